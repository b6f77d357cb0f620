//! `dwt study table2|points|delay CASE`: the paper's Table 2, Fig. 8 and Fig. 14 for the DWT loop in the
//! frequency domain with ideal actuation, Monte Carlo over seeded mode-shape errors, in parallel over seeds.

use super::dwt_loop::{choose_points, setup, LoopSetup, PlacementKind};
use super::output::{out_dir, print_json, progress_bar, write_csv_cells, write_json, Cell};
use super::plot::{lines, panels, Panel, Series};
use super::CaseArgs;
use anyhow::{anyhow, Result};
use clap::Args;
use dwt::dwt_flutter::study::{
    monte_carlo, table2_cells, NoiseCell, Statistic, Stop, StopRule, FIRST_SEED, PAPER_TABLE2,
};
use dwt::dwt_flutter::{loops, LoopSpec, Truth};
use dwt::placement::Candidates;
use serde_json::json;
use std::fmt::Write as _;
use std::time::Instant;

#[derive(Args)]
pub struct LoopStudyArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Most draws per noisy cell: draws are added in batches of 16 (antithetic pairs) until the standard
    /// error of the mean error is at most --se-target-pp, or this cap (then the output says so).
    #[arg(long, default_value_t = 1024)]
    pub seeds: usize,
    /// Target standard error of a noisy cell's mean error (percentage points).
    #[arg(long, default_value_t = 0.25)]
    pub se_target_pp: f64,
    /// Point counts studied.
    #[arg(long, value_delimiter = ',', default_value = "2,3,4,5")]
    pub points: Vec<usize>,
    /// Noise levels (percent).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', default_value = "0,5,10")]
    pub noise_percent: Vec<f64>,
}

#[derive(Args)]
pub struct DelayStudyArgs {
    #[command(flatten)]
    pub study: LoopStudyArgs,
    /// Delays (ms).
    #[arg(
        long,
        allow_negative_numbers = true,
        value_delimiter = ',',
        default_value = "0,0.5,1,2,3,5,8,12"
    )]
    pub delay_ms: Vec<f64>,
    /// Points of the loop.
    #[arg(long, default_value_t = 4)]
    pub n_points: usize,
    /// Cut-off of the band limit (second-order Butterworth on the force references) in the remedies panel, Hz.
    #[arg(long, allow_negative_numbers = true, default_value_t = 60.0)]
    pub band_limit_hz: f64,
}

pub const PLACEMENTS: [(PlacementKind, &str); 2] =
    [(PlacementKind::Efi, "efi"), (PlacementKind::Spillover, "spillover")];

struct Row {
    placement: &'static str,
    nodes: Vec<u32>,
    cond: f64,
    /// The set's nominal loop: 100 (V/V_ref − 1) and its flutter frequency against the reference's.
    nominal: Nominal,
    /// The spillover-aware search's account of the set (None for EfI).
    search: Option<dwt::placement::SpilloverSummary>,
    cells: Vec<NoiseCell>,
}

/// A set's nominal loop (no noise, no delay), continued from the reference: its branch and speed.
#[derive(Clone, Copy, serde::Serialize)]
struct Nominal {
    speed_error_percent: Option<f64>,
    frequency_hz: Option<f64>,
    frequency_error_percent: Option<f64>,
}

fn nominal(s: &LoopSetup, nodes: &[u32], m: usize) -> Nominal {
    let f_ref = s.truth.start.frequency_hz();
    let r = loops::solve(&s.truth, &s.candidates, &LoopSpec::nominal(nodes.to_vec(), m)).ok();
    let f = r.as_ref().and_then(|r| r.flutter_frequency_hz);
    Nominal {
        speed_error_percent: r.and_then(|r| r.error_percent),
        frequency_hz: f,
        frequency_error_percent: f.map(|f| 100.0 * (f / f_ref - 1.0)),
    }
}

/// The stop rule of the noisy cells (Table 2's, watching `statistic`).
fn rule(a: &LoopStudyArgs, statistic: Statistic) -> StopRule {
    StopRule {
        target_se_percent: a.se_target_pp,
        statistic,
        ..StopRule::table2(a.seeds)
    }
}

fn validate(a: &LoopStudyArgs) -> Result<()> {
    if a.seeds == 0 || a.seeds > 100_000 {
        return Err(anyhow!(
            "--seeds {}: the cap on draws per noisy cell must be in 1..=100000",
            a.seeds
        ));
    }
    if !(a.se_target_pp.is_finite() && a.se_target_pp > 0.0) {
        return Err(anyhow!("--se-target-pp {}: must be finite and > 0", a.se_target_pp));
    }
    if let Some(e) = a
        .noise_percent
        .iter()
        .find(|e| !(e.is_finite() && (0.0..100.0).contains(*e)))
    {
        return Err(anyhow!("--noise-percent {e}: each level must be in [0, 100)"));
    }
    if let Some(j) = a.points.iter().find(|&&j| j == 0) {
        return Err(anyhow!("--points {j}: at least one point"));
    }
    Ok(())
}

fn rows(s: &LoopSetup, a: &LoopStudyArgs, placements: &[(PlacementKind, &'static str)]) -> Result<Vec<Row>> {
    let mut sets = Vec::new();
    for &j in &a.points {
        let m = j.min(s.case_aero_modes);
        for &(kind, name) in placements {
            let pl = choose_points(s, None, j, m, kind)?;
            sets.push((name, pl.node_ids(), m, pl.cond_phi_j, pl.search));
        }
    }
    let pb = progress_bar((sets.len() * a.noise_percent.len()) as u64, "Table 2 cells");
    let nodes: Vec<(Vec<u32>, usize)> = sets.iter().map(|t| (t.1.clone(), t.2)).collect();
    let cells = table2_cells(
        &s.truth,
        &s.candidates,
        &nodes,
        &a.noise_percent,
        &rule(a, Statistic::Branch),
        &|| pb.inc(1),
    );
    pb.finish_and_clear();
    Ok(sets
        .into_iter()
        .zip(cells)
        .map(|((placement, nodes, m, cond, search), cells)| Row {
            placement,
            nominal: nominal(s, &nodes, m),
            nodes,
            cond,
            search,
            cells,
        })
        .collect())
}

/// One line per draw of every noisy cell: what the statistics are taken over, to check them from outside.
fn draws_csv(rows: &[Row]) -> String {
    let o = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6}"));
    let mut t = String::from("points,placement,noise_percent,seed,sign,first_onset,branch_speed_m_s,branch_error_percent,first_speed_m_s,first_error_percent,divergence_speed_m_s,branch_frequency_hz\n");
    for r in rows {
        for c in &r.cells {
            for d in &c.draws {
                t += &format!(
                    "{},{},{},{},{},{},{},{},{},{},{},{}\n",
                    c.points,
                    r.placement,
                    c.noise_percent,
                    d.seed,
                    d.sign,
                    serde_json::to_value(d.first)
                        .ok()
                        .and_then(|v| v.as_str().map(String::from))
                        .unwrap_or_default(),
                    o(d.branch_speed_m_s),
                    o(d.branch_error_percent),
                    o(d.first_speed_m_s),
                    o(d.first_error_percent),
                    o(d.divergence_speed_m_s),
                    o(d.branch_frequency_hz)
                );
            }
        }
    }
    t
}

/// "+1.23 ± 0.21 (SE; sd 4.1), 2 other-branch / 1 divergence first of 96, cap" for a table.
fn cell_text(c: &NoiseCell) -> String {
    if c.stop == Stop::Deterministic {
        return format!("{:+.2} ({})", c.mean_error_percent, onset_word(c));
    }
    format!(
        "{:+.2} ± {} (sd {:.2}; {} draws, {} other branch / {} divergence first{})",
        c.mean_error_percent,
        if c.se_error_percent.is_finite() {
            format!("{:.2}", c.se_error_percent)
        } else {
            "n/a (one seed)".to_string()
        },
        c.sd_error_percent,
        c.seeds,
        c.other_branch_first,
        c.divergence_first,
        if c.se_met() {
            ""
        } else {
            "; cap reached, SE target not met"
        }
    )
}

fn onset_word(c: &NoiseCell) -> &'static str {
    match c.draws.first().map(|d| d.first) {
        Some(dwt::dwt_flutter::study::FirstOnset::Branch) => "branch first",
        Some(dwt::dwt_flutter::study::FirstOnset::OtherBranch) => "another branch first",
        Some(dwt::dwt_flutter::study::FirstOnset::Divergence) => "divergence first",
        _ => "no instability",
    }
}

fn cells_json(rows: &[Row]) -> serde_json::Value {
    json!(rows
        .iter()
        .map(|r| json!({"placement": r.placement, "points": r.nodes.len(), "nodes": r.nodes, "cond_phi_hat": r.cond,
            "nominal_speed_error_percent": r.nominal.speed_error_percent, "nominal_frequency_hz": r.nominal.frequency_hz,
            "nominal_frequency_error_percent": r.nominal.frequency_error_percent, "search": r.search, "cells": r.cells}))
        .collect::<Vec<_>>())
}

/// A richer truth (every mode of a larger FE modal analysis) to evaluate point sets against.
fn richer_truth(lc: &dwt::case::LoadedCase, n: usize) -> Result<Option<(Truth, Candidates)>> {
    if lc.case.fe.is_none() {
        return Ok(None);
    }
    // the same truth as every loop command, of a modal analysis with n modes
    let mut rich = lc.clone();
    rich.case.structure.n_modes = Some(n);
    let s = setup(&rich)?;
    Ok(Some((s.truth, s.candidates)))
}

/// table2.md: one row per point set, each noisy cell with its SE, its draws and what went first.
fn table2_markdown(s: &LoopSetup, a: &LoopStudyArgs, rows: &[Row], paper: bool) -> String {
    let mut md = String::new();
    let capped = rows.iter().flat_map(|r| &r.cells).filter(|c| !c.se_met()).count();
    let _ = writeln!(
        md,
        "# Table 2 equivalent: {} (M {}, {}-mode truth, reference {:.2} m/s)\n\nDWT flutter speed with ideal actuation (frequency domain). Error = 100 (V_dwt/V_ref - 1) of the branch that flutters in the truth, mean ± its standard error over the draws where that branch goes unstable first; draws that go unstable on another branch or diverge first (p-k sweep of each draw's loop over every branch, static divergence) are counted, not averaged. Draws are antithetic pairs of seeded mode-shape errors from seed {FIRST_SEED}, added 16 at a time until the SE is at most {} percentage points (at least 32, at most {} per cell). {}\n",
        s.name,
        s.truth.mach,
        s.truth.n_modes(),
        s.truth.start.velocity_m_s,
        a.se_target_pp,
        a.seeds,
        if capped == 0 {
            "Every noisy cell met the SE target.".to_string()
        } else {
            format!("**{capped} cells reached the cap before the SE target** (marked).")
        }
    );
    let _ = write!(md, "| points | placement | nodes | cond |");
    for e in &a.noise_percent {
        let _ = write!(md, " {e} %: speed (m/s) | {e} %: error (%) |");
    }
    if paper {
        let _ = write!(md, " paper speeds 0/5/10 % | paper errors (%) |");
    }
    let _ = writeln!(md);
    let _ = writeln!(
        md,
        "|{}",
        "---|".repeat(4 + 2 * a.noise_percent.len() + if paper { 2 } else { 0 })
    );
    for r in rows {
        let _ = write!(
            md,
            "| {} | {} | {:?} | {:.2} |",
            r.nodes.len(),
            r.placement,
            r.nodes,
            r.cond
        );
        for c in &r.cells {
            let _ = write!(md, " {:.1} | {} |", c.mean_speed_m_s, cell_text(c));
        }
        if paper {
            match PAPER_TABLE2.iter().find(|p| p.0 == r.nodes.len()) {
                Some(p) => {
                    let _ = write!(md, " {:?} | {:?} |", p.1, p.2);
                }
                None => {
                    let _ = write!(md, " - | - |");
                }
            }
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(
        md,
        "\nNominal loops (no noise), continued from the reference's flutter at {:.3} Hz: the branch each set flutters on. The spillover-aware search admits only sets whose nominal loop flutters within {} % of that frequency.\n",
        s.truth.start.frequency_hz(),
        100.0 * dwt::placement::BRANCH_FREQUENCY_TOLERANCE
    );
    for r in rows {
        let _ = writeln!(md, "- {} points, {}: {}", r.nodes.len(), r.placement, nominal_text(r));
    }
    md
}

/// "speed error +0.81 %, 8.700 Hz (-0.61 %); search: 512 sets scored, 40 rejected for another branch".
fn nominal_text(r: &Row) -> String {
    let o = |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map_or("-".to_string(), f);
    let mut t = format!(
        "speed error {} %, flutter at {} Hz ({} % from the reference)",
        o(r.nominal.speed_error_percent, &|v| format!("{v:+.2}")),
        o(r.nominal.frequency_hz, &|v| format!("{v:.3}")),
        o(r.nominal.frequency_error_percent, &|v| format!("{v:+.2}"))
    );
    if let Some(x) = &r.search {
        let _ = write!(
            t,
            "; search: {} sets scored, {} rejected for fluttering on another branch, {} over the condition cap or without a neutral point",
            x.sets_scored, x.rejected_other_branch, x.rejected_inadmissible
        );
    }
    t
}

pub fn run_table2(a: &LoopStudyArgs) -> Result<()> {
    validate(a)?;
    let t0 = Instant::now();
    let lc = a.case.load()?;
    let s = setup(&lc)?;
    let rows = rows(&s, a, &PLACEMENTS)?;
    let dir = out_dir(&a.case.out, &s.name, "study/table2")?;
    let v_ref = s.truth.start.velocity_m_s;
    let paper = s.name == "paper-plate";
    let md = table2_markdown(&s, a, &rows, paper);
    let mut header = vec!["points".to_string(), "placement".into(), "cond_phi_hat".into()];
    for e in &a.noise_percent {
        header.extend([
            format!("speed_m_s_at_{e}_percent"),
            format!("mean_error_percent_at_{e}_percent"),
            format!("sd_error_percent_at_{e}_percent"),
            format!("se_error_percent_at_{e}_percent"),
            format!("mean_abs_error_percent_at_{e}_percent"),
            format!("draws_at_{e}_percent"),
            format!("other_branch_first_at_{e}_percent"),
            format!("divergence_first_at_{e}_percent"),
        ]);
    }
    header.extend([
        "nominal_speed_error_percent".to_string(),
        "nominal_frequency_hz".into(),
        "nominal_frequency_error_percent".into(),
        "search_sets_scored".into(),
        "search_rejected_other_branch".into(),
    ]);
    write_csv_cells(
        &dir.join("table2.csv"),
        &header,
        rows.iter().map(|r| {
            let mut v = vec![Cell::from(r.nodes.len()), Cell::from(r.placement), r.cond.into()];
            for c in &r.cells {
                v.extend([
                    c.mean_speed_m_s.into(),
                    c.mean_error_percent.into(),
                    c.sd_error_percent.into(),
                    c.se_error_percent.into(),
                    c.mean_abs_error_percent.into(),
                    Cell::from(c.seeds),
                    Cell::from(c.other_branch_first),
                    Cell::from(c.divergence_first),
                ]);
            }
            let n = |v: Option<usize>| v.map_or(Cell::None, Cell::from);
            v.extend([
                r.nominal.speed_error_percent.into(),
                r.nominal.frequency_hz.into(),
                r.nominal.frequency_error_percent.into(),
                n(r.search.as_ref().map(|x| x.sets_scored)),
                n(r.search.as_ref().map(|x| x.rejected_other_branch)),
            ]);
            v
        }),
    )?;
    std::fs::write(dir.join("table2_draws.csv"), draws_csv(&rows))?;
    std::fs::write(dir.join("table2.md"), &md)?;
    // One panel per placement, one colour per noise level, bars ± 2 SE; the paper's Table 2 (its EfI
    // points) as markers of the same colour in both, only for the paper's plate.
    let panel_series = |name: &str| {
        let mut series = Vec::new();
        for (ci, e) in a.noise_percent.iter().enumerate() {
            let pts: Vec<(f64, f64, f64)> = rows
                .iter()
                .filter(|r| r.placement == name)
                .map(|r| {
                    let c = &r.cells[ci];
                    (r.nodes.len() as f64, c.mean_error_percent, 2.0 * c.se_error_percent)
                })
                .filter(|p| p.1.is_finite() && p.2.is_finite())
                .collect();
            series.push(Series {
                name: format!("ours, {e} % noise"),
                points: pts.iter().map(|p| (p.0, p.1)).collect(),
                markers: false,
                colour: Some(ci),
            });
            series.extend(super::demo_plots::error_bars(&pts, ci));
            if let Some(k) = [0.0, 5.0, 10.0]
                .iter()
                .position(|p| (p - e).abs() < 1e-9)
                .filter(|_| paper)
            {
                series.push(Series {
                    name: format!("paper Table 2, {e} % noise"),
                    points: PAPER_TABLE2.iter().map(|p| (p.0 as f64, p.2[k])).collect(),
                    markers: true,
                    colour: Some(ci),
                });
            }
        }
        series
    };
    let efi = panel_series("efi");
    let spill = panel_series("spillover");
    let title = format!(
        "{}: mean DWT flutter-speed error (bars ± 2 SE); top EfI points, bottom spillover-aware points",
        s.name
    );
    let ys = efi
        .iter()
        .chain(&spill)
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite());
    let (lo, hi) = ys.fold((0.0f64, 0.0f64), |(l, h), v| (l.min(v), h.max(v)));
    let pad = 0.05 * (hi - lo).max(1e-3);
    let mut top = Panel::new(&title, "points j", "EfI: mean error [%]", &efi);
    let mut bottom = Panel::new("", "points j", "spillover-aware: mean error [%]", &spill);
    // The same error scale in both panels, with zero in it.
    top.y_range = Some((lo - pad, hi + pad));
    bottom.y_range = top.y_range;
    top.h_lines.push(super::plot::RefLine::default());
    bottom.h_lines.push(super::plot::RefLine::default());
    panels(&dir.join("table2.png"), 1100, &[450, 400], &[top, bottom]).map_err(|e| anyhow!("table2.png: {e}"))?;
    let elapsed = t0.elapsed().as_secs_f64();
    let out = json!({
        "case": s.name, "reference_speed_m_s": v_ref, "truth_modes": s.truth.n_modes(), "max_draws": a.seeds,
        "se_target_pp": a.se_target_pp, "first_seed": FIRST_SEED,
        "se_target_met": rows.iter().all(|r| r.cells.iter().all(|c| c.se_met())),
        "rows": cells_json(&rows), "elapsed_s": elapsed,
        "files": ["table2.md", "table2.csv", "table2_draws.csv", "table2.png", "table2.json"],
        "output_dir": dir.display().to_string(),
    });
    write_json(&dir.join("table2.json"), &out)?;
    if a.case.json {
        print_json(&out);
    } else {
        print!("{md}");
        println!(
            "\n{:.1} s; files in {}: table2.md, table2.csv, table2_draws.csv, table2.png, table2.json",
            elapsed,
            dir.display()
        );
    }
    Ok(())
}

pub fn run_points(a: &LoopStudyArgs) -> Result<()> {
    validate(a)?;
    let t0 = Instant::now();
    let lc = a.case.load()?;
    let s = setup(&lc)?;
    let rows = rows(&s, a, &PLACEMENTS)?;
    let rich_n = 2 * s.truth.n_modes();
    let rich = richer_truth(&lc, rich_n)?;
    let dir = out_dir(&a.case.out, &s.name, "study/points")?;
    let mut table = Vec::new();
    for r in &rows {
        let m = r.nodes.len().min(s.case_aero_modes);
        let rich_loop = rich.as_ref().and_then(|(t, c)| {
            let spec = LoopSpec::nominal(r.nodes.clone(), m);
            let f_ref = t.start.frequency_hz();
            loops::solve(t, c, &spec).ok().map(|x| {
                (
                    x.error_percent,
                    x.flutter_frequency_hz.map(|f| 100.0 * (f / f_ref - 1.0)),
                )
            })
        });
        let rich_err = rich_loop.and_then(|x| x.0);
        table.push(json!({
            "placement": r.placement, "points": r.nodes.len(), "nodes": r.nodes, "cond_phi_hat": r.cond,
            "nominal_error_percent": r.cells[0].mean_error_percent,
            "nominal_frequency_hz": r.nominal.frequency_hz,
            "nominal_frequency_error_percent": r.nominal.frequency_error_percent,
            "richer_truth_frequency_error_percent": rich_loop.and_then(|x| x.1),
            "search": r.search,
            "noise": r.cells.iter().map(|c| json!({"noise_percent": c.noise_percent, "mean_error_percent": c.mean_error_percent, "sd_error_percent": c.sd_error_percent, "mean_abs_error_percent": c.mean_abs_error_percent})).collect::<Vec<_>>(),
            "richer_truth_error_percent": rich_err,
        }));
    }
    let mut md = format!(
        "# Fig. 8 equivalent: {} — DWT flutter-speed error against points, EfI and spillover-aware placement\n\nTruth: {} modes (reference {:.2} m/s); richer truth: {} modes{}. Ideal actuation, no delay; noisy columns: mean |error| over {} seeds.\n\n| points | placement | nodes | cond | nominal (%) |",
        s.name,
        s.truth.n_modes(),
        s.truth.start.velocity_m_s,
        rich_n,
        rich.as_ref().map_or(" (not available: modal-data case)".to_string(), |(t, _)| format!(" (reference {:.2} m/s)", t.start.velocity_m_s)),
        a.seeds
    );
    for e in a.noise_percent.iter().filter(|e| **e > 0.0) {
        md += &format!(" {e} % mean|e| (%) | {e} % sd (%) |");
    }
    md += " richer truth (%) | nominal frequency error (%) |\n|---|---|---|---|---|";
    md += &"---|---|".repeat(a.noise_percent.iter().filter(|e| **e > 0.0).count());
    md += "---|---|\n";
    for (r, t) in rows.iter().zip(&table) {
        md += &format!(
            "| {} | {} | {:?} | {:.2} | {:+.3} |",
            r.nodes.len(),
            r.placement,
            r.nodes,
            r.cond,
            r.cells[0].mean_error_percent
        );
        for c in r.cells.iter().filter(|c| c.noise_percent > 0.0) {
            md += &format!(" {:.2} | {:.2} |", c.mean_abs_error_percent, c.sd_error_percent);
        }
        md += &match t["richer_truth_error_percent"].as_f64() {
            Some(v) => format!(" {v:+.3} |"),
            None => " - |".into(),
        };
        md += &match r.nominal.frequency_error_percent {
            Some(v) => format!(" {v:+.2} |\n"),
            None => " - |\n".into(),
        };
    }
    std::fs::write(dir.join("points.md"), &md)?;
    let mut series = Vec::new();
    for (pi, (_, name)) in PLACEMENTS.iter().enumerate() {
        let sel: Vec<(&Row, &serde_json::Value)> =
            rows.iter().zip(&table).filter(|(r, _)| r.placement == *name).collect();
        series.push(Series {
            name: format!("{name}, nominal |error|"),
            points: sel
                .iter()
                .map(|(r, _)| (r.nodes.len() as f64, r.cells[0].mean_error_percent.abs()))
                .collect(),
            // one point count makes no line: show it as a marker
            markers: sel.len() == 1,
            colour: Some(pi),
        });
        series.push(Series {
            name: format!("{name}, richer truth |error|"),
            points: sel
                .iter()
                .filter_map(|(r, t)| {
                    t["richer_truth_error_percent"]
                        .as_f64()
                        .map(|v| (r.nodes.len() as f64, v.abs()))
                })
                .collect(),
            markers: true,
            colour: Some(pi),
        });
    }
    // the paper's numbers are for its plate only
    if s.name == "paper-plate" {
        series.push(Series {
            name: "paper, no noise".into(),
            points: PAPER_TABLE2.iter().map(|p| (p.0 as f64, p.2[0])).collect(),
            markers: true,
            colour: Some(7),
        });
    }
    lines(
        &dir.join("points.png"),
        &format!("{}: |DWT flutter-speed error| against points (no noise)", s.name),
        "points j",
        "|error| [%]",
        &series,
        false,
        false,
    )
    .map_err(|e| anyhow!("points.png: {e}"))?;
    let elapsed = t0.elapsed().as_secs_f64();
    let out = json!({"case": s.name, "reference_speed_m_s": s.truth.start.velocity_m_s, "truth_modes": s.truth.n_modes(),
        "richer_truth_modes": rich.as_ref().map(|(t, _)| t.n_modes()), "rows": table, "elapsed_s": elapsed,
        "figure_shows_paper_table2": s.name == "paper-plate",
        "files": ["points.md", "points.png", "points.json"], "output_dir": dir.display().to_string()});
    write_json(&dir.join("points.json"), &out)?;
    if a.case.json {
        print_json(&out);
    } else {
        print!("{md}");
        println!(
            "\n{:.1} s; files in {}: points.md, points.png, points.json",
            elapsed,
            dir.display()
        );
    }
    Ok(())
}

pub fn run_delay(a: &DelayStudyArgs) -> Result<()> {
    validate(&a.study)?;
    if let Some(t) = a.delay_ms.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
        return Err(anyhow!("--delay-ms {t}: delays must be finite and >= 0"));
    }
    let t0 = Instant::now();
    let lc = a.study.case.load()?;
    let s = setup(&lc)?;
    let j = a.n_points;
    let m = j.min(s.case_aero_modes);
    let pl = choose_points(&s, None, j, m, PlacementKind::Efi)?;
    let pb = progress_bar((a.delay_ms.len() * a.study.noise_percent.len()) as u64, "delays");
    let mut cells = Vec::new();
    for &e in &a.study.noise_percent {
        for &d in &a.delay_ms {
            let base = LoopSpec {
                delay_s: d * 1e-3,
                ..LoopSpec::nominal(pl.node_ids(), m)
            };
            cells.push(monte_carlo(
                &s.truth,
                &s.candidates,
                &base,
                e,
                &rule(&a.study, Statistic::First),
                FIRST_SEED,
            ));
            pb.inc(1);
        }
    }
    pb.finish_and_clear();
    // the full p-k sweep of the nominal loop at each delay sees every branch: a delay destabilises modes far
    // above the flutter frequency (the sudden jump of the paper's Fig. 14)
    let eq = loops::equivalence(&s.truth, &s.candidates, &LoopSpec::nominal(pl.node_ids(), m))
        .map_err(|e| anyhow!("{e}"))?;
    let gaf = eq.dwt_gaf_set(&s.truth.gaf).map_err(|e| anyhow!("{e}"))?;
    let mut sweeps = Vec::new();
    for &d in &a.delay_ms {
        let r = s.truth.pk(&gaf, d * 1e-3).map_err(|e| anyhow!("{e}"))?;
        sweeps.push(json!({
            "delay_ms": d,
            "first_flutter_speed_m_s": r.flutter.as_ref().map(|f| f.velocity_m_s),
            "first_flutter_frequency_hz": r.flutter.as_ref().map(|f| f.frequency_hz),
            "first_flutter_mode": r.flutter.as_ref().map(|f| f.mode),
            "error_percent": r.flutter.as_ref().map(|f| 100.0 * (f.velocity_m_s / s.truth.start.velocity_m_s - 1.0)),
            "k_in_list": r.flutter.as_ref().map(|f| f.k_in_list),
        }));
    }
    // what a band limit and a delay compensation buy: the linear loop's eigenvalues see every branch
    if !(a.band_limit_hz.is_finite() && a.band_limit_hz > 0.0) {
        return Err(anyhow!("--band-limit-hz {}: must be finite and > 0", a.band_limit_hz));
    }
    let aero = super::loop_methods::loop_aero(&s, m)?;
    let nominal = LoopSpec::nominal(pl.node_ids(), m);
    let v = &s.truth.settings.velocities_m_s;
    let remedies: [(&str, bool, bool); 4] = [
        ("delay alone", false, false),
        ("band limit", true, false),
        ("compensation", false, true),
        ("band limit + compensation", true, true),
    ];
    let pb = progress_bar((a.delay_ms.len() * remedies.len()) as u64, "remedies");
    let mut remedy_rows = Vec::new();
    for &(name, band, comp) in &remedies {
        for &d in &a.delay_ms {
            let mut path = dwt::closed_loop::SignalPath::delay(d * 1e-3);
            if band {
                path.band_limit_hz = Some(a.band_limit_hz);
            }
            if comp {
                path.compensation_s = d * 1e-3;
            }
            let lin =
                dwt::closed_loop::ideal(&s.truth, &s.candidates, &nominal, &aero, path).map_err(|e| anyhow!("{e}"))?;
            let on = lin.onset(v[0], v[v.len() - 1], 80);
            let (speed, freq, kind, note) = match on {
                Ok(Some(o)) => (Some(o.velocity_m_s), Some(o.frequency_hz), o.kind, None),
                Ok(None) => (None, None, "none", None),
                // unstable already at the lowest speed: the first instability is at or below it
                Err(e) => (Some(v[0]), None, "at or below the lowest speed", Some(e)),
            };
            remedy_rows.push(json!({
                "remedy": name, "delay_ms": d, "speed_m_s": speed, "frequency_hz": freq, "kind": kind, "note": note,
                "error_percent": speed.map(|v| 100.0 * (v / s.truth.start.velocity_m_s - 1.0)),
            }));
            pb.inc(1);
        }
    }
    pb.finish_and_clear();
    let dir = out_dir(&a.study.case.out, &s.name, "study/delay")?;
    {
        // text columns: written by hand
        let mut text = String::from("remedy,delay_ms,speed_m_s,frequency_hz,error_percent,kind\n");
        for r in &remedy_rows {
            text += &format!(
                "{},{},{},{},{},{}\n",
                r["remedy"].as_str().unwrap_or(""),
                r["delay_ms"],
                r["speed_m_s"].as_f64().map_or(String::new(), |v| format!("{v:.4}")),
                r["frequency_hz"].as_f64().map_or(String::new(), |v| format!("{v:.4}")),
                r["error_percent"].as_f64().map_or(String::new(), |v| format!("{v:.4}")),
                r["kind"].as_str().unwrap_or("")
            );
        }
        std::fs::write(dir.join("delay_remedies.csv"), text)?;
    }
    let remedy_series: Vec<Series> = remedies
        .iter()
        .enumerate()
        .map(|(i, (name, _, _))| Series {
            name: if name.contains("band") {
                format!("{name} ({} Hz)", a.band_limit_hz)
            } else {
                name.to_string()
            },
            points: remedy_rows
                .iter()
                .filter(|r| r["remedy"] == *name)
                .filter_map(|r| Some((r["delay_ms"].as_f64()?, r["error_percent"].as_f64()?)))
                .collect(),
            markers: false,
            colour: Some(i),
        })
        .collect();
    // Markers at the delays computed (the lines only join them), and the floor: a loop already
    // unstable at the lowest speed swept has its first instability at or below it.
    let remedy_series = super::plot::with_point_markers(remedy_series);
    let title = format!(
        "{}: first instability against delay, with a band limit and compensation",
        s.name
    );
    let mut panel = Panel::new(
        &title,
        "delay [ms]",
        "error of the first instability [%]",
        &remedy_series,
    );
    panel.h_lines.push(super::plot::RefLine {
        value: 100.0 * (v[0] / s.truth.start.velocity_m_s - 1.0),
        label: format!(" floor: unstable at or below {:.0} m/s, the lowest speed swept", v[0]),
    });
    panel.h_lines.push(super::plot::RefLine::default());
    panels(&dir.join("delay_remedies.png"), 1100, &[620], &[panel]).map_err(|e| anyhow!("delay_remedies.png: {e}"))?;
    write_csv_cells(
        &dir.join("delay.csv"),
        &[
            "noise_percent".into(),
            "delay_ms".into(),
            "mean_speed_m_s".into(),
            "mean_error_percent".into(),
            "sd_error_percent".into(),
            "failures".into(),
        ],
        cells.iter().map(|c| {
            vec![
                c.noise_percent.into(),
                (c.delay_s * 1e3).into(),
                c.mean_speed_m_s.into(),
                c.mean_error_percent.into(),
                c.sd_error_percent.into(),
                Cell::from(c.failures),
            ]
        }),
    )?;
    let mut series: Vec<Series> = a
        .study
        .noise_percent
        .iter()
        .enumerate()
        .map(|(i, e)| Series {
            name: format!("{e} % shape noise"),
            points: cells
                .iter()
                .filter(|c| (c.noise_percent - e).abs() < 1e-12 && c.mean_error_percent.is_finite())
                .map(|c| (c.delay_s * 1e3, c.mean_error_percent))
                .collect(),
            markers: false,
            colour: Some(i),
        })
        .collect();
    series.push(Series {
        name: "no noise, every branch (p-k sweep)".into(),
        points: sweeps
            .iter()
            .filter_map(|w| Some((w["delay_ms"].as_f64()?, w["error_percent"].as_f64()?)))
            .collect(),
        markers: true,
        colour: Some(7),
    });
    // Markers at the delays computed; the lines only join them.
    let series = super::plot::with_point_markers(series);
    let title = format!(
        "{}: DWT flutter-speed error against loop delay ({j} EfI points, ideal actuation)",
        s.name
    );
    let mut panel = Panel::new(
        &title,
        "delay [ms]",
        "error against the reference flutter speed [%]",
        &series,
    );
    panel.h_lines.push(super::plot::RefLine::default());
    panels(&dir.join("delay.png"), 1100, &[620], &[panel]).map_err(|e| anyhow!("delay.png: {e}"))?;
    let elapsed = t0.elapsed().as_secs_f64();
    let out = json!({"case": s.name, "points": pl.node_ids(), "modes": m, "reference_speed_m_s": s.truth.start.velocity_m_s,
        "cells": cells, "sweeps": sweeps, "remedies": remedy_rows, "band_limit_hz": a.band_limit_hz, "elapsed_s": elapsed,
        "files": ["delay.csv", "delay.png", "delay_remedies.csv", "delay_remedies.png", "delay.json"], "output_dir": dir.display().to_string()});
    write_json(&dir.join("delay.json"), &out)?;
    if a.study.case.json {
        print_json(&out);
    } else {
        println!(
            "{}: {j} EfI points {:?}, aero model in {m} modes, reference {:.2} m/s",
            s.name,
            pl.node_ids(),
            s.truth.start.velocity_m_s
        );
        println!(
            "{:>8} {:>10} {:>12} {:>14} {:>8}",
            "noise %", "delay ms", "speed m/s", "error %", "failed"
        );
        for c in &cells {
            println!(
                "{:>8} {:>10} {:>12.2} {:>8.3} ± {:<5.3} {:>6}",
                c.noise_percent,
                c.delay_s * 1e3,
                c.mean_speed_m_s,
                c.mean_error_percent,
                c.sd_error_percent,
                c.failures
            );
        }
        println!("every branch, no noise (p-k sweep of the loop):");
        for w in &sweeps {
            match w["first_flutter_speed_m_s"].as_f64() {
                Some(v) => println!(
                    "  delay {:>5} ms: {:.2} m/s ({:+.2} %), {:.1} Hz, branch of mode {}{}",
                    w["delay_ms"],
                    v,
                    w["error_percent"].as_f64().unwrap_or(f64::NAN),
                    w["first_flutter_frequency_hz"].as_f64().unwrap_or(f64::NAN),
                    w["first_flutter_mode"],
                    if w["k_in_list"].as_bool() == Some(false) {
                        " (k beyond aero.reduced_frequencies: Q extrapolated)"
                    } else {
                        ""
                    }
                ),
                None => println!("  delay {:>5} ms: no flutter in range", w["delay_ms"]),
            }
        }
        println!("first instability of the linear loop (eigenvalues, every branch), with the remedies:");
        for r in &remedy_rows {
            match r["speed_m_s"].as_f64() {
                // a loop unstable from the lowest speed swept has no frequency of its own onset: say so
                Some(v) => println!(
                    "  {:<26} {:>5} ms: {}{:.2} m/s ({:+.2} %){}",
                    r["remedy"].as_str().unwrap_or(""),
                    r["delay_ms"],
                    if r["frequency_hz"].is_null() {
                        "unstable already at "
                    } else {
                        ""
                    },
                    v,
                    r["error_percent"].as_f64().unwrap_or(f64::NAN),
                    r["frequency_hz"]
                        .as_f64()
                        .map_or(", the lowest speed swept".to_string(), |f| format!(
                            ", {f:.1} Hz {}",
                            r["kind"].as_str().unwrap_or("")
                        ))
                ),
                None => println!(
                    "  {:<26} {:>5} ms: {}",
                    r["remedy"].as_str().unwrap_or(""),
                    r["delay_ms"],
                    r["kind"].as_str().unwrap_or("")
                ),
            }
        }
        println!(
            "{:.1} s; files in {}: delay.csv, delay.png, delay_remedies.csv, delay_remedies.png, delay.json",
            elapsed,
            dir.display()
        );
    }
    Ok(())
}

#[derive(Args)]
pub struct MachStudyArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Mach numbers (each gets its own GAFs and reference).
    #[arg(
        long,
        allow_negative_numbers = true,
        value_delimiter = ',',
        default_value = "0.5,0.6,0.7,0.8"
    )]
    pub mach: Vec<f64>,
    /// Points of the loop (the paper's Fig. 7 uses five).
    #[arg(long, default_value_t = 5)]
    pub n_points: usize,
}

/// Fig. 7's rows: at each Mach number the truth's reference and the DWT loop's flutter speed for each
/// placement of `n_points` points. A Mach number that cannot be done gets a row with its "error".
pub fn mach_rows(
    lc: &dwt::case::LoadedCase,
    machs: &[f64],
    n_points: usize,
    placements: &[(PlacementKind, &'static str)],
    progress: &dyn Fn(),
) -> Vec<serde_json::Value> {
    let one = |mach: f64| -> Result<serde_json::Value> {
        let mut lm = lc.clone();
        if let Some(aero) = lm.case.aero.as_mut() {
            aero.mach = vec![mach];
        }
        if let Some(f) = lm.case.flutter.as_mut() {
            f.mach = Some(vec![mach]);
        }
        let s = setup(&lm)?;
        let j = n_points;
        let m = j.min(s.case_aero_modes);
        let mut row = json!({"mach": mach, "reference_speed_m_s": s.truth.start.velocity_m_s,
            "reference_frequency_hz": s.truth.start.frequency_hz()});
        for &(kind, name) in placements {
            let pl = choose_points(&s, None, j, m, kind)?;
            let spec = LoopSpec::nominal(pl.node_ids(), m);
            let r = loops::solve(&s.truth, &s.candidates, &spec).map_err(|e| anyhow!("{e}"))?;
            row[format!("{name}_nodes")] = json!(pl.node_ids());
            row[format!("{name}_speed_m_s")] = json!(r.flutter_speed_m_s);
            row[format!("{name}_frequency_hz")] = json!(r.flutter_frequency_hz);
            row[format!("{name}_error_percent")] = json!(r.error_percent);
        }
        Ok(row)
    };
    machs
        .iter()
        .map(|&mach| {
            let r = one(mach).unwrap_or_else(|e| json!({"mach": mach, "error": format!("M {mach}: {e:#}")}));
            progress();
            r
        })
        .collect()
}

pub fn run_mach(a: &MachStudyArgs) -> Result<()> {
    if let Some(m) = a.mach.iter().find(|m| !(m.is_finite() && (0.0..1.0).contains(*m))) {
        return Err(anyhow!(
            "--mach {m}: the doublet-lattice GAFs are subsonic, each Mach number must be in [0, 1)"
        ));
    }
    let t0 = Instant::now();
    let lc = a.case.load()?;
    let pb = progress_bar(a.mach.len() as u64, "Mach");
    let rows = mach_rows(&lc, &a.mach, a.n_points, &PLACEMENTS, &|| pb.inc(1));
    pb.finish_and_clear();
    if let Some(e) = rows.iter().find_map(|r| r["error"].as_str()) {
        return Err(anyhow!("{e}"));
    }
    let name = lc.case.case.name.clone();
    let dir = out_dir(&a.case.out, &name, "study/mach")?;
    let col = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap_or(f64::NAN);
    let keys = [
        "mach",
        "reference_speed_m_s",
        "efi_speed_m_s",
        "efi_error_percent",
        "spillover_speed_m_s",
        "spillover_error_percent",
    ];
    write_csv_cells(
        &dir.join("mach.csv"),
        &keys.map(String::from),
        rows.iter()
            .map(|r| keys.iter().map(|k| Cell::from(r[*k].as_f64())).collect()),
    )?;
    let series = |k: &str, label: &str, markers: bool, colour: usize| Series {
        name: label.into(),
        points: rows
            .iter()
            .map(|r| (col(r, "mach"), col(r, k)))
            .filter(|p| p.1.is_finite())
            .collect(),
        markers,
        colour: Some(colour),
    };
    lines(
        &dir.join("mach.png"),
        &format!(
            "{name}: flutter speed against Mach ({} points, ideal actuation)",
            a.n_points
        ),
        "Mach number",
        "flutter speed [m/s]",
        &[
            series("reference_speed_m_s", "reference (p-k on the truth)", false, 0),
            series("efi_speed_m_s", "DWT, EfI points", true, 1),
            series("spillover_speed_m_s", "DWT, spillover-aware points", true, 2),
        ],
        false,
        false,
    )
    .map_err(|e| anyhow!("mach.png: {e}"))?;
    let elapsed = t0.elapsed().as_secs_f64();
    let out = json!({"case": name, "points": a.n_points, "rows": rows, "elapsed_s": elapsed,
        "files": ["mach.csv", "mach.png", "mach.json"], "output_dir": dir.display().to_string()});
    write_json(&dir.join("mach.json"), &out)?;
    if a.case.json {
        print_json(&out);
    } else {
        println!(
            "{:>6} {:>14} {:>14} {:>9} {:>14} {:>9}",
            "Mach", "reference m/s", "EfI m/s", "error %", "spillover m/s", "error %"
        );
        for r in &rows {
            println!(
                "{:>6} {:>14.2} {:>14.2} {:>+9.3} {:>14.2} {:>+9.3}",
                col(r, "mach"),
                col(r, "reference_speed_m_s"),
                col(r, "efi_speed_m_s"),
                col(r, "efi_error_percent"),
                col(r, "spillover_speed_m_s"),
                col(r, "spillover_error_percent")
            );
        }
        println!(
            "{:.1} s; files in {}: mach.csv, mach.png, mach.json",
            elapsed,
            dir.display()
        );
    }
    Ok(())
}

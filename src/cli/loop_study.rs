//! `dwt study table2|points|delay CASE`: the paper's Table 2, Fig. 8 and Fig. 14 for the DWT loop in the
//! frequency domain with ideal actuation, Monte Carlo over seeded mode-shape errors, in parallel over seeds.

use super::dwt_loop::{choose_points, setup, LoopSetup, PlacementKind};
use super::output::{out_dir, print_json, progress_bar, write_csv_cells, write_json, Cell};
use super::plot::{lines, panels, Panel, Series};
use super::CaseArgs;
use anyhow::{anyhow, Result};
use clap::Args;
use dwt::dwt_flutter::study::{monte_carlo, NoiseCell, PAPER_TABLE2};
use dwt::dwt_flutter::{loops, LoopSpec, Truth};
use dwt::placement::Candidates;
use serde_json::json;
use std::fmt::Write as _;
use std::time::Instant;

#[derive(Args)]
pub struct LoopStudyArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Seeds per noisy cell.
    #[arg(long, default_value_t = 20)]
    pub seeds: usize,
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

const PLACEMENTS: [(PlacementKind, &str); 2] = [(PlacementKind::Efi, "efi"), (PlacementKind::Spillover, "spillover")];

struct Row {
    placement: &'static str,
    nodes: Vec<u32>,
    cond: f64,
    cells: Vec<NoiseCell>,
}

fn validate(a: &LoopStudyArgs) -> Result<()> {
    if a.seeds == 0 {
        return Err(anyhow!("--seeds 0: at least one seed per noisy cell"));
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
    // the placements first (each spillover-aware search shows its own stage), then the Monte Carlo
    let mut sets = Vec::new();
    for &j in &a.points {
        let m = j.min(s.case_aero_modes);
        for &(kind, name) in placements {
            sets.push((m, name, choose_points(s, None, j, m, kind)?));
        }
    }
    let pb = progress_bar(sets.len() as u64, "noise draws");
    let mut out = Vec::new();
    for (m, name, pl) in sets {
        let base = LoopSpec::nominal(pl.node_ids(), m);
        // evaluation seeds start at 1000, away from the 0..24 the spillover search trains on
        let cells = a
            .noise_percent
            .iter()
            .map(|&e| monte_carlo(&s.truth, &s.candidates, &base, e, a.seeds, 1000))
            .collect();
        out.push(Row {
            placement: name,
            nodes: pl.node_ids(),
            cond: pl.cond_phi_j,
            cells,
        });
        pb.inc(1);
    }
    pb.finish_and_clear();
    Ok(out)
}

fn cells_json(rows: &[Row]) -> serde_json::Value {
    json!(rows
        .iter()
        .map(|r| json!({"placement": r.placement, "points": r.nodes.len(), "nodes": r.nodes, "cond_phi_hat": r.cond, "cells": r.cells}))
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

pub fn run_table2(a: &LoopStudyArgs) -> Result<()> {
    validate(a)?;
    let t0 = Instant::now();
    let lc = a.case.load()?;
    let s = setup(&lc)?;
    let rows = rows(&s, a, &PLACEMENTS)?;
    let dir = out_dir(&a.case.out, &s.name, "study/table2")?;
    let v_ref = s.truth.start.velocity_m_s;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Table 2 equivalent: {} (M {}, {}-mode truth, reference {:.2} m/s)\n\nDWT flutter speed with ideal actuation (frequency domain), mean over {} seeded mode-shape draws per noisy cell; error = mean of 100 (V_dwt/V_ref - 1) ± its standard deviation. The paper's Table 2 (reference 259 m/s by NASTRAN) beside.\n",
        s.name, s.truth.mach, s.truth.n_modes(), v_ref, a.seeds
    );
    let _ = write!(md, "| points | placement | nodes | cond |");
    for e in &a.noise_percent {
        let _ = write!(md, " {e} %: speed (m/s) | {e} %: error (%) |");
    }
    let _ = writeln!(md, " paper speeds 0/5/10 % | paper errors (%) |");
    let _ = writeln!(md, "|{}", "---|".repeat(4 + 2 * a.noise_percent.len() + 2));
    for r in &rows {
        let _ = write!(
            md,
            "| {} | {} | {:?} | {:.2} |",
            r.nodes.len(),
            r.placement,
            r.nodes,
            r.cond
        );
        for c in &r.cells {
            let _ = write!(
                md,
                " {:.1} | {:+.2} ± {:.2} |",
                c.mean_speed_m_s, c.mean_error_percent, c.sd_error_percent
            );
        }
        match PAPER_TABLE2.iter().find(|p| p.0 == r.nodes.len()) {
            Some(p) => {
                let _ = writeln!(md, " {:?} | {:?} |", p.1, p.2);
            }
            None => {
                let _ = writeln!(md, " - | - |");
            }
        }
    }
    let mut header = vec!["points".to_string(), "placement".into(), "cond_phi_hat".into()];
    for e in &a.noise_percent {
        header.extend([
            format!("speed_m_s_at_{e}_percent"),
            format!("mean_error_percent_at_{e}_percent"),
            format!("sd_error_percent_at_{e}_percent"),
            format!("mean_abs_error_percent_at_{e}_percent"),
        ]);
    }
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
                    c.mean_abs_error_percent.into(),
                ]);
            }
            v
        }),
    )?;
    std::fs::write(dir.join("table2.md"), &md)?;
    // One panel per placement, one colour per noise level; the paper's Table 2 (its EfI points)
    // as markers of the same colour in both, so each panel compares with it directly.
    let panel_series = |name: &str| {
        let mut series = Vec::new();
        for (ci, e) in a.noise_percent.iter().enumerate() {
            series.push(Series {
                name: format!("ours, {e} % noise"),
                points: rows
                    .iter()
                    .filter(|r| r.placement == name)
                    .map(|r| (r.nodes.len() as f64, r.cells[ci].mean_abs_error_percent))
                    .collect(),
                markers: false,
                colour: Some(ci),
            });
            if let Some(k) = [0.0, 5.0, 10.0].iter().position(|p| (p - e).abs() < 1e-9) {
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
        "{}: mean |DWT flutter-speed error| over {} seeds; top EfI points, bottom spillover-aware points",
        s.name, a.seeds
    );
    let max_err = efi
        .iter()
        .chain(&spill)
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let mut top = Panel::new(&title, "points j", "EfI: mean |error| [%]", &efi);
    let mut bottom = Panel::new("", "points j", "spillover-aware: mean |error| [%]", &spill);
    // The same error scale in both panels, from 0.
    top.y_range = Some((0.0, 1.05 * max_err.max(1e-3)));
    bottom.y_range = top.y_range;
    panels(&dir.join("table2.png"), 1100, &[450, 400], &[top, bottom]).map_err(|e| anyhow!("table2.png: {e}"))?;
    let elapsed = t0.elapsed().as_secs_f64();
    let out = json!({
        "case": s.name, "reference_speed_m_s": v_ref, "truth_modes": s.truth.n_modes(), "seeds": a.seeds,
        "rows": cells_json(&rows), "elapsed_s": elapsed,
        "files": ["table2.md", "table2.csv", "table2.png", "table2.json"],
        "output_dir": dir.display().to_string(),
    });
    write_json(&dir.join("table2.json"), &out)?;
    if a.case.json {
        print_json(&out);
    } else {
        print!("{md}");
        println!(
            "\n{:.1} s; files in {}: table2.md, table2.csv, table2.png, table2.json",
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
        let rich_err = rich.as_ref().and_then(|(t, c)| {
            let spec = LoopSpec::nominal(r.nodes.clone(), m);
            loops::solve(t, c, &spec).ok().and_then(|x| x.error_percent)
        });
        table.push(json!({
            "placement": r.placement, "points": r.nodes.len(), "nodes": r.nodes, "cond_phi_hat": r.cond,
            "nominal_error_percent": r.cells[0].mean_error_percent,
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
    md += " richer truth (%) |\n|---|---|---|---|---|";
    md += &"---|---|".repeat(a.noise_percent.iter().filter(|e| **e > 0.0).count());
    md += "---|\n";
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
            Some(v) => format!(" {v:+.3} |\n"),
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
            markers: false,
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
    series.push(Series {
        name: "paper, no noise".into(),
        points: PAPER_TABLE2.iter().map(|p| (p.0 as f64, p.2[0])).collect(),
        markers: true,
        colour: Some(7),
    });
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
            cells.push(monte_carlo(&s.truth, &s.candidates, &base, e, a.study.seeds, 1000));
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
                Some(v) => println!(
                    "  {:<26} {:>5} ms: {:.2} m/s ({:+.2} %), {:.1} Hz {}",
                    r["remedy"].as_str().unwrap_or(""),
                    r["delay_ms"],
                    v,
                    r["error_percent"].as_f64().unwrap_or(f64::NAN),
                    r["frequency_hz"].as_f64().unwrap_or(f64::NAN),
                    r["kind"].as_str().unwrap_or("")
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

pub fn run_mach(a: &MachStudyArgs) -> Result<()> {
    if let Some(m) = a.mach.iter().find(|m| !(m.is_finite() && (0.0..1.0).contains(*m))) {
        return Err(anyhow!(
            "--mach {m}: the doublet-lattice GAFs are subsonic, each Mach number must be in [0, 1)"
        ));
    }
    let t0 = Instant::now();
    let lc = a.case.load()?;
    let mut rows = Vec::new();
    for (i, &mach) in a.mach.iter().enumerate() {
        let pb = super::output::spinner(&format!(
            "Mach {mach} ({} of {}): truth, placements, loops",
            i + 1,
            a.mach.len()
        ));
        let mut lm = lc.clone();
        if let Some(aero) = lm.case.aero.as_mut() {
            aero.mach = vec![mach];
        }
        if let Some(f) = lm.case.flutter.as_mut() {
            f.mach = Some(vec![mach]);
        }
        let s = super::dwt_loop::setup_lib(&lm).map_err(|e| anyhow!("{e}"))?;
        let j = a.n_points;
        let m = j.min(s.case_aero_modes);
        let mut row = json!({"mach": mach, "reference_speed_m_s": s.truth.start.velocity_m_s,
            "reference_frequency_hz": s.truth.start.frequency_hz()});
        for (kind, name) in PLACEMENTS {
            let pl = dwt::pipeline::dwt_loop::choose_points(&s, None, j, m, kind.into()).map_err(|e| anyhow!("{e}"))?;
            let spec = LoopSpec::nominal(pl.node_ids(), m);
            let r = loops::solve(&s.truth, &s.candidates, &spec).map_err(|e| anyhow!("{e}"))?;
            row[format!("{name}_nodes")] = json!(pl.node_ids());
            row[format!("{name}_speed_m_s")] = json!(r.flutter_speed_m_s);
            row[format!("{name}_error_percent")] = json!(r.error_percent);
        }
        rows.push(row);
        pb.finish_and_clear();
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

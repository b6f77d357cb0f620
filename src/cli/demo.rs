//! `dwt demo [CASE] [-o DIR]`: the main job end to end on a case (default: the paper's plate). Each stage
//! runs once and hands its result to the next:
//!
//!   reference flutter (modes, DLM, p-k / k) and its mechanism  →  the DWT truth (every mode, the loop's k
//!   range)  →  point placement (EfI for 2-5 points, spillover-aware for the loop's)  →  H∞ force controller
//!   →  DWT flutter for 2-5 points with and without shape noise (Table 2, Fig. 8)  →  flutter speed over Mach
//!   (Fig. 7)  →  delay study and delay budget (Fig. 14)  →  the loop's FMU family, its "decays / grows"
//!   speeds checked on the built DwtLoop  →  report.md and a self-contained report.html, demo.json.
//!
//! A stage that cannot be done on a case is said so (report, stderr, demo.json's `stages_failed`) and the
//! stages that need it are skipped; the report is written in every case. Exit status: 0 when every stage
//! ran, 3 when the report was written with stages failed, 1 when the case cannot be loaded or written.

use super::demo_checks::{bounded, loop_growth, sane, sane_opt};
use super::demo_plots::{self, error_bars, series, xy};
use super::loop_methods::{self, LoopOptions, Method};
use super::loop_study::mach_rows;
use super::output::{out_dir, print_json, spinner, write_json};
use super::report::Report;
use super::CaseArgs;
use anyhow::{anyhow, Context, Result};
use clap::Args;
use dwt::case::aero_section::AeroMethod;
use dwt::case::loop_section::PlacementChoice;
use dwt::closed_loop::time_domain::{TimeSettings, Velocity};
use dwt::closed_loop::SignalPath;
use dwt::dwt_flutter::delay_budget::{delay_budget, first_onset, DelayBudget};
use dwt::dwt_flutter::study::{
    monte_carlo, table2_cells, NoiseCell, Statistic, Stop, StopRule, FIRST_SEED, PAPER_TABLE2,
};
use dwt::dwt_flutter::LoopSpec;
use dwt::pipeline::dwt_loop::{choose_points, loop_setup_from};
use serde_json::json;
use std::path::Path;
use std::time::Instant;

#[derive(Args)]
pub struct DemoArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Most mode-shape draws per noisy cell of Table 2 and the delay study: draws are added 16 at a time
    /// (antithetic pairs, the seeds of `dwt study table2`) until the SE of the mean error meets
    /// --se-target-pp, or this cap (the report says which).
    #[arg(long, default_value_t = 1024)]
    pub seeds: usize,
    /// Target standard error of a noisy cell's mean error (percentage points).
    #[arg(long, default_value_t = 0.25)]
    pub se_target_pp: f64,
    /// Mach numbers of the Fig. 7 section (default: the paper plate's 0.5-0.8; another case's Mach and the
    /// three below it, 0.1 apart, those below zero replaced by ones above).
    #[arg(long, value_delimiter = ',')]
    pub mach: Vec<f64>,
}

/// Noise levels of Table 2 and Fig. 14 (percent).
const NOISE_PERCENT: [f64; 3] = [0.0, 5.0, 10.0];
/// Delays of the Fig. 14 equivalent (s).
const DELAYS_S: [f64; 5] = [0.0, 1e-3, 2e-3, 3e-3, 5e-3];
/// Points of Table 2 and Fig. 8.
const POINTS: [usize; 4] = [2, 3, 4, 5];
/// The delay budget keeps the first instability within this of the loop's without delay (percent), scanned
/// in these steps up to this delay (s).
const BUDGET_BOUND_PERCENT: f64 = 1.0;
const BUDGET_STEP_S: f64 = 0.5e-3;
const BUDGET_MAX_S: f64 = 10e-3;
/// Sane magnitudes: speeds (m/s) and frequencies (Hz) a report may carry.
const MAX_SPEED_M_S: f64 = 1e4;
const MAX_FREQ_HZ: f64 = 1e5;

/// Times each stage, shows a spinner while it runs, and keeps the stages that failed with why.
struct Stages {
    quiet: bool,
    done: Vec<(&'static str, f64)>,
    failed: Vec<(&'static str, String)>,
}

impl Stages {
    fn run<T>(&mut self, name: &'static str, f: impl FnOnce() -> Result<T>) -> Option<T> {
        let pb = (!self.quiet).then(|| spinner(name));
        let t0 = Instant::now();
        let out = f();
        if let Some(pb) = pb {
            pb.finish_and_clear();
        }
        self.done.push((name, t0.elapsed().as_secs_f64()));
        match out {
            Ok(v) => Some(v),
            Err(e) => {
                let msg = format!("{e:#}").replace('\n', " ");
                eprintln!("dwt: demo stage \"{name}\" failed: {msg}");
                self.failed.push((name, msg));
                None
            }
        }
    }

    /// A stage that cannot run because one it needs failed.
    fn skip(&mut self, name: &'static str, needs: &str) {
        self.failed.push((name, format!("not run: needs {needs}")));
    }
}

pub(super) fn f2(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite()).map_or("none".into(), |v| format!("{v:.2}"))
}

/// A standard error, or why there is none (fewer than two seeds).
fn se_text(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "n/a (one seed)".into()
    }
}

/// A speed (m/s) to one decimal, or "none".
fn f1(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.1}")
    } else {
        "none".into()
    }
}

fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{v:+.2} %")
    } else {
        "none".into()
    }
}

/// The Mach numbers of the Fig. 7 section.
fn mach_list(a: &DemoArgs, paper: bool, m0: f64) -> Vec<f64> {
    if !a.mach.is_empty() {
        return a.mach.clone();
    }
    if paper {
        return vec![0.5, 0.6, 0.7, 0.8];
    }
    let r = |m: f64| (m * 100.0).round() / 100.0;
    let mut v: Vec<f64> = (0..4)
        .rev()
        .map(|i| r(m0 - 0.1 * i as f64))
        .filter(|m| *m >= 0.0)
        .collect();
    let mut up = 1;
    while v.len() < 4 && r(m0 + 0.1 * up as f64) < 0.95 {
        v.push(r(m0 + 0.1 * up as f64));
        up += 1;
    }
    v
}

fn validate(a: &DemoArgs) -> Result<()> {
    if a.seeds == 0 || a.seeds > 100_000 {
        return Err(anyhow!("--seeds {}: must be in 1..=100000", a.seeds));
    }
    if !(a.se_target_pp.is_finite() && a.se_target_pp > 0.0) {
        return Err(anyhow!("--se-target-pp {}: must be finite and > 0", a.se_target_pp));
    }
    if let Some(m) = a.mach.iter().find(|m| !(m.is_finite() && (0.0..1.0).contains(*m))) {
        return Err(anyhow!(
            "--mach {m}: the doublet-lattice GAFs are subsonic, each Mach number must be in [0, 1)"
        ));
    }
    Ok(())
}

/// "mode 2 (61 %), mode 1 (35 %)": the largest shares of a flutter eigenvector (at least 3 % each).
fn participation_text(p: &[f64]) -> String {
    let mut idx: Vec<usize> = (0..p.len()).collect();
    idx.sort_by(|a, b| p[*b].total_cmp(&p[*a]));
    idx.iter()
        .take(4)
        .filter(|&&i| p[i] >= 0.03)
        .map(|&i| format!("mode {} ({:.0} %)", i + 1, 100.0 * p[i]))
        .collect::<Vec<_>>()
        .join(", ")
}

pub fn run(a: &DemoArgs) -> Result<()> {
    validate(a)?;
    let t_all = Instant::now();
    let quiet = super::output::quiet() || a.case.json;
    let lc = a.case.load()?;
    let name = lc.case.case.name.clone();
    let paper = name == "paper-plate";
    let dir = out_dir(&a.case.out, &name, "demo")?;
    let mut st = Stages {
        quiet,
        done: Vec::new(),
        failed: Vec::new(),
    };
    let mut body = Report::default();
    let mut head: Vec<Vec<String>> = Vec::new();
    let mut warnings: Vec<String> = Vec::new();
    let mut summary = serde_json::Map::new();
    summary.insert("case".into(), json!(name));
    let fmu_dir = dir.join("fmu");
    let rule = StopRule {
        target_se_percent: a.se_target_pp,
        ..StopRule::table2(a.seeds)
    };

    'stages: {
        // 1. the case's reference flutter analysis, exactly as `dwt flutter`
        let Some((flut, figures_vg)) = st.run("reference flutter (modes, DLM GAFs, p-k and k)", || {
            let flut = dwt::pipeline::flutter(&lc, &|_, _, _| {})?;
            let mut figs = Vec::new();
            for r in &flut.report.results {
                let f = format!("vg_{}_M{}.png", r.method.name(), r.mach);
                super::flutter::write_diagram(&dir.join(&f), r, &name)?;
                figs.push((f, r.method.name().to_string(), r.mach));
            }
            let h = &flut.report.results[0];
            sane_opt(
                "reference flutter speed (m/s)",
                h.flutter.as_ref().map(|f| f.velocity_m_s),
                0.0,
                MAX_SPEED_M_S,
            )?;
            sane_opt(
                "reference flutter frequency (Hz)",
                h.flutter.as_ref().map(|f| f.frequency_hz),
                0.0,
                MAX_FREQ_HZ,
            )?;
            Ok((flut, figs))
        }) else {
            break 'stages;
        };
        let h0 = &flut.report.results[0];
        let ref_speed = h0.flutter.as_ref().map(|f| f.velocity_m_s);
        let ref_freq = h0.flutter.as_ref().map(|f| f.frequency_hz);
        summary.insert("reference_flutter_speed_m_s".into(), json!(ref_speed));
        summary.insert("reference_flutter_frequency_hz".into(), json!(ref_freq));
        head.push(vec![
            "reference flutter speed (`dwt flutter`, p-k)".into(),
            format!("{} m/s at {} Hz", f2(ref_speed), f2(ref_freq)),
        ]);

        // 2. the DWT's truth: every mode with its GAFs over the loop's k range, and its own reference p-k
        let Some(s) = st.run("DWT truth (every mode, the loop's k range)", || {
            let s = loop_setup_from(&lc, flut.modal.clone(), ref_freq).map_err(|e| anyhow!("{e}"))?;
            sane(
                "the truth's reference speed (m/s)",
                s.truth.start.velocity_m_s,
                0.0,
                MAX_SPEED_M_S,
            )?;
            Ok(s)
        }) else {
            break 'stages;
        };
        let v_truth = s.truth.start.velocity_m_s;
        summary.insert("truth_reference_speed_m_s".into(), json!(v_truth));
        head.push(vec![
            "DWT truth's reference (all modes, loop k range)".into(),
            format!("{v_truth:.2} m/s"),
        ]);
        let freqs: Vec<f64> = s.truth.modal.modes.iter().map(|m| m.frequency_hz).collect();

        // 3. placement: EfI for 2-5 points, the loop's own set, and the spillover-aware search for it
        let sec = s.section.clone();
        let j_loop = sec.nodes.as_ref().map_or(sec.points, |n| n.len());
        let m_of = |j: usize| j.min(s.case_aero_modes);
        let Some((efi_sets, loop_pl, spill)) = st.run("point placement (EfI, spillover-aware)", || {
            let mut sets = Vec::new();
            for j in POINTS {
                if j <= s.candidates.node_ids.len() && j <= s.truth.n_modes() {
                    sets.push((
                        j,
                        choose_points(&s, None, j, m_of(j), PlacementChoice::Efi).map_err(|e| anyhow!("{e}"))?,
                    ));
                }
            }
            let m = sec.modes.unwrap_or(m_of(j_loop));
            let lp = choose_points(&s, sec.nodes.as_deref(), j_loop, m, sec.placement).map_err(|e| anyhow!("{e}"))?;
            let sp = choose_points(&s, None, j_loop, m, PlacementChoice::Spillover).ok();
            Ok((sets, lp, sp))
        }) else {
            break 'stages;
        };
        let loop_points = loop_pl.node_ids();
        summary.insert("points".into(), json!(loop_points));
        let m_loop = sec.modes.unwrap_or(m_of(j_loop));
        let spec = LoopSpec {
            aero_mode_list: sec.aero_mode_list.clone(),
            seed: sec.seed,
            ..LoopSpec::nominal(loop_points.clone(), m_loop)
        };
        head.push(vec![
            format!(
                "loop points ({})",
                match loop_pl.method {
                    dwt::placement::PlacementMethod::Efi => "effective independence",
                    dwt::placement::PlacementMethod::ByHand => "by hand, [loop] nodes",
                    dwt::placement::PlacementMethod::Spillover => "spillover-aware search",
                }
            ),
            format!("{loop_points:?}"),
        ]);
        let spill_ids = spill.as_ref().map(|p| p.node_ids());
        body.h(2, "Structure and placement");
        body.p(format!(
            "{} structural modes ({} Hz); the loop's aero model carries modes {:?}. The EfI set is Kammer's effective independence over the aero modes; the spillover-aware set exchanges points to minimise the flutter-speed error under {} % shape noise{}.",
            freqs.len(),
            freqs.iter().map(|f| format!("{f:.2}")).collect::<Vec<_>>().join(", "),
            spec.aero_mode_indices().iter().map(|i| i + 1).collect::<Vec<_>>(),
            sec.search_noise_percent,
            spill_ids.as_ref().map_or(" (the search found no admissible set)".to_string(), |p| format!(": {p:?}"))
        ));
        if st
            .run("figure: mode shapes", || {
                demo_plots::mode_shapes(
                    &dir.join("mode_shapes.png"),
                    &format!(
                        "{name}: mode shapes; circles: the {j_loop} loop points, crosses: the spillover-aware set"
                    ),
                    &s.candidates,
                    &freqs,
                    &loop_points,
                    spill_ids.as_deref(),
                    4,
                )
            })
            .is_some()
        {
            body.figure("mode_shapes.png", "First four mode shapes over the candidate points; circles: the loop's points, crosses: the spillover-aware set");
        }

        // the reference's flutter and its mechanism: which modes the flutter eigenvector is made of
        body.h(2, "Reference flutter");
        for (f, method, mach) in &figures_vg {
            body.figure(f.clone(), format!("V-g and V-f diagram, {method} method, M {mach}"));
        }
        body.h(3, "Flutter mechanism");
        let r = &s.truth.reference;
        let mech = participation_text(&r.participation);
        body.p(format!(
            "On the {}-mode truth the reference flutters at {:.2} m/s and {:.2} Hz (k = {:.4}) on the branch of mode {}; the branch nearest in frequency there is {}. Modal participation of the flutter eigenvector at onset (share of each in-vacuo mode, |φ_iᵀ M x|² normalised to 1): {}.{}",
            s.truth.n_modes(),
            r.velocity_m_s,
            r.frequency_hz,
            r.reduced_frequency,
            r.mode,
            r.nearest_branch_mode.map_or("none".to_string(), |m| format!("mode {m}")),
            if mech.is_empty() { "none above 3 %".to_string() } else { mech.clone() },
            match r.nearest_branch_mode {
                Some(m) if r.participation.get(m - 1).is_some_and(|p| *p >= 0.03) => format!(
                    " The flutter couples modes {} and {m} ({:.2} and {:.2} Hz in vacuo).",
                    r.mode,
                    freqs.get(r.mode - 1).copied().unwrap_or(f64::NAN),
                    freqs.get(m - 1).copied().unwrap_or(f64::NAN)
                ),
                _ => String::new(),
            }
        ));
        summary.insert(
            "mechanism".into(),
            json!({"branch_mode": r.mode, "nearest_branch_mode": r.nearest_branch_mode, "participation": r.participation,
                "frequency_hz": r.frequency_hz, "reduced_frequency": r.reduced_frequency}),
        );

        // 4. the loop's aero model and the H∞ force controller for exciters at its points
        let design = st.run("loop aero model and H∞ force controller", || {
            let aero = s.loop_aero_for(&spec).map_err(|e| anyhow!("{e}"))?;
            let (rig, cdesign) = s.loop_controller(&spec).map_err(|e| anyhow!("{e}"))?;
            sane("controller H∞ norm", cdesign.hinf_norm, 0.0, 1e12)?;
            Ok((aero, rig, cdesign))
        });
        if let Some((aero, rig, cdesign)) = &design {
            let spec_met = cdesign.hinf_norm <= 1.0;
            head.push(vec![
                "controller".into(),
                format!(
                    "order {}, γ = {:.3}, ‖·‖∞ = {:.3} (spec {})",
                    cdesign.order,
                    cdesign.gamma,
                    cdesign.hinf_norm,
                    if spec_met { "met" } else { "NOT MET" }
                ),
            ]);
            // an unmet spec and rods heavier than the modes they load, said in the report and demo.json
            let loads = dwt::dwt_flutter::actuation::mass_loading(rig);
            warnings.extend(dwt::dwt_flutter::actuation::spec_warning(cdesign));
            warnings.extend(dwt::dwt_flutter::actuation::mass_warning(&loads));
            summary.insert(
                "controller".into(),
                json!({"order": cdesign.order, "gamma": cdesign.gamma, "hinf_norm": cdesign.hinf_norm, "spec_met": spec_met}),
            );
            summary.insert("exciter_mass_loading".into(), json!(loads));
            if st
                .run("figure: loop aero fit", || {
                    demo_plots::rfa_fit(
                        &dir.join("loop_rfa_fit.png"),
                        &format!(
                            "{name}: loop aero model, minimum state with {} lags, M {}",
                            aero.fit.lags.len(),
                            aero.mach
                        ),
                        &s,
                        aero,
                    )
                })
                .is_some()
            {
                body.figure(
                    "loop_rfa_fit.png",
                    format!(
                        "The loop's minimum-state aero model (lines) against the truth's DLM values (markers), a few elements of Q, up to twice the case's k range (k ≤ {:.2}); above it the fit weighs each k by (k_case / k)^4",
                        s.case_k_max
                    ),
                );
            }
        }

        if let Some((_, _, cdesign)) = &design {
            body.h(2, "Force controller");
            for f in super::controller::write_bode(&dir, cdesign)?
                .into_iter()
                .filter(|f| f.ends_with(".png"))
            {
                let cap = format!(
                    "{} of the H∞ force loop against its weight",
                    f.trim_end_matches(".png").replace('_', " ")
                );
                body.figure(f, cap);
            }
        }

        // 5. the headline loop, as `dwt loop`
        let headline = st.run("DWT flutter of the loop (`dwt loop`, frequency domain)", || {
            let opts = LoopOptions {
                method: Method::Frequency,
                controlled: false,
                path: SignalPath::delay(0.0),
                sensor_noise: 0.0,
                seed: sec.seed,
                ramp_rate_m_s2: None,
            };
            let ans = loop_methods::compute(&s, &spec, &opts)?;
            sane_opt("DWT flutter speed (m/s)", ans.speed_m_s, 0.0, MAX_SPEED_M_S)?;
            Ok(ans)
        });
        if let Some(hl) = &headline {
            let err = hl.speed_m_s.map(|v| 100.0 * (v / v_truth - 1.0));
            summary.insert("dwt_flutter_speed_m_s".into(), json!(hl.speed_m_s));
            summary.insert("dwt_error_percent".into(), json!(err));
            summary.insert("cross_check".into(), hl.cross_check.clone());
            head.push(vec![
                "DWT flutter speed, ideal actuation (`dwt loop`)".into(),
                format!("{} m/s ({})", f2(hl.speed_m_s), pct(err.unwrap_or(f64::NAN))),
            ]);
            warnings.extend(hl.warnings.iter().cloned());
            if hl.first == "flutter" {
                let spillover = sec.nodes.is_none() && sec.placement == PlacementChoice::Spillover;
                warnings.extend(super::dwt_loop::branch_remark(
                    s.truth.start.frequency_hz(),
                    hl.frequency_hz,
                    spillover,
                ));
            }
        }

        // 6. Table 2: the same cells, seeds and stop rule as `dwt study table2`
        let sets: Vec<(Vec<u32>, usize)> = efi_sets.iter().map(|(j, p)| (p.node_ids(), m_of(*j))).collect();
        let cells = st.run("Table 2: DWT flutter, 2-5 points, with and without noise", || {
            let cells: Vec<NoiseCell> = table2_cells(&s.truth, &s.candidates, &sets, &NOISE_PERCENT, &rule, &|| {})
                .into_iter()
                .flatten()
                .collect();
            for c in &cells {
                if c.mean_error_percent.is_finite() {
                    sane("a Table 2 mean error (%)", c.mean_error_percent, -100.0, 1e4)?;
                }
            }
            Ok(cells)
        });
        body.h(2, "DWT flutter against the number of points (Table 2, Fig. 8)");
        if let Some(cells) = &cells {
            table2_section(&mut body, cells, paper, v_truth, &rule, s.case_aero_modes);
            if st
                .run("figure: Table 2", || table2_figure(&dir, &name, cells, paper))
                .is_some()
            {
                body.figure(
                    "table2.png",
                    if paper {
                        "Mean DWT flutter-speed error against points, ours (lines, bars ± 2 SE) and the paper's (markers)"
                    } else {
                        "Mean DWT flutter-speed error against points (bars ± 2 SE)"
                    },
                );
            }
            if paper {
                body.p(trends(cells));
            }
            summary.insert("table2".into(), json!(cells));
        } else {
            body.p("**Not done**: see the stages that failed.".to_string());
        }

        // 7. Fig. 7: the reference's and the loop's flutter speed over Mach
        let j7 = efi_sets.last().map_or(j_loop, |(j, _)| *j);
        let machs = mach_list(a, paper, s.truth.mach);
        // strip theory has no Mach number: a flat line over Mach would be no finding, so the section is
        // left out unless Mach numbers were asked for (then the stage says why they cannot be done)
        let strip = lc.case.aero.as_ref().is_some_and(|c| c.method == AeroMethod::Strip);
        let mach_applies = !(strip && a.mach.is_empty());
        let mach = mach_applies
            .then(|| {
                st.run("Fig. 7: flutter speed over Mach (`dwt study mach`)", || {
                    if strip {
                        dwt::aero::strip::check_mach(&machs).map_err(|e| anyhow!("--mach: aero.{e}"))?;
                    }
                    let rows = mach_rows(&lc, &machs, j7, &super::loop_study::PLACEMENTS[..1], &|| {});
                    if rows.iter().all(|r| r.get("error").is_some()) {
                        return Err(anyhow!(
                            "no Mach number could be done: {}",
                            rows.iter()
                                .filter_map(|r| r["error"].as_str())
                                .collect::<Vec<_>>()
                                .join("; ")
                        ));
                    }
                    for r in &rows {
                        for k in ["reference_speed_m_s", "efi_speed_m_s"] {
                            sane_opt(k, r[k].as_f64(), 0.0, MAX_SPEED_M_S)?;
                        }
                    }
                    mach_figure(&dir, &name, &rows, j7)?;
                    Ok(rows)
                })
            })
            .flatten();
        body.h(2, "Flutter speed over Mach (Fig. 7)");
        if let Some(rows) = &mach {
            mach_section(&mut body, rows, j7);
            summary.insert("mach_study".into(), json!(rows));
        } else if !mach_applies {
            body.p("**Not applicable**: the case's aerodynamics are strip theory (`aero.method = \"strip\"`, Theodorsen, incompressible), which has no Mach number. A study over Mach needs `aero.method = \"dlm\"`.".to_string());
            summary.insert(
                "mach_study".into(),
                json!("not applicable: strip theory has no Mach number"),
            );
        } else {
            body.p("**Not done**: see the stages that failed.".to_string());
        }

        // 8. delay (Fig. 14): the first instability over every branch, the noisy loops, the delay budget
        let delay = st.run("delay study and budget (Fig. 14)", || {
            let eq =
                dwt::dwt_flutter::loops::equivalence(&s.truth, &s.candidates, &spec).map_err(|e| anyhow!("{e}"))?;
            let gaf = eq.dwt_gaf_set(&s.truth.gaf).map_err(|e| anyhow!("{e}"))?;
            let v_lo = s.truth.settings.velocities_m_s[0];
            let mut pk = Vec::new();
            for d in DELAYS_S {
                let o = first_onset(&s.truth.pk(&gaf, d).map_err(|e| anyhow!("{e}"))?, v_lo);
                sane_opt("first instability with delay (m/s)", o.map(|o| o.0), 0.0, MAX_SPEED_M_S)?;
                pk.push((d, o));
            }
            let budget = delay_budget(&s.truth, &gaf, BUDGET_BOUND_PERCENT, BUDGET_STEP_S, BUDGET_MAX_S)
                .map_err(|e| anyhow!("{e}"))?;
            let first_rule = StopRule {
                statistic: Statistic::First,
                ..rule
            };
            let mut cells = Vec::new();
            for d in DELAYS_S {
                let base = LoopSpec {
                    delay_s: d,
                    ..spec.clone()
                };
                for e in NOISE_PERCENT.iter().filter(|e| **e > 0.0) {
                    cells.push(monte_carlo(&s.truth, &s.candidates, &base, *e, &first_rule, FIRST_SEED));
                }
            }
            delay_figure(&dir, &name, j_loop, v_truth, &pk, &cells, &budget)?;
            Ok((pk, cells, budget))
        });
        body.h(2, "Delay (Fig. 14) and the delay budget");
        if let Some((pk, cells, budget)) = &delay {
            delay_section(&mut body, pk, cells, budget, v_truth);
            summary.insert("delay_study".into(), json!(cells));
            summary.insert("delay_budget".into(), json!(budget));
            head.push(vec![
                format!("delay budget (first instability within {BUDGET_BOUND_PERCENT} %)"),
                budget_text(budget),
            ]);
        } else {
            body.p("**Not done**: see the stages that failed.".to_string());
        }

        // 9. a subcritical flutter test on the controlled loop, exactly as `dwt test CASE`
        body.h(2, "Flutter test campaign (`dwt test`)");
        let campaign = match &design {
            Some((aero, rig, cdesign)) => st.run("flutter test campaign (`dwt test`)", || {
                let settings = super::test_campaign::default_settings();
                let test_spec = LoopSpec {
                    delay_s: sec.delay_ms * 1e-3,
                    ..spec.clone()
                };
                let r = super::test_campaign::run_campaign(&s, &test_spec, aero, Some((rig, cdesign)), &settings)?;
                super::test_campaign_plot::plot(
                    &dir.join("test_campaign.png"),
                    &name,
                    &r.campaign,
                    r.eigen_m_s,
                    &settings,
                )
                .map_err(|e| anyhow!("{e}"))?;
                Ok(r)
            }),
            None => {
                st.skip("flutter test campaign", "the loop aero model and H∞ controller");
                None
            }
        };
        if let Some(r) = &campaign {
            super::demo_campaign::section(&mut body, &name, r, Some("test_campaign.png"));
            head.push(vec![
                "flutter test prediction (`dwt test`, ZW margin)".into(),
                super::demo_campaign::headline(r),
            ]);
            summary.insert(
                "test_campaign".into(),
                super::test_campaign::report(&name, &r.campaign, r.eigen_m_s, r.pre_test_m_s, &spec.points),
            );
        } else {
            body.p("**Not done**: see the stages that failed.".to_string());
        }

        // 10. the FMU family of this loop
        let Some((aero, rig, cdesign)) = &design else {
            st.skip("FMU family", "the loop aero model and H∞ controller");
            body.h(2, "FMUs");
            body.p("**Not built**: the loop aero model or the H∞ controller could not be designed (see the stages that failed).".to_string());
            break 'stages;
        };
        let Some((family, packaged)) = st.run("FMU family (DwtLoop, DwtRig, DwtAero, DwtController, SSP)", || {
            let fam =
                dwt::pipeline::fmu_family::family_from(&s, &spec, aero, rig, cdesign).map_err(|e| anyhow!("{e}"))?;
            // without the shared library the FMUs cannot be zipped; the rest of the report stands
            let p = match dwt::fmu_package::find_cdylib() {
                Some(so) => Some(dwt::fmu_package::package_family(&fam, &so, &fmu_dir)?),
                None => {
                    eprintln!("dwt: warning: libdwt.so not found beside the dwt executable: FMUs not built (run `cargo build --release`, then `dwt fmu`)");
                    None
                }
            };
            Ok((fam, p))
        }) else {
            body.h(2, "FMUs");
            body.p("**Not built**: see the stages that failed.".to_string());
            break 'stages;
        };
        let info = &family.info;
        let v_c = info
            .controlled_loop_flutter_speed_m_s
            .filter(|v| v.is_finite() && *v > 0.0);
        let f_c = info
            .controlled_loop_flutter_frequency_hz
            .unwrap_or(s.truth.start.frequency_hz());
        summary.insert("controlled_loop_flutter_speed_m_s".into(), json!(v_c));
        head.push(vec![
            "DWT flutter speed, H∞ exciters (eigenvalues)".into(),
            format!(
                "{} m/s at {} Hz",
                f2(v_c),
                f2(info.controlled_loop_flutter_frequency_hz)
            ),
        ]);
        let fmu = match &family.looped.fmu {
            dwt::fmi::resources::FmuPayload::DwtLoop(d) => Some(d.as_ref()),
            _ => None,
        };

        // 11. the built DwtLoop at 0.9 and 1.1 × its own flutter speed: decays, then grows
        let checks = st.run("DwtLoop checked at 0.9 and 1.1 × its flutter speed", || {
            let fmu = fmu.ok_or_else(|| anyhow!("the family's loop is not a DwtLoop"))?;
            let v = v_c.ok_or_else(|| {
                anyhow!(
                    "the controlled loop has no flutter speed in the range, so no speed decays or grows for certain"
                )
            })?;
            let (_, g_lo) = loop_growth(fmu, 0.9 * v, f_c, 3.0)?;
            let (_, g_hi) = loop_growth(fmu, 1.1 * v, f_c, 3.0)?;
            Ok([(0.9 * v, g_lo), (1.1 * v, g_hi)])
        });
        let tracking = st.run("time-domain loop (force tracking)", || {
            let fmu = fmu.ok_or_else(|| anyhow!("the family's loop is not a DwtLoop"))?;
            let v = 0.95 * v_c.ok_or_else(|| anyhow!("the controlled loop has no flutter speed in the range"))?;
            let mut tl = fmu.design.time_loop().map_err(|e| anyhow!("{e}"))?;
            let n = (1.0 / fmu.design.step_s).round() as usize;
            let rec = tl.run(Velocity::Constant(v), n, &TimeSettings::default());
            bounded("force reference at 0.95 × the flutter speed", &rec.force_ref_n, 100.0)?;
            bounded("exciter force at 0.95 × the flutter speed", &rec.force_n, 100.0)?;
            tracking_figure(&dir, &name, v, &rec)?;
            Ok(v)
        });
        body.h(2, "FMUs");
        if tracking.is_some() {
            body.figure(
                "tracking.png",
                "Force tracking in the time-domain controlled loop (10 kHz), point 1, at 0.95 × the loop's own flutter speed",
            );
        }
        fmu_section(&mut body, packaged.as_ref(), &fmu_dir, checks.as_ref());
        summary.insert("fmus".into(), json!(packaged));
        summary.insert(
            "fmu_checks".into(),
            json!(checks.map(|c| c
                .iter()
                .map(|(v, g)| json!({"velocity_m_s": v, "growth_rate_1_s": g}))
                .collect::<Vec<_>>())),
        );
    }

    // ---- report: title, what failed, headline, then the stages' sections ----
    let mut rep = Report::default();
    rep.h(1, format!("DWT design report: {name}"));
    rep.p(format!(
        "Case `{name}` ({}). Every number below was computed by this run of `dwt demo`; the paper is Z. Zhang, B. Gao, J. Wang, D. Xu, G. Chen and W. Yao, \"A generalised force equivalence-based modelling method for a dry wind-tunnel flutter test system\", *The Aeronautical Journal* (2021).",
        lc.case.case.description
    ));
    if !st.failed.is_empty() {
        rep.h(2, "Stages that failed");
        rep.p(format!(
            "{} stage(s) could not be done on this case; the sections that need them say so. `dwt demo` exits with status 3.",
            st.failed.len()
        ));
        rep.table(
            &["stage", "why"],
            st.failed.iter().map(|(n, e)| vec![n.to_string(), e.clone()]).collect(),
        );
    }
    rep.h(2, "Headline");
    rep.table(&["quantity", "value"], head);
    // the methods' cross-check and an unmet H∞ spec, said under the headline (and on stderr, in demo.json)
    for w in &warnings {
        rep.p(format!("**Warning:** {w}."));
        eprintln!("dwt: warning: {w}");
    }
    rep.blocks.extend(body.blocks);
    if paper {
        paper_differences(&mut rep);
    }
    rep.h(2, "Stage times");
    rep.table(
        &["stage", "time (s)"],
        st.done
            .iter()
            .map(|(n, t)| vec![n.to_string(), format!("{t:.2}")])
            .collect(),
    );
    std::fs::write(dir.join("report.md"), rep.markdown()).context("writing report.md")?;
    std::fs::write(
        dir.join("report.html"),
        rep.html(&dir, &format!("DWT design report: {name}"))?,
    )
    .context("writing report.html")?;
    let total_s = t_all.elapsed().as_secs_f64();
    summary.insert("report".into(), json!(dir.join("report.md").display().to_string()));
    summary.insert(
        "report_html".into(),
        json!(dir.join("report.html").display().to_string()),
    );
    summary.insert("figures".into(), json!(rep.figures()));
    summary.insert("warnings".into(), json!(warnings));
    summary.insert(
        "stages_failed".into(),
        json!(st
            .failed
            .iter()
            .map(|(n, e)| json!({"stage": n, "error": e}))
            .collect::<Vec<_>>()),
    );
    summary.insert(
        "stage_times_s".into(),
        json!(st
            .done
            .iter()
            .map(|(n, t)| json!({"stage": n, "seconds": t}))
            .collect::<Vec<_>>()),
    );
    summary.insert("total_s".into(), json!(total_s));
    let summary = serde_json::Value::Object(summary);
    write_json(&dir.join("demo.json"), &summary)?;
    if a.case.json {
        print_json(&summary);
    } else if !super::output::quiet() {
        println!(
            "{name}: reference flutter {} m/s (`dwt flutter`), DWT truth {} m/s; DWT with points {}: {} m/s, with H∞ exciters {} m/s",
            f2(summary["reference_flutter_speed_m_s"].as_f64()),
            f2(summary["truth_reference_speed_m_s"].as_f64()),
            summary["points"],
            f2(summary["dwt_flutter_speed_m_s"].as_f64()),
            f2(summary["controlled_loop_flutter_speed_m_s"].as_f64())
        );
        for (n, t) in &st.done {
            println!("  {t:6.2} s  {n}");
        }
        println!("  {total_s:6.2} s  total");
        println!(
            "report: {} (and report.html), FMUs in {}",
            dir.join("report.md").display(),
            fmu_dir.display()
        );
    }
    if !st.failed.is_empty() {
        eprintln!(
            "dwt: demo: {} stage(s) failed ({}); the report says which and why: {}",
            st.failed.len(),
            st.failed.iter().map(|f| f.0).collect::<Vec<_>>().join("; "),
            dir.join("report.md").display()
        );
        use std::io::Write as _;
        let _ = std::io::stdout().flush();
        std::process::exit(3);
    }
    Ok(())
}

fn table2_section(
    body: &mut Report,
    cells: &[NoiseCell],
    paper: bool,
    v_truth: f64,
    rule: &StopRule,
    aero_modes: usize,
) {
    let cell = |j: usize, e: f64| cells.iter().find(|c| c.points == j && c.noise_percent == e);
    let text = |c: &NoiseCell| {
        if c.stop == Stop::Deterministic {
            format!("{} ({})", f1(c.mean_speed_m_s), pct(c.mean_error_percent))
        } else {
            format!(
                "{} ({} ± {}; {} draws, {} other branch / {} divergence first{})",
                f1(c.mean_speed_m_s),
                pct(c.mean_error_percent),
                se_text(c.se_error_percent),
                c.seeds,
                c.other_branch_first,
                c.divergence_first,
                if c.se_met() { "" } else { "; **cap reached**" }
            )
        }
    };
    let mut rows = Vec::new();
    for j in POINTS {
        if cell(j, 0.0).is_none() {
            continue;
        }
        let mut r = vec![j.to_string()];
        for (k, e) in NOISE_PERCENT.iter().enumerate() {
            r.push(cell(j, *e).map_or("-".into(), text));
            if paper {
                if let Some((_, spd, err)) = PAPER_TABLE2.iter().find(|p| p.0 == j) {
                    r.push(format!("{:.1} ({:.2} %)", spd[k], err[k]));
                }
            }
        }
        rows.push(r);
    }
    let header: Vec<&str> = if paper {
        vec![
            "points",
            "ours 0 %",
            "paper 0 %",
            "ours 5 %",
            "paper 5 %",
            "ours 10 %",
            "paper 10 %",
        ]
    } else {
        vec!["points", "0 % noise", "5 % noise", "10 % noise"]
    };
    body.table(&header, rows);
    let capped = cells.iter().filter(|c| !c.se_met()).count();
    body.p(format!(
        "Mean DWT flutter speed (m/s) and the mean error ± its standard error against the truth's {v_truth:.2} m/s, over the draws where the branch that flutters in the truth goes unstable first; draws whose loop goes unstable on another branch or diverges first (p-k sweep of each draw's loop over every branch, static divergence) are counted beside, not averaged. Shape noise Φ̂_j = Φ_j ∘ (1 ± ε N), antithetic pairs from seed {FIRST_SEED} (the seeds of `dwt study table2`), 16 draws at a time until the SE is at most {} percentage points (at least {}, at most {}); {}. EfI points, aero model in min(j, {aero_modes}) modes.{}",
        rule.target_se_percent,
        rule.min_draws,
        rule.max_draws,
        if capped == 0 {
            "every noisy cell met the SE target".to_string()
        } else {
            format!("**{capped} cell(s) reached the cap before the SE target**")
        },
        if paper {
            " The paper's column is its Table 2 (NASTRAN reference 259 m/s)."
        } else {
            ""
        }
    ));
}

fn table2_figure(dir: &Path, name: &str, cells: &[NoiseCell], paper: bool) -> Result<()> {
    let mut t2 = Vec::new();
    for (k, e) in NOISE_PERCENT.iter().enumerate() {
        let pts: Vec<(f64, f64, f64)> = POINTS
            .iter()
            .filter_map(|j| cells.iter().find(|c| c.points == *j && c.noise_percent == *e))
            .map(|c| (c.points as f64, c.mean_error_percent, 2.0 * c.se_error_percent))
            .filter(|p| p.1.is_finite())
            .collect();
        t2.push(series(
            &format!("ours, {e:.0} % noise"),
            pts.iter().map(|p| (p.0, p.1)).collect(),
            false,
            k,
        ));
        t2.extend(error_bars(&pts, k));
        if paper {
            t2.push(series(
                &format!("paper, {e:.0} % noise"),
                PAPER_TABLE2.iter().map(|(j, _, err)| (*j as f64, err[k])).collect(),
                true,
                k,
            ));
        }
    }
    xy(
        &dir.join("table2.png"),
        &format!("{name}: DWT flutter-speed error against points (Table 2; bars ± 2 SE)"),
        "points j (sensors = exciters)",
        "mean error of the DWT flutter speed (%)",
        &super::plot::with_point_markers(t2),
    )
}

fn mach_figure(dir: &Path, name: &str, rows: &[serde_json::Value], j: usize) -> Result<()> {
    let line = |k: &str, label: &str, colour: usize| {
        series(
            label,
            rows.iter()
                .filter_map(|r| Some((r["mach"].as_f64()?, r[k].as_f64()?)))
                .collect(),
            false,
            colour,
        )
    };
    xy(
        &dir.join("mach.png"),
        &format!("{name}: flutter speed against Mach ({j} EfI points, ideal actuation; Fig. 7)"),
        "Mach number (-)",
        "flutter speed (m/s)",
        &super::plot::with_point_markers(vec![
            line("reference_speed_m_s", "reference (p-k on the truth)", 0),
            line("efi_speed_m_s", "DWT loop, EfI points", 1),
        ]),
    )
}

fn mach_section(body: &mut Report, rows: &[serde_json::Value], j: usize) {
    let mut t = Vec::new();
    for r in rows {
        let m = r["mach"].as_f64().unwrap_or(f64::NAN);
        match r["error"].as_str() {
            Some(e) => t.push(vec![format!("{m}"), format!("not done: {e}"), "-".into(), "-".into()]),
            None => t.push(vec![
                format!("{m}"),
                format!(
                    "{} m/s at {} Hz",
                    f2(r["reference_speed_m_s"].as_f64()),
                    f2(r["reference_frequency_hz"].as_f64())
                ),
                format!(
                    "{} m/s at {} Hz",
                    f2(r["efi_speed_m_s"].as_f64()),
                    f2(r["efi_frequency_hz"].as_f64())
                ),
                pct(r["efi_error_percent"].as_f64().unwrap_or(f64::NAN)),
            ]),
        }
    }
    body.table(&["Mach", "reference (truth, p-k)", "DWT loop", "error"], t);
    body.p(format!(
        "At each Mach number its own DLM GAFs and truth; the loop at {j} EfI points of that truth, ideal actuation, no delay or noise (`dwt study mach` gives the spillover-aware points too)."
    ));
    body.figure("mach.png", "Reference and DWT flutter speed against Mach (Fig. 7)");
}

type Onset = Option<(f64, Option<f64>)>;

fn budget_text(b: &DelayBudget) -> String {
    match b.broken_at_s {
        Some(_) => format!("{:.2} ms (± {:.3} ms)", 1e3 * b.budget_s, 1e3 * b.resolution_s),
        None => format!("at least {:.1} ms (the bound held over the scan)", 1e3 * b.budget_s),
    }
}

fn delay_figure(
    dir: &Path,
    name: &str,
    j: usize,
    v_truth: f64,
    pk: &[(f64, Onset)],
    cells: &[NoiseCell],
    budget: &DelayBudget,
) -> Result<()> {
    let err = |v: f64| 100.0 * (v / v_truth - 1.0);
    // the headline: the first instability over every branch, at every delay the budget's scan swept too
    let mut by_delay = std::collections::BTreeMap::new();
    for (d, v) in budget
        .swept
        .iter()
        .map(|(d, v, _)| (*d, *v))
        .chain(pk.iter().map(|(d, o)| (*d, o.map(|o| o.0))))
    {
        if let Some(v) = v {
            by_delay.insert((d * 1e7).round() as i64, (d * 1e3, err(v)));
        }
    }
    let mut f14 = vec![series(
        "no noise, every branch (p-k)",
        by_delay.into_values().collect(),
        false,
        0,
    )];
    for (k, e) in NOISE_PERCENT.iter().filter(|e| **e > 0.0).enumerate() {
        let pts: Vec<(f64, f64, f64)> = cells
            .iter()
            .filter(|c| c.noise_percent == *e && c.first_mean_error_percent.is_finite())
            .map(|c| {
                (
                    c.delay_s * 1e3,
                    c.first_mean_error_percent,
                    2.0 * c.first_se_error_percent,
                )
            })
            .collect();
        f14.push(series(
            &format!("{e:.0} % shape noise (mean ± 2 SE)"),
            pts.iter().map(|p| (p.0, p.1)).collect(),
            false,
            k + 1,
        ));
        f14.extend(error_bars(&pts, k + 1));
    }
    let title = format!(
        "{name}: first instability of the DWT loop against control delay ({j} points, Fig. 14); budget {}",
        budget_text(budget)
    );
    let f14 = super::plot::with_point_markers(f14);
    let mut panel = super::plot::Panel::new(
        &title,
        "delay between measurement and applied force (ms)",
        "error of the first instability (%)",
        &f14,
    );
    panel.h_lines.push(super::plot::RefLine::default());
    panel.v_lines.push(super::plot::RefLine {
        value: 1e3 * budget.budget_s,
        label: format!(" delay budget ({} % bound)", budget.bound_percent),
    });
    super::plot::panels(&dir.join("delay.png"), 1100, &[620], &[panel]).map_err(|e| anyhow!("delay.png: {e}"))
}

fn delay_section(body: &mut Report, pk: &[(f64, Onset)], cells: &[NoiseCell], b: &DelayBudget, v_truth: f64) {
    let err = |v: f64| 100.0 * (v / v_truth - 1.0);
    let mut rows = Vec::new();
    for (d, o) in pk {
        let mut r = vec![format!("{:.0}", d * 1e3)];
        r.push(match o {
            Some((v, Some(f))) => format!("{} ({v:.1} m/s, {f:.1} Hz)", pct(err(*v))),
            Some((v, None)) => format!(
                "{} (unstable at or below {v:.1} m/s, the lowest speed swept)",
                pct(err(*v))
            ),
            None => "none in range".into(),
        });
        for e in NOISE_PERCENT.iter().filter(|e| **e > 0.0) {
            r.push(
                cells
                    .iter()
                    .find(|c| c.delay_s == *d && c.noise_percent == *e)
                    .map_or("-".into(), |c| {
                        format!(
                            "{} ± {} ({} of {} draws another branch first{})",
                            pct(c.first_mean_error_percent),
                            se_text(c.first_se_error_percent),
                            c.other_branch_first,
                            c.seeds,
                            if c.se_met() { "" } else { "; **cap reached**" }
                        )
                    }),
            );
        }
        rows.push(r);
    }
    body.table(
        &[
            "delay (ms)",
            "first instability, every branch, no noise (p-k)",
            "5 % noise: first instability (mean ± SE)",
            "10 % noise",
        ],
        rows,
    );
    body.p("Every column is the first instability over every branch of the delayed loop (p-k sweep of P Q_mm T e^{−iωτ} over every structural branch, and static divergence): what a rig sees first. Where its frequency jumps, another branch of the delayed loop goes first (the jump of Fig. 14).".to_string());
    body.p(format!(
        "**Delay budget.** The largest delay that keeps the loop's first instability within {} % of its own without delay ({:.2} m/s, {} against the truth): {}. Scanned in {:.1} ms steps up to {:.0} ms, then bisected{}.",
        b.bound_percent,
        b.speed_0_m_s,
        pct(err(b.speed_0_m_s)),
        budget_text(b),
        1e3 * b.step_s,
        1e3 * BUDGET_MAX_S,
        match (b.broken_at_s, b.broken_speed_m_s) {
            (Some(d), Some(v)) => format!(
                "; at {:.2} ms the first instability is {v:.1} m/s{} ({})",
                1e3 * d,
                b.broken_frequency_hz.map_or(" (at or below the lowest speed)".to_string(), |f| format!(" at {f:.1} Hz")),
                pct(100.0 * (v / b.speed_0_m_s - 1.0))
            ),
            (Some(d), None) => format!("; at {:.2} ms the loop has no instability in the range", 1e3 * d),
            _ => String::new(),
        }
    ));
    body.figure(
        "delay.png",
        "First instability over every branch against the control delay; the vertical line is the delay budget",
    );
}

fn tracking_figure(dir: &Path, name: &str, v: f64, rec: &dwt::closed_loop::time_domain::Record) -> Result<()> {
    let show = ((0.3 / rec.step_s).round() as usize).min(rec.n_samples());
    let j = rec.n_points;
    let pick = |x: &[f64]| (0..show).map(|k| (k as f64 * rec.step_s, x[k * j])).collect();
    xy(
        &dir.join("tracking.png"),
        &format!("{name}: force tracking at point 1, controlled loop at {v:.1} m/s (0.95 x its flutter speed)"),
        "time (s)",
        "force at point 1 (N)",
        &[
            series("reference f_ref (eq 28)", pick(&rec.force_ref_n), false, 0),
            series("exciter force f", pick(&rec.force_n), false, 1),
        ],
    )
}

fn fmu_section(
    body: &mut Report,
    packaged: Option<&dwt::fmu_package::PackagedFamily>,
    fmu_dir: &Path,
    checks: Option<&[(f64, f64); 2]>,
) {
    match packaged {
        Some(packaged) => body.p(format!(
            "Written to `fmu/`: {}, `DwtSystem.ssp`, `family.json`, `modal_points.json`. DwtAero and DwtController publish one loop step after they sample (the computer's latency, which DwtLoop runs too), so any FMI 2.0 master that reads outputs after doStep (Jacobi, fmpy's SSP runner, a parallel container) reproduces DwtLoop (docs/fmu.md).",
            packaged
                .fmus
                .iter()
                .map(|p| format!(
                    "`{}`",
                    Path::new(&p.fmu_path).file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default()
                ))
                .collect::<Vec<_>>()
                .join(", ")
        )),
        None => body.p("**Not built:** `libdwt.so` was not found beside the `dwt` executable. Run `cargo build --release`, then `dwt fmu` with this case.".to_string()),
    }
    let Some([(v_lo, g_lo), (v_hi, g_hi)]) = checks.copied() else {
        body.p(
            "No decays / grows speeds: the built DwtLoop could not be checked (see the stages that failed)."
                .to_string(),
        );
        return;
    };
    let claim = |g: f64, want_decay: bool| match (g < 0.0, want_decay) {
        (true, true) => format!("decays (measured σ = {g:.3} 1/s on the built DwtLoop)"),
        (false, false) => format!("grows (measured σ = {g:+.3} 1/s on the built DwtLoop)"),
        _ => format!(
            "**expected to {} but measured σ = {g:+.3} 1/s on the built DwtLoop**",
            if want_decay { "decay" } else { "grow" }
        ),
    };
    body.code(&[
        format!(
            "fmpy simulate {}/DwtLoop.fmu --start-values flow_velocity {v_lo:.1}   # {}",
            fmu_dir.display(),
            claim(g_lo, true)
        ),
        format!(
            "fmpy simulate {}/DwtLoop.fmu --start-values flow_velocity {v_hi:.1}   # {}",
            fmu_dir.display(),
            claim(g_hi, false)
        ),
        format!(
            "python examples/python/dwt_master.py {} --delay-steps 10",
            fmu_dir.display()
        ),
    ]);
    body.p("The two speeds are 0.9 and 1.1 × the controlled loop's own flutter speed (eigenvalues of the loop the FMU steps); σ is the growth rate of the log-RMS envelope of the point displacements over 3 s of the FMU's own time loop, windows of four periods of the flutter frequency.".to_string());
}

fn paper_differences(rep: &mut Report) {
    rep.h(2, "Where our numbers differ from the paper's, and why");
    rep.p("- **Plate thickness and support.** The paper gives neither the plate thickness nor the support's layout and section. For the paper plate the thickness (33 mm) puts first bending and first torsion inside the 5-20 Hz band of its controller weights, and the support is our reading of its nine root beams (README, \"Choices the paper leaves open\"). Our modes therefore differ from the paper's.".to_string());
    rep.p("- **Flight density.** With that plate the ISA density at Mach 0.8 would put flutter at 545 m/s. So the case's flight density is chosen to meet the paper's 259 m/s reference, and the DWT errors are measured against it.".to_string());
    rep.p(
        "- **Aerodynamics.** Ours are a doublet lattice (checked against PanelAero); the paper's are ZONA6."
            .to_string(),
    );
    rep.p("- **Noise and truth.** Our shape noise is element-wise relative noise on Φ_j, and our truth keeps every structural mode. The paper defines neither its noise model nor its truth. So our noisy errors and spreads are larger than the paper's, and our noise-free errors do not vanish with more points.".to_string());
}

/// What Table 2's numbers show against the paper's two trends, said from the numbers of this run.
fn trends(cells: &[NoiseCell]) -> String {
    let at = |j: usize, e: f64| {
        cells
            .iter()
            .find(|c| c.points == j && c.noise_percent == e)
            .map(|c| c.mean_abs_error_percent)
            .filter(|v| v.is_finite())
    };
    let js: Vec<usize> = POINTS.iter().copied().filter(|j| at(*j, 0.0).is_some()).collect();
    let grows: Vec<usize> = js
        .iter()
        .copied()
        .filter(|j| matches!((at(*j, 0.0), at(*j, 5.0), at(*j, 10.0)), (Some(a), Some(b), Some(c)) if a <= b && b <= c))
        .collect();
    let clean: Vec<f64> = js.iter().filter_map(|j| at(*j, 0.0)).collect();
    let falls = clean.windows(2).all(|w| w[1] <= w[0]);
    let worst = js
        .iter()
        .copied()
        .max_by(|a, b| at(*a, 0.0).unwrap_or(0.0).total_cmp(&at(*b, 0.0).unwrap_or(0.0)));
    format!(
        "Trends. The paper's error grows with the noise at every j; ours grows (mean absolute error) at j = {:?} of {:?}. The paper's error falls with more points; ours {}. Our noise-free errors are larger than the paper's: our truth keeps every structural mode while the loop's aero model carries min(j, m) of them, so the loop misses the modes it leaves out.",
        grows,
        js,
        if falls {
            "falls too, noise-free".to_string()
        } else {
            format!(
                "does not fall monotonically, noise-free: the worst is j = {} ({:.2} %), where the EfI points resolve the aero modes badly (see `dwt study points` for both placements)",
                worst.unwrap_or(0),
                worst.and_then(|j| at(j, 0.0)).unwrap_or(0.0)
            )
        }
    )
}

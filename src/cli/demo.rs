//! `dwt demo [CASE] [-o DIR]`: the main job end to end on a case (default: the paper's plate). Each stage
//! runs once and hands its result to the next:
//!
//!   reference flutter (modes, DLM, p-k / k)  →  the DWT truth (every mode, the loop's k range)  →
//!   point placement (EfI for 2-5 points, spillover-aware for the loop's)  →  H∞ force controller  →
//!   DWT flutter for 2-5 points with and without shape noise (Table 2, Fig. 8)  →  delay study (Fig. 14)  →
//!   the loop's FMU family  →  report.md and a self-contained report.html, demo.json.

use super::demo_plots::{self, series, xy};
use super::loop_methods::{self, LoopOptions, Method};
use super::output::{out_dir, print_json, spinner, write_json};
use super::report::Report;
use super::CaseArgs;
use anyhow::{anyhow, Context, Result};
use clap::Args;
use dwt::case::loop_section::PlacementChoice;
use dwt::closed_loop::time_domain::{TimeSettings, Velocity};
use dwt::closed_loop::SignalPath;
use dwt::dwt_flutter::study::{monte_carlo, NoiseCell, PAPER_TABLE2};
use dwt::dwt_flutter::LoopSpec;
use dwt::pipeline::dwt_loop::{choose_points, loop_setup_from};
use serde_json::json;
use std::path::Path;
use std::time::Instant;

#[derive(Args)]
pub struct DemoArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Seeded mode-shape draws per noisy cell of Table 2 and the delay study.
    #[arg(long, default_value_t = 8)]
    pub seeds: usize,
}

/// Noise levels of Table 2 and Fig. 14 (percent).
const NOISE_PERCENT: [f64; 3] = [0.0, 5.0, 10.0];
/// Delays of the Fig. 14 equivalent (s).
const DELAYS_S: [f64; 5] = [0.0, 1e-3, 2e-3, 3e-3, 5e-3];
/// Points of Table 2 and Fig. 8.
const POINTS: [usize; 4] = [2, 3, 4, 5];

/// Times each stage and shows a spinner while it runs.
struct Stages {
    quiet: bool,
    done: Vec<(&'static str, f64)>,
}

impl Stages {
    fn run<T>(&mut self, name: &'static str, f: impl FnOnce() -> Result<T>) -> Result<T> {
        let pb = (!self.quiet).then(|| spinner(name));
        let t0 = Instant::now();
        let out = f().with_context(|| format!("demo stage \"{name}\""));
        if let Some(pb) = pb {
            pb.finish_and_clear();
        }
        self.done.push((name, t0.elapsed().as_secs_f64()));
        out
    }
}

fn f2(v: Option<f64>) -> String {
    v.map_or("none".into(), |v| format!("{v:.2}"))
}

pub fn run(a: &DemoArgs) -> Result<()> {
    if a.seeds == 0 || a.seeds > 1000 {
        return Err(anyhow!("--seeds {}: must be in 1..=1000", a.seeds));
    }
    let t_all = Instant::now();
    let quiet = super::output::quiet() || a.case.json;
    let lc = a.case.load()?;
    let name = lc.case.case.name.clone();
    let dir = out_dir(&a.case.out, &name, "demo")?;
    let mut st = Stages {
        quiet,
        done: Vec::new(),
    };
    let mut rep = Report::default();

    // 1. the case's reference flutter analysis, exactly as `dwt flutter`
    let flut = st.run("reference flutter (modes, DLM GAFs, p-k and k)", || {
        Ok(dwt::pipeline::flutter(&lc, &|_, _, _| {})?)
    })?;
    let head = &flut.report.results[0];
    let ref_speed = head.flutter.as_ref().map(|f| f.velocity_m_s);
    let ref_freq = head.flutter.as_ref().map(|f| f.frequency_hz);
    let mut figures_vg = Vec::new();
    for r in &flut.report.results {
        let f = format!("vg_{}_M{}.png", r.method.name(), r.mach);
        super::flutter::write_diagram(&dir.join(&f), r, &name)?;
        figures_vg.push((f, r.method.name().to_string(), r.mach));
    }

    // 2. the DWT's truth: every mode with its GAFs over the loop's k range, and its own reference p-k
    // (the flutter stage's modes and flutter frequency are handed over: no second FE or flutter run)
    let s = st.run("DWT truth (every mode, the loop's k range)", || {
        loop_setup_from(&lc, flut.modal.clone(), ref_freq).map_err(|e| anyhow!("{e}"))
    })?;
    let v_truth = s.truth.reference.velocity_m_s;

    // 3. placement: EfI for 2-5 points, the loop's own set, and the spillover-aware search for it
    let sec = s.section.clone();
    let j_loop = sec.nodes.as_ref().map_or(sec.points, |n| n.len());
    let m_of = |j: usize| j.min(s.case_aero_modes);
    let (efi_sets, loop_pl, spill) = st.run("point placement (EfI, spillover-aware)", || {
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
    })?;
    let loop_points = loop_pl.node_ids();
    let m_loop = sec.modes.unwrap_or(m_of(j_loop));
    let spec = LoopSpec {
        aero_mode_list: sec.aero_mode_list.clone(),
        seed: sec.seed,
        ..LoopSpec::nominal(loop_points.clone(), m_loop)
    };

    // 4. the loop's aero model and the H∞ force controller for exciters at its points
    let (aero, (rig, cdesign)) = st.run("loop aero model and H∞ force controller", || {
        let aero = s.loop_aero_for(&spec).map_err(|e| anyhow!("{e}"))?;
        let ctl = s.loop_controller(&spec).map_err(|e| anyhow!("{e}"))?;
        Ok((aero, ctl))
    })?;
    let control_pngs: Vec<String> = super::controller::write_bode(&dir, &cdesign)?
        .into_iter()
        .filter(|f| f.ends_with(".png"))
        .collect();

    // 5. DWT flutter for 2-5 points, with and without shape noise; the headline loop as `dwt loop`
    let (cells, headline) = st.run("DWT flutter, 2-5 points, with and without noise", || {
        let mut cells: Vec<NoiseCell> = Vec::new();
        for (j, p) in &efi_sets {
            let base = LoopSpec::nominal(p.node_ids(), m_of(*j));
            for e in NOISE_PERCENT {
                cells.push(monte_carlo(&s.truth, &s.candidates, &base, e, a.seeds, 1));
            }
        }
        let opts = LoopOptions {
            method: Method::Frequency,
            controlled: false,
            path: SignalPath::delay(0.0),
            sensor_noise: 0.0,
            seed: sec.seed,
            ramp_rate_m_s2: None,
        };
        let ans = loop_methods::compute(&s, &spec, &opts)?;
        Ok((cells, ans))
    })?;

    // 6. delay study (Fig. 14): the loop's points, noise and delay
    let (delay_cells, delay_pk) = st.run("delay study (Fig. 14)", || {
        // the first instability of the noise-free loop over every branch (p-k on the loop's GAFs)
        let eq = dwt::dwt_flutter::loops::equivalence(&s.truth, &s.candidates, &spec).map_err(|e| anyhow!("{e}"))?;
        let gaf = eq.dwt_gaf_set(&s.truth.gaf).map_err(|e| anyhow!("{e}"))?;
        let mut pk = Vec::new();
        for d in DELAYS_S {
            let f = s.truth.pk(&gaf, d).map_err(|e| anyhow!("{e}"))?.flutter;
            pk.push((d, f.map(|f| (f.velocity_m_s, f.frequency_hz))));
        }
        let mut out = Vec::new();
        for d in DELAYS_S {
            let base = LoopSpec {
                delay_s: d,
                ..spec.clone()
            };
            for e in NOISE_PERCENT {
                out.push(monte_carlo(&s.truth, &s.candidates, &base, e, a.seeds, 1));
            }
        }
        Ok((out, pk))
    })?;

    // 7. the FMU family of this loop, and a time-domain run of it (force tracking)
    let fmu_dir = dir.join("fmu");
    let (family, packaged) = st.run("FMU family (DwtLoop, DwtRig, DwtAero, DwtController, SSP)", || {
        let fam =
            dwt::pipeline::fmu_family::family_from(&s, &spec, &aero, &rig, &cdesign).map_err(|e| anyhow!("{e}"))?;
        // without the shared library the FMUs cannot be zipped; the rest of the report stands
        let p = match dwt::fmu_package::find_cdylib() {
            Some(so) => Some(dwt::fmu_package::package_family(&fam, &so, &fmu_dir)?),
            None => {
                eprintln!("dwt: warning: libdwt.so not found beside the dwt executable: FMUs not built (run `cargo build --release`, then `dwt fmu`)");
                None
            }
        };
        Ok((fam, p))
    })?;
    let info = &family.info;
    let tracking = st.run("time-domain loop (force tracking)", || {
        let fmu = match &family.looped.fmu {
            dwt::fmi::resources::FmuPayload::DwtLoop(d) => d,
            _ => return Err(anyhow!("the family's loop is not a DwtLoop")),
        };
        let mut tl = fmu.design.time_loop().map_err(|e| anyhow!("{e}"))?;
        let v = 0.95 * info.controlled_loop_flutter_speed_m_s.unwrap_or(v_truth);
        let n = (1.0 / fmu.design.step_s).round() as usize;
        Ok((v, tl.run(Velocity::Constant(v), n, &TimeSettings::default())))
    })?;

    // ---- figures ----
    let t_plots = Instant::now();
    let freqs: Vec<f64> = s.truth.modal.modes.iter().map(|m| m.frequency_hz).collect();
    let spill_ids = spill.as_ref().map(|p| p.node_ids());
    demo_plots::mode_shapes(
        &dir.join("mode_shapes.png"),
        &format!("{name}: mode shapes; circles: the {j_loop} loop points, crosses: the spillover-aware set"),
        &s.candidates,
        &freqs,
        &loop_points,
        spill_ids.as_deref(),
        4,
    )?;
    demo_plots::rfa_fit(
        &dir.join("loop_rfa_fit.png"),
        &format!(
            "{name}: loop aero model, minimum state with {} lags, M {}",
            aero.fit.lags.len(),
            aero.mach
        ),
        &s,
        &aero,
    )?;
    let cell = |j: usize, e: f64| cells.iter().find(|c| c.points == j && c.noise_percent == e);
    let mut t2 = Vec::new();
    for (k, e) in NOISE_PERCENT.iter().enumerate() {
        t2.push(series(
            &format!("ours, {e:.0} % noise"),
            POINTS
                .iter()
                .filter_map(|j| cell(*j, *e).map(|c| (*j as f64, c.mean_error_percent)))
                .collect(),
            false,
            k,
        ));
        t2.push(series(
            &format!("paper, {e:.0} % noise"),
            PAPER_TABLE2.iter().map(|(j, _, err)| (*j as f64, err[k])).collect(),
            true,
            k,
        ));
    }
    xy(
        &dir.join("table2.png"),
        &format!("{name}: DWT flutter-speed error against points (Table 2; noise-free is Fig. 8)"),
        "points j (sensors = exciters)",
        "mean error of the DWT flutter speed (%)",
        &t2,
    )?;
    let mut f14 = Vec::new();
    for (k, e) in NOISE_PERCENT.iter().enumerate() {
        f14.push(series(
            &format!("{e:.0} % shape noise"),
            DELAYS_S
                .iter()
                .filter_map(|d| {
                    delay_cells
                        .iter()
                        .find(|c| c.delay_s == *d && c.noise_percent == *e && c.seeds > c.failures)
                        .map(|c| (d * 1e3, c.mean_error_percent))
                })
                .collect(),
            false,
            k,
        ));
    }
    f14.push(series(
        "first instability over every branch (p-k), 0 % noise",
        delay_pk
            .iter()
            .filter_map(|(d, p)| p.map(|(v, _)| (d * 1e3, 100.0 * (v / v_truth - 1.0))))
            .collect(),
        true,
        3,
    ));
    xy(
        &dir.join("delay.png"),
        &format!(
            "{name}: DWT flutter-speed error against control delay ({} points, Fig. 14)",
            j_loop
        ),
        "delay between measurement and applied force (ms)",
        "mean error of the DWT flutter speed (%)",
        &f14,
    )?;
    let (v_track, rec) = &tracking;
    let show = (0.3 / rec.step_s).round() as usize;
    let j = rec.n_points;
    xy(
        &dir.join("tracking.png"),
        &format!("{name}: force tracking at point 1, controlled loop at {v_track:.1} m/s (0.95 x its flutter speed)"),
        "time (s)",
        "force at point 1 (N)",
        &[
            series(
                "reference f_ref (eq 28)",
                (0..show.min(rec.n_samples()))
                    .map(|k| (k as f64 * rec.step_s, rec.force_ref_n[k * j]))
                    .collect(),
                false,
                0,
            ),
            series(
                "exciter force f",
                (0..show.min(rec.n_samples()))
                    .map(|k| (k as f64 * rec.step_s, rec.force_n[k * j]))
                    .collect(),
                false,
                1,
            ),
        ],
    )?;
    let plots_s = t_plots.elapsed().as_secs_f64();
    st.done.push(("figures", plots_s));

    // ---- report ----
    let headline_speed = headline.speed_m_s;
    let headline_err = headline_speed.zip(Some(v_truth)).map(|(v, r)| 100.0 * (v / r - 1.0));
    rep.h(1, format!("DWT design report: {name}"));
    rep.p(format!(
        "Case `{name}` ({}). Every number below was computed by this run of `dwt demo`; the paper is Z. Zhang, B. Gao, J. Wang, D. Xu, G. Chen and W. Yao, \"A generalised force equivalence-based modelling method for a dry wind-tunnel flutter test system\", *The Aeronautical Journal* (2021).",
        lc.case.case.description
    ));
    rep.h(2, "Headline");
    rep.table(
        &["quantity", "value"],
        vec![
            vec![
                "reference flutter speed (`dwt flutter`, p-k)".into(),
                format!("{} m/s at {} Hz", f2(ref_speed), f2(ref_freq)),
            ],
            vec![
                "DWT truth's reference (all modes, loop k range)".into(),
                format!("{v_truth:.2} m/s"),
            ],
            vec![
                format!(
                    "loop points ({})",
                    match loop_pl.method {
                        dwt::placement::PlacementMethod::Efi => "effective independence",
                        dwt::placement::PlacementMethod::ByHand => "by hand, [loop] nodes",
                        dwt::placement::PlacementMethod::Spillover => "spillover-aware search",
                    }
                ),
                format!("{loop_points:?}"),
            ],
            vec![
                "DWT flutter speed, ideal actuation (`dwt loop`)".into(),
                format!(
                    "{} m/s ({:+.2} %)",
                    f2(headline_speed),
                    headline_err.unwrap_or(f64::NAN)
                ),
            ],
            vec![
                "DWT flutter speed, H∞ exciters (eigenvalues)".into(),
                format!(
                    "{} m/s at {} Hz",
                    f2(info.controlled_loop_flutter_speed_m_s),
                    f2(info.controlled_loop_flutter_frequency_hz)
                ),
            ],
            vec![
                "controller".into(),
                format!(
                    "order {}, γ = {:.3}, ‖·‖∞ = {:.3}",
                    cdesign.order, cdesign.gamma, cdesign.hinf_norm
                ),
            ],
        ],
    );
    // the methods' cross-check and an unmet H∞ spec, said under the headline (and on stderr, in demo.json)
    let warnings: Vec<String> = headline
        .warnings
        .iter()
        .cloned()
        .chain(dwt::dwt_flutter::actuation::spec_warning(&cdesign))
        .collect();
    for w in &warnings {
        rep.p(format!("**Warning:** {w}."));
        eprintln!("dwt: warning: {w}");
    }
    rep.h(2, "Structure and placement");
    rep.p(format!(
        "{} structural modes ({} Hz); the loop's aero model carries modes {:?}. The EfI set is Kammer's effective independence over the aero modes; the spillover-aware set exchanges points to minimise the flutter-speed error under {} % shape noise{}.",
        freqs.len(),
        freqs.iter().map(|f| format!("{f:.2}")).collect::<Vec<_>>().join(", "),
        info.aero_modes,
        sec.search_noise_percent,
        spill_ids.as_ref().map_or(" (the search found no admissible set)".to_string(), |p| format!(": {p:?}"))
    ));
    rep.figure("mode_shapes.png", "First four mode shapes over the candidate points; circles: the loop's points, crosses: the spillover-aware set");
    rep.h(2, "Reference flutter");
    for (f, method, mach) in &figures_vg {
        rep.figure(f.clone(), format!("V-g and V-f diagram, {method} method, M {mach}"));
    }
    rep.figure(
        "loop_rfa_fit.png",
        format!(
            "The loop's minimum-state aero model (lines) against the truth's DLM values (markers), a few elements of Q, up to twice the case's k range (k ≤ {:.2}); above it the fit weighs each k by (k_case / k)^4",
            s.case_k_max
        ),
    );
    rep.h(2, "Force controller");
    for f in &control_pngs {
        rep.figure(
            f.clone(),
            format!(
                "{} of the H∞ force loop against its weight",
                f.trim_end_matches(".png").replace('_', " ")
            ),
        );
    }
    rep.figure(
        "tracking.png",
        "Force tracking in the time-domain controlled loop (10 kHz), point 1",
    );
    rep.h(2, "DWT flutter against the number of points (Table 2, Fig. 8)");
    let mut rows = Vec::new();
    for (j, spd, err) in PAPER_TABLE2.iter() {
        let mut r = vec![j.to_string()];
        for (k, e) in NOISE_PERCENT.iter().enumerate() {
            let ours = cell(*j, *e).map_or("-".into(), |c| {
                format!(
                    "{:.1} ({:+.2} ± {:.2} %)",
                    c.mean_speed_m_s, c.mean_error_percent, c.sd_error_percent
                )
            });
            r.push(ours);
            r.push(format!("{:.1} ({:.2} %)", spd[k], err[k]));
        }
        rows.push(r);
    }
    rep.table(
        &[
            "points",
            "ours 0 %",
            "paper 0 %",
            "ours 5 %",
            "paper 5 %",
            "ours 10 %",
            "paper 10 %",
        ],
        rows,
    );
    rep.p(format!(
        "Ours: mean DWT flutter speed (m/s) and mean ± sd of the error against the truth's {v_truth:.2} m/s over {} seeded shape-noise draws Φ̂_j = Φ_j ∘ (1 + ε N), EfI points, aero model in min(j, {}) modes. The paper's column is its Table 2 (NASTRAN reference 259 m/s).",
        a.seeds, s.case_aero_modes
    ));
    rep.figure(
        "table2.png",
        "Mean DWT flutter-speed error against points, ours (lines) and the paper's (markers)",
    );
    rep.p(trends(&cells));
    rep.h(2, "Delay (Fig. 14)");
    let mut rows = Vec::new();
    for d in DELAYS_S {
        let mut r = vec![format!("{:.0}", d * 1e3)];
        for e in NOISE_PERCENT {
            r.push(
                delay_cells
                    .iter()
                    .find(|c| c.delay_s == d && c.noise_percent == e)
                    .map_or("-".into(), |c| {
                        if c.failures == c.seeds.max(1) {
                            "no flutter found".into()
                        } else {
                            format!("{:+.2} %", c.mean_error_percent)
                        }
                    }),
            );
        }
        rows.push(r);
    }
    for (r, (_, pk)) in rows.iter_mut().zip(&delay_pk) {
        r.push(pk.map_or("none in range".into(), |(v, f)| {
            format!("{:+.2} % ({v:.1} m/s, {f:.1} Hz)", 100.0 * (v / v_truth - 1.0))
        }));
    }
    rep.table(
        &[
            "delay (ms)",
            "0 % noise",
            "5 % noise",
            "10 % noise",
            "first instability, every branch (p-k, 0 %)",
        ],
        rows,
    );
    rep.p("The noise columns follow the branch that flutters without delay (continuation from the reference, mean over the seeds). The last column is the first instability over every branch of the noise-free delayed loop: where its frequency jumps, another branch of the delayed loop goes first (the jump of Fig. 14).".to_string());
    rep.figure("delay.png", "DWT flutter-speed error against the control delay");
    rep.h(2, "Where our numbers differ from the paper's, and why");
    rep.p("- **Plate thickness and support.** The paper gives neither the plate thickness nor the support's layout and section. For the paper plate the thickness (33 mm) puts first bending and first torsion inside the 5-20 Hz band of its controller weights, and the support is our reading of its nine root beams (README, \"Choices the paper leaves open\"). Our modes therefore differ from the paper's.".to_string());
    rep.p("- **Flight density.** With that plate the ISA density at Mach 0.8 would put flutter at 545 m/s. So the case's flight density is chosen to meet the paper's 259 m/s reference, and the DWT errors are measured against it.".to_string());
    rep.p(
        "- **Aerodynamics.** Ours are a doublet lattice (checked against PanelAero); the paper's are ZONA6."
            .to_string(),
    );
    rep.p("- **Noise and truth.** Our shape noise is element-wise relative noise on Φ_j, and our truth keeps every structural mode. The paper defines neither its noise model nor its truth. So our noisy errors and spreads are larger than the paper's, and our noise-free errors do not vanish with more points.".to_string());
    rep.h(2, "FMUs");
    match &packaged {
        Some(packaged) => rep.p(format!(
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
        None => rep.p("**Not built:** `libdwt.so` was not found beside the `dwt` executable. Run `cargo build --release`, then `dwt fmu` with this case.".to_string()),
    }
    rep.code(&[
        format!(
            "fmpy simulate {}/DwtLoop.fmu                      # decays: starts at {:.1} m/s",
            fmu_dir.display(),
            info.start_velocity_m_s
        ),
        format!(
            "fmpy simulate {}/DwtLoop.fmu --start-values flow_velocity {:.1}   # grows",
            fmu_dir.display(),
            1.1 * info.reference_flutter_speed_m_s
        ),
        format!(
            "python examples/python/dwt_master.py {} --delay-steps 10",
            fmu_dir.display()
        ),
    ]);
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
    let summary = json!({
        "case": name,
        "report": dir.join("report.md").display().to_string(),
        "report_html": dir.join("report.html").display().to_string(),
        "figures": rep.figures(),
        "reference_flutter_speed_m_s": ref_speed,
        "reference_flutter_frequency_hz": ref_freq,
        "truth_reference_speed_m_s": v_truth,
        "points": loop_points,
        "dwt_flutter_speed_m_s": headline_speed,
        "dwt_error_percent": headline_err,
        "controlled_loop_flutter_speed_m_s": info.controlled_loop_flutter_speed_m_s,
        "warnings": warnings,
        "cross_check": headline.cross_check,
        "table2": cells,
        "delay_study": delay_cells,
        "fmus": packaged,
        "stage_times_s": st.done.iter().map(|(n, t)| json!({"stage": n, "seconds": t})).collect::<Vec<_>>(),
        "total_s": total_s,
    });
    write_json(&dir.join("demo.json"), &summary)?;
    if a.case.json {
        print_json(&summary);
    } else if !super::output::quiet() {
        println!(
            "{name}: reference flutter {} m/s (`dwt flutter`), DWT truth {v_truth:.2} m/s; DWT with {} points {:?}: {} m/s ({:+.2} % against the truth), with H∞ exciters {} m/s",
            f2(ref_speed),
            j_loop,
            loop_points,
            f2(headline_speed),
            headline_err.unwrap_or(f64::NAN),
            f2(info.controlled_loop_flutter_speed_m_s)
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
    Ok(())
}

/// What Table 2's numbers show against the paper's two trends, said from the numbers of this run.
fn trends(cells: &[NoiseCell]) -> String {
    let at = |j: usize, e: f64| {
        cells
            .iter()
            .find(|c| c.points == j && c.noise_percent == e)
            .map(|c| c.mean_abs_error_percent)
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
                worst.and_then(|j| at(j, 0.0)).unwrap_or(f64::NAN)
            )
        }
    )
}

//! `dwt study tracking|sensitivity`: the closed-loop force-control studies of Sect. 4.3
//! (Fig. 11: tracking and decoupling under feedback noise; Fig. 12: exciter-parameter sensitivity
//! of the control index ∫|e| dt, eq 29) with the controller the case designs.

use super::controller::synthesise;
use super::output::{out_dir, print_json, progress_bar, write_csv_cells, write_json, Cell};
use super::plot::{lines, Series};
use super::CaseArgs;
use anyhow::{anyhow, Result};
use clap::{Args, Subcommand};
use dwt::control::studies::{self, sensitivity, tracking};
use serde_json::json;

#[derive(Args)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub which: StudyKind,
}

#[derive(Subcommand)]
pub enum StudyKind {
    /// Fig. 11: a sine on one channel, zero on the others, 10 % feedback noise; tracking error and leakage.
    Tracking(CaseArgs),
    /// Fig. 12: each exciter parameter ±10 % in the plant, controller fixed; ∫|e| dt per parameter.
    Sensitivity(CaseArgs),
    /// Table 2: DWT flutter-speed error for 2-5 points at 0, 5, 10 % shape noise (EfI and spillover-aware).
    Table2(super::loop_study::LoopStudyArgs),
    /// Fig. 8: error against points for both placements, and against a richer truth.
    Points(super::loop_study::LoopStudyArgs),
    /// Fig. 14: error against loop delay for several noise levels.
    Delay(super::loop_study::DelayStudyArgs),
    /// Fig. 7: reference and DWT flutter speeds over Mach.
    Mach(super::loop_study::MachStudyArgs),
    /// Bias and spread of the DWT flutter speed for each noise model (shape, sensor, both), time domain.
    Noise(super::noise_study::NoiseStudyArgs),
}

pub fn run(args: &StudyArgs) -> Result<()> {
    match &args.which {
        StudyKind::Tracking(a) => run_tracking(a),
        StudyKind::Sensitivity(a) => run_sensitivity(a),
        StudyKind::Table2(a) => super::loop_study::run_table2(a),
        StudyKind::Points(a) => super::loop_study::run_points(a),
        StudyKind::Delay(a) => super::loop_study::run_delay(a),
        StudyKind::Mach(a) => super::loop_study::run_mach(a),
        StudyKind::Noise(a) => super::noise_study::run(a),
    }
}

fn run_tracking(args: &CaseArgs) -> Result<()> {
    let lc = args.load()?;
    let t = lc.tracking_section();
    let d = synthesise(&lc)?;
    let dir = out_dir(&args.out, &d.name, "study/tracking")?;
    let spec = tracking::TrackingSpec {
        drive_channels: t.drive_channels.iter().map(|c| c - 1).collect(),
        frequencies_hz: t.frequencies_hz.clone(),
        amplitude_n: t.amplitude_n,
        noise_level: t.noise_level,
        seed: t.seed,
        settle_s: t.settle_s,
        window_s: t.window_s,
    };
    let n_runs = if spec.drive_channels.is_empty() {
        d.n_exciters
    } else {
        spec.drive_channels.len()
    } * spec.frequencies_hz.len();
    let pb = progress_bar(n_runs as u64, "tracking");
    let res =
        tracking::study(&d.plant, &d.discrete, &spec, || pb.inc(1)).map_err(|e| anyhow!("tracking study: {e}"))?;
    pb.finish_and_clear();
    // CSV of every run and a Fig. 11-like time history (first channel driven at the first frequency).
    let p = d.n_exciters;
    let mut header = vec![
        "drive_channel".to_string(),
        "frequency_hz".into(),
        "amplitude_error".into(),
        "phase_error_deg".into(),
        "max_leakage".into(),
        "rms_error".into(),
    ];
    header.extend((1..=p).map(|j| format!("amplitude_ratio_{j}")));
    write_csv_cells(
        &dir.join("tracking.csv"),
        &header,
        res.runs.iter().map(|r| {
            let mut v = vec![
                Cell::from(r.drive_channel + 1),
                r.frequency_hz.into(),
                r.amplitude_error.into(),
                r.phase_error_deg.into(),
                r.max_leakage.into(),
                r.rms_error.into(),
            ];
            v.extend(r.amplitude_ratio.iter().map(|&a| Cell::from(a)));
            v
        }),
    )?;
    let ch = spec.drive_channels.first().copied().unwrap_or(0);
    let f0 = spec.frequencies_hz[0];
    let h = d.discrete.step_s;
    let omega = 2.0 * std::f64::consts::PI * f0;
    let n = ((spec.settle_s + 4.0 / f0) / h).round() as usize;
    let run = studies::run_loop(
        &d.plant,
        &d.discrete,
        n,
        |k, r| {
            r.iter_mut().for_each(|v| *v = 0.0);
            r[ch] = spec.amplitude_n * (omega * k as f64 * h).sin();
        },
        spec.noise_level * spec.amplitude_n,
        spec.seed,
    )
    .map_err(|e| anyhow!("tracking history: {e}"))?;
    let mut series = vec![Series {
        name: format!("reference {}", ch + 1),
        points: run
            .reference
            .iter()
            .enumerate()
            .step_by(5)
            .map(|(k, r)| (k as f64 * h, r[ch]))
            .collect(),
        markers: false,
        colour: Some(7),
    }];
    for j in 0..p {
        series.push(Series {
            name: format!("force {}", j + 1),
            points: run
                .force
                .iter()
                .enumerate()
                .step_by(5)
                .map(|(k, f)| (k as f64 * h, f[j]))
                .collect(),
            markers: false,
            colour: Some(j),
        });
    }
    // the reference on top (drawn last): it lies under the tracked force and would be hidden otherwise
    series.rotate_left(1);
    lines(
        &dir.join("tracking.png"),
        &format!(
            "{}: {f0} Hz sine on channel {}, {:.0} % feedback noise",
            d.name,
            ch + 1,
            spec.noise_level * 100.0
        ),
        "time [s]",
        "force [N]",
        &series,
        false,
        false,
    )
    .map_err(|e| anyhow!("plot: {e}"))?;
    // the tracking is only as good as the spec: an unmet one is said (stderr, JSON)
    let spec_warning = dwt::dwt_flutter::actuation::spec_warning(&d);
    if let Some(w) = &spec_warning {
        eprintln!("dwt: warning: {w}");
    }
    let v = json!({
        "case": d.name,
        "hinf_norm": d.hinf_norm,
        "gamma": d.gamma,
        "spec_met": d.hinf_norm <= 1.0,
        "warnings": spec_warning.into_iter().collect::<Vec<_>>(),
        "noise_level": spec.noise_level,
        "amplitude_n": spec.amplitude_n,
        "worst_amplitude_error": res.worst_amplitude_error,
        "worst_leakage": res.worst_leakage,
        "runs": res.runs,
        "output_dir": dir.display().to_string(),
        "files": ["tracking.csv", "tracking.png", "tracking.json"],
    });
    write_json(&dir.join("tracking.json"), &v)?;
    if args.json {
        print_json(&v);
    } else {
        println!(
            "tracking on '{}' ({} exciters, {:.0} % feedback noise, {} N sine):",
            d.name,
            p,
            spec.noise_level * 100.0,
            spec.amplitude_n
        );
        println!(
            "  {:>7} {:>8} {:>10} {:>10} {:>10}",
            "channel", "f [Hz]", "amp err %", "phase deg", "leak %"
        );
        for r in &res.runs {
            println!(
                "  {:>7} {:>8.2} {:>10.3} {:>10.3} {:>10.3}",
                r.drive_channel + 1,
                r.frequency_hz,
                100.0 * r.amplitude_error,
                r.phase_error_deg,
                100.0 * r.max_leakage
            );
        }
        println!("files in {}: tracking.csv, tracking.png, tracking.json", dir.display());
    }
    Ok(())
}

fn run_sensitivity(args: &CaseArgs) -> Result<()> {
    let lc = args.load()?;
    let s = lc.sensitivity_section();
    let d = synthesise(&lc)?;
    let rig = dwt::pipeline::rig_design(&lc)?;
    let dir = out_dir(&args.out, &d.name, "study/sensitivity")?;
    let spec = sensitivity::SensitivitySpec {
        perturbation: s.perturbation,
        drive_channel: s.drive_channel - 1,
        frequency_hz: s.frequency_hz,
        amplitude_n: s.amplitude_n,
        duration_s: s.duration_s,
        noise_level: s.noise_level,
        seed: s.seed,
    };
    let pb = progress_bar(1 + 2 * sensitivity::PARAMETERS.len() as u64, "sensitivity");
    let res =
        sensitivity::study(&rig, &d.discrete, &spec, || pb.inc(1)).map_err(|e| anyhow!("sensitivity study: {e}"))?;
    pb.finish_and_clear();
    write_csv_cells(
        &dir.join("sensitivity.csv"),
        &[
            "rank".into(),
            "parameter".into(),
            "index_minus_n_s".into(),
            "index_plus_n_s".into(),
            "relative_change".into(),
            "normalised_slope".into(),
        ],
        res.parameters.iter().enumerate().map(|(i, p)| {
            vec![
                Cell::from(i + 1),
                Cell::from(p.symbol.as_str()),
                p.index_minus.into(),
                p.index_plus.into(),
                p.relative_change.into(),
                p.normalised_slope.into(),
            ]
        }),
    )?;
    let series: Vec<Series> = sensitivity::PARAMETERS
        .iter()
        .enumerate()
        .map(|(i, (_, sym))| {
            let p = res
                .parameters
                .iter()
                .find(|p| p.symbol == *sym)
                .expect("every parameter");
            Series {
                name: format!("{sym}: {:.2} %", 100.0 * p.relative_change),
                points: vec![(i as f64 + 1.0, 100.0 * p.relative_change)],
                markers: true,
                colour: Some(i),
            }
        })
        .collect();
    lines(
        &dir.join("sensitivity_index.png"),
        &format!(
            "{}: change of ∫|e|dt for ±{:.0} % per exciter parameter",
            d.name,
            100.0 * spec.perturbation
        ),
        "parameter (1 m, 2 c, 3 k, 4 K_f, 5 R, 6 L)",
        "max |ΔJ| / J₀ [%]",
        &series,
        false,
        false,
    )
    .map_err(|e| anyhow!("plot: {e}"))?;
    let v = json!({
        "case": d.name,
        "perturbation": spec.perturbation,
        "nominal_index_n_s": res.nominal_index,
        "parameters": res.parameters,
        "ranking": res.parameters.iter().map(|p| p.symbol.clone()).collect::<Vec<_>>(),
        "output_dir": dir.display().to_string(),
        "files": ["sensitivity.csv", "sensitivity_index.png", "sensitivity.json"],
    });
    write_json(&dir.join("sensitivity.json"), &v)?;
    if args.json {
        print_json(&v);
    } else {
        println!(
            "sensitivity on '{}': nominal ∫|e|dt = {:.6e} N·s ({} Hz, {} N on channel {}, {} s)",
            d.name,
            res.nominal_index,
            spec.frequency_hz,
            spec.amplitude_n,
            spec.drive_channel + 1,
            spec.duration_s
        );
        println!(
            "  {:>5} {:>14} {:>14} {:>10} {:>10}",
            "param", "J(-δ) [N s]", "J(+δ) [N s]", "max ΔJ/J0", "slope"
        );
        for p in &res.parameters {
            println!(
                "  {:>5} {:>14.6e} {:>14.6e} {:>9.3}% {:>10.4}",
                p.symbol,
                p.index_minus,
                p.index_plus,
                100.0 * p.relative_change,
                p.normalised_slope
            );
        }
        println!(
            "files in {}: sensitivity.csv, sensitivity_index.png, sensitivity.json",
            dir.display()
        );
    }
    Ok(())
}

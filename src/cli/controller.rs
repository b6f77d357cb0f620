//! `dwt controller`: H∞ mixed-sensitivity synthesis of the exciter force controller (eq 18),
//! its discretisation, Bode plots of S, KS, T against the inverse weights, and the design file.

use super::output::{out_dir, print_json, write_csv, write_json};
use super::plot::{lines, Series};
use super::CaseArgs;
use anyhow::{anyhow, Context, Result};
use clap::Args;
use dwt::control::{design, loops, realisation::ControllerRuntime, weights, ControllerDesign};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct ControllerArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Also write the whole design (plant, weights, continuous and discrete controller matrices)
    /// as JSON to this file (what tests and other tools read).
    #[arg(long, value_name = "FILE")]
    pub dump: Option<PathBuf>,
}

/// Run the synthesis of a case (shared with the studies).
pub fn synthesise(lc: &dwt::case::LoadedCase) -> Result<ControllerDesign> {
    Ok(synthesise_with_spec(lc)?.0)
}

/// The synthesis and the spec it was made from.
pub fn synthesise_with_spec(lc: &dwt::case::LoadedCase) -> Result<(ControllerDesign, dwt::control::ControlSpec)> {
    let rig = dwt::pipeline::rig_design(lc)?;
    let spec = dwt::pipeline::control_spec(lc)?;
    let d = design::design(&rig, &spec).map_err(|e| match e {
        dwt::control::DesignError::Weight { key, value, reason } => {
            anyhow!(lc.invalid(&format!("control.{key}"), value, reason))
        }
        other => anyhow!("controller synthesis for '{}': {other}", lc.origin()),
    })?;
    Ok((d, spec))
}

/// Mean wall time of one discrete controller step, µs.
fn step_time_us(d: &ControllerDesign) -> f64 {
    let mut rt = ControllerRuntime::new(&d.discrete);
    let m = rt.n_inputs();
    let mut e = vec![0.0; m];
    let mut u = vec![0.0; rt.n_outputs()];
    let n = 20_000;
    let t0 = std::time::Instant::now();
    for k in 0..n {
        e[k % m] = 1e-3 * ((k % 97) as f64 - 48.0);
        rt.step(std::hint::black_box(&e), &mut u);
        std::hint::black_box(&u);
    }
    t0.elapsed().as_secs_f64() / n as f64 * 1e6
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64)).collect()
}

/// σ̄(S), σ̄(KS), σ̄(T) with γ/|W| of channel 1; PNGs and one CSV. Returns file names.
pub(super) fn write_bode(dir: &Path, d: &ControllerDesign) -> Result<Vec<String>> {
    let f = log_grid(0.5, 0.45 / d.discrete.step_s, 500);
    let resp = loops::responses(&d.plant, &d.controller, &f);
    let mut rows = Vec::new();
    let (mut s, mut ks, mut t) = (vec![], vec![], vec![]);
    let (mut ws, mut wks, mut wt) = (vec![], vec![], vec![]);
    let tau = 2.0 * std::f64::consts::PI;
    for (fi, r) in f.iter().zip(&resp) {
        let Some(r) = r else { continue };
        let (a, b, c) = r.sigma();
        let om = tau * fi;
        let inv = |w: &dwt::control::StateSpace| d.hinf_norm / weights::magnitude(w, om);
        let (ia, ib, ic) = (inv(&d.weights.w_p[0]), inv(&d.weights.w_u[0]), inv(&d.weights.w_g[0]));
        s.push((*fi, a));
        ks.push((*fi, b));
        t.push((*fi, c));
        ws.push((*fi, ia));
        wks.push((*fi, ib));
        wt.push((*fi, ic));
        rows.push(vec![*fi, a, b, c, ia, ib, ic]);
    }
    write_csv(
        &dir.join("loop_sigma.csv"),
        &[
            "frequency_hz".into(),
            "sigma_s".into(),
            "sigma_ks_v_per_n".into(),
            "sigma_t".into(),
            "gamma_over_wp".into(),
            "gamma_over_wu".into(),
            "gamma_over_wg".into(),
        ],
        rows.into_iter(),
    )?;
    let mut files = vec!["loop_sigma.csv".to_string()];
    // σ_max is the largest singular value over the exciter channels; the bound is channel 1's
    // inverse weight scaled by the achieved norm (the curve must stay below it).
    for (name, title, ylabel, sig, bound, wname) in [
        (
            "sensitivity.png",
            "sensitivity S",
            "σ_max(S) [N/N]",
            s,
            ws,
            "‖·‖∞ / |W_P| (bound)",
        ),
        (
            "control_sensitivity.png",
            "control sensitivity KS",
            "σ_max(KS) [V/N]",
            ks,
            wks,
            "‖·‖∞ / |W_U| (bound)",
        ),
        (
            "complementary_sensitivity.png",
            "complementary sensitivity T",
            "σ_max(T) [N/N]",
            t,
            wt,
            "‖·‖∞ / |W_G| (bound)",
        ),
    ] {
        let series = [
            Series {
                name: ylabel.split(' ').next().unwrap_or(ylabel).to_string(),
                points: sig,
                markers: false,
                colour: Some(0),
            },
            Series {
                name: wname.to_string(),
                points: bound,
                markers: false,
                colour: Some(1),
            },
        ];
        lines(
            &dir.join(name),
            &format!(
                "{}: {title}; achieved ‖[W_P S; W_U KS; W_G T]‖∞ = {:.4}",
                d.name, d.hinf_norm
            ),
            "frequency [Hz]",
            ylabel,
            &series,
            true,
            true,
        )
        .map_err(|e| anyhow!("plot {name}: {e}"))?;
        files.push(name.to_string());
    }
    Ok(files)
}

pub fn summary(d: &ControllerDesign, step_us: f64) -> serde_json::Value {
    serde_json::json!({
        "case": d.name,
        "n_exciters": d.n_exciters,
        "gamma": d.gamma,
        "gamma_lower_bound": d.gamma_lower_bound,
        "gamma_lower_bound_hz": d.gamma_lower_bound_hz,
        "gamma_rejected": d.gamma_rejected,
        "optimal_gamma": d.optimal_gamma,
        "optimal_hinf_norm": d.optimal_hinf_norm,
        "hinf_norm": d.hinf_norm,
        "peak_hz": d.peak_hz,
        "sampled_hinf_norm": d.sampled_hinf_norm,
        "sampled_peak_hz": d.sampled_peak_hz,
        "order": d.order,
        "plant_states": d.plant_states,
        "augmented_states": d.augmented_states,
        "closed_loop_stable": d.closed_loop_abscissa < 0.0,
        "closed_loop_abscissa": d.closed_loop_abscissa,
        "gamma_iterations": d.gamma_steps.len(),
        "synthesis_time_s": d.synthesis_time_s,
        "gamma_iteration_time_s": d.gamma_iteration_time_s,
        "sample_time_s": d.discrete.step_s,
        "discretisation": d.discrete.method,
        "prewarp_hz": d.discrete.prewarp_hz,
        "discrete_loop_spectral_radius": d.discrete_loop_spectral_radius,
        "discrete_loop_stable": d.discrete_loop_spectral_radius < 1.0,
        "step_time_us": step_us,
    })
}

pub fn run(args: &ControllerArgs) -> Result<()> {
    let lc = args.case.load()?;
    let (d, spec) = synthesise_with_spec(&lc)?;
    let dir = out_dir(&args.case.out, &d.name, "controller")?;
    let step_us = step_time_us(&d);
    let mut files = write_bode(&dir, &d)?;
    let design_json = serde_json::to_value(&d)?;
    write_json(&dir.join("controller.json"), &design_json)?;
    files.push("controller.json".into());
    if let Some(p) = &args.dump {
        std::fs::write(p, serde_json::to_string(&d)?).with_context(|| format!("writing {}", p.display()))?;
    }
    let mut v = summary(&d, step_us);
    v["w_p_band_hz"] = serde_json::json!(spec.w_p.effective_band_hz());
    v["w_p_centre_hz"] = serde_json::json!(spec.w_p.centre_hz);
    // the rods' moving mass against the modes it loads, and whether the spec is met
    let loads = dwt::dwt_flutter::actuation::mass_loading(&dwt::pipeline::rig_design(&lc)?);
    let warnings: Vec<String> = dwt::dwt_flutter::actuation::mass_warning(&loads)
        .into_iter()
        .chain(dwt::dwt_flutter::actuation::spec_warning(&d))
        .collect();
    v["spec_met"] = serde_json::json!(d.hinf_norm <= 1.0);
    v["exciter_mass_loading"] = serde_json::json!(loads);
    v["warnings"] = serde_json::json!(warnings);
    for w in &warnings {
        eprintln!("dwt: warning: {w}");
    }
    if args.case.json {
        v["output_dir"] = dir.display().to_string().into();
        v["files"] = files.into();
        print_json(&v);
    } else {
        println!(
            "H∞ force controller for '{}': {} exciters, plant {} states, augmented {} states",
            d.name, d.n_exciters, d.plant_states, d.augmented_states
        );
        println!(
            "  γ = {:.6}, achieved ‖[W_P S; W_U KS; W_G T]‖∞ = {:.6} at {:.3} Hz (continuous), {:.6} at {:.3} Hz (sampled loop)",
            d.gamma, d.hinf_norm, d.peak_hz, d.sampled_hinf_norm, d.sampled_peak_hz
        );
        println!(
            "  optimum γ = {:.6} achieving {:.6}; lower bound for any controller {:.6} at {:.3} Hz",
            d.optimal_gamma, d.optimal_hinf_norm, d.gamma_lower_bound, d.gamma_lower_bound_hz
        );
        println!(
            "  order {}, {} γ steps in {:.3} s; closed loop {} (max Re = {:.3e})",
            d.order,
            d.gamma_steps.len(),
            d.synthesis_time_s,
            if d.closed_loop_abscissa < 0.0 {
                "stable"
            } else {
                "UNSTABLE"
            },
            d.closed_loop_abscissa
        );
        println!(
            "  spec {}: ‖·‖∞ = {:.4} {} 1",
            if d.hinf_norm <= 1.0 { "met" } else { "NOT MET" },
            d.hinf_norm,
            if d.hinf_norm <= 1.0 { "≤" } else { ">" }
        );
        let top = loads.iter().max_by(|a, b| a.ratio.total_cmp(&b.ratio));
        if let Some(l) = top {
            println!(
                "  exciters' moving mass Σ m φ² against the modal mass: largest on mode {} ({:.2} Hz), {:.3} kg against {:.3} kg (ratio {:.2})",
                l.mode, l.frequency_hz, l.exciter_mass_kg, l.modal_mass_kg, l.ratio
            );
        }
        println!(
            "  discrete: {:?} at {} s, sampled-loop spectral radius {:.8}, {:.2} µs per step",
            d.discrete.method, d.discrete.step_s, d.discrete_loop_spectral_radius, step_us
        );
        println!("files in {}: {}", dir.display(), files.join(", "));
    }
    Ok(())
}

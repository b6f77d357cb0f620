//! The loop's flutter speed by each method, for `dwt loop` and the studies: the exact frequency-domain
//! continuation (with the force loop's tracking for real exciters), the eigenvalues of the linear loop over
//! velocity, and the time-domain detection (bisection on the measured growth rate, and a velocity ramp).

use super::dwt_loop::LoopSetup;
use super::loop_checks::{cross_check, sampling_remedy, sampling_warning, unstable_at_start, MethodAnswer};
use anyhow::{anyhow, Result};
use dwt::closed_loop::detect::{self, DetectSettings, NoOnset};
use dwt::closed_loop::linear::Scan;
use dwt::closed_loop::sampled;
use dwt::closed_loop::time_domain::{TimeLoop, TimeSettings};
use dwt::closed_loop::{self, LinearLoop, LoopAero, SignalPath};
use dwt::control::ControllerDesign;
use dwt::dwt_flutter::{actuation, loops, path_pk, LoopSpec};
use serde_json::{json, Value};

/// Velocities the eigenvalue scan visits before bisecting.
const SCAN_POINTS: usize = 80;
/// Relative bracket of the sampled loop's onset.
const SAMPLED_REL_TOL: f64 = 1e-6;

#[derive(Copy, Clone, PartialEq, Eq, Debug)]
pub enum Method {
    Frequency,
    Eigen,
    Time,
}

#[derive(Clone, Debug)]
pub struct LoopOptions {
    pub method: Method,
    pub controlled: bool,
    pub path: SignalPath,
    /// Relative sensor noise ε (time method only).
    pub sensor_noise: f64,
    pub seed: u64,
    /// Also run a velocity ramp at this rate (m/s², time method).
    pub ramp_rate_m_s2: Option<f64>,
}

pub struct LoopAnswer {
    pub speed_m_s: Option<f64>,
    pub frequency_hz: Option<f64>,
    /// "flutter", "divergence" or "none".
    pub first: &'static str,
    /// The frequency-domain (exact aero) answer of the same loop, for comparison.
    pub frequency_domain_m_s: Option<f64>,
    pub details: Value,
    /// What the time method measured (for plots).
    pub detection: Option<detect::Detection>,
    pub ramp: Option<detect::RampOnset>,
    pub time_loop: Option<TimeLoop>,
    /// Each method's answer (the cheap ones beside the one asked for) and their spread.
    pub cross_check: Value,
    /// What the user must hear: disagreement, a method that failed, an unmet spec, heavy exciters.
    pub warnings: Vec<String>,
    /// Why the answer is "none", when it is: what was tried.
    pub none_reason: Option<String>,
}

pub fn loop_aero(s: &LoopSetup, m: usize) -> Result<LoopAero> {
    s.loop_aero(m).map_err(|e| anyhow!("{e}"))
}

pub fn loop_controller(s: &LoopSetup, spec: &LoopSpec) -> Result<(dwt::rig::RigDesign, ControllerDesign)> {
    s.loop_controller(spec).map_err(|e| anyhow!("{e}"))
}

fn linear(
    s: &LoopSetup,
    spec: &LoopSpec,
    aero: &LoopAero,
    path: SignalPath,
    ctl: Option<&(dwt::rig::RigDesign, ControllerDesign)>,
) -> Result<LinearLoop> {
    match ctl {
        Some((rig, d)) => closed_loop::controlled(&s.truth, &s.candidates, spec, aero, path, rig, &d.controller),
        None => closed_loop::ideal(&s.truth, &s.candidates, spec, aero, path),
    }
    .map_err(|e| anyhow!("{e}"))
}

pub fn compute(s: &LoopSetup, spec: &LoopSpec, o: &LoopOptions) -> Result<LoopAnswer> {
    let eq = loops::equivalence(&s.truth, &s.candidates, spec).map_err(|e| anyhow!("{e}"))?;
    let mut warnings: Vec<String> = Vec::new();
    warnings.extend(dwt::flutter::crossings::undamped_warning(&s.truth.st));
    let ctl = if o.controlled {
        Some(loop_controller(s, spec)?)
    } else {
        None
    };
    let mut loading = None;
    if let Some((rig, d)) = &ctl {
        let l = actuation::mass_loading(rig);
        warnings.extend(actuation::mass_warning(&l));
        warnings.extend(actuation::spec_warning(d));
        loading = Some(l);
    }
    let tracking = ctl.as_ref().map(|(_, d)| (&d.plant, &d.controller));
    let plain_delay = o.path.band_limit_hz.is_none() && o.path.compensation_s == 0.0 && !o.controlled;
    // frequency domain: the full p-k sweep (every branch) on the loop's GAFs when the path is a pure delay,
    // the p-k sweep with the whole path H(ω) (the force loop's T(iω) of the exciters included) otherwise;
    // the continuation from the reference's neutral point beside it
    let cont = closed_loop::frequency::onset(&s.truth, &eq, &o.path, tracking);
    let (mut f_speed, mut f_freq) = (cont.map(|p| p.velocity_m_s), cont.map(|p| p.frequency_hz()));
    let (mut pk_mode, mut pk_speed) = (None, None);
    let mut f_error = None;
    if plain_delay {
        let gaf = eq.dwt_gaf_set(&s.truth.gaf).map_err(|e| anyhow!("{e}"))?;
        if let Some(f) = s.truth.pk(&gaf, o.path.delay_s).map_err(|e| anyhow!("{e}"))?.flutter {
            f_speed = Some(f.velocity_m_s);
            f_freq = Some(f.frequency_hz);
            pk_mode = Some(f.mode);
            pk_speed = Some(f.velocity_m_s);
        }
    } else if let Some((_, d)) = &ctl {
        // real exciters: the p-k method over every root of the coupled rig and its controller (the force
        // loop's own poles included, which the sweep over the bare structure's branches does not start from)
        let v = &s.truth.settings.velocities_m_s;
        let coupled = closed_loop::coupled_pk::CoupledLoop::new(&s.truth, &eq, o.path, &d.plant, &d.controller)
            .and_then(|c| c.scan(v[0], v[v.len() - 1], SCAN_POINTS, SAMPLED_REL_TOL));
        match coupled {
            Ok(Scan::Onset(x)) => {
                f_speed = Some(x.velocity_m_s);
                f_freq = Some(x.frequency_hz);
                pk_speed = Some(x.velocity_m_s);
            }
            Ok(Scan::Stable) => {
                f_speed = None;
                f_freq = None;
            }
            Ok(Scan::UnstableAtStart(a)) => {
                f_speed = None;
                f_freq = None;
                f_error = Some(format!(
                    "the coupled loop's p-k is unstable already at {} m/s, the start of the range (root at {:.2} Hz growing at {:.3e} 1/s)",
                    v[0], a.frequency_hz, a.growth_rate_1_s
                ));
            }
            Err(e) => f_error = Some(format!("the coupled loop's p-k failed: {e}")),
        }
    } else {
        let j = eq.n_points;
        let h = |omega: f64| closed_loop::frequency::path_response(&o.path, j, tracking, omega);
        match path_pk::first_instability(&s.truth, &eq, &h) {
            Ok(p) => {
                if let Some(f) = &p.flutter {
                    f_speed = Some(f.velocity_m_s);
                    f_freq = Some(f.frequency_hz);
                    pk_mode = Some(f.mode);
                    pk_speed = Some(f.velocity_m_s);
                }
                // said, not fatal: p-k's damping off the imaginary axis is an approximation, its neutral points
                // are exact; the eigenvalues beside it check
                if !p.unstable_at_start.is_empty() {
                    warnings.push(format!(
                        "frequency domain: the branches of modes {:?} of the loop's p-k sweep are unstable already at {} m/s, the start of the range; its answer is the first crossing after it",
                        p.unstable_at_start, s.truth.settings.velocities_m_s[0]
                    ));
                }
            }
            Err(e) => f_error = Some(format!("the loop's p-k sweep failed: {e}")),
        }
    }
    let divergence = loops::divergence_speed(&s.truth, &eq);
    let controller_json = ctl.as_ref().map(
        |(_, d)| json!({"order": d.order, "gamma": d.gamma, "hinf_norm": d.hinf_norm, "spec_met": d.hinf_norm <= 1.0}),
    );
    let mut ans = LoopAnswer {
        speed_m_s: f_speed,
        frequency_hz: f_freq,
        first: "none",
        frequency_domain_m_s: f_speed,
        details: json!({
            // with real exciters the continuation runs along the bare structure's branch with
            // f = T(iω) f_ref, which misses the exciter-dominated roots the coupled p-k finds: kept under
            // a name that says so, not beside the answer as if it were one
            "continuation_speed_m_s": if o.controlled { None } else { cont.map(|p| p.velocity_m_s) },
            "bare_branch_continuation_speed_m_s": if o.controlled { cont.map(|p| p.velocity_m_s) } else { None },
            "pk_flutter_mode": pk_mode,
            "pk_speed_m_s": pk_speed,
            "divergence_speed_m_s": divergence,
            "cond_phi_hat": eq.cond_phi_hat,
            "controller": controller_json,
            "exciter_mass_loading": loading,
        }),
        detection: None,
        ramp: None,
        time_loop: None,
        cross_check: Value::Null,
        warnings: Vec::new(),
        none_reason: None,
    };
    let mut answers = vec![MethodAnswer {
        name: "frequency",
        speed_m_s: f_speed,
        frequency_hz: f_freq,
        error: f_error.clone(),
    }];
    ans.first = match (f_speed, divergence) {
        (Some(v), Some(d)) if d < v => "divergence",
        (None, Some(_)) => "divergence",
        (Some(_), _) => "flutter",
        (None, None) => "none",
    };
    if o.method == Method::Frequency {
        if let Some(e) = &f_error {
            return Err(anyhow!("frequency domain: {e}"));
        }
    }
    // the eigenvalues of the linear loop: asked for, or beside the frequency domain as its check
    let v = &s.truth.settings.velocities_m_s;
    let (v_lo, v_hi) = (v[0], v[v.len() - 1]);
    let others = |answers: &[MethodAnswer]| {
        let a: Vec<String> = answers
            .iter()
            .filter_map(|a| a.speed_m_s.map(|v| format!("{} answers {v:.2} m/s", a.name)))
            .collect();
        if a.is_empty() {
            String::new()
        } else {
            format!(" ({})", a.join(", "))
        }
    };
    let eigen = (|| -> Result<(LoopAero, LinearLoop, Scan)> {
        let aero = s.loop_aero_for(spec).map_err(|e| anyhow!("{e}"))?;
        let lin = linear(s, spec, &aero, o.path, ctl.as_ref())?;
        let scan = lin.scan(v_lo, v_hi, SCAN_POINTS).map_err(|e| anyhow!("{e}"))?;
        Ok((aero, lin, scan))
    })();
    let (aero, lin, scan) = match eigen {
        Ok(x) => x,
        Err(e) if o.method == Method::Frequency => {
            answers.push(MethodAnswer {
                name: "eigen",
                speed_m_s: None,
                frequency_hz: None,
                error: Some(format!("failed: {e}")),
            });
            finish(&mut ans, &answers, "frequency", warnings);
            return Ok(ans);
        }
        Err(e) => return Err(anyhow!("{e}{}", others(&answers))),
    };
    ans.details["aero_fit"] = json!({
        "lags": aero.fit.lags, "k_max": aero.k_max, "worst_weighted_error": aero.worst_error(),
        "tail_exponent": closed_loop::aero::TAIL_EXPONENT,
        "choice": aero.choice, "holdout_error": aero.holdout_error,
    });
    ans.details["loop_states"] = json!(lin.abscissa(v_lo).map_err(|e| anyhow!("{e}"))?.n_states);
    ans.details["growth_tolerance_1_s"] = json!(lin.growth_tolerance_1_s(0.0).map_err(|e| anyhow!("{e}"))?);
    let onset = match scan {
        Scan::Onset(x) => Some(x),
        Scan::Stable => None,
        Scan::UnstableAtStart(first) => {
            let why = unstable_at_start(s, spec, &lin, &aero, &first, v_lo, f_speed);
            if o.method == Method::Eigen {
                return Err(anyhow!("eigen: {why}{}", others(&answers)));
            }
            answers.push(MethodAnswer {
                name: "eigen",
                speed_m_s: None,
                frequency_hz: None,
                error: Some(why),
            });
            None
        }
    };
    ans.details["eigen_speed_m_s"] = json!(onset.map(|o| o.velocity_m_s));
    ans.details["eigen_frequency_hz"] = json!(onset.map(|o| o.frequency_hz));
    if !matches!(scan, Scan::UnstableAtStart(_)) {
        answers.push(MethodAnswer {
            name: "eigen",
            speed_m_s: onset.map(|o| o.velocity_m_s),
            frequency_hz: onset.map(|o| o.frequency_hz),
            error: None,
        });
    }
    // the loop as the real-time computer runs it: the sampled loop's own eigenvalues (exact for the time
    // loop), beside the continuous ones
    // the loop's rate: the case's control.sample_time_s (the controller runs in the same frame)
    let step_s = s.loop_step_s();
    let mut tl = TimeLoop::new(&lin, ctl.as_ref().map(|(_, d)| &d.discrete), step_s).map_err(|e| anyhow!("{e}"))?;
    let mut sampled_refusal = None;
    let mut sampled_guess = None;
    if !matches!(scan, Scan::UnstableAtStart(_)) {
        let sampled_scan = sampled::scan(&mut tl, &lin, v_lo, v_hi, SCAN_POINTS, SAMPLED_REL_TOL);
        let (sampled_onset, sampled_error) = match &sampled_scan {
            Ok(Scan::Onset(x)) => (Some(*x), None),
            Ok(Scan::Stable) => (None, None),
            Ok(Scan::UnstableAtStart(a)) => {
                let why = format!(
                    "the loop as sampled every {} ms is unstable already at {v_lo} m/s (root at {:.2} Hz growing at {:.3e} 1/s, from the sampled loop's transition matrix)",
                    step_s * 1e3,
                    a.frequency_hz,
                    a.growth_rate_1_s
                );
                let faster = s.stable_loop_step_s(spec, &aero, o.path, o.controlled, v_lo);
                sampled_refusal = Some(format!(
                    "{why}: {}",
                    sampling_remedy(faster, v_lo, o.path.band_limit_hz)
                ));
                (None, Some(why))
            }
            Err(e) => (None, Some(format!("failed: {e}"))),
        };
        ans.details["sampled"] = json!({
            "step_s": step_s,
            "speed_m_s": sampled_onset.map(|o| o.velocity_m_s),
            "frequency_hz": sampled_onset.map(|o| o.frequency_hz),
            "error": sampled_error,
        });
        warnings.extend(sampling_warning(
            step_s,
            onset.as_ref(),
            sampled_onset.as_ref(),
            o.path.band_limit_hz,
        ));
        sampled_guess = sampled_onset.map(|o| o.velocity_m_s);
        answers.push(MethodAnswer {
            name: "sampled",
            speed_m_s: sampled_onset.map(|o| o.velocity_m_s),
            frequency_hz: sampled_onset.map(|o| o.frequency_hz),
            error: sampled_error,
        });
    }
    if o.method == Method::Frequency {
        finish(&mut ans, &answers, "frequency", warnings);
        return Ok(ans);
    }
    ans.speed_m_s = onset.map(|o| o.velocity_m_s);
    ans.frequency_hz = onset.map(|o| o.frequency_hz);
    ans.first = onset.map_or("none", |o| o.kind);
    if onset.is_none() {
        ans.none_reason = Some(format!(
            "the eigenvalues of the loop stay below round-off growth ({:.1e} 1/s) from {v_lo} to {v_hi} m/s",
            lin.growth_tolerance_1_s(0.0).unwrap_or(0.0)
        ));
    }
    if o.method == Method::Eigen {
        finish(&mut ans, &answers, "eigen", warnings);
        return Ok(ans);
    }
    // the time method: a pluck at each speed, bisection on the measured growth rate; a sampled loop that
    // is unstable from the start of the range has no onset to bisect for, and is said so
    if let Some(why) = sampled_refusal {
        return Err(anyhow!("time: {why}{}", others(&answers)));
    }
    let ts = TimeSettings {
        step_s,
        sensor_noise: o.sensor_noise,
        seed: o.seed,
        ..TimeSettings::default()
    };
    let ds = DetectSettings {
        growth_tol_1_s: lin.growth_tolerance_1_s(0.0).map_err(|e| anyhow!("{e}"))?,
        ..DetectSettings::default()
    };
    // the bracket starts at the sampled loop's onset (the runs measure their own growth, so a wrong guess
    // shows as a bracket with no sign change), or at the truth's reference without one
    let guess = sampled_guess.unwrap_or(s.truth.start.velocity_m_s);
    let det = detect::bisect_outcome(&mut tl, guess, &ts, &ds);
    let tried = match &det {
        Ok(d) => d.tried.clone(),
        Err(n) => n.tried().to_vec(),
    };
    ans.details["time"] = json!({
        "step_s": step_s, "run_s": ds.run_s, "window_s": ds.window_s, "skip_s": ds.skip_s,
        "runs": tried.len(), "growth_rates": tried,
        "outcome": match &det {
            Ok(_) => "onset",
            Err(NoOnset::GrowsEverywhere { .. }) => "grows_everywhere",
            Err(NoOnset::DecaysEverywhere { .. }) => "decays_everywhere",
        },
        "flops_per_step": tl.flops_per_step(),
    });
    let lags = s.section.aero_lags;
    let advice = format!(
        "change the loop's aero model (--set loop.aero_lags={}, now {lags}), carry fewer structural modes (--set structure.n_modes=N, now {}) or other aero modes (--modes, now {})",
        if lags > 3 { 3 } else { lags + 1 },
        s.truth.n_modes(),
        spec.aero_modes
    );
    match &det {
        Ok(_) => {}
        Err(NoOnset::GrowsEverywhere { tried }) => {
            return Err(anyhow!(
                "time: the time-domain loop grows at every speed tried ({}): it is unstable below any flutter the bracket could find{}; {advice}",
                detect::describe_tried(tried),
                others(&answers)
            ))
        }
        Err(NoOnset::DecaysEverywhere { tried }) => {
            ans.none_reason = Some(format!(
                "every run decayed ({})",
                detect::describe_tried(tried)
            ));
        }
    }
    let det = det.ok();
    ans.speed_m_s = det.as_ref().map(|d| d.velocity_m_s);
    ans.frequency_hz = None;
    ans.first = if det.is_some() { "flutter" } else { "none" };
    answers.push(MethodAnswer {
        name: "time",
        speed_m_s: ans.speed_m_s,
        frequency_hz: None,
        error: det
            .is_none()
            .then(|| "finds no instability: every run decayed".to_string()),
    });
    if let (Some(rate), Some(d)) = (o.ramp_rate_m_s2, det.as_ref()) {
        let start = 0.97 * d.velocity_m_s;
        // 6 % of the speed, plus the time the flutter mode needs to grow out of the decayed response
        let run_s = 0.06 * d.velocity_m_s / rate + 4.0;
        let r = detect::ramp(&mut tl, start, rate, run_s, &ts, &ds);
        ans.details["ramp"] = json!({
            "rate_m_s2": rate, "start_m_s": start,
            "onset_m_s": r.as_ref().map(|r| r.velocity_m_s),
            "bias_m_s": r.as_ref().map(|r| r.velocity_m_s - d.velocity_m_s),
        });
        ans.ramp = r;
    }
    ans.detection = det;
    ans.time_loop = Some(tl);
    finish(&mut ans, &answers, "time", warnings);
    Ok(ans)
}

/// The cross-check and every warning into the answer.
fn finish(ans: &mut LoopAnswer, answers: &[MethodAnswer], asked: &'static str, mut warnings: Vec<String>) {
    let (cc, w) = cross_check(answers, asked);
    warnings.extend(w);
    ans.cross_check = cc;
    ans.warnings = warnings;
}

//! The loop's flutter speed by each method, for `dwt loop` and the studies: the exact frequency-domain
//! continuation (with the force loop's tracking for real exciters), the eigenvalues of the linear loop over
//! velocity, and the time-domain detection (bisection on the measured growth rate, and a velocity ramp).

use super::dwt_loop::LoopSetup;
use anyhow::{anyhow, Result};
use dwt::closed_loop::detect::{self, DetectSettings};
use dwt::closed_loop::time_domain::{TimeLoop, TimeSettings};
use dwt::closed_loop::{self, LinearLoop, LoopAero, SignalPath};
use dwt::control::ControllerDesign;
use dwt::dwt_flutter::{loops, LoopSpec};
use serde_json::{json, Value};

/// Velocities the eigenvalue scan visits before bisecting.
const SCAN_POINTS: usize = 80;
/// Loop rate of the time-domain method (s): the controller's sample time when controlled.
const LOOP_STEP_S: f64 = 1e-4;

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
    let ctl = if o.controlled {
        Some(loop_controller(s, spec)?)
    } else {
        None
    };
    let tracking = ctl.as_ref().map(|(_, d)| (&d.plant, &d.controller));
    let plain_delay = o.path.band_limit_hz.is_none() && o.path.compensation_s == 0.0 && !o.controlled;
    // frequency domain: the full p-k sweep when the path is a pure delay (it sees every branch), the
    // continuation through the whole path otherwise
    let cont = closed_loop::frequency::onset(&s.truth, &eq, &o.path, tracking);
    let (mut f_speed, mut f_freq) = (cont.map(|p| p.velocity_m_s), cont.map(|p| p.frequency_hz()));
    let (mut pk_mode, mut pk_speed) = (None, None);
    if plain_delay {
        let gaf = eq.dwt_gaf_set(&s.truth.gaf).map_err(|e| anyhow!("{e}"))?;
        if let Some(f) = s.truth.pk(&gaf, o.path.delay_s).map_err(|e| anyhow!("{e}"))?.flutter {
            f_speed = Some(f.velocity_m_s);
            f_freq = Some(f.frequency_hz);
            pk_mode = Some(f.mode);
            pk_speed = Some(f.velocity_m_s);
        }
    }
    let divergence = loops::divergence_speed(&s.truth, &eq);
    let controller_json = ctl
        .as_ref()
        .map(|(_, d)| json!({"order": d.order, "gamma": d.gamma, "hinf_norm": d.hinf_norm}));
    let mut ans = LoopAnswer {
        speed_m_s: f_speed,
        frequency_hz: f_freq,
        first: "none",
        frequency_domain_m_s: f_speed,
        details: json!({
            "continuation_speed_m_s": cont.map(|p| p.velocity_m_s),
            "pk_flutter_mode": pk_mode,
            "pk_speed_m_s": pk_speed,
            "divergence_speed_m_s": divergence,
            "cond_phi_hat": eq.cond_phi_hat,
            "controller": controller_json,
        }),
        detection: None,
        ramp: None,
        time_loop: None,
    };
    match o.method {
        Method::Frequency => {
            ans.first = match (f_speed, divergence) {
                (Some(v), Some(d)) if d < v => "divergence",
                (None, Some(_)) => "divergence",
                (Some(_), _) => "flutter",
                (None, None) => "none",
            };
        }
        Method::Eigen | Method::Time => {
            let aero = s.loop_aero_for(spec).map_err(|e| anyhow!("{e}"))?;
            let lin = linear(s, spec, &aero, o.path, ctl.as_ref())?;
            let v = &s.truth.settings.velocities_m_s;
            let (v_lo, v_hi) = (v[0], v[v.len() - 1]);
            let onset = lin.onset(v_lo, v_hi, SCAN_POINTS).map_err(|e| anyhow!("{e}"))?;
            ans.details["aero_fit"] = json!({
                "lags": aero.fit.lags, "k_max": aero.k_max, "worst_weighted_error": aero.worst_error(),
                "tail_exponent": closed_loop::aero::TAIL_EXPONENT,
                "choice": aero.choice, "holdout_error": aero.holdout_error,
            });
            ans.details["loop_states"] = json!(lin.abscissa(v_lo).map_err(|e| anyhow!("{e}"))?.n_states);
            ans.details["eigen_speed_m_s"] = json!(onset.map(|o| o.velocity_m_s));
            ans.details["eigen_frequency_hz"] = json!(onset.map(|o| o.frequency_hz));
            ans.speed_m_s = onset.map(|o| o.velocity_m_s);
            ans.frequency_hz = onset.map(|o| o.frequency_hz);
            ans.first = onset.map_or("none", |o| o.kind);
            if o.method == Method::Time {
                let mut tl = TimeLoop::new(&lin, ctl.as_ref().map(|(_, d)| &d.discrete), LOOP_STEP_S)
                    .map_err(|e| anyhow!("{e}"))?;
                let ts = TimeSettings {
                    step_s: LOOP_STEP_S,
                    sensor_noise: o.sensor_noise,
                    seed: o.seed,
                    ..TimeSettings::default()
                };
                let ds = DetectSettings::default();
                // the bracket starts at the truth's reference, not at the eigenvalue answer: an independent search
                let det = detect::bisect(&mut tl, s.truth.start.velocity_m_s, &ts, &ds);
                ans.speed_m_s = det.as_ref().map(|d| d.velocity_m_s);
                ans.frequency_hz = None;
                ans.first = if det.is_some() { "flutter" } else { "none" };
                ans.details["time"] = json!({
                    "step_s": LOOP_STEP_S, "run_s": ds.run_s, "window_s": ds.window_s, "skip_s": ds.skip_s,
                    "runs": det.as_ref().map(|d| d.runs), "growth_rates": det.as_ref().map(|d| d.tried.clone()),
                    "flops_per_step": tl.flops_per_step(),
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
            }
        }
    }
    Ok(ans)
}

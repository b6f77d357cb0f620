//! Flutter detection from time responses, as a test engineer does it: disturb the loop, estimate the growth
//! rate of the dominant mode from the measured point displacements, and bisect on velocity; or ramp the
//! velocity and report where the response starts to grow.
//!
//! The growth rate is the slope of the log-RMS envelope: the point displacements' mean square over windows
//! of `window_s`, after `skip_s` of transient (the faster-decaying modes), fitted by a straight line in log.
//! At σ = 0 the envelope of the dominant mode is flat, so a constant floor (sensor noise, the noise-driven
//! response) does not move the zero crossing the bisection looks for, only flattens decays away from it.

use super::time_domain::{Record, TimeLoop, TimeSettings, Velocity};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectSettings {
    pub run_s: f64,
    pub skip_s: f64,
    pub window_s: f64,
    /// Stop the bisection at this relative bracket width.
    pub rel_tol: f64,
    /// Growth rates at or below this (1/s) are neutral, not growth: round-off on an undamped mode.
    #[serde(default)]
    pub growth_tol_1_s: f64,
}

impl Default for DetectSettings {
    fn default() -> Self {
        DetectSettings {
            run_s: 6.0,
            skip_s: 1.5,
            window_s: 0.25,
            rel_tol: 2e-4,
            growth_tol_1_s: 0.0,
        }
    }
}

/// log-RMS envelope of the point displacements: (window centre time, ln RMS) per window.
pub fn envelope(rec: &Record, window_s: f64) -> Vec<(f64, f64)> {
    let j = rec.n_points;
    let w = ((window_s / rec.step_s).round() as usize).max(1);
    let n = rec.n_samples();
    (0..n / w)
        .map(|i| {
            let s: f64 = rec.displacement_m[i * w * j..(i + 1) * w * j]
                .iter()
                .map(|v| v * v)
                .sum();
            let t = (i as f64 + 0.5) * w as f64 * rec.step_s;
            (t, 0.5 * (s / (w * j) as f64).max(f64::MIN_POSITIVE).ln())
        })
        .collect()
}

fn slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    if n < 2.0 {
        return f64::NAN;
    }
    let (mt, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    sxy / sxx
}

/// Factor by which a response must have decayed into its floor (the last windows: sensor noise and the
/// noise-driven response) to count as a fast decay, and the margin above the floor its fit stops at.
const DECAYED: f64 = 10.0;
const ABOVE_FLOOR: f64 = 3.0;

/// The dominant mode's growth rate σ (1/s): the least-squares slope of the log envelope after `skip_s`. A
/// response that decays into its floor before the end (well below flutter, with noise) is fitted from the
/// first window until it reaches ABOVE_FLOOR × the floor instead, so the floor does not read as σ ≈ 0.
pub fn growth_rate(rec: &Record, s: &DetectSettings) -> f64 {
    let env = envelope(rec, s.window_s);
    if env.len() < 4 {
        return f64::NAN;
    }
    let floor = env[env.len() - 3..].iter().map(|p| p.1).sum::<f64>() / 3.0;
    if env[0].1 - floor > DECAYED.ln() {
        let pts: Vec<(f64, f64)> = env
            .iter()
            .take_while(|p| p.1 > floor + ABOVE_FLOOR.ln())
            .cloned()
            .collect();
        let pts = if pts.len() >= 2 { pts } else { env[..2].to_vec() };
        return slope(&pts);
    }
    let pts: Vec<(f64, f64)> = env.into_iter().filter(|p| p.0 >= s.skip_s).collect();
    slope(&pts)
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    pub velocity_m_s: f64,
    /// Velocities tried and the growth rates measured there (1/s).
    pub tried: Vec<(f64, f64)>,
    pub runs: usize,
}

/// What a bisection saw when it found no onset: the speeds it ran and the growth rates measured there (a
/// run whose response blew up, not finite, is listed at +∞: it grew).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum NoOnset {
    /// Every run grew: the loop is unstable over the whole bracket (or its low end is below the range).
    GrowsEverywhere { tried: Vec<(f64, f64)> },
    /// Every run decayed: no instability within the bracket.
    DecaysEverywhere { tried: Vec<(f64, f64)> },
}

impl NoOnset {
    pub fn tried(&self) -> &[(f64, f64)] {
        match self {
            NoOnset::GrowsEverywhere { tried } | NoOnset::DecaysEverywhere { tried } => tried,
        }
    }
}

/// "20.00 m/s: +4.570e2 1/s, 30.00 m/s: blew up (not finite)", in order of speed.
pub fn describe_tried(tried: &[(f64, f64)]) -> String {
    let mut t = tried.to_vec();
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    t.iter()
        .map(|(v, r)| {
            if r.is_finite() {
                format!("{v:.2} m/s: {r:+.3e} 1/s")
            } else {
                format!("{v:.2} m/s: blew up (not finite)")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The velocity where the measured growth rate crosses zero: bracket around `guess_m_s`, bisect, and
/// interpolate linearly in the last bracket. None when no sign change is found within a factor 2 of the guess.
pub fn bisect(lp: &mut TimeLoop, guess_m_s: f64, time: &TimeSettings, s: &DetectSettings) -> Option<Detection> {
    bisect_outcome(lp, guess_m_s, time, s).ok()
}

/// `bisect`, saying why when there is no onset: every run grew, every run decayed, or a response was not
/// finite. A rate at or below `s.growth_tol_1_s` counts as decay (round-off on an undamped mode).
pub fn bisect_outcome(
    lp: &mut TimeLoop,
    guess_m_s: f64,
    time: &TimeSettings,
    s: &DetectSettings,
) -> Result<Detection, NoOnset> {
    let n = (s.run_s / lp.step_s()).round() as usize;
    let tol = s.growth_tol_1_s.max(0.0);
    let mut tried = Vec::new();
    // a response that is not finite blew up within the run: it grew (never read as a growth rate: ln of
    // NaN clamps to a "decay"); it counts as +∞ and stays out of the final interpolation. The default
    // settings' runs hold dozens of windows, so a NaN slope is never a record too short to fit.
    let rate = |lp: &mut TimeLoop, v: f64, tried: &mut Vec<(f64, f64)>| -> f64 {
        let rec = lp.run(Velocity::Constant(v), n, time);
        let finite = rec.displacement_m.iter().all(|x| x.is_finite());
        let r = if finite { growth_rate(&rec, s) } else { f64::INFINITY };
        // a record that is finite but whose mean square overflows has no finite slope: it blew up too
        let r = if r.is_nan() { f64::INFINITY } else { r };
        tried.push((v, r));
        r - tol
    };
    let (mut lo, mut hi) = (0.9 * guess_m_s, 1.1 * guess_m_s);
    let mut r_lo = rate(lp, lo, &mut tried);
    let mut r_hi = rate(lp, hi, &mut tried);
    for _ in 0..6 {
        if r_lo <= 0.0 && r_hi > 0.0 {
            break;
        }
        if r_lo > 0.0 {
            hi = lo;
            r_hi = r_lo;
            lo *= 0.9;
            r_lo = rate(lp, lo, &mut tried);
        } else {
            lo = hi;
            r_lo = r_hi;
            hi *= 1.1;
            r_hi = rate(lp, hi, &mut tried);
        }
    }
    if !(r_lo <= 0.0 && r_hi > 0.0) {
        return Err(if r_lo > 0.0 {
            NoOnset::GrowsEverywhere { tried }
        } else {
            NoOnset::DecaysEverywhere { tried }
        });
    }
    while hi - lo > s.rel_tol * hi {
        let mid = 0.5 * (lo + hi);
        let r = rate(lp, mid, &mut tried);
        if r > 0.0 {
            hi = mid;
            r_hi = r;
        } else {
            lo = mid;
            r_lo = r;
        }
    }
    // linear in the last bracket; a blown-up end gives the bracket's low end
    let v = if r_hi.is_finite() {
        lo + (hi - lo) * r_lo / (r_lo - r_hi)
    } else {
        lo
    };
    let runs = tried.len();
    Ok(Detection {
        velocity_m_s: v,
        tried,
        runs,
    })
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RampOnset {
    /// Velocity at the envelope's minimum: where decay turns into growth.
    pub velocity_m_s: f64,
    pub time_s: f64,
    pub rate_m_s2: f64,
    pub envelope: Vec<(f64, f64)>,
}

/// A run whose velocity ramps from `start_m_s` at `rate_m_s2` for `run_s`; the onset is the minimum of the
/// log-RMS envelope (a parabola through the lowest window and its neighbours). For a slowly varying loop
/// d ln A/dt = σ(V(t)), so the minimum sits where σ crosses zero; the windows and the time the flutter mode
/// needs to dominate bias it by about a window times the rate.
pub fn ramp(
    lp: &mut TimeLoop,
    start_m_s: f64,
    rate_m_s2: f64,
    run_s: f64,
    time: &TimeSettings,
    s: &DetectSettings,
) -> Option<RampOnset> {
    let n = (run_s / lp.step_s()).round() as usize;
    let vel = Velocity::Ramp { start_m_s, rate_m_s2 };
    let rec = lp.run(vel, n, time);
    let env = envelope(&rec, s.window_s);
    // the first window holds the pluck's fast transients; a minimum at either end is no onset inside the ramp
    let (i, _) = env
        .iter()
        .enumerate()
        .skip(1)
        .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1))?;
    if i < 2 || i + 1 >= env.len() {
        return None;
    }
    let (y0, y1, y2) = (env[i - 1].1, env[i].1, env[i + 1].1);
    let den = y0 - 2.0 * y1 + y2;
    let shift = if den > 0.0 { 0.5 * (y0 - y2) / den } else { 0.0 };
    let t = env[i].0 + shift.clamp(-1.0, 1.0) * s.window_s;
    Some(RampOnset {
        velocity_m_s: vel.at(t),
        time_s: t,
        rate_m_s2,
        envelope: env,
    })
}

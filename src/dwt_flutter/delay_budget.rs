//! The delay budget of a loop: the largest measurement-to-force delay that keeps its first instability over
//! every branch (p-k sweep of Q_dwt(ik) e^{−iωτ}, every structural branch, paper Fig. 14) within a bound of
//! the same loop's without delay. A delay destabilises branches far above the flutter frequency, so the
//! budget ends where another branch goes first (Fig. 14's jump) or where the flutter branch itself moves
//! by more than the bound, whichever comes first.

use super::truth::Truth;
use crate::aero::GafSet;
use crate::flutter::{FlutterError, MethodResult};
use serde::{Deserialize, Serialize};

/// An onset: speed (m/s) and frequency (Hz; None at or below the lowest speed swept).
pub type Onset = (f64, Option<f64>);

/// The first instability of a p-k sweep: speed and frequency (None: a branch already unstable at the
/// lowest speed swept, whose onset lies at or below it).
pub fn first_onset(r: &MethodResult, v_lo_m_s: f64) -> Option<Onset> {
    if !r.unstable_at_start.is_empty() {
        return Some((v_lo_m_s, None));
    }
    r.flutter.as_ref().map(|f| (f.velocity_m_s, Some(f.frequency_hz)))
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DelayBudget {
    /// |V(τ)/V(0) − 1| ≤ bound (percent).
    pub bound_percent: f64,
    /// The loop's first instability without delay (m/s).
    pub speed_0_m_s: f64,
    /// The largest delay found within the bound (s); when `broken_at_s` is None, the bound held up to it.
    pub budget_s: f64,
    /// The smallest delay tried that breaks the bound, and the first instability there.
    pub broken_at_s: Option<f64>,
    pub broken_speed_m_s: Option<f64>,
    pub broken_frequency_hz: Option<f64>,
    /// Scan step (s) and the bisection's final bracket width (s).
    pub step_s: f64,
    pub resolution_s: f64,
    /// Every delay swept: (delay s, first instability m/s, its frequency Hz).
    pub swept: Vec<(f64, Option<f64>, Option<f64>)>,
}

/// Scan the delay in steps of `step_s` up to `max_s`, then bisect the first step that breaks the bound.
pub fn delay_budget(
    truth: &Truth,
    loop_gaf: &GafSet,
    bound_percent: f64,
    step_s: f64,
    max_s: f64,
) -> Result<DelayBudget, FlutterError> {
    let v_lo = truth.settings.velocities_m_s[0];
    let mut swept = Vec::new();
    let mut at = |d: f64| -> Result<Option<Onset>, FlutterError> {
        let o = first_onset(&truth.pk(loop_gaf, d)?, v_lo);
        swept.push((d, o.map(|o| o.0), o.and_then(|o| o.1)));
        Ok(o)
    };
    let v0 = at(0.0)?.map(|o| o.0).ok_or_else(|| {
        crate::flutter::error::invalid(
            "flutter.velocity_range_m_s",
            format!("{:?}", truth.settings.velocities_m_s.last()),
            "the loop has no instability in the range without delay, so it has no delay budget",
        )
    })?;
    let within = |o: Option<Onset>| o.is_some_and(|(v, _)| (v / v0 - 1.0).abs() * 100.0 <= bound_percent);
    let mut ok = 0.0;
    let mut bad: Option<(f64, Option<Onset>)> = None;
    let n = (max_s / step_s).round().max(1.0) as usize;
    for i in 1..=n {
        let d = i as f64 * step_s;
        let o = at(d)?;
        if within(o) {
            ok = d;
        } else {
            bad = Some((d, o));
            break;
        }
    }
    let mut resolution = step_s;
    if let Some((mut hi, mut o_hi)) = bad {
        for _ in 0..6 {
            let mid = 0.5 * (ok + hi);
            let o = at(mid)?;
            if within(o) {
                ok = mid;
            } else {
                hi = mid;
                o_hi = o;
            }
        }
        resolution = hi - ok;
        bad = Some((hi, o_hi));
    }
    swept.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(DelayBudget {
        bound_percent,
        speed_0_m_s: v0,
        budget_s: ok,
        broken_at_s: bad.map(|b| b.0),
        broken_speed_m_s: bad.and_then(|b| b.1.map(|o| o.0)),
        broken_frequency_hz: bad.and_then(|b| b.1.and_then(|o| o.1)),
        step_s,
        resolution_s: resolution,
        swept,
    })
}

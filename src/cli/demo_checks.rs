//! What the demo checks before it writes a number or a claim: values finite and in a sane range, and the
//! "decays / grows" lines of the FMU section measured on the built DwtLoop itself (its own time loop run at
//! the speeds those lines give, the growth rate of the log-RMS envelope over several periods).

use anyhow::{anyhow, Result};
use dwt::closed_loop::detect::{growth_rate, DetectSettings};
use dwt::closed_loop::time_domain::{Record, TimeSettings, Velocity};
use dwt::fmi::loop_fmu::LoopFmuDesign;

/// `v` when it is finite and within [lo, hi]; otherwise an error naming `what` and the value.
pub fn sane(what: &str, v: f64, lo: f64, hi: f64) -> Result<f64> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(anyhow!("{what} = {v}: not finite or outside [{lo}, {hi}]"))
    }
}

/// The same for an optional value (None passes).
pub fn sane_opt(what: &str, v: Option<f64>, lo: f64, hi: f64) -> Result<Option<f64>> {
    v.map(|v| sane(what, v, lo, hi)).transpose()
}

/// A time response that stayed finite and did not grow by more than `factor` over its first tenth's peak.
pub fn bounded(what: &str, x: &[f64], factor: f64) -> Result<()> {
    if let Some(bad) = x.iter().find(|v| !v.is_finite()) {
        return Err(anyhow!("{what}: the response reached {bad}"));
    }
    let n0 = (x.len() / 10).max(1).min(x.len());
    let peak = |s: &[f64]| s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (p0, p) = (peak(&x[..n0]), peak(x));
    if p > factor * p0.max(f64::MIN_POSITIVE) {
        return Err(anyhow!(
            "{what}: the response grew from {p0:.3e} to {p:.3e} (more than {factor}×)"
        ));
    }
    Ok(())
}

/// The built DwtLoop run at `v` for `run_s`: its record and growth rate (1/s), the envelope taken over
/// windows of four periods of `freq_hz` (at least 0.25 s).
pub fn loop_growth(fmu: &LoopFmuDesign, v: f64, freq_hz: f64, run_s: f64) -> Result<(Record, f64)> {
    let mut tl = fmu.design.time_loop().map_err(|e| anyhow!("{e}"))?;
    let n = (run_s / fmu.design.step_s).round() as usize;
    let rec = tl.run(Velocity::Constant(v), n, &TimeSettings::default());
    let window_s = (4.0 / freq_hz.max(1e-3)).max(0.25).min(run_s / 6.0);
    let s = DetectSettings {
        run_s,
        skip_s: (0.25 * run_s).max(window_s),
        window_s,
        ..DetectSettings::default()
    };
    let g = growth_rate(&rec, &s);
    if !g.is_finite() {
        return Err(anyhow!(
            "the DwtLoop run at {v:.1} m/s gave a growth rate of {g} (non-finite response)"
        ));
    }
    Ok((rec, g))
}

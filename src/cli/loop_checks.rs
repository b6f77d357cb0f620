//! How `dwt loop`'s methods check each other (issue 19): each method's answer side by side, the warning when
//! they differ by more than SPEED_SPREAD in speed or FREQUENCY_SPREAD in frequency or one fails where another
//! answers, and what the eigenvalues saw when the loop is unstable already at the start of the range.

use super::dwt_loop::LoopSetup;
use dwt::case::num;
use dwt::closed_loop::{self, LinearLoop, LoopAero};
use dwt::dwt_flutter::LoopSpec;
use serde_json::{json, Value};

/// Methods that differ by more than this in speed ...
pub const SPEED_SPREAD: f64 = 0.01;
/// ... or this in frequency are said to disagree.
pub const FREQUENCY_SPREAD: f64 = 0.02;

/// One method's answer for the cross-check.
pub struct MethodAnswer {
    pub name: &'static str,
    pub speed_m_s: Option<f64>,
    pub frequency_hz: Option<f64>,
    /// Why it gave no answer (a failure, not "stable").
    pub error: Option<String>,
}

/// Methods of the loop as sampled at the loop's rate (the sampled loop's eigenvalues and the time-domain
/// runs); the others (frequency domain, eigenvalues) model the computer as continuous.
const SAMPLED_METHODS: [&str; 2] = ["sampled", "time"];

fn spread(x: &[f64]) -> Option<f64> {
    (x.len() > 1).then(|| {
        let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = x.iter().cloned().fold(0.0, f64::max);
        hi / lo - 1.0
    })
}

fn listing(answers: &[&MethodAnswer]) -> String {
    answers
        .iter()
        .filter_map(|a| {
            a.speed_m_s.map(|v| match a.frequency_hz {
                Some(f) => format!("{} {v:.2} m/s at {f:.2} Hz", a.name),
                None => format!("{} {v:.2} m/s", a.name),
            })
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Speed and frequency spread of a group of answers.
fn group_spread(group: &[&MethodAnswer]) -> (Option<f64>, Option<f64>) {
    let speeds: Vec<f64> = group.iter().filter_map(|a| a.speed_m_s).collect();
    let freqs: Vec<f64> = group
        .iter()
        .filter_map(|a| a.frequency_hz)
        .filter(|f| *f > 0.0)
        .collect();
    (spread(&speeds), spread(&freqs))
}

/// The `cross_check` object and the warnings when the methods disagree or one fails where another answers.
/// Methods that model the same loop are compared with each other: the continuous ones (frequency, eigen),
/// and the sampled ones (the sampled loop's eigenvalues, the time runs) when the sampled loop was solved;
/// between the two groups the difference is the sampling's own effect (eigen against sampled), which is
/// physics, said in its own warning by `sampling_warning`, not a method's error.
pub fn cross_check(answers: &[MethodAnswer], asked: &'static str) -> (Value, Vec<String>) {
    let has_sampled = answers.iter().any(|a| a.name == "sampled");
    let (sampled, continuous): (Vec<&MethodAnswer>, Vec<&MethodAnswer>) = answers
        .iter()
        .partition(|a| has_sampled && SAMPLED_METHODS.contains(&a.name));
    let all: Vec<&MethodAnswer> = answers.iter().collect();
    let mut warnings = Vec::new();
    let mut worst = (None::<f64>, None::<f64>);
    for group in [&continuous, &sampled] {
        let (sv, sf) = group_spread(group);
        let larger = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(x), Some(y)) => Some(x.max(y)),
            (x, y) => x.or(y),
        };
        worst = (larger(worst.0, sv), larger(worst.1, sf));
        if sv.is_some_and(|x| x > SPEED_SPREAD) || sf.is_some_and(|x| x > FREQUENCY_SPREAD) {
            warnings.push(format!(
                "the loop's methods disagree by {:.2} % in speed and {:.2} % in frequency (more than {} % / {} %): {}; the answer of one of them is wrong for this loop (another branch, or the aero fit)",
                100.0 * sv.unwrap_or(0.0),
                100.0 * sf.unwrap_or(0.0),
                100.0 * SPEED_SPREAD,
                100.0 * FREQUENCY_SPREAD,
                listing(group)
            ));
        }
    }
    let any_speed = answers.iter().any(|a| a.speed_m_s.is_some());
    if any_speed {
        for a in answers.iter().filter(|a| a.speed_m_s.is_none()) {
            let what = a.error.as_deref().unwrap_or("finds no instability");
            warnings.push(format!("{}: {what}, while {}", a.name, listing(&all)));
        }
    }
    let get = |name: &str| answers.iter().find(|a| a.name == name).and_then(|a| a.speed_m_s);
    let sampling_shift = match (get("eigen"), get("sampled")) {
        (Some(e), Some(d)) => Some(d / e - 1.0),
        _ => None,
    };
    let v = json!({
        "asked": asked,
        "methods": answers.iter().map(|a| json!({
            "method": a.name, "speed_m_s": a.speed_m_s, "frequency_hz": a.frequency_hz, "error": a.error,
            "sampled": has_sampled && SAMPLED_METHODS.contains(&a.name),
        })).collect::<Vec<_>>(),
        "speed_spread": worst.0,
        "frequency_spread": worst.1,
        "sampling_shift": sampling_shift,
        "speed_tolerance": SPEED_SPREAD,
        "frequency_tolerance": FREQUENCY_SPREAD,
        "agree": warnings.is_empty(),
    });
    (v, warnings)
}

/// What to change when a fast root of the sampled loop (a spillover mode) grows.
pub fn spillover_remedy(band_limit_hz: Option<f64>) -> String {
    format!(
        "a root this fast is a structural mode the estimator sees but the aero model does not carry (spillover): the added-mass and damping forces the loop feeds back onto it, lagged by the hold, act as negative damping. More points (--points) let the estimator tell it apart; a faster loop shortens the lag; a band limit adds lag there and makes it worse{}",
        band_limit_hz.map_or(String::new(), |b| format!(" (now {b:.0} Hz)"))
    )
}

/// What to change when the loop as sampled is unstable already at `v_lo` (m/s): the faster rate found
/// stable there (`LoopSetup::stable_loop_step_s`), or that none down to the fastest tried is, then why.
pub fn sampling_remedy(faster: Result<f64, f64>, v_lo: f64, band_limit_hz: Option<f64>) -> String {
    let rate = match faster {
        Ok(h) => format!(
            "at control.sample_time_s = {} ({:.0} kHz) the loop as sampled is stable at {v_lo} m/s: try --set control.sample_time_s={}",
            num(h),
            1e-3 / h,
            num(h)
        ),
        Err(h) => format!(
            "no faster loop down to control.sample_time_s = {} makes it stable at {v_lo} m/s",
            num(h)
        ),
    };
    format!("{rate}; {}", spillover_remedy(band_limit_hz))
}

/// The warning when the loop as sampled at `step_s` turns unstable more than SPEED_SPREAD away from the
/// continuous loop (or where the continuous loop is stable): what the sampled loop's roots show, why the
/// continuous methods miss it, and what changes it.
pub fn sampling_warning(
    step_s: f64,
    continuous: Option<&closed_loop::LoopOnset>,
    sampled: Option<&closed_loop::LoopOnset>,
    band_limit_hz: Option<f64>,
) -> Option<String> {
    let s = sampled?;
    let shift = continuous.map(|c| s.velocity_m_s / c.velocity_m_s - 1.0);
    if shift.is_some_and(|x| x.abs() <= SPEED_SPREAD) {
        return None;
    }
    let against = match continuous {
        Some(c) => format!(
            "{:+.1} % from the continuous loop's {:.2} m/s at {:.2} Hz",
            100.0 * shift.unwrap_or(0.0),
            c.velocity_m_s,
            c.frequency_hz
        ),
        None => "where the continuous loop is stable".to_string(),
    };
    let fast = continuous.is_none_or(|c| s.frequency_hz > 3.0 * c.frequency_hz);
    let remedy = if fast {
        spillover_remedy(band_limit_hz)
    } else {
        "the loop is sensitive to the half-step lag of the held forces: a rig at this rate flutters at the sampled answer; sample faster to approach the continuous one".to_string()
    };
    Some(format!(
        "sampling: the loop as the real-time computer runs it (sensors sampled and forces held every {:.3} ms) turns unstable at {:.2} m/s on a {:.2} Hz root, {against}; the frequency and eigen methods leave the sampling out (the held forces lag the sensors by half a step and the sampled acceleration carries the step before's force); {remedy}",
        step_s * 1e3,
        s.velocity_m_s,
        s.frequency_hz
    ))
}

/// What the eigenvalues saw when the loop is unstable already at the start of the range, and what to change:
/// the root, the mode it follows, whether the loop without air is unstable too (then the loop itself is).
pub fn unstable_at_start(
    s: &LoopSetup,
    spec: &LoopSpec,
    lin: &LinearLoop,
    aero: &LoopAero,
    first: &closed_loop::Abscissa,
    v_lo: f64,
    frequency_domain_m_s: Option<f64>,
) -> String {
    let freqs: Vec<f64> = s.truth.modal.modes.iter().map(|m| m.frequency_hz).collect();
    let (mode, f_mode) = freqs
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1 - first.frequency_hz)
                .abs()
                .total_cmp(&(b.1 - first.frequency_hz).abs())
        })
        .map(|(i, f)| (i + 1, *f))
        .unwrap_or((0, f64::NAN));
    let k = 2.0 * std::f64::consts::PI * first.frequency_hz * aero.b_ref_m / v_lo;
    let mut out = format!(
        "the loop is unstable already at {v_lo:.1} m/s, the start of the velocity range: root at {:.2} Hz growing at {:.3e} 1/s, nearest structural mode {mode} ({f_mode:.2} Hz), k = {k:.3} there (the loop's aero fit has full weight up to k = {:.3}, fitted to k = {:.3})",
        first.frequency_hz, first.growth_rate_1_s, s.case_k_max, aero.k_max
    );
    match lin.without_aero(v_lo) {
        Ok(a)
            if a.growth_rate_1_s
                > lin
                    .growth_tolerance_1_s(2.0 * std::f64::consts::PI * a.frequency_hz)
                    .unwrap_or(0.0) =>
        {
            out.push_str(&format!(
                ". Without air (ρ = 0) the loop is unstable too (root at {:.2} Hz growing at {:.3e} 1/s): the loop itself (controller, exciters, spillover through the estimator at points {:?}) is unstable, not the speed range; check the controller ([control] weights), the exciters (exciter_defaults) or the points (--nodes)",
                a.frequency_hz, a.growth_rate_1_s, spec.points
            ));
        }
        Ok(_) => {
            let exact = match frequency_domain_m_s {
                Some(v) if v > 1.01 * v_lo => format!(" (the exact-aero frequency domain is stable there and flutters at {v:.2} m/s)"),
                Some(_) => " (the exact-aero frequency domain flutters at the start too: the flutter may lie below the range; lower the start of flutter.velocity_range_m_s)".to_string(),
                None => String::new(),
            };
            let lags = s.section.aero_lags;
            out.push_str(&format!(
                ". Without air (ρ = 0) the loop is stable, so the instability comes from the loop's minimum-state aero model at this speed{exact}: change its lags (--set loop.aero_lags={}, now {lags}), raise its full-weight range (the largest k of aero.reduced_frequencies, now {:.3}) or carry other aero modes (--modes, now {})",
                if lags > 3 { 3 } else { lags + 1 },
                s.case_k_max,
                spec.aero_modes
            ));
        }
        Err(e) => out.push_str(&format!("; the loop without air could not be checked: {e}")),
    }
    out
}

//! The `[control]` and `[study]` sections: the H∞ force controller's weights and options, and the
//! tracking (Fig. 11) and sensitivity (Fig. 12) studies. Absent sections take the paper's values.

use super::{CaseError, LoadedCase};
use crate::control::design::{ChannelWeights, ControlSpec};
use crate::control::discretise::Method;
use crate::control::hinf::HinfOptions;
use crate::control::weights::WeightSpec;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlSection {
    /// Performance weight on the force error, every channel (Sect. 4.3 default).
    #[serde(default = "WeightSpec::paper_performance")]
    pub w_p: WeightSpec,
    /// Weight on the amplifier voltage.
    #[serde(default = "WeightSpec::paper_control")]
    pub w_u: WeightSpec,
    /// Weight on the force (complementary sensitivity).
    #[serde(default = "WeightSpec::paper_force")]
    pub w_g: WeightSpec,
    /// Per-channel overrides, one `[[control.channels]]` per exciter in order.
    #[serde(default)]
    pub channels: Vec<ChannelEntry>,
    /// Loop rate of the discrete controller.
    #[serde(default = "d_sample")]
    pub sample_time_s: f64,
    #[serde(default = "d_method")]
    pub discretisation: Method,
    /// Tustin prewarping frequency (default: the W_P band centre).
    #[serde(default)]
    pub prewarp_hz: Option<f64>,
    /// The sampled loop's weighted norm must be within this of the continuous one (γ is backed
    /// off until it is).
    #[serde(default = "d_sampled_tol")]
    pub sampled_norm_tol: f64,
    #[serde(default = "d_tol")]
    pub gamma_rel_tol: f64,
    #[serde(default = "d_gmax")]
    pub gamma_max: f64,
    #[serde(default = "d_iter")]
    pub max_iterations: usize,
    #[serde(default = "d_rtol")]
    pub riccati_tol: f64,
    #[serde(default = "d_riter")]
    pub riccati_max_iterations: usize,
    /// Centre W_P's band on the case's reference flutter frequency (`dwt flutter`: the first
    /// method at the first Mach number of `[flutter]`) instead of `w_p.centre_hz`.
    #[serde(default)]
    pub centre_on_flutter: bool,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelEntry {
    #[serde(default)]
    pub w_p: Option<WeightSpec>,
    #[serde(default)]
    pub w_u: Option<WeightSpec>,
    #[serde(default)]
    pub w_g: Option<WeightSpec>,
}

fn d_sample() -> f64 {
    1e-4
}
fn d_sampled_tol() -> f64 {
    0.05
}
fn d_method() -> Method {
    Method::Tustin
}
fn d_tol() -> f64 {
    HinfOptions::default().gamma_rel_tol
}
fn d_gmax() -> f64 {
    HinfOptions::default().gamma_max
}
fn d_iter() -> usize {
    HinfOptions::default().max_iterations
}
fn d_rtol() -> f64 {
    HinfOptions::default().riccati_tol
}
fn d_riter() -> usize {
    HinfOptions::default().riccati_max_iterations
}

impl Default for ControlSection {
    fn default() -> Self {
        toml::from_str("").expect("every field has a default")
    }
}

/// `[study.tracking]`: Fig. 11, a sine reference on one channel, zero on the others, noise in
/// the measured force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingSection {
    /// Channels driven one after the other (1-based); empty = every channel.
    #[serde(default)]
    pub drive_channels: Vec<usize>,
    #[serde(default = "d_freqs")]
    pub frequencies_hz: Vec<f64>,
    #[serde(default = "d_amp")]
    pub amplitude_n: f64,
    /// Measurement noise: Gaussian, standard deviation = level × amplitude, white at the loop rate.
    #[serde(default = "d_noise")]
    pub noise_level: f64,
    #[serde(default = "d_seed")]
    pub seed: u64,
    /// Whole periods are analysed after `settle_s`.
    #[serde(default = "d_settle")]
    pub settle_s: f64,
    #[serde(default = "d_window")]
    pub window_s: f64,
}

/// `[study.sensitivity]`: Fig. 12, each exciter parameter ±perturbation in the plant with the
/// controller held fixed; control index ∫|e| dt (eq 29).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivitySection {
    #[serde(default = "d_pert")]
    pub perturbation: f64,
    /// Reference: a sine on `drive_channel` at `frequency_hz`.
    #[serde(default = "d_one")]
    pub drive_channel: usize,
    #[serde(default = "d_f")]
    pub frequency_hz: f64,
    #[serde(default = "d_amp")]
    pub amplitude_n: f64,
    #[serde(default = "d_dur")]
    pub duration_s: f64,
    #[serde(default)]
    pub noise_level: f64,
    #[serde(default = "d_seed")]
    pub seed: u64,
}

fn d_freqs() -> Vec<f64> {
    vec![5.0, 7.5, 10.0, 15.0, 20.0]
}
fn d_amp() -> f64 {
    10.0
}
fn d_noise() -> f64 {
    0.1
}
fn d_seed() -> u64 {
    1
}
fn d_settle() -> f64 {
    1.0
}
fn d_window() -> f64 {
    2.0
}
fn d_pert() -> f64 {
    0.1
}
fn d_one() -> usize {
    1
}
fn d_f() -> f64 {
    10.0
}
fn d_dur() -> f64 {
    2.0
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySection {
    #[serde(default)]
    pub tracking: Option<TrackingSection>,
    #[serde(default)]
    pub sensitivity: Option<SensitivitySection>,
}

impl Default for TrackingSection {
    fn default() -> Self {
        toml::from_str("").expect("every field has a default")
    }
}

impl Default for SensitivitySection {
    fn default() -> Self {
        toml::from_str("").expect("every field has a default")
    }
}

impl LoadedCase {
    pub fn control_section(&self) -> ControlSection {
        self.case.control.clone().unwrap_or_default()
    }
    pub fn tracking_section(&self) -> TrackingSection {
        self.case
            .study
            .as_ref()
            .and_then(|s| s.tracking.clone())
            .unwrap_or_default()
    }
    pub fn sensitivity_section(&self) -> SensitivitySection {
        self.case
            .study
            .as_ref()
            .and_then(|s| s.sensitivity.clone())
            .unwrap_or_default()
    }
}

/// The synthesis spec of a case.
pub fn spec(lc: &LoadedCase) -> ControlSpec {
    let c = lc.control_section();
    ControlSpec {
        w_p: c.w_p,
        w_u: c.w_u,
        w_g: c.w_g,
        channels: c
            .channels
            .iter()
            .map(|e| ChannelWeights {
                w_p: e.w_p.clone(),
                w_u: e.w_u.clone(),
                w_g: e.w_g.clone(),
            })
            .collect(),
        options: HinfOptions {
            gamma_rel_tol: c.gamma_rel_tol,
            gamma_max: c.gamma_max,
            max_iterations: c.max_iterations,
            riccati_tol: c.riccati_tol,
            riccati_max_iterations: c.riccati_max_iterations,
            ..HinfOptions::default()
        },
        sample_time_s: c.sample_time_s,
        method: c.discretisation,
        prewarp_hz: c.prewarp_hz,
        sampled_norm_tol: c.sampled_norm_tol,
        latency_samples: 0,
    }
}

fn positive(lc: &LoadedCase, key: &str, v: f64) -> Result<(), CaseError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(lc.invalid(key, v, "must be finite and > 0"))
    }
}

/// Checks of the control and study sections that need no other stage's data.
pub fn validate(lc: &LoadedCase) -> Result<(), CaseError> {
    let c = lc.control_section();
    let n_exc = lc.case.exciters.len();
    let spec = spec(lc);
    spec.channel_systems(n_exc.max(c.channels.len())).map_err(|e| match e {
        crate::control::DesignError::Weight { key, value, reason } => {
            lc.invalid(&format!("control.{key}"), value, reason)
        }
        other => lc.invalid("control", "", other.to_string()),
    })?;
    if c.channels.len() > n_exc {
        return Err(lc.invalid(
            "control.channels",
            c.channels.len(),
            format!("more [[control.channels]] entries than exciters ({n_exc})"),
        ));
    }
    positive(lc, "control.sample_time_s", c.sample_time_s)?;
    if let Some(f) = c.prewarp_hz {
        if !(f.is_finite() && f > 0.0 && f < 0.5 / c.sample_time_s) {
            return Err(lc.invalid(
                "control.prewarp_hz",
                f,
                format!(
                    "must be > 0 and below the Nyquist frequency {} Hz",
                    0.5 / c.sample_time_s
                ),
            ));
        }
    }
    if !(c.gamma_rel_tol > 0.0 && c.gamma_rel_tol < 1.0) {
        return Err(lc.invalid("control.gamma_rel_tol", c.gamma_rel_tol, "must be in (0, 1)"));
    }
    positive(lc, "control.gamma_max", c.gamma_max)?;
    positive(lc, "control.sampled_norm_tol", c.sampled_norm_tol)?;
    positive(lc, "control.riccati_tol", c.riccati_tol)?;
    if c.max_iterations == 0 {
        return Err(lc.invalid("control.max_iterations", 0, "must be >= 1"));
    }
    if c.riccati_max_iterations == 0 {
        return Err(lc.invalid("control.riccati_max_iterations", 0, "must be >= 1"));
    }
    let t = lc.tracking_section();
    for (i, ch) in t.drive_channels.iter().enumerate() {
        if n_exc > 0 && (*ch == 0 || *ch > n_exc) {
            return Err(lc.invalid(
                &format!("study.tracking.drive_channels[{}]", i + 1),
                ch,
                format!("must be in 1..={n_exc} (the number of exciters)"),
            ));
        }
    }
    if t.frequencies_hz.is_empty() {
        return Err(lc.invalid("study.tracking.frequencies_hz", "[]", "give at least one frequency"));
    }
    for f in &t.frequencies_hz {
        if !(f.is_finite() && *f > 0.0 && *f < 0.5 / c.sample_time_s) {
            return Err(lc.invalid(
                "study.tracking.frequencies_hz",
                f,
                format!(
                    "must be > 0 and below the Nyquist frequency {} Hz",
                    0.5 / c.sample_time_s
                ),
            ));
        }
    }
    positive(lc, "study.tracking.amplitude_n", t.amplitude_n)?;
    positive(lc, "study.tracking.window_s", t.window_s)?;
    if !(t.noise_level.is_finite() && t.noise_level >= 0.0) {
        return Err(lc.invalid("study.tracking.noise_level", t.noise_level, "must be finite and >= 0"));
    }
    if !(t.settle_s.is_finite() && t.settle_s >= 0.0) {
        return Err(lc.invalid("study.tracking.settle_s", t.settle_s, "must be finite and >= 0"));
    }
    let s = lc.sensitivity_section();
    if !(s.perturbation > 0.0 && s.perturbation < 1.0) {
        return Err(lc.invalid("study.sensitivity.perturbation", s.perturbation, "must be in (0, 1)"));
    }
    if n_exc > 0 && (s.drive_channel == 0 || s.drive_channel > n_exc) {
        return Err(lc.invalid(
            "study.sensitivity.drive_channel",
            s.drive_channel,
            format!("must be in 1..={n_exc} (the number of exciters)"),
        ));
    }
    positive(lc, "study.sensitivity.frequency_hz", s.frequency_hz)?;
    positive(lc, "study.sensitivity.amplitude_n", s.amplitude_n)?;
    positive(lc, "study.sensitivity.duration_s", s.duration_s)?;
    if !(s.noise_level.is_finite() && s.noise_level >= 0.0) {
        return Err(lc.invalid(
            "study.sensitivity.noise_level",
            s.noise_level,
            "must be finite and >= 0",
        ));
    }
    Ok(())
}

//! The sections of a case file, one struct each; unknown keys are rejected everywhere.

pub use super::aero_section::AeroSection;
use crate::exciters::{ExciterParam, ExciterParams};
use crate::structure::modal_model::Component;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub case: CaseInfo,
    pub structure: StructureSection,
    #[serde(default)]
    pub exciter_defaults: ExciterDefaults,
    #[serde(default)]
    pub exciters: Vec<ExciterEntry>,
    #[serde(default)]
    pub rig: RigSection,
    #[serde(default)]
    pub demo: DemoSection,
    /// A finite-element model whose modal analysis gives the modes (instead of
    /// `structure.modal_model`).
    #[serde(default)]
    pub fe: Option<crate::structure::fe::case_section::FeSection>,
    #[serde(default)]
    pub control: Option<super::control::ControlSection>,
    #[serde(default)]
    pub study: Option<super::control::StudySection>,
    #[serde(default)]
    pub aero: Option<AeroSection>,
    #[serde(default)]
    pub flutter: Option<super::flutter_section::FlutterSection>,
    /// Defaults of the DWT loop commands (`dwt loop`, the placement search).
    #[serde(default, rename = "loop")]
    pub dwt_loop: super::loop_section::LoopSection,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseInfo {
    pub name: String,
    #[serde(default)]
    pub description: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StructureSection {
    /// A built-in modal model's name, or a path (relative to the case file) to a
    /// `dwt-modal-model/1` JSON file. Exactly one of this and an `[fe]` section.
    #[serde(default)]
    pub modal_model: Option<String>,
    /// How many of the lowest modes to keep (all when absent).
    #[serde(default)]
    pub n_modes: Option<usize>,
    /// One modal damping ratio for every mode, replacing the file's (absent: keep the file's).
    #[serde(default)]
    pub damping_ratio: Option<f64>,
}

/// Table 1 of the paper unless the case says otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExciterDefaults {
    #[serde(default = "d_mass")]
    pub mass_kg: f64,
    #[serde(default = "d_damping")]
    pub damping_n_s_m: f64,
    #[serde(default = "d_stiffness")]
    pub stiffness_n_m: f64,
    #[serde(default = "d_force_constant")]
    pub force_constant_n_a: f64,
    #[serde(default = "d_resistance")]
    pub resistance_ohm: f64,
    #[serde(default = "d_inductance")]
    pub inductance_h: f64,
    #[serde(default = "d_gain")]
    pub amplifier_gain: f64,
}

fn d_mass() -> f64 {
    ExciterParams::default().mass_kg
}
fn d_damping() -> f64 {
    ExciterParams::default().damping_n_s_m
}
fn d_stiffness() -> f64 {
    ExciterParams::default().stiffness_n_m
}
fn d_force_constant() -> f64 {
    ExciterParams::default().force_constant_n_a
}
fn d_resistance() -> f64 {
    ExciterParams::default().resistance_ohm
}
fn d_inductance() -> f64 {
    ExciterParams::default().inductance_h
}
fn d_gain() -> f64 {
    ExciterParams::default().amplifier_gain
}

impl Default for ExciterDefaults {
    fn default() -> Self {
        let p = ExciterParams::default();
        ExciterDefaults {
            mass_kg: p.mass_kg,
            damping_n_s_m: p.damping_n_s_m,
            stiffness_n_m: p.stiffness_n_m,
            force_constant_n_a: p.force_constant_n_a,
            resistance_ohm: p.resistance_ohm,
            inductance_h: p.inductance_h,
            amplifier_gain: p.amplifier_gain,
        }
    }
}

impl ExciterDefaults {
    pub fn params(&self) -> ExciterParams {
        ExciterParams {
            mass_kg: self.mass_kg,
            damping_n_s_m: self.damping_n_s_m,
            stiffness_n_m: self.stiffness_n_m,
            force_constant_n_a: self.force_constant_n_a,
            resistance_ohm: self.resistance_ohm,
            inductance_h: self.inductance_h,
            amplifier_gain: self.amplifier_gain,
        }
    }
}

/// One exciter (and the sensor at the same point): where it is and what differs from the defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExciterEntry {
    pub node: u32,
    #[serde(default = "d_component")]
    pub component: Component,
    pub mass_kg: Option<f64>,
    pub damping_n_s_m: Option<f64>,
    pub stiffness_n_m: Option<f64>,
    pub force_constant_n_a: Option<f64>,
    pub resistance_ohm: Option<f64>,
    pub inductance_h: Option<f64>,
    pub amplifier_gain: Option<f64>,
}

fn d_component() -> Component {
    Component::Tz
}

impl ExciterEntry {
    pub fn override_for(&self, p: ExciterParam) -> Option<f64> {
        match p {
            ExciterParam::Mass => self.mass_kg,
            ExciterParam::Damping => self.damping_n_s_m,
            ExciterParam::Stiffness => self.stiffness_n_m,
            ExciterParam::ForceConstant => self.force_constant_n_a,
            ExciterParam::Resistance => self.resistance_ohm,
            ExciterParam::Inductance => self.inductance_h,
            ExciterParam::AmplifierGain => self.amplifier_gain,
        }
    }

    /// The defaults with this entry's overrides applied.
    pub fn params(&self, defaults: &ExciterDefaults) -> ExciterParams {
        let mut p = defaults.params();
        for k in ExciterParam::ALL {
            if let Some(v) = self.override_for(k) {
                k.set(&mut p, v);
            }
        }
        p
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigSection {
    /// Internal step of the exact ZOH discretisation (10 kHz by default).
    #[serde(default = "d_internal_step")]
    pub internal_step_s: f64,
}

fn d_internal_step() -> f64 {
    1e-4
}

impl Default for RigSection {
    fn default() -> Self {
        RigSection {
            internal_step_s: d_internal_step(),
        }
    }
}

/// The `dwt demo` run: a linear sine sweep on one amplifier, then the FRF of every exciter force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemoSection {
    #[serde(default = "d_drive")]
    pub drive_exciter: usize,
    #[serde(default = "d_amp")]
    pub amplitude_v: f64,
    #[serde(default = "d_f0")]
    pub sweep_start_hz: f64,
    #[serde(default = "d_f1")]
    pub sweep_end_hz: f64,
    #[serde(default = "d_dur")]
    pub sweep_duration_s: f64,
    /// Quiet time after the sweep so the response decays before the FFT.
    #[serde(default = "d_tail")]
    pub tail_s: f64,
    /// Communication step of the demo run (a whole multiple of the internal step).
    #[serde(default = "d_comm")]
    pub communication_step_s: f64,
}

fn d_drive() -> usize {
    1
}
fn d_amp() -> f64 {
    1.0
}
fn d_f0() -> f64 {
    5.0
}
fn d_f1() -> f64 {
    100.0
}
fn d_dur() -> f64 {
    4.0
}
fn d_tail() -> f64 {
    12.0
}
fn d_comm() -> f64 {
    1e-4
}

impl Default for DemoSection {
    fn default() -> Self {
        DemoSection {
            drive_exciter: d_drive(),
            amplitude_v: d_amp(),
            sweep_start_hz: d_f0(),
            sweep_end_hz: d_f1(),
            sweep_duration_s: d_dur(),
            tail_s: d_tail(),
            communication_step_s: d_comm(),
        }
    }
}

//! The `[aero]` section of a case: lifting surfaces, flow conditions, method and RFA settings.

use crate::aero::dlm::DlmKernel;
use crate::aero::rfa::RfaSettings;
use crate::aero::{Surface, Symmetry};
use serde::{Deserialize, Serialize};

/// Which aerodynamic theory makes the generalised forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AeroMethod {
    /// Doublet-lattice method (steady part by the vortex lattice).
    #[default]
    Dlm,
    /// Theodorsen two-dimensional aerodynamics on each spanwise strip of boxes.
    Strip,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroSection {
    #[serde(default)]
    pub method: AeroMethod,
    /// DLM kernel approximation: "quartic" (Rodden 1998, default) or "parabolic" (Rodden 1971).
    #[serde(default)]
    pub kernel: DlmKernel,
    /// "none", "symmetric" (half-span model, mirror image about y = 0, e.g. a wall-mounted
    /// model) or "antisymmetric".
    #[serde(default)]
    pub symmetry: Symmetry,
    /// Reference chord c_ref; k = ω b / V with b = c_ref / 2.
    pub reference_chord_m: f64,
    /// Mach numbers (each < 1).
    pub mach: Vec<f64>,
    /// Reduced frequencies k = ω b / V, increasing, >= 0 (include 0 for the RFA's A0 = Q(0)).
    pub reduced_frequencies: Vec<f64>,
    /// How many of the structure's modes the aero model uses (all when absent).
    #[serde(default)]
    pub n_modes: Option<usize>,
    /// Flight speed (m/s) at which `dwt aero` reports the k list in Hz (optional).
    #[serde(default)]
    pub speed_m_s: Option<f64>,
    #[serde(rename = "surfaces")]
    pub surfaces: Vec<Surface>,
    #[serde(default)]
    pub rfa: RfaSettings,
}

impl AeroSection {
    /// Reference semi-chord b (m).
    pub fn b_ref_m(&self) -> f64 {
        0.5 * self.reference_chord_m
    }

    /// Every check that needs no modal model; errors name the `aero.` key.
    pub fn validate(&self) -> Result<(), crate::aero::AeroError> {
        use crate::aero::error::invalid;
        if !(self.reference_chord_m.is_finite() && self.reference_chord_m > 0.0) {
            return Err(invalid(
                "reference_chord_m",
                self.reference_chord_m,
                "must be finite and > 0",
            ));
        }
        crate::aero::gaf::check_lists(&self.mach, &self.reduced_frequencies)?;
        if self.method == AeroMethod::Strip {
            crate::aero::strip::check_mach(&self.mach)?;
        }
        if let Some(n) = self.n_modes {
            if n == 0 {
                return Err(invalid("n_modes", n, "must be >= 1"));
            }
        }
        if let Some(v) = self.speed_m_s {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid("speed_m_s", v, "must be finite and > 0"));
            }
        }
        // builds the mesh: checks every surface and box
        crate::aero::AeroMesh::new(&self.surfaces, self.symmetry)?;
        self.rfa.validate()
    }
}

impl super::LoadedCase {
    /// The case's `[aero]` section (an error naming the section when it has none).
    pub fn aero_section(&self) -> Result<&AeroSection, super::CaseError> {
        self.case.aero.as_ref().ok_or_else(|| {
            self.invalid(
                "aero",
                "(none)",
                "this case has no [aero] section (lifting surfaces, mach, reduced_frequencies)",
            )
        })
    }
}

/// An aero error as a case error at the `aero.` key it names.
pub fn case_error(lc: &super::LoadedCase, e: crate::aero::AeroError) -> super::CaseError {
    match e {
        crate::aero::AeroError::Invalid { field, value, reason } => lc.invalid(&format!("aero.{field}"), value, reason),
        crate::aero::AeroError::NoConvergence {
            ref what, iterations, ..
        } if what.contains("RFA") => {
            // the effective value (the key may be absent: then it is the default), and values to try
            let n_lags = lc.case.aero.as_ref().map(|a| a.rfa.n_lags).unwrap_or(0);
            let fewer = if n_lags > 1 {
                format!(", or try aero.rfa.n_lags = {}", n_lags - 1)
            } else {
                String::new()
            };
            lc.invalid(
                "aero.rfa.max_iterations",
                iterations,
                format!(
                    "{e}; try aero.rfa.max_iterations = {} or a looser aero.rfa.tolerance{fewer}",
                    4 * iterations
                ),
            )
        }
        other => lc.invalid("aero", "[aero]", other.to_string()),
    }
}

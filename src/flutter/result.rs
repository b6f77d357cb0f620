//! What a flutter solution gives (plain serde data): per-branch V-g / V-f tables, the damping
//! crossings refined by root finding, the flutter onset, divergence and warnings.

use super::atmosphere::Atmosphere;
use serde::{Deserialize, Serialize};

pub const FLUTTER_FORMAT: &str = "dwt-flutter/1";

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// NASTRAN's p-k method (Rodden: aerodynamic stiffness Re Q, damping Im Q / k).
    Pk,
    /// The k method (V-g method): artificial structural damping for harmonic motion.
    K,
    /// Eigenvalues of the structure + minimum-state aero lag states (docs/physics.md).
    StateSpace,
}

impl Method {
    pub fn name(&self) -> &'static str {
        match self {
            Method::Pk => "pk",
            Method::K => "k",
            Method::StateSpace => "state_space",
        }
    }
}

/// One root of one branch at one velocity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VgPoint {
    pub velocity_m_s: f64,
    pub frequency_hz: f64,
    /// k = ω b / V.
    pub reduced_frequency: f64,
    /// g = 2 σ/ω (p-k, state space) or the k method's required structural damping; null for a
    /// real (non-oscillatory) root.
    pub damping_g: Option<f64>,
    /// Re s (1/s): > 0 is unstable. For the k method, −g ω / 2.
    pub real_part_1_s: f64,
    pub density_kg_m3: f64,
    /// false when the iteration did not converge (the point is still the last iterate).
    pub converged: bool,
    /// false when k lies outside the tabulated reduced frequencies (extrapolated Q).
    pub k_in_list: bool,
}

/// A root followed over the sweep, starting from in-vacuo mode `mode` (1-based).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    pub mode: usize,
    pub vacuum_frequency_hz: f64,
    pub points: Vec<VgPoint>,
    /// The air does not touch this branch (see `aero_free`): its damping is the structure's.
    #[serde(default)]
    pub aero_free: bool,
}

/// A branch whose mode has no aerodynamic coupling (Q row and column nil, e.g. an in-plane mode
/// of a flat plate): its damping is the structure's own, and any sign change of it is round-off,
/// never an onset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AeroFreeBranch {
    /// 1-based in-vacuo mode.
    pub mode: usize,
    pub vacuum_frequency_hz: f64,
    /// Largest |Q̃| of the mode's row and column over the k list, relative to the largest |Q̃|.
    pub q_relative: f64,
    /// g of the structure alone, −c̃_jj/ω_j.
    pub damping_g_structure: f64,
    /// Largest |g − damping_g_structure| along the branch (round-off).
    pub damping_g_spread: f64,
    /// true: "neutral, aero-free" (no structural damping either).
    pub neutral: bool,
    /// Sign changes of its damping that were dropped from `crossings`.
    pub ignored_crossings: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrossingKind {
    /// An oscillatory root crosses Re s = 0.
    Flutter,
    /// A real root crosses s = 0.
    Divergence,
}

/// A branch's damping crossing zero, refined by root finding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Crossing {
    pub mode: usize,
    pub kind: CrossingKind,
    /// true: stable → unstable as V grows; false: the root becomes stable again (end of a hump).
    pub becomes_unstable: bool,
    pub velocity_m_s: f64,
    pub frequency_hz: f64,
    pub reduced_frequency: f64,
    pub density_kg_m3: f64,
    /// The altitude of an ISA matched point (m).
    pub altitude_m: Option<f64>,
    /// Share of each in-vacuo mode (1..n) in the flutter eigenvector.
    pub participation: Vec<f64>,
    /// The other branch closest in frequency at the crossing (the coalescence partner).
    pub nearest_branch_mode: Option<usize>,
    pub k_in_list: bool,
}

/// Static divergence from K x = q∞ Q(0) x (no tracking involved).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Divergence {
    pub dynamic_pressure_pa: f64,
    /// In the sweep's atmosphere; None when it lies beyond the atmosphere's reach.
    pub velocity_m_s: Option<f64>,
    pub participation: Vec<f64>,
}

/// One method at one Mach number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodResult {
    pub method: Method,
    pub mach: f64,
    pub atmosphere: Atmosphere,
    pub velocity_range_m_s: [f64; 2],
    pub branches: Vec<Branch>,
    pub crossings: Vec<Crossing>,
    /// The lowest stable → unstable flutter crossing, if any in the range.
    pub flutter: Option<Crossing>,
    pub divergence: Option<Divergence>,
    /// Branches already unstable at the first velocity (1-based modes), aero-free ones excepted.
    pub unstable_at_start: Vec<usize>,
    /// Branches the air does not touch, kept out of `flutter`, `crossings` and `unstable_at_start`.
    #[serde(default)]
    pub aero_free: Vec<AeroFreeBranch>,
    pub warnings: Vec<String>,
    pub solve_time_s: f64,
}

impl MethodResult {
    /// "flutter at 263.4 m/s, 11.2 Hz" or "no flutter in [100, 400] m/s".
    pub fn summary(&self) -> String {
        let [a, b] = self.velocity_range_m_s;
        match &self.flutter {
            Some(f) => format!(
                "{} M {}: flutter at {:.2} m/s, {:.3} Hz (k {:.4}), branch of mode {}",
                self.method.name(),
                self.mach,
                f.velocity_m_s,
                f.frequency_hz,
                f.reduced_frequency,
                f.mode
            ),
            None => format!("{} M {}: no flutter in [{a}, {b}] m/s", self.method.name(), self.mach),
        }
    }
}

/// Lowest stable → unstable flutter crossing.
pub fn first_flutter(crossings: &[Crossing]) -> Option<Crossing> {
    crossings
        .iter()
        .filter(|c| c.becomes_unstable && c.kind == CrossingKind::Flutter)
        .min_by(|a, b| a.velocity_m_s.total_cmp(&b.velocity_m_s))
        .cloned()
}

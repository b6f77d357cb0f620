//! What real exciters do to the loop, said where it matters: their moving mass against the structure's
//! modal masses (M̃ = M̄ + Φ_mᵀ m Φ_m, paper eqs 13-14: where the rods' mass dominates a mode, the rig's mode
//! is the exciters', not the wing's), and whether the H∞ force loop meets its spec (‖·‖∞ ≤ 1, eq 18).

use crate::control::ControllerDesign;
use crate::rig::RigDesign;
use serde::{Deserialize, Serialize};

/// Σ m φ² over the exciters at or above this fraction of a mode's modal mass: the exciters dominate it.
pub const DOMINANT_RATIO: f64 = 1.0;

/// One mode's modal mass and the exciters' moving mass it sees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeLoad {
    /// 1-based.
    pub mode: usize,
    pub frequency_hz: f64,
    pub modal_mass_kg: f64,
    /// Σ_p m_p φ_p² of the exciters' rods (the diagonal of Φ_mᵀ m Φ_m).
    pub exciter_mass_kg: f64,
    pub ratio: f64,
}

/// The exciters' moving mass against each mode's modal mass.
pub fn mass_loading(rig: &RigDesign) -> Vec<ModeLoad> {
    let phi = rig.point_mode_shapes();
    rig.modal
        .modes
        .iter()
        .take(rig.n_modes())
        .enumerate()
        .map(|(r, mode)| {
            let exciter_mass_kg: f64 = rig
                .exciters
                .iter()
                .enumerate()
                .map(|(i, e)| e.params.mass_kg * phi[(i, r)].powi(2))
                .sum();
            ModeLoad {
                mode: r + 1,
                frequency_hz: mode.frequency_hz,
                modal_mass_kg: mode.modal_mass_kg,
                exciter_mass_kg,
                ratio: exciter_mass_kg / mode.modal_mass_kg,
            }
        })
        .collect()
}

/// One line naming the modes the exciters' moving mass dominates, if any.
pub fn mass_warning(loads: &[ModeLoad]) -> Option<String> {
    let all: Vec<&ModeLoad> = loads.iter().filter(|l| l.ratio >= DOMINANT_RATIO).collect();
    // the heaviest three by name, the count of the rest
    let mut top = all.clone();
    top.sort_by(|a, b| b.ratio.total_cmp(&a.ratio));
    let mut heavy: Vec<String> = top
        .iter()
        .take(3)
        .map(|l| {
            format!(
                "mode {} ({:.2} Hz): {:.3} kg against {:.3} kg",
                l.mode, l.frequency_hz, l.exciter_mass_kg, l.modal_mass_kg
            )
        })
        .collect();
    if all.len() > 3 {
        heavy.push(format!("and {} more modes", all.len() - 3));
    }
    (!heavy.is_empty()).then(|| {
        format!(
            "the exciters' moving mass (Σ m φ² at the points) is at least the modal mass of {} mode(s): {}: the rig's modes there are the exciters', the force loop must cancel them (lighter exciters: exciter_defaults.mass_kg, or other points)",
            all.len(),
            heavy.join("; ")
        )
    })
}

/// Whether the H∞ force loop meets its spec, as a warning when it does not.
pub fn spec_warning(d: &ControllerDesign) -> Option<String> {
    (d.hinf_norm > 1.0).then(|| {
        format!(
            "the H∞ force loop does not meet its spec: ‖[W_P S; W_U KS; W_G T]‖∞ = {:.3} > 1 (γ = {:.3}), so the exciters do not track the force references to the [control] weights and controlled flutter speeds carry that tracking error (relax control.w_p, or lighter exciters)",
            d.hinf_norm, d.gamma
        )
    })
}

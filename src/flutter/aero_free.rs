//! Branches the air does not touch (issue 14, "onsets that are real"). An in-plane mode of a flat
//! plate has no normal motion, so its row and column of Q(ik) are nil; with no structural
//! damping its root sits on the imaginary axis and its computed damping is round-off (±1e-26)
//! whose sign flips at random. Such a branch is listed as "neutral, aero-free" and its sign
//! changes are kept out of the flutter onset, in every method.
//!
//! A mode j (in-vacuo, mass-normalised shapes Φ) is aero-free when, at every tabulated k,
//! max_l max(|Q̃_jl|, |Q̃_lj|) ≤ Q_NIL · max |Q̃| with Q̃ = Φᵀ Q Φ, and the structural damping
//! Φᵀ C Φ does not couple it to another mode (off-diagonal ≤ Q_NIL · max |Φᵀ C Φ|). Its root is
//! then the structure's own, s = −c̃_jj/2 ± i ω_j (to first order), with g = −c̃_jj/ω_j; a branch
//! whose damping stays within round-off (G_ROUNDOFF, and the O(g³) of the damped frequency) of that at every point is confirmed aero-free, and
//! neutral when that g is itself zero to round-off.

use super::result::{AeroFreeBranch, Branch, Crossing};
use super::structure::Structure;
use crate::aero::C64;
use nalgebra::DMatrix;

/// A Q row and column below this share of the largest Q element is nil (DLM round-off on a mode
/// with no normal motion is about 1e-16 of it; real weak coupling is far above 1e-9).
pub const Q_NIL: f64 = 1e-9;
/// Damping g within this of the structure's own counts as the structure's own (round-off).
pub const G_ROUNDOFF: f64 = 1e-9;
/// A crossing whose eigenvector has this share in aero-free modes is one of theirs.
const SHARE: f64 = 1.0 - 1e-6;

/// An in-vacuo mode (0-based) whose Q row and column are nil, with that row's and column's
/// largest element relative to the largest Q element, and the structure's own damping g.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroFreeMode {
    pub mode: usize,
    pub q_relative: f64,
    pub damping_g_structure: f64,
}

/// The aero-free in-vacuo modes of `st` under the tabulated Q matrices `q` (one Mach number).
pub fn aero_free_modes(st: &Structure, q: &[DMatrix<C64>]) -> Vec<AeroFreeMode> {
    let n = st.n();
    let phi = st.vacuum_shapes.map(C64::from);
    let qt: Vec<DMatrix<C64>> = q.iter().map(|qk| phi.transpose() * qk * &phi).collect();
    let q_max = qt.iter().flat_map(|m| m.iter().map(|z| z.norm())).fold(0.0, f64::max);
    if q_max == 0.0 {
        // no air at all: nothing to single out, every branch is the structure's
        return Vec::new();
    }
    let ct = st.vacuum_shapes.transpose() * &st.c * &st.vacuum_shapes;
    let c_max = ct.amax();
    (0..n)
        .filter_map(|j| {
            let rel = qt
                .iter()
                .flat_map(|m| (0..n).map(move |l| m[(j, l)].norm().max(m[(l, j)].norm())))
                .fold(0.0, f64::max)
                / q_max;
            let c_coupled = (0..n)
                .filter(|&l| l != j)
                .any(|l| ct[(j, l)].abs().max(ct[(l, j)].abs()) > Q_NIL * c_max);
            let w = st.vacuum_omega[j];
            (rel <= Q_NIL && !c_coupled && w > 0.0).then(|| AeroFreeMode {
                mode: j,
                q_relative: rel,
                damping_g_structure: -ct[(j, j)] / w,
            })
        })
        .collect()
}

/// Mark the aero-free branches of one method's result, drop their crossings, and say which.
/// Returns the entries for `MethodResult::aero_free`; `crossings` loses every crossing whose
/// eigenvector lies in the aero-free modes; `unstable_at_start` loses their branches.
pub fn classify(
    free: &[AeroFreeMode],
    branches: &mut [Branch],
    crossings: &mut Vec<Crossing>,
    unstable_at_start: &mut Vec<usize>,
) -> Vec<AeroFreeBranch> {
    let mut out = Vec::new();
    let mut confirmed: Vec<usize> = Vec::new();
    for m in free {
        let Some(b) = branches.get_mut(m.mode) else {
            continue;
        };
        let g_s = m.damping_g_structure;
        let spread = b
            .points
            .iter()
            .filter_map(|p| p.damping_g)
            .map(|g| (g - g_s).abs())
            .fold(0.0, f64::max);
        // p-k and the state space see g = −c̃/ω_d with ω_d = ω √(1 − ζ²), the k method −c̃/ω:
        // they differ by about g²/8 of g
        if spread > G_ROUNDOFF + g_s.abs() * (0.25 * g_s * g_s + 1e-6) {
            // tracking put another root on this branch somewhere: leave it as it is
            continue;
        }
        b.aero_free = true;
        confirmed.push(m.mode);
        out.push(AeroFreeBranch {
            mode: m.mode + 1,
            vacuum_frequency_hz: b.vacuum_frequency_hz,
            q_relative: m.q_relative,
            damping_g_structure: g_s,
            damping_g_spread: spread,
            neutral: g_s.abs() <= G_ROUNDOFF,
            ignored_crossings: 0,
        });
    }
    crossings.retain(|c| {
        let share: f64 = confirmed.iter().filter_map(|&j| c.participation.get(j)).sum();
        let theirs = share >= SHARE;
        if theirs {
            if let Some(e) = out.iter_mut().find(|e| e.mode == c.mode) {
                e.ignored_crossings += 1;
            } else if let Some(e) = out.first_mut() {
                e.ignored_crossings += 1;
            }
        }
        !theirs
    });
    unstable_at_start.retain(|m| !confirmed.contains(&(m - 1)));
    out
}

/// "mode 7 (206.33 Hz)" for messages.
pub fn describe(e: &AeroFreeBranch) -> String {
    let what = if e.neutral {
        "neutral, aero-free".to_string()
    } else {
        format!(
            "aero-free, damped by the structure alone (g = {:.3e})",
            e.damping_g_structure
        )
    };
    format!(
        "branch of mode {} ({:.2} Hz): {what} (its Q row and column are {:.1e} of the largest Q element){}",
        e.mode,
        e.vacuum_frequency_hz,
        e.q_relative,
        if e.ignored_crossings > 0 {
            format!(
                "; {} round-off sign change(s) of its damping are not onsets",
                e.ignored_crossings
            )
        } else {
            String::new()
        }
    )
}

//! Spillover-aware placement: the points that make the DWT's flutter speed closest to the truth's.
//!
//! EfI sees only the m modes the loop's aerodynamic model carries. The DWT's error comes from the modes above
//! m leaking through the estimator (T = Φ̂_j⁺Φ_j has columns beyond m) and the force mapping
//! (P = Φ_jᵀ(Φ̂_jᵀ)⁺ has rows beyond m), and from shape errors amplified by cond(Φ̂_j). This search scores a
//! point set by the DWT's flutter speed error with ideal actuation, |V_dwt/V_ref − 1|, averaged over the
//! nominal shapes and seeded mode-shape errors, and improves the set by single-point exchanges from the EfI
//! set, keeping cond(Φ̂_j) under a cap (minimising the nominal error alone picks ill-conditioned sets that
//! noise ruins). Each V_dwt is the neutral point continued from the reference (dwt_flutter::point, about
//! 0.1 ms, equal to a full p-k sweep to 1e-4 % on the paper plate); a first-order estimate at the reference
//! root was tried first and got even the sign wrong for 2-3 points, so the search solves each loop.

use super::candidates::Candidates;
use super::error::{invalid, PlacementError};
use super::selection::{build, Placement, PlacementMethod};
use crate::dwt_flutter::{FlutterPoint, NeutralPointSolver};
use crate::equivalence::{noise::perturbed_shapes_at, Equivalence};
use serde::{Deserialize, Serialize};

/// The truth's flutter and how to solve a loop's: what the search scores against.
pub struct FlutterTarget<'a> {
    pub solver: NeutralPointSolver<'a>,
    /// The truth's (refined) flutter point.
    pub reference: FlutterPoint,
    /// Truth modes n.
    pub n_modes: usize,
}

impl FlutterTarget<'_> {
    /// V_dwt/V_ref − 1 of a loop with ideal actuation; None when no neutral point is found.
    pub fn relative_error(&self, eq: &Equivalence, delay_s: f64) -> Option<f64> {
        self.solver
            .dwt_point(self.reference, eq, delay_s)
            .map(|p| p.velocity_m_s / self.reference.velocity_m_s - 1.0)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpilloverSettings {
    /// Relative mode-shape error ε the set must stand (0.1 = 10 %).
    pub noise_relative: f64,
    /// Seeded draws of the shape error averaged per score.
    pub seeds: usize,
    /// Largest cond(Φ̂_j) a set may have.
    pub max_condition: f64,
    /// Exchange passes over all points at most.
    pub max_passes: usize,
}

impl Default for SpilloverSettings {
    fn default() -> Self {
        SpilloverSettings {
            noise_relative: 0.10,
            seeds: 24,
            max_condition: 10.0,
            max_passes: 8,
        }
    }
}

/// Relative error a draw counts as when its loop has no neutral point near the reference (and the cap of any).
const FAILED: f64 = 1.0;

/// Score of one set: mean |δV/V| over the nominal shapes and `seeds` perturbed ones. None if inadmissible.
fn score(
    c: &Candidates,
    rows: &[usize],
    m: usize,
    target: &FlutterTarget,
    s: &SpilloverSettings,
) -> Option<(f64, f64)> {
    let phi_j = c.phi.select_rows(rows).columns(0, target.n_modes).into_owned();
    let hat = phi_j.columns(0, m).into_owned();
    let eq = Equivalence::new(&phi_j, &hat).ok()?;
    if eq.cond_phi_hat > s.max_condition {
        return None;
    }
    let nominal = target.relative_error(&eq, 0.0)?;
    let node_ids: Vec<u32> = rows.iter().map(|&r| c.node_ids[r]).collect();
    let mut total = nominal.abs().min(FAILED);
    for seed in 0..s.seeds as u64 {
        // a noisy loop without a neutral point near the reference counts as the worst error
        let e = Equivalence::new(&phi_j, &perturbed_shapes_at(&hat, &node_ids, s.noise_relative, seed))
            .ok()
            .and_then(|e| target.relative_error(&e, 0.0));
        total += e.map_or(FAILED, |v| v.abs().min(FAILED));
    }
    Some((total / (s.seeds + 1) as f64, nominal))
}

/// What the search found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpilloverResult {
    pub placement: Placement,
    /// Mean |V_dwt/V_ref − 1| (nominal and noisy draws) of the start set and of the result.
    pub start_score: f64,
    pub score: f64,
    /// Nominal V_dwt/V_ref − 1 of the result (ideal actuation, no delay).
    pub nominal_error: f64,
    pub passes: usize,
}

/// Improve `start` (e.g. the EfI set) by single-point exchanges over every candidate, best exchange first,
/// until a pass finds none. The candidates' Φ must carry at least the truth's n modes.
pub fn spillover_placement(
    c: &Candidates,
    start: &Placement,
    target: &FlutterTarget,
    s: &SpilloverSettings,
) -> Result<SpilloverResult, PlacementError> {
    let m = start.target_modes;
    if c.phi.ncols() < target.n_modes {
        return Err(invalid(
            "placement truth modes",
            target.n_modes,
            format!("the candidates carry only {} modes", c.phi.ncols()),
        ));
    }
    let mut rows: Vec<usize> = start
        .node_ids()
        .iter()
        .map(|&id| c.index_of(id).ok_or_else(|| invalid("points", id, "not a candidate")))
        .collect::<Result<_, _>>()?;
    let inadmissible = || {
        invalid(
            "placement.max_condition",
            s.max_condition,
            "the start set is over the condition cap, its estimator fails or its loop has no neutral point near the reference: raise the cap or change the start",
        )
    };
    let (start_score, _) = score(c, &rows, m, target, s).ok_or_else(inadmissible)?;
    let mut best = start_score;
    let mut passes = 0;
    while passes < s.max_passes {
        passes += 1;
        let mut improved = false;
        for slot in 0..rows.len() {
            let mut best_here: Option<(usize, f64)> = None;
            for cand in 0..c.len() {
                if rows.contains(&cand) {
                    continue;
                }
                let mut trial = rows.clone();
                trial[slot] = cand;
                if let Some((v, _)) = score(c, &trial, m, target, s) {
                    if v < best_here.map_or(best * (1.0 - 1e-9), |b| b.1) {
                        best_here = Some((cand, v));
                    }
                }
            }
            if let Some((cand, v)) = best_here {
                rows[slot] = cand;
                best = v;
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
    let (final_score, nominal) = score(c, &rows, m, target, s).ok_or_else(inadmissible)?;
    let phi = c.phi.columns(0, m).into_owned();
    let placement = build(c, &phi, &rows, PlacementMethod::Spillover, m)?;
    Ok(SpilloverResult {
        placement,
        start_score,
        score: final_score,
        nominal_error: nominal,
        passes,
    })
}

//! Spillover-aware placement: the points that make the DWT's flutter speed closest to the truth's, on the
//! truth's flutter branch.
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
//!
//! The speed alone can be met by a coincidence of branches: the continuation can end on another mechanism
//! whose speed happens to lie near the reference's (3 points on the paper plate: +0.03 % at 7.63 Hz against
//! the reference's 8.75 Hz, and +7.3 % against a 6-mode truth). A set whose nominal loop flutters more than
//! `BRANCH_FREQUENCY_TOLERANCE` from the reference's flutter frequency is therefore not admitted, and the
//! search counts how many sets it turned away for that.

use super::candidates::Candidates;
use super::error::{invalid, PlacementError};
use super::selection::{build, Placement, PlacementMethod};
use crate::dwt_flutter::{FlutterPoint, NeutralPointSolver};
use crate::equivalence::{noise::perturbed_shapes_at, Equivalence};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Largest |f_dwt/f_ref − 1| of an admitted set's nominal loop: beyond it the loop flutters on another branch.
pub const BRANCH_FREQUENCY_TOLERANCE: f64 = 0.02;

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
        self.relative_errors(eq, delay_s).map(|e| e.0)
    }

    /// (V_dwt/V_ref − 1, f_dwt/f_ref − 1) of a loop with ideal actuation; None without a neutral point.
    pub fn relative_errors(&self, eq: &Equivalence, delay_s: f64) -> Option<(f64, f64)> {
        self.solver.dwt_point(self.reference, eq, delay_s).map(|p| {
            (
                p.velocity_m_s / self.reference.velocity_m_s - 1.0,
                p.omega_rad_s / self.reference.omega_rad_s - 1.0,
            )
        })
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

/// A scored set: mean |δV/V| over the nominal shapes and the seeded draws, and the nominal loop's errors.
#[derive(Debug, Clone, Copy)]
struct Score {
    mean: f64,
    speed: f64,
    frequency: f64,
}

/// Why a set is not admitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rejected {
    /// Over the condition cap, no estimator, or no neutral point near the reference.
    Inadmissible,
    /// The nominal loop flutters more than BRANCH_FREQUENCY_TOLERANCE from the reference's frequency.
    OtherBranch,
}

/// Score of one set: mean |δV/V| over the nominal shapes and `seeds` perturbed ones.
fn score(
    c: &Candidates,
    rows: &[usize],
    m: usize,
    target: &FlutterTarget,
    s: &SpilloverSettings,
) -> Result<Score, Rejected> {
    let phi_j = c.phi.select_rows(rows).columns(0, target.n_modes).into_owned();
    let hat = phi_j.columns(0, m).into_owned();
    let eq = Equivalence::new(&phi_j, &hat).map_err(|_| Rejected::Inadmissible)?;
    if eq.cond_phi_hat > s.max_condition {
        return Err(Rejected::Inadmissible);
    }
    let (speed, frequency) = target.relative_errors(&eq, 0.0).ok_or(Rejected::Inadmissible)?;
    if frequency.abs() > BRANCH_FREQUENCY_TOLERANCE {
        return Err(Rejected::OtherBranch);
    }
    let node_ids: Vec<u32> = rows.iter().map(|&r| c.node_ids[r]).collect();
    let mut total = speed.abs().min(FAILED);
    for seed in 0..s.seeds as u64 {
        // a noisy loop without a neutral point near the reference counts as the worst error
        let e = Equivalence::new(&phi_j, &perturbed_shapes_at(&hat, &node_ids, s.noise_relative, seed))
            .ok()
            .and_then(|e| target.relative_error(&e, 0.0));
        total += e.map_or(FAILED, |v| v.abs().min(FAILED));
    }
    Ok(Score {
        mean: total / (s.seeds + 1) as f64,
        speed,
        frequency,
    })
}

/// What the search found, and what it turned away (errors in percent).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpilloverSummary {
    /// Mean 100 |V_dwt/V_ref − 1| (nominal and noisy draws) of the start set (None: not admitted) and the result.
    pub start_score_percent: Option<f64>,
    pub score_percent: f64,
    /// The result's nominal loop (ideal actuation, no delay): 100 (V_dwt/V_ref − 1) and 100 (f_dwt/f_ref − 1).
    pub speed_error_percent: f64,
    pub frequency_error_percent: f64,
    pub reference_frequency_hz: f64,
    pub flutter_frequency_hz: f64,
    /// The admission bound on 100 |f_dwt/f_ref − 1|.
    pub frequency_tolerance_percent: f64,
    /// Sets scored (every trial of every pass, the start included), those not admitted because their loop
    /// flutters on another branch, and those over the condition cap or without a neutral point.
    pub sets_scored: usize,
    pub rejected_other_branch: usize,
    pub rejected_inadmissible: usize,
    pub passes: usize,
}

/// What the search found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpilloverResult {
    /// The chosen points, with the summary in `placement.search`.
    pub placement: Placement,
    pub summary: SpilloverSummary,
}

/// Counts of the sets scored and turned away.
#[derive(Default)]
struct Tally {
    scored: usize,
    other_branch: usize,
    inadmissible: usize,
}

impl Tally {
    fn add(&mut self, r: &Result<Score, Rejected>) {
        self.scored += 1;
        match r {
            Err(Rejected::OtherBranch) => self.other_branch += 1,
            Err(Rejected::Inadmissible) => self.inadmissible += 1,
            Ok(_) => {}
        }
    }
}

/// Improve `start` (e.g. the EfI set) by single-point exchanges over every candidate, best exchange first,
/// until a pass finds none. A start that is not admitted (its loop flutters on another branch, say) is
/// left by the first admitted exchange. The candidates' Φ must carry at least the truth's n modes. The
/// candidates of one slot are scored in parallel; the choice is the serial one (first best in order).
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
    let mut tally = Tally::default();
    let first = score(c, &rows, m, target, s);
    tally.add(&first);
    let start_score = first.as_ref().ok().map(|x| x.mean);
    let mut best = first.ok();
    let mut passes = 0;
    while passes < s.max_passes {
        passes += 1;
        let mut improved = false;
        for slot in 0..rows.len() {
            let trials: Vec<(usize, Result<Score, Rejected>)> = (0..c.len())
                .into_par_iter()
                .filter(|cand| !rows.contains(cand))
                .map(|cand| {
                    let mut trial = rows.clone();
                    trial[slot] = cand;
                    (cand, score(c, &trial, m, target, s))
                })
                .collect();
            let mut best_here: Option<(usize, Score)> = None;
            for (cand, r) in &trials {
                tally.add(r);
                if let Ok(v) = r {
                    let bar = best_here.map_or(best.map_or(f64::INFINITY, |b| b.mean * (1.0 - 1e-9)), |b| b.1.mean);
                    if v.mean < bar {
                        best_here = Some((*cand, *v));
                    }
                }
            }
            if let Some((cand, v)) = best_here {
                rows[slot] = cand;
                best = Some(v);
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
    let Some(best) = best else {
        return Err(invalid(
            "placement.max_condition",
            s.max_condition,
            format!(
                "no set of {} points reached by exchanges from {:?} is admitted ({} sets scored: {} flutter on another branch, more than {} % from the reference's {:.3} Hz; {} are over the condition cap or have no neutral point near the reference): raise the cap or change the start",
                rows.len(),
                start.node_ids(),
                tally.scored,
                tally.other_branch,
                100.0 * BRANCH_FREQUENCY_TOLERANCE,
                target.reference.frequency_hz(),
                tally.inadmissible
            ),
        ));
    };
    let phi = c.phi.columns(0, m).into_owned();
    let mut placement = build(c, &phi, &rows, PlacementMethod::Spillover, m)?;
    let f_ref = target.reference.frequency_hz();
    let summary = SpilloverSummary {
        start_score_percent: start_score.map(|v| 100.0 * v),
        score_percent: 100.0 * best.mean,
        speed_error_percent: 100.0 * best.speed,
        frequency_error_percent: 100.0 * best.frequency,
        reference_frequency_hz: f_ref,
        flutter_frequency_hz: f_ref * (1.0 + best.frequency),
        frequency_tolerance_percent: 100.0 * BRANCH_FREQUENCY_TOLERANCE,
        sets_scored: tally.scored,
        rejected_other_branch: tally.other_branch,
        rejected_inadmissible: tally.inadmissible,
        passes,
    };
    placement.search = Some(summary.clone());
    Ok(SpilloverResult { placement, summary })
}

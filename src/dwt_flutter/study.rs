//! Monte Carlo over seeded mode-shape errors for one loop (a cell of the paper's Table 2), and the paper's
//! published numbers to print beside ours.
//!
//! Each draw is solved twice: by continuation from the reference's neutral point (the branch that flutters
//! in the truth) and by a p-k sweep of the draw's loop up to that speed (every branch), with the loop's
//! static divergence beside. A draw whose loop diverges or goes unstable on another branch first is counted
//! as such, not as flutter of the branch. Draws are added in batches, as antithetic pairs (+ε N and −ε N
//! from one seed), until the standard error of the mean error (`mc_stats`) meets the target or a cap.
//! `dwt demo` and `dwt study table2` call `monte_carlo` with the same seeds from FIRST_SEED.

use super::delay_budget::first_onset;
use super::loops::{divergence_speed, equivalence, LoopSpec};
use super::mc_stats::{stats, Stats};
use super::truth::Truth;
use crate::flutter::FlutterInput;
use crate::placement::Candidates;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Table 2 of the paper (trapezoidal plate, M 0.8, NASTRAN reference 259 m/s): points, then the flutter speed
/// (m/s) and error (%) without noise, at 5 % and at 10 % noise.
pub const PAPER_TABLE2: [(usize, [f64; 3], [f64; 3]); 4] = [
    (2, [260.4, 264.6, 269.6], [0.54, 2.16, 4.09]),
    (3, [260.1, 262.6, 265.3], [0.42, 1.39, 2.43]),
    (4, [259.2, 260.8, 262.1], [0.08, 0.69, 1.20]),
    (5, [259.1, 260.1, 261.3], [0.04, 0.42, 0.89]),
];

/// Evaluation seeds start here, away from the 0..24 the spillover-aware search trains on.
pub const FIRST_SEED: u64 = 1000;

/// A p-k onset within this fraction below the branch's speed is the branch itself (p-k interpolates its
/// crossings between the sweep's velocities; the continuation solves the same equation at σ = 0).
const SAME_SPEED: f64 = 0.01;
/// Velocities of a draw's p-k sweep (a subset of the truth's, up to a little above the branch's speed).
const SWEEP_VELOCITIES: usize = 24;
/// ... and within this fraction of its frequency.
const SAME_FREQUENCY: f64 = 0.1;

/// What a draw's loop meets first as the speed rises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FirstOnset {
    /// Flutter of the branch that flutters in the truth.
    Branch,
    /// Flutter of another branch (or a branch unstable already at the lowest speed swept).
    OtherBranch,
    /// Static divergence.
    Divergence,
    /// Nothing in the velocity range.
    None,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Draw {
    pub seed: u64,
    /// +1 or −1: the sign of the draw's noise (an antithetic pair shares its seed).
    pub sign: i8,
    /// The branch's flutter (continuation from the reference).
    pub branch_speed_m_s: Option<f64>,
    pub branch_frequency_hz: Option<f64>,
    pub branch_error_percent: Option<f64>,
    pub divergence_speed_m_s: Option<f64>,
    pub first: FirstOnset,
    /// The first instability over every branch, divergence included.
    pub first_speed_m_s: Option<f64>,
    pub first_frequency_hz: Option<f64>,
    pub first_error_percent: Option<f64>,
}

/// Which mean the stop rule watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Statistic {
    /// The branch's flutter over the draws where it comes first (Table 2).
    Branch,
    /// The first instability over every branch, over every draw with one (Fig. 14).
    First,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StopRule {
    /// Stop once the standard error of the mean error is at most this (percentage points).
    pub target_se_percent: f64,
    /// Draws per batch (even: antithetic pairs).
    pub batch: usize,
    /// Draws before the rule may stop (the SE of a few draws is itself uncertain).
    pub min_draws: usize,
    /// Cap on the draws of one cell.
    pub max_draws: usize,
    pub antithetic: bool,
    pub statistic: Statistic,
}

impl StopRule {
    /// Table 2's rule: SE ≤ 0.25 pp, batches of 16, at least 32 draws, at most `max_draws`.
    pub fn table2(max_draws: usize) -> StopRule {
        StopRule {
            target_se_percent: 0.25,
            batch: 16,
            min_draws: 32,
            max_draws,
            antithetic: true,
            statistic: Statistic::Branch,
        }
    }

    /// "--max-seeds 0: ..." when the rule cannot run.
    pub fn check(&self) -> Result<(), String> {
        if self.max_draws == 0 || self.max_draws > 100_000 {
            return Err(format!("--max-draws {}: must be in 1..=100000", self.max_draws));
        }
        if !(self.target_se_percent.is_finite() && self.target_se_percent > 0.0) {
            return Err(format!(
                "--se-target-pp {}: must be finite and > 0",
                self.target_se_percent
            ));
        }
        Ok(())
    }
}

/// Why a cell stopped adding draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// No noise: one draw is the answer.
    Deterministic,
    SeTarget,
    /// The cap was reached before the SE target.
    Cap,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseCell {
    pub points: usize,
    pub noise_percent: f64,
    pub delay_s: f64,
    /// Draws made.
    pub seeds: usize,
    /// Draws with no instability of any kind in the range.
    pub failures: usize,
    /// Draws whose loop goes unstable on another branch first, and draws that diverge first.
    pub other_branch_first: usize,
    pub divergence_first: usize,
    /// The branch's flutter over the draws where it comes first: mean speed, and mean, sample sd, standard
    /// error of the mean and mean |·| of 100 (V_dwt/V_ref − 1).
    pub mean_speed_m_s: f64,
    pub mean_error_percent: f64,
    pub sd_error_percent: f64,
    pub se_error_percent: f64,
    pub mean_abs_error_percent: f64,
    /// The first instability over every branch over every draw that has one: mean and SE of its error.
    pub first_mean_error_percent: f64,
    pub first_se_error_percent: f64,
    pub rule: StopRule,
    pub stop: Stop,
    pub draws: Vec<Draw>,
}

impl NoiseCell {
    /// The statistic the rule watches met its target (always, without noise).
    pub fn se_met(&self) -> bool {
        self.stop != Stop::Cap
    }
}

/// The loop's p-k sweep over every branch up to `v_max_m_s` (the truth's velocities, at least its first two).
fn sweep_up_to(
    truth: &Truth,
    gaf: &crate::aero::GafSet,
    delay_s: f64,
    v_max_m_s: Option<f64>,
) -> Option<crate::flutter::MethodResult> {
    let mut settings = truth.settings.clone();
    settings.delay_s = delay_s;
    if let Some(v) = v_max_m_s {
        let keep = settings.velocities_m_s.iter().filter(|u| **u <= v).count().max(2);
        settings.velocities_m_s.truncate(keep);
    }
    // at most SWEEP_VELOCITIES of them, the last kept: the sweep only classifies what goes first (its
    // crossings are refined between velocities), and it is most of a draw's cost
    let n = settings.velocities_m_s.len();
    let every = n.div_ceil(SWEEP_VELOCITIES).max(1);
    if every > 1 {
        let last = settings.velocities_m_s[n - 1];
        let mut v: Vec<f64> = settings.velocities_m_s.iter().copied().step_by(every).collect();
        if v.last() != Some(&last) {
            v.push(last);
        }
        settings.velocities_m_s = v;
    }
    let input = FlutterInput {
        structure: &truth.structure,
        gaf,
        rfa: None,
        settings: &settings,
    };
    crate::flutter::solve(&input, &|_, _, _| {})
        .ok()
        .map(|mut r| r.results.remove(0))
}

/// One draw of the loop `base` with shape noise `sign` × `noise_percent` from `seed`.
pub fn draw(truth: &Truth, c: &Candidates, base: &LoopSpec, noise_percent: f64, seed: u64, sign: i8) -> Draw {
    let spec = LoopSpec {
        shape_noise: f64::from(sign) * noise_percent / 100.0,
        seed,
        ..base.clone()
    };
    let v_ref = truth.start.velocity_m_s;
    let err = |v: f64| 100.0 * (v / v_ref - 1.0);
    let mut d = Draw {
        seed,
        sign,
        branch_speed_m_s: None,
        branch_frequency_hz: None,
        branch_error_percent: None,
        divergence_speed_m_s: None,
        first: FirstOnset::None,
        first_speed_m_s: None,
        first_frequency_hz: None,
        first_error_percent: None,
    };
    let Ok(eq) = equivalence(truth, c, &spec) else {
        return d;
    };
    let branch = truth.solver().dwt_point(truth.start, &eq, spec.delay_s);
    d.branch_speed_m_s = branch.map(|p| p.velocity_m_s);
    d.branch_frequency_hz = branch.map(|p| p.frequency_hz());
    d.branch_error_percent = d.branch_speed_m_s.map(err);
    d.divergence_speed_m_s = divergence_speed(truth, &eq);
    // every branch, up to a little above the branch's speed (a lower onset is all that matters)
    let v_cap = match (d.branch_speed_m_s, d.divergence_speed_m_s) {
        (Some(b), Some(dv)) => Some(b.min(dv)),
        (b, _) => b,
    }
    .map(|v| v * (1.0 + 2.0 * SAME_SPEED));
    let pk = eq
        .dwt_gaf_set(&truth.gaf)
        .ok()
        .and_then(|g| sweep_up_to(truth, &g, spec.delay_s, v_cap));
    let v_lo = truth.settings.velocities_m_s[0];
    // the lowest p-k onset: a branch already unstable at the lowest speed, else the first crossing
    let other = pk.as_ref().and_then(|r| first_onset(r, v_lo));
    let mut first: Option<(FirstOnset, f64, Option<f64>)> = None;
    if let (Some(v), f) = (d.branch_speed_m_s, d.branch_frequency_hz) {
        first = Some((FirstOnset::Branch, v, f));
    }
    if let Some((v, f)) = other {
        let lower = match first {
            Some((_, vb, fb)) => {
                let same_freq = match (f, fb) {
                    (Some(f), Some(fb)) => (f / fb - 1.0).abs() <= SAME_FREQUENCY,
                    _ => false,
                };
                v < vb * (1.0 - SAME_SPEED) || (v <= vb * (1.0 + SAME_SPEED) && !same_freq)
            }
            None => true,
        };
        if lower {
            first = Some((FirstOnset::OtherBranch, v, f));
        }
    }
    if let Some(vd) = d.divergence_speed_m_s {
        if first.is_none_or(|(_, v, _)| vd < v) && vd <= *truth.settings.velocities_m_s.last().unwrap_or(&vd) {
            first = Some((FirstOnset::Divergence, vd, None));
        }
    }
    if let Some((kind, v, f)) = first {
        d.first = kind;
        d.first_speed_m_s = Some(v);
        d.first_frequency_hz = f;
        d.first_error_percent = Some(err(v));
    }
    d
}

/// The (seed, value) pairs a cell's statistics are taken over: the branch's error where the branch comes
/// first, or the first instability's error wherever there is one.
pub fn values(draws: &[Draw], statistic: Statistic) -> Vec<(u64, f64)> {
    draws
        .iter()
        .filter_map(|d| match statistic {
            Statistic::Branch => (d.first == FirstOnset::Branch)
                .then_some(d.branch_error_percent)
                .flatten()
                .map(|e| (d.seed, e)),
            Statistic::First => d.first_error_percent.map(|e| (d.seed, e)),
        })
        .collect()
}

/// Draws of the shape error at `noise_percent` from seed `first_seed` on, in parallel batches, until `rule`
/// stops. At zero noise one draw is made (the loop is deterministic).
pub fn monte_carlo(
    truth: &Truth,
    c: &Candidates,
    base: &LoopSpec,
    noise_percent: f64,
    rule: &StopRule,
    first_seed: u64,
) -> NoiseCell {
    let mut draws: Vec<Draw> = Vec::new();
    let stop = if noise_percent == 0.0 {
        draws.push(draw(truth, c, base, 0.0, first_seed, 1));
        Stop::Deterministic
    } else {
        let per_seed = if rule.antithetic { 2 } else { 1 };
        let mut next = first_seed;
        loop {
            // a batch, or what is left under the cap (whole pairs)
            let want = rule.batch.min(rule.max_draws.saturating_sub(draws.len())).max(1);
            let batch_seeds = want.div_ceil(per_seed) as u64;
            let jobs: Vec<(u64, i8)> = (next..next + batch_seeds)
                .flat_map(|s| [(s, 1i8), (s, -1i8)].into_iter().take(per_seed))
                .collect();
            next += batch_seeds;
            let new: Vec<Draw> = jobs
                .into_par_iter()
                .map(|(s, sign)| draw(truth, c, base, noise_percent, s, sign))
                .collect();
            draws.extend(new);
            let se = stats(&values(&draws, rule.statistic)).se;
            if draws.len() >= rule.min_draws && se <= rule.target_se_percent {
                break Stop::SeTarget;
            }
            if draws.len() >= rule.max_draws {
                break Stop::Cap;
            }
        }
    };
    cell_of(base, noise_percent, *rule, stop, draws)
}

/// The cell's counts and statistics from its draws.
pub fn cell_of(base: &LoopSpec, noise_percent: f64, rule: StopRule, stop: Stop, draws: Vec<Draw>) -> NoiseCell {
    let count = |k: FirstOnset| draws.iter().filter(|d| d.first == k).count();
    let b: Stats = stats(&values(&draws, Statistic::Branch));
    let f: Stats = stats(&values(&draws, Statistic::First));
    let branch_speeds: Vec<f64> = draws
        .iter()
        .filter(|d| d.first == FirstOnset::Branch)
        .filter_map(|d| d.branch_speed_m_s)
        .collect();
    let deterministic = stop == Stop::Deterministic;
    NoiseCell {
        points: base.points.len(),
        noise_percent,
        delay_s: base.delay_s,
        seeds: draws.len(),
        failures: count(FirstOnset::None),
        other_branch_first: count(FirstOnset::OtherBranch),
        divergence_first: count(FirstOnset::Divergence),
        mean_speed_m_s: if branch_speeds.is_empty() {
            f64::NAN
        } else {
            branch_speeds.iter().sum::<f64>() / branch_speeds.len() as f64
        },
        mean_error_percent: b.mean,
        sd_error_percent: b.sd,
        se_error_percent: if deterministic && b.n == 1 { 0.0 } else { b.se },
        mean_abs_error_percent: b.mean_abs,
        first_mean_error_percent: f.mean,
        first_se_error_percent: if deterministic && f.n == 1 { 0.0 } else { f.se },
        rule,
        stop,
        draws,
    }
}

/// The cells of Table 2 for each point set `(nodes, aero modes)` and noise level, with one rule and one
/// seed set: what `dwt demo` and `dwt study table2` both report. `progress` is called after each cell.
/// The cells run in parallel (each cell's batches too): a cell's draws and statistics do not depend on which
/// other cells run beside it, and a few cells need ten times the draws of the others, so cell by cell the
/// cores would wait on one cell's last batch.
pub fn table2_cells(
    truth: &Truth,
    c: &Candidates,
    sets: &[(Vec<u32>, usize)],
    noise_percent: &[f64],
    rule: &StopRule,
    progress: &(dyn Fn() + Sync),
) -> Vec<Vec<NoiseCell>> {
    let jobs: Vec<(usize, f64)> = (0..sets.len())
        .flat_map(|i| noise_percent.iter().map(move |&e| (i, e)))
        .collect();
    let mut cells: Vec<NoiseCell> = jobs
        .into_par_iter()
        .map(|(i, e)| {
            let (nodes, m) = &sets[i];
            let cell = monte_carlo(truth, c, &LoopSpec::nominal(nodes.clone(), *m), e, rule, FIRST_SEED);
            progress();
            cell
        })
        .collect();
    let per_set = noise_percent.len().max(1);
    let mut out = Vec::with_capacity(sets.len());
    while !cells.is_empty() {
        let rest = cells.split_off(per_set.min(cells.len()));
        out.push(std::mem::replace(&mut cells, rest));
    }
    out.resize_with(sets.len(), Vec::new);
    out
}

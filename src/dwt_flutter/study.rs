//! Monte Carlo over seeded mode-shape errors for one loop (a cell of the paper's Table 2), and the paper's
//! published numbers to print beside ours.

use super::loops::{solve, LoopSpec};
use super::truth::Truth;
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

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseCell {
    pub points: usize,
    pub noise_percent: f64,
    pub delay_s: f64,
    pub seeds: usize,
    /// Seeds whose loop had no neutral point near the reference (left out of the statistics).
    pub failures: usize,
    pub mean_speed_m_s: f64,
    /// Mean and sample standard deviation of 100 (V_dwt/V_ref − 1) over the seeds.
    pub mean_error_percent: f64,
    pub sd_error_percent: f64,
    pub mean_abs_error_percent: f64,
}

/// `seeds` draws of the shape error at `noise_percent` (seeds first_seed, first_seed + 1, ...), in parallel.
/// At zero noise one draw is made (the loop is deterministic).
pub fn monte_carlo(
    truth: &Truth,
    c: &Candidates,
    base: &LoopSpec,
    noise_percent: f64,
    seeds: usize,
    first_seed: u64,
) -> NoiseCell {
    let n = if noise_percent > 0.0 { seeds.max(1) } else { 1 };
    let results: Vec<Option<(f64, f64)>> = (0..n as u64)
        .into_par_iter()
        .map(|s| {
            let spec = LoopSpec {
                shape_noise: noise_percent / 100.0,
                seed: first_seed + s,
                ..base.clone()
            };
            solve(truth, c, &spec)
                .ok()
                .and_then(|r| Some((r.flutter_speed_m_s?, r.error_percent?)))
        })
        .collect();
    let ok: Vec<(f64, f64)> = results.iter().flatten().copied().collect();
    let k = ok.len().max(1) as f64;
    let mean_speed = ok.iter().map(|r| r.0).sum::<f64>() / k;
    let mean = ok.iter().map(|r| r.1).sum::<f64>() / k;
    let sd = if ok.len() > 1 {
        (ok.iter().map(|r| (r.1 - mean).powi(2)).sum::<f64>() / (ok.len() - 1) as f64).sqrt()
    } else {
        0.0
    };
    NoiseCell {
        points: base.points.len(),
        noise_percent,
        delay_s: base.delay_s,
        seeds: n,
        failures: n - ok.len(),
        mean_speed_m_s: if ok.is_empty() { f64::NAN } else { mean_speed },
        mean_error_percent: if ok.is_empty() { f64::NAN } else { mean },
        sd_error_percent: sd,
        mean_abs_error_percent: if ok.is_empty() {
            f64::NAN
        } else {
            ok.iter().map(|r| r.1.abs()).sum::<f64>() / k
        },
    }
}

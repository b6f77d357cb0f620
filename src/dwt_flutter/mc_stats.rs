//! The statistics of a Monte Carlo cell: the mean of the draws, their spread, and the standard error of the
//! mean with draws grouped by seed (an antithetic pair, +ε N and −ε N from one seed, is one independent unit).
//!
//! The standard error is the cluster-robust one, Var(ȳ) = G/(G−1) Σ_g (Σ_{i∈g} (y_i − ȳ))² / N² over G seeds
//! and N draws: with one draw per seed it is s/√N, with complete pairs it is the sample sd of the pair means
//! over √G, and a pair with one member left out (it went unstable elsewhere first) still counts once.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Draws that entered (N).
    pub n: usize,
    /// Seeds they came from (G).
    pub groups: usize,
    pub mean: f64,
    /// Sample standard deviation of the draws.
    pub sd: f64,
    /// Standard error of the mean (infinite below two seeds: not yet known).
    pub se: f64,
    pub mean_abs: f64,
}

/// Statistics of `(seed, value)` draws (any order).
pub fn stats(draws: &[(u64, f64)]) -> Stats {
    let n = draws.len();
    if n == 0 {
        return Stats {
            n,
            groups: 0,
            mean: f64::NAN,
            sd: f64::NAN,
            se: f64::INFINITY,
            mean_abs: f64::NAN,
        };
    }
    let nf = n as f64;
    let mean = draws.iter().map(|d| d.1).sum::<f64>() / nf;
    let mean_abs = draws.iter().map(|d| d.1.abs()).sum::<f64>() / nf;
    let sd = if n > 1 {
        (draws.iter().map(|d| (d.1 - mean).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt()
    } else {
        0.0
    };
    let mut seeds: Vec<u64> = draws.iter().map(|d| d.0).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let g = seeds.len();
    let se = if g > 1 {
        let sum_sq: f64 = seeds
            .iter()
            .map(|s| {
                draws
                    .iter()
                    .filter(|d| d.0 == *s)
                    .map(|d| d.1 - mean)
                    .sum::<f64>()
                    .powi(2)
            })
            .sum();
        (g as f64 / (g as f64 - 1.0) * sum_sq).sqrt() / nf
    } else {
        f64::INFINITY
    };
    Stats {
        n,
        groups: g,
        mean,
        sd,
        se,
        mean_abs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_draw_per_seed_gives_s_over_root_n() {
        let v = [1.0, 2.0, 4.0, 7.0];
        let d: Vec<(u64, f64)> = v.iter().enumerate().map(|(i, v)| (i as u64, *v)).collect();
        let s = stats(&d);
        // mean 3.5, sample variance (6.25 + 2.25 + 0.25 + 12.25) / 3 = 7
        assert!((s.mean - 3.5).abs() < 1e-12);
        assert!((s.sd - 7f64.sqrt()).abs() < 1e-12);
        assert!((s.se - (7.0f64 / 4.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn complete_pairs_give_the_sd_of_the_pair_means() {
        // pairs (seed 0: 1, 3), (seed 1: 2, 6), (seed 2: 5, 5): pair means 2, 4, 5
        let d = [(0, 1.0), (0, 3.0), (1, 2.0), (1, 6.0), (2, 5.0), (2, 5.0)];
        let s = stats(&d);
        let pm = [2.0, 4.0, 5.0];
        let m: f64 = pm.iter().sum::<f64>() / 3.0;
        let var = pm.iter().map(|p| (p - m).powi(2)).sum::<f64>() / 2.0;
        assert!((s.mean - m).abs() < 1e-12);
        assert!((s.se - (var / 3.0).sqrt()).abs() < 1e-12, "{}", s.se);
        assert_eq!(s.groups, 3);
        assert!(stats(&d[..2]).se.is_infinite());
    }
}

//! DwtLoop's running growth-rate and damping estimate.

use crate::fmi::model::{first_non_finite, non_finite_scalar, NonFinite};

/// The running growth-rate and damping estimate over windows of whole samples: the log-RMS slope of all
/// point displacements between the last two windows, and the frequency from the zero crossings of the
/// point that moved most in the last window.
#[derive(Debug, Clone, PartialEq, Default)]
pub(super) struct Monitor {
    pub(super) window: u64,
    pub(super) count: u64,
    /// Per point: sum of squares, zero crossings and last sign in this window.
    pub(super) sum_sq: Vec<f64>,
    pub(super) crossings: Vec<f64>,
    pub(super) last_sign: Vec<f64>,
    pub(super) prev_rms: f64,
    pub(super) growth_1_s: f64,
    pub(super) damping: f64,
}

impl Monitor {
    pub(super) fn new(window: u64, j: usize) -> Monitor {
        Monitor {
            window: window.max(1),
            sum_sq: vec![0.0; j],
            crossings: vec![0.0; j],
            last_sign: vec![0.0; j],
            ..Monitor::default()
        }
    }

    pub(super) fn add(&mut self, u: &[f64], step_s: f64) {
        for (p, x) in u.iter().enumerate() {
            self.sum_sq[p] += x * x;
            let s = x.signum();
            if self.last_sign[p] != 0.0 && *x != 0.0 && s != self.last_sign[p] {
                self.crossings[p] += 1.0;
            }
            if *x != 0.0 {
                self.last_sign[p] = s;
            }
        }
        self.count += 1;
        if self.count == self.window {
            let window_s = self.window as f64 * step_s;
            let rms = (self.sum_sq.iter().sum::<f64>() / self.window as f64).sqrt();
            let top = (0..u.len())
                .max_by(|a, b| self.sum_sq[*a].total_cmp(&self.sum_sq[*b]))
                .unwrap_or(0);
            if self.prev_rms > 0.0 && rms > 0.0 {
                self.growth_1_s = (rms / self.prev_rms).ln() / window_s;
                let f = self.crossings[top] / (2.0 * window_s);
                self.damping = if f > 0.0 {
                    -self.growth_1_s / (2.0 * std::f64::consts::PI * f)
                } else {
                    0.0
                };
            }
            self.prev_rms = rms;
            self.count = 0;
            self.sum_sq.iter_mut().for_each(|v| *v = 0.0);
            self.crossings.iter_mut().for_each(|v| *v = 0.0);
        }
    }

    /// The first running sum or estimate that is not finite (no allocation).
    pub(super) fn first_non_finite(&self) -> Option<NonFinite> {
        first_non_finite("damping monitor: sum of squares of point displacement", &self.sum_sq)
            .or_else(|| non_finite_scalar("damping monitor: last window's RMS", self.prev_rms))
            .or_else(|| non_finite_scalar("growth_rate", self.growth_1_s))
            .or_else(|| non_finite_scalar("damping_ratio_estimate", self.damping))
    }

    pub(super) fn to_vec(&self) -> Vec<f64> {
        let mut v = vec![
            self.window as f64,
            self.count as f64,
            self.prev_rms,
            self.growth_1_s,
            self.damping,
        ];
        v.extend(&self.sum_sq);
        v.extend(&self.crossings);
        v.extend(&self.last_sign);
        v
    }

    pub(super) fn len(j: usize) -> usize {
        5 + 3 * j
    }

    pub(super) fn from_slice(v: &[f64], j: usize) -> Monitor {
        Monitor {
            window: v[0] as u64,
            count: v[1] as u64,
            prev_rms: v[2],
            growth_1_s: v[3],
            damping: v[4],
            sum_sq: v[5..5 + j].to_vec(),
            crossings: v[5 + j..5 + 2 * j].to_vec(),
            last_sign: v[5 + 2 * j..5 + 3 * j].to_vec(),
        }
    }
}

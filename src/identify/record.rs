//! Point records and what the identification makes of them: decimation to the band of interest, the
//! blocks ERA reads (the decay itself, the Markov parameters of a forced record whose forces are known,
//! or the output correlations of one whose forces are not), seeded sensor noise, and the whole
//! identification of one test point.

use super::era::era_checked;
use super::modes::{physical, Mode, Selection};
use super::{invalid, IdentifyError};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Point motions sampled at a fixed rate: `data` is sample-major (n_samples × n_points).
#[derive(Debug, Clone, PartialEq)]
pub struct PointRecord {
    pub step_s: f64,
    pub n_points: usize,
    pub data: Vec<f64>,
    /// The known forcing at the same samples (n_samples × n_points, N), when the record is a forced one
    /// whose forces were recorded: then its identification is input-output (`okid`).
    pub input: Option<Vec<f64>>,
}

/// How the response was excited, which sets what ERA reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Excitation {
    /// A free decay after a pluck: ERA on the response itself.
    Pluck,
    /// Band-limited random forcing: ERA on the output correlations (covariance-driven SSI).
    Random,
}

/// Settings of the identification of one test point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IdentifySettings {
    /// Rate the record is averaged down to before identification (Hz).
    pub sample_rate_hz: f64,
    /// Model order (twice the modes it may hold; noise needs room).
    pub order: usize,
    /// Hankel block rows.
    pub rows: usize,
    /// Correlation lags or Markov parameters (random excitation), in decimated samples.
    pub lags: usize,
    /// Order of the ARX model of a forced record with its forces (random excitation, `okid`).
    #[serde(default = "default_arx_order")]
    pub arx_order: usize,
    pub selection: Selection,
}

fn default_arx_order() -> usize {
    20
}

impl Default for IdentifySettings {
    fn default() -> Self {
        IdentifySettings {
            sample_rate_hz: 400.0,
            order: 24,
            rows: 40,
            lags: 160,
            arx_order: default_arx_order(),
            selection: Selection {
                band_hz: (1.0, 150.0),
                max_damping: 0.5,
                min_participation: 0.02,
            },
        }
    }
}

impl PointRecord {
    pub fn new(step_s: f64, n_points: usize, data: Vec<f64>) -> Result<PointRecord, IdentifyError> {
        if !(step_s.is_finite() && step_s > 0.0) {
            return Err(invalid("step_s", step_s, "the sample time must be finite and > 0"));
        }
        if n_points == 0 || data.is_empty() || !data.len().is_multiple_of(n_points) {
            return Err(invalid(
                "record",
                format!("{} values for {n_points} points", data.len()),
                "needs whole samples of every point",
            ));
        }
        if let Some(i) = data.iter().position(|v| !v.is_finite()) {
            return Err(invalid(
                &format!("record point {} sample {}", i % n_points + 1, i / n_points),
                data[i],
                "every sample must be finite",
            ));
        }
        Ok(PointRecord {
            step_s,
            n_points,
            data,
            input: None,
        })
    }

    pub fn n_samples(&self) -> usize {
        self.data.len() / self.n_points
    }

    /// The samples from `start` (inclusive) to `end` (exclusive).
    pub fn slice(&self, start: usize, end: usize) -> PointRecord {
        let j = self.n_points;
        let end = end.min(self.n_samples());
        PointRecord {
            step_s: self.step_s,
            n_points: j,
            data: self.data[start * j..end * j].to_vec(),
            input: self.input.as_ref().map(|u| u[start * j..end * j].to_vec()),
        }
    }

    /// The record with seeded white noise of `relative` × each point's RMS added (a sensor's noise).
    pub fn with_noise(&self, relative: f64, seed: u64) -> PointRecord {
        let j = self.n_points;
        let n = self.n_samples() as f64;
        let rms: Vec<f64> = (0..j)
            .map(|p| (self.data.iter().skip(p).step_by(j).map(|x| x * x).sum::<f64>() / n).sqrt())
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let data = self
            .data
            .iter()
            .enumerate()
            .map(|(i, x)| {
                let z: f64 = StandardNormal.sample(&mut rng);
                x + relative * rms[i % j] * z
            })
            .collect();
        PointRecord { data, ..self.clone() }
    }

    /// Block means over `factor` samples (a boxcar FIR then every `factor`-th sample): the poles of a
    /// response made of damped exponentials are untouched, the modes above the new Nyquist rate are
    /// attenuated and the noise averaged.
    pub fn decimate(&self, factor: usize) -> PointRecord {
        let j = self.n_points;
        let f = factor.max(1);
        let n = self.n_samples() / f;
        let means = |x: &[f64]| {
            let mut out = vec![0.0; n * j];
            for k in 0..n {
                for s in 0..f {
                    let row = &x[(k * f + s) * j..(k * f + s + 1) * j];
                    for (d, v) in out[k * j..(k + 1) * j].iter_mut().zip(row) {
                        *d += v / f as f64;
                    }
                }
            }
            out
        };
        PointRecord {
            step_s: self.step_s * f as f64,
            n_points: j,
            data: means(&self.data),
            input: self.input.as_deref().map(means),
        }
    }

    /// Each sample as a j × 1 block (the free decay ERA reads).
    pub fn decay_blocks(&self) -> Vec<DMatrix<f64>> {
        self.data
            .chunks(self.n_points)
            .map(|c| DMatrix::from_column_slice(self.n_points, 1, c))
            .collect()
    }

    /// Output correlations R_k = 1/(N−k) Σ_t y_{t+k} y_tᵀ for k < `lags`, the mean removed.
    pub fn correlation_blocks(&self, lags: usize) -> Vec<DMatrix<f64>> {
        let j = self.n_points;
        let n = self.n_samples();
        let mean: Vec<f64> = (0..j)
            .map(|p| self.data.iter().skip(p).step_by(j).sum::<f64>() / n as f64)
            .collect();
        let y: Vec<f64> = self.data.iter().enumerate().map(|(i, x)| x - mean[i % j]).collect();
        (0..lags.min(n))
            .map(|k| {
                let mut r = DMatrix::zeros(j, j);
                for t in 0..n - k {
                    let a = &y[(t + k) * j..(t + k + 1) * j];
                    let b = &y[t * j..(t + 1) * j];
                    for (c, bc) in b.iter().enumerate() {
                        for (rr, ar) in a.iter().enumerate() {
                            r[(rr, c)] += ar * bc;
                        }
                    }
                }
                r / (n - k) as f64
            })
            .collect()
    }
}

/// Highest model order a clean record gets: noise-free data resolve every pole the loop has in band (a
/// model truncated to order 24 of the paper plate's ~100-state loop put a heavily damped mode 0.6 % off
/// in frequency; at 60 it is within 1e-5). Noisy records keep `IdentifySettings::order` (`era_up_to`).
const CLEAN_ORDER_CAP: usize = 60;

/// The modes of one test point.
pub fn identify(rec: &PointRecord, excitation: Excitation, s: &IdentifySettings) -> Result<Vec<Mode>, IdentifyError> {
    if !(s.sample_rate_hz.is_finite() && s.sample_rate_hz > 0.0) {
        return Err(invalid("sample_rate_hz", s.sample_rate_hz, "must be finite and > 0"));
    }
    let factor = ((1.0 / s.sample_rate_hz) / rec.step_s).round().max(1.0) as usize;
    let d = rec.decimate(factor);
    let blocks = match (excitation, &d.input) {
        (Excitation::Pluck, _) => d.decay_blocks(),
        (Excitation::Random, Some(u)) => {
            super::okid::markov_parameters(&d.data, u, d.n_points, d.n_points, s.arx_order, s.lags)?
        }
        (Excitation::Random, None) => d.correlation_blocks(s.lags),
    };
    let rows = s.rows.min(blocks.len() / 2);
    // forced records excite every mode in band and the noise's own poles: keep the modes a realisation of
    // higher order (from the same SVD) finds again, one column of a stabilisation diagram
    let check = (excitation == Excitation::Random).then_some(STABILITY_ORDER_STEP);
    let (r, higher) = era_checked(&blocks, rows, s.order, CLEAN_ORDER_CAP, check)?;
    let modes = physical(&r, d.step_s, &s.selection);
    let Some(higher) = higher else {
        return Ok(modes);
    };
    let again = physical(&higher, d.step_s, &s.selection);
    Ok(modes
        .into_iter()
        .filter(|m| again.iter().any(|a| stable(m, a)))
        .collect())
}

/// Order added for the stability check of a forced record's modes.
const STABILITY_ORDER_STEP: usize = 8;

/// Two realisations' modes are one when frequency agrees within 1 % and damping ratio within 10 % (or
/// 0.005 absolute, for lightly damped modes), the usual criteria of a stabilisation diagram.
fn stable(a: &Mode, b: &Mode) -> bool {
    (a.frequency_hz / b.frequency_hz - 1.0).abs() <= 0.01
        && (a.damping_ratio - b.damping_ratio).abs() <= (0.1 * a.damping_ratio.abs()).max(0.005)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A decimated two-mode decay keeps its poles: frequency and damping of both come back (0.1 %, 1 %).
    #[test]
    fn decimated_decay_keeps_its_modes() {
        let dt = 1e-4;
        let modes: [(f64, f64); 2] = [(8.0, 0.02), (23.0, 0.01)];
        let data: Vec<f64> = (0..30_000)
            .flat_map(|k| {
                let t = k as f64 * dt;
                let m: Vec<f64> = modes
                    .iter()
                    .map(|(f, z)| {
                        let w = 2.0 * PI * f;
                        (-z * w * t).exp() * (w * (1.0f64 - z * z).sqrt() * t).cos()
                    })
                    .collect();
                [m[0] + m[1], m[0] - 0.5 * m[1]]
            })
            .collect();
        let rec = PointRecord::new(dt, 2, data).unwrap();
        let got = identify(&rec, Excitation::Pluck, &IdentifySettings::default()).unwrap();
        for (f, z) in modes {
            let fd = f * (1.0f64 - z * z).sqrt();
            let m = got
                .iter()
                .min_by(|a, b| (a.frequency_hz - fd).abs().total_cmp(&(b.frequency_hz - fd).abs()))
                .unwrap();
            assert!((m.frequency_hz / fd - 1.0).abs() < 1e-3, "{got:?}");
            assert!((m.damping_ratio / z - 1.0).abs() < 1e-2, "{got:?}");
        }
    }

    #[test]
    fn a_nan_sample_is_refused_with_its_place() {
        let e = PointRecord::new(1e-3, 2, vec![0.0, 1.0, f64::NAN, 2.0]).unwrap_err();
        assert!(e.to_string().contains("point 1 sample 1"), "{e}");
    }
}

//! Flutter onset from subcritical test points: a least-squares polynomial through a stability measure
//! (damping ratio of the critical mode, or a flutter margin) against speed or dynamic pressure, its first
//! zero beyond the last point, and its 95 % interval: the replicates' scatter (a parametric bootstrap with
//! Student-t tails) widened by how far the onset moved since the test point before.

use super::{invalid, IdentifyError};
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{ChiSquared, Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// How many times the last move of the onset (the same fit one test point earlier) the interval is
/// widened by on each side: the prediction is still converging as the points near the onset, and what is
/// left of its bias was up to twice the last move in 50 seeded campaigns on each of the two plates (5 %
/// noise, up to 0.9 × the onset; docs/identify.md). With 1× the interval covered the onset in 27 of 37
/// experimental-plate campaigns, with 2× in 34.
pub const DRIFT_FACTOR: f64 = 2.0;

/// What the measure is fitted against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Abscissa {
    Speed,
    /// q = ½ρV²: flutter margins are near quadratic in it (Zimmerman and Weissenburger).
    DynamicPressure,
}

/// One test point: its speed and the replicates of the measure there (record segments or repeated runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub velocity_m_s: f64,
    pub replicates: Vec<f64>,
}

impl Sample {
    pub fn mean(&self) -> f64 {
        self.replicates.iter().sum::<f64>() / self.replicates.len().max(1) as f64
    }
}

/// A prediction: the onset, its 95 % bootstrap interval (the upper end infinite when some resamples
/// cross nowhere ahead) and the fit's coefficients in the abscissa (lowest power first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    pub velocity_m_s: Option<f64>,
    pub interval_m_s: (f64, f64),
    pub coefficients: Vec<f64>,
    pub abscissa: Abscissa,
    pub degree: usize,
}

/// Settings of the extrapolation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extrapolation {
    pub abscissa: Abscissa,
    /// Polynomial degree (lowered to points − 1 when there are fewer points).
    pub degree: usize,
    /// Fit through the last `last` points only (the trend near the onset matters).
    pub last: usize,
    /// How far beyond the last point a zero is looked for (× the last speed).
    pub reach: f64,
    pub bootstrap: usize,
    pub seed: u64,
    pub density_kg_m3: f64,
}

fn x_of(v: f64, e: &Extrapolation) -> f64 {
    match e.abscissa {
        Abscissa::Speed => v,
        Abscissa::DynamicPressure => 0.5 * e.density_kg_m3 * v * v,
    }
}

fn v_of(x: f64, e: &Extrapolation) -> f64 {
    match e.abscissa {
        Abscissa::Speed => x,
        Abscissa::DynamicPressure => (2.0 * x / e.density_kg_m3).sqrt(),
    }
}

/// Least-squares polynomial of `degree` through (x, y), x scaled by `scale` (coefficients in x / scale).
fn polyfit(x: &[f64], y: &[f64], degree: usize, scale: f64) -> Option<Vec<f64>> {
    let a = DMatrix::from_fn(x.len(), degree + 1, |r, c| (x[r] / scale).powi(c as i32));
    let b = DVector::from_column_slice(y);
    let sol = a.svd(true, true).solve(&b, 1e-12).ok()?;
    Some(sol.iter().cloned().collect())
}

fn poly(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ci| acc * x + ci)
}

/// The first sign change of the polynomial after `x0` up to `x1`, by a scan and bisection.
fn first_zero(c: &[f64], x0: f64, x1: f64) -> Option<f64> {
    let n = 400;
    let f0 = poly(c, x0);
    let mut prev = x0;
    for i in 1..=n {
        let x = x0 + (x1 - x0) * i as f64 / n as f64;
        if poly(c, x).signum() != f0.signum() {
            let (mut lo, mut hi) = (prev, x);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if poly(c, mid).signum() == f0.signum() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return Some(0.5 * (lo + hi));
        }
        prev = x;
    }
    None
}

fn onset(points: &[(f64, f64)], e: &Extrapolation, degree: usize) -> Option<(f64, Vec<f64>)> {
    let x: Vec<f64> = points.iter().map(|p| x_of(p.0, e)).collect();
    let y: Vec<f64> = points.iter().map(|p| p.1).collect();
    let x_last = x.iter().cloned().fold(f64::MIN, f64::max);
    let c = polyfit(&x, &y, degree, x_last)?;
    // a measure that is already ≤ 0 at the last point predicts the onset there
    let start = 1.0;
    if poly(&c, start) <= 0.0 {
        return Some((v_of(x_last, e), c));
    }
    let reach = x_of(e.reach * v_of(x_last, e), e) / x_last;
    first_zero(&c, start, reach).map(|z| (v_of(z * x_last, e), c))
}

/// The onset predicted from `samples` (sorted by speed inside), with its bootstrap interval.
pub fn predict(samples: &[Sample], e: &Extrapolation) -> Result<Prediction, IdentifyError> {
    if samples.len() < 2 {
        return Err(invalid(
            "test points",
            samples.len(),
            "an extrapolation needs at least 2 test points",
        ));
    }
    if let Some(s) = samples.iter().find(|s| {
        s.replicates.is_empty()
            || s.replicates.iter().any(|r| !r.is_finite())
            || s.velocity_m_s.is_nan()
            || s.velocity_m_s <= 0.0
    }) {
        return Err(invalid(
            "test point",
            format!("{} m/s: {:?}", s.velocity_m_s, s.replicates),
            "needs a speed > 0 and at least one finite measure",
        ));
    }
    let mut sorted = samples.to_vec();
    sorted.sort_by(|a, b| a.velocity_m_s.total_cmp(&b.velocity_m_s));
    let used = &sorted[sorted.len().saturating_sub(e.last.max(2))..];
    let degree = e.degree.min(used.len() - 1);
    let means: Vec<(f64, f64)> = used.iter().map(|s| (s.velocity_m_s, s.mean())).collect();
    let best = onset(&means, e, degree);
    let (mut lo, mut hi) = noise_interval(used, e, degree, best.as_ref().map(|b| b.0));
    // the fit's own error: the same fit through the points one test point earlier; its onset moved by d,
    // and the interval is widened by DRIFT_FACTOR d on each side (no earlier onset: the upper end is open)
    if let Some(v) = best.as_ref().map(|b| b.0) {
        match drift(&sorted, used.len(), e, degree) {
            Some(Some(prev)) => {
                let d = DRIFT_FACTOR * (v - prev).abs();
                lo -= d;
                hi += d;
            }
            Some(None) => hi = f64::INFINITY,
            None => {}
        }
    }
    Ok(Prediction {
        velocity_m_s: best.as_ref().map(|b| b.0),
        interval_m_s: (lo, hi),
        coefficients: best.map(|b| b.1).unwrap_or_default(),
        abscissa: e.abscissa,
        degree,
    })
}

/// The 95 % interval of the onset from the replicates' scatter: a parametric bootstrap of each point's
/// mean with the pooled within-point variance s² (ν = Σ(rᵢ − 1) degrees of freedom), σ drawn as
/// s √(ν / χ²_ν) in each resample, so that the few replicates of a test point (4 by default) give
/// Student-t tails rather than the resampled replicates' too narrow spread (which covered the loop's
/// onset in about half of 50 seeded campaigns). Draws with no onset ahead count as infinite. No scatter
/// (ν = 0 or s = 0): the interval is the point estimate.
fn noise_interval(used: &[Sample], e: &Extrapolation, degree: usize, best: Option<f64>) -> (f64, f64) {
    let point = best.unwrap_or(f64::INFINITY);
    let nu: usize = used.iter().map(|s| s.replicates.len() - 1).sum();
    let ss: f64 = used
        .iter()
        .map(|s| {
            let m = s.mean();
            s.replicates.iter().map(|r| (r - m) * (r - m)).sum::<f64>()
        })
        .sum();
    if nu == 0 || ss <= 0.0 || e.bootstrap == 0 {
        return (point, point);
    }
    let s2 = ss / nu as f64;
    let Ok(chi2) = ChiSquared::new(nu as f64) else {
        return (point, point);
    };
    let mut rng = ChaCha8Rng::seed_from_u64(e.seed);
    let mut draws: Vec<f64> = (0..e.bootstrap)
        .map(|_| {
            let sigma = (s2 * nu as f64 / chi2.sample(&mut rng).max(f64::MIN_POSITIVE)).sqrt();
            let pts: Vec<(f64, f64)> = used
                .iter()
                .map(|s| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    (
                        s.velocity_m_s,
                        s.mean() + sigma / (s.replicates.len() as f64).sqrt() * z,
                    )
                })
                .collect();
            onset(&pts, e, degree).map_or(f64::INFINITY, |o| o.0)
        })
        .collect();
    draws.sort_by(|a, b| a.total_cmp(b));
    let q = |p: f64| draws[((p * (draws.len() - 1) as f64).round() as usize).min(draws.len() - 1)];
    (q(0.025).min(point), q(0.975).max(point))
}

/// The onset of the same fit through the same number of points ending one test point earlier: Some(None)
/// when that fit has no onset ahead, None when there is no earlier point to take.
fn drift(sorted: &[Sample], used: usize, e: &Extrapolation, degree: usize) -> Option<Option<f64>> {
    if sorted.len() <= used {
        return None;
    }
    let earlier = &sorted[sorted.len() - used - 1..sorted.len() - 1];
    let pts: Vec<(f64, f64)> = earlier.iter().map(|s| (s.velocity_m_s, s.mean())).collect();
    Some(onset(&pts, e, degree).map(|o| o.0))
}

/// The next speed that keeps `margin` (a fraction) below the lower end of the predicted interval.
pub fn next_safe_speed(p: &Prediction, margin: f64) -> Option<f64> {
    let lower = p.interval_m_s.0.min(p.velocity_m_s.unwrap_or(f64::INFINITY));
    lower.is_finite().then_some((1.0 - margin) * lower)
}

/// The fitted curve at speed `v` (for plots).
pub fn fitted(p: &Prediction, e: &Extrapolation, v_last: f64, v: f64) -> f64 {
    poly(&p.coefficients, x_of(v, e) / x_of(v_last, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ext(abscissa: Abscissa, degree: usize) -> Extrapolation {
        Extrapolation {
            abscissa,
            degree,
            last: 10,
            reach: 2.0,
            bootstrap: 200,
            seed: 3,
            density_kg_m3: 1.2,
        }
    }

    /// Exact data of ζ = 0.04 (1 − V/120): the line's zero is 120 m/s and the replicates' spread is zero,
    /// so the interval collapses on it.
    #[test]
    fn a_linear_damping_trend_extrapolates_to_its_zero() {
        let s: Vec<Sample> = [60.0, 70.0, 80.0, 90.0]
            .iter()
            .map(|&v| Sample {
                velocity_m_s: v,
                replicates: vec![0.04 * (1.0 - v / 120.0); 3],
            })
            .collect();
        let p = predict(&s, &ext(Abscissa::Speed, 1)).unwrap();
        assert!((p.velocity_m_s.unwrap() - 120.0).abs() < 1e-9);
        assert!((p.interval_m_s.0 - 120.0).abs() < 1e-9 && (p.interval_m_s.1 - 120.0).abs() < 1e-9);
        assert!((next_safe_speed(&p, 0.1).unwrap() - 108.0).abs() < 1e-9);
    }

    /// A margin quadratic in q, F = (q_f − q)(q + 300) with q_f = ½ρ 130², predicts 130 m/s in q.
    #[test]
    fn a_margin_quadratic_in_dynamic_pressure_extrapolates_to_its_zero() {
        let qf = 0.5 * 1.2 * 130.0f64.powi(2);
        let s: Vec<Sample> = [50.0, 70.0, 90.0, 100.0, 110.0]
            .iter()
            .map(|&v| {
                let q = 0.5 * 1.2 * v * v;
                Sample {
                    velocity_m_s: v,
                    replicates: vec![(qf - q) * (q + 300.0)],
                }
            })
            .collect();
        let p = predict(&s, &ext(Abscissa::DynamicPressure, 2)).unwrap();
        assert!((p.velocity_m_s.unwrap() / 130.0 - 1.0).abs() < 1e-9, "{p:?}");
    }

    #[test]
    fn one_point_is_refused() {
        let s = [Sample {
            velocity_m_s: 50.0,
            replicates: vec![0.01],
        }];
        assert!(predict(&s, &ext(Abscissa::Speed, 1))
            .unwrap_err()
            .to_string()
            .contains("test points"));
    }
}

//! Roger's approximation: Q(p) ≈ A0 + A1 p + A2 p² + Σ_l A_{l+2} p/(p + γ_l), A0 = Q(0), the other
//! matrices real and fitted element by element by linear least squares over the nonzero k.
//! Per-element weights constant in k do not change a per-element fit, so one design matrix serves
//! every element. Lags are given, or chosen automatically by a search over geometric
//! sequences γ_1 … γ_n in [0.05, 3] k_max that minimises the weighted fit error.

use super::{least_squares, report, FitReport, GafTable, RfaSettings};
use crate::aero::error::AeroError;
use crate::aero::gaf::{from_real_rows, real_rows};
use crate::aero::C64;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RogerFit {
    pub lags: Vec<f64>,
    pub a0: Vec<Vec<f64>>,
    pub a1: Vec<Vec<f64>>,
    pub a2: Vec<Vec<f64>>,
    /// One matrix per lag.
    pub a_lag: Vec<Vec<Vec<f64>>>,
    pub report: FitReport,
}

/// Design matrix over the nonzero k: rows [Re at k_1.., Im at k_1..], columns [A1, A2, lags].
fn design(k: &[f64], lags: &[f64]) -> DMatrix<f64> {
    let nk = k.len();
    let mut a = DMatrix::zeros(2 * nk, 2 + lags.len());
    for (r, &kv) in k.iter().enumerate() {
        a[(r, 1)] = -kv * kv;
        a[(nk + r, 0)] = kv;
        for (l, &g) in lags.iter().enumerate() {
            let t = super::lag_term(kv, g);
            a[(r, 2 + l)] = t.re;
            a[(nk + r, 2 + l)] = t.im;
        }
    }
    a
}

struct Raw {
    a0: DMatrix<f64>,
    coef: DMatrix<f64>, // (2 + n_lags) × n²
}

fn fit_raw(table: &GafTable, lags: &[f64]) -> Result<Raw, AeroError> {
    let n = table.n();
    let ks = &table.k[1..];
    let a = design(ks, lags);
    let nk = ks.len();
    let a0 = table.q[0].map(|v| v.re);
    let mut b = DMatrix::zeros(2 * nk, n * n);
    for (r, q) in table.q[1..].iter().enumerate() {
        for j in 0..n {
            for i in 0..n {
                b[(r, i + n * j)] = q[(i, j)].re - a0[(i, j)];
                b[(nk + r, i + n * j)] = q[(i, j)].im;
            }
        }
    }
    let coef = least_squares(&a, &b, "Roger fit")?;
    Ok(Raw { a0, coef })
}

fn eval_raw(raw: &Raw, n: usize, lags: &[f64], k: f64) -> DMatrix<C64> {
    let p = C64::new(0.0, k);
    DMatrix::from_fn(n, n, |i, j| {
        let c = raw.coef.column(i + n * j);
        let mut v = C64::new(raw.a0[(i, j)], 0.0) + p * c[0] + p * p * c[1];
        for (l, &g) in lags.iter().enumerate() {
            v += super::lag_term(k, g) * c[2 + l];
        }
        v
    })
}

/// Weighted squared error of a fit over the table.
fn cost(raw: &Raw, table: &GafTable, lags: &[f64], w: &DMatrix<f64>) -> f64 {
    let n = table.n();
    let mut c = 0.0;
    for (k, q) in table.k.iter().zip(&table.q) {
        let f = eval_raw(raw, n, lags, *k);
        for i in 0..n {
            for j in 0..n {
                c += (w[(i, j)] * (f[(i, j)] - q[(i, j)]).norm()).powi(2);
            }
        }
    }
    c
}

/// Geometric sequence of `n` lags from g0 to g1.
pub fn geometric(n: usize, g0: f64, g1: f64) -> Vec<f64> {
    if n == 1 {
        return vec![(g0 * g1).sqrt()];
    }
    (0..n).map(|l| g0 * (g1 / g0).powf(l as f64 / (n - 1) as f64)).collect()
}

/// Lags by search: the geometric sequence in [0.05, 3] k_max with the smallest weighted Roger error.
pub fn choose_lags(table: &GafTable, settings: &RfaSettings) -> Result<Vec<f64>, AeroError> {
    if let Some(l) = &settings.lags {
        return Ok(l.clone());
    }
    let kmax = table.k.iter().cloned().fold(0.0, f64::max);
    let w = table.weights(settings.weighting, settings.significance);
    let n = settings.n_lags;
    let grid: Vec<f64> = (0..16).map(|i| kmax * 0.05 * 60f64.powf(i as f64 / 15.0)).collect();
    let mut best: Option<(f64, Vec<f64>)> = None;
    for (a, &g0) in grid.iter().enumerate() {
        for &g1 in &grid[a..] {
            if n > 1 && g1 <= g0 {
                continue;
            }
            let lags = geometric(n, g0, g1);
            let Ok(raw) = fit_raw(table, &lags) else { continue };
            let c = cost(&raw, table, &lags, &w);
            if c.is_finite() && best.as_ref().is_none_or(|b| c < b.0) {
                best = Some((c, lags));
            }
            if n == 1 {
                break;
            }
        }
    }
    best.map(|b| b.1).ok_or_else(|| AeroError::SingularFit {
        what: "Roger lag search".into(),
    })
}

impl RogerFit {
    pub fn fit(table: &GafTable, lags: &[f64], settings: &RfaSettings) -> Result<RogerFit, AeroError> {
        table.check(2 + lags.len())?;
        let n = table.n();
        let raw = fit_raw(table, lags)?;
        let m = |row: usize| DMatrix::from_fn(n, n, |i, j| raw.coef[(row, i + n * j)]);
        let rep = report("roger", lags, table, settings.significance, 0, |k| {
            eval_raw(&raw, n, lags, k)
        });
        Ok(RogerFit {
            lags: lags.to_vec(),
            a0: real_rows(&raw.a0),
            a1: real_rows(&m(0)),
            a2: real_rows(&m(1)),
            a_lag: (0..lags.len()).map(|l| real_rows(&m(2 + l))).collect(),
            report: rep,
        })
    }

    /// Q̃(p) at p = ik.
    pub fn eval(&self, k: f64) -> DMatrix<C64> {
        let p = C64::new(0.0, k);
        let a0 = from_real_rows(&self.a0);
        let a1 = from_real_rows(&self.a1);
        let a2 = from_real_rows(&self.a2);
        let mut q = a0.map(|v| C64::new(v, 0.0)) + a1.map(|v| p * v) + a2.map(|v| p * p * v);
        for (l, &g) in self.lags.iter().enumerate() {
            let t = super::lag_term(k, g);
            q += from_real_rows(&self.a_lag[l]).map(|v| t * v);
        }
        q
    }
}

//! Karpel's minimum-state approximation (Karpel 1982; Tiffany & Adams 1988):
//!   Q(p) ≈ A0 + A1 p + A2 p² + D (pI − R)⁻¹ E p,   R = −diag(γ),  A0 = Q(0)   (paper eq 21)
//! fitted by alternating least squares: with E fixed, each row of D is linear; with D fixed, each
//! column of E is. A1 and A2 are eliminated exactly (variable projection): for every element the
//! residual is projected off span{i k, −k²}, which is the same projection for every element since
//! the weights are constant in k. Each half-step is then a small n_lag × n_lag normal-equation
//! solve per row (column). The start is Roger's fit with the same lags, each lag matrix split by
//! its leading singular pair.
//!
//! Time domain (docs/physics.md): ẋ_a = (V/b) R x_a + E q̇,
//!   f̄ = q∞ [A0 q + (b/V) A1 q̇ + (b/V)² A2 q̈ + D x_a].

use super::roger::RogerFit;
use super::{report, FitReport, GafTable, RfaSettings};
use crate::aero::error::AeroError;
use crate::aero::gaf::{from_real_rows, real_rows};
use crate::aero::C64;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MinimumStateFit {
    /// γ_l > 0; R = −diag(γ).
    pub lags: Vec<f64>,
    pub a0: Vec<Vec<f64>>,
    pub a1: Vec<Vec<f64>>,
    pub a2: Vec<Vec<f64>>,
    /// n × n_lags
    pub d: Vec<Vec<f64>>,
    /// n_lags × n
    pub e: Vec<Vec<f64>>,
    pub report: FitReport,
}

/// Projected data of the fit (see the module doc).
struct Projected {
    n: usize,
    nl: usize,
    /// G[l][m] = τ̂_l · τ̂_m
    g: DMatrix<f64>,
    /// h[(i, j)][l] = τ̂_l · b̂_ij
    h: Vec<DVector<f64>>,
    /// b̂_ij · b̂_ij
    bb: DMatrix<f64>,
    w2: DMatrix<f64>,
}

/// Real stacking [Re over k_1..; Im over k_1..] of a function of the nonzero k, each k's rows scaled by
/// its weight `wk` (the fit minimises the weighted residual; all ones without `GafTable::k_weights`).
fn stack(ks: &[f64], wk: &[f64], f: impl Fn(f64) -> C64) -> DVector<f64> {
    let nk = ks.len();
    let mut v = DVector::zeros(2 * nk);
    for (r, &k) in ks.iter().enumerate() {
        let z = f(k);
        v[r] = wk[r] * z.re;
        v[nk + r] = wk[r] * z.im;
    }
    v
}

/// Coefficients (a2, a1) of the weighted least-squares fit of a stacked vector by the A2 and A1 columns
/// (−k² real, k imaginary, both scaled by the k weights).
fn a2_a1(ks: &[f64], wk: &[f64], v: &DVector<f64>) -> (f64, f64) {
    let nk = ks.len();
    let s4: f64 = ks.iter().zip(wk).map(|(k, w)| (w * k * k).powi(2)).sum();
    let s2: f64 = ks.iter().zip(wk).map(|(k, w)| (w * k).powi(2)).sum();
    let a2: f64 = ks
        .iter()
        .zip(wk)
        .enumerate()
        .map(|(r, (k, w))| -w * k * k * v[r])
        .sum::<f64>()
        / s4;
    let a1: f64 = ks
        .iter()
        .zip(wk)
        .enumerate()
        .map(|(r, (k, w))| w * k * v[nk + r])
        .sum::<f64>()
        / s2;
    (a2, a1)
}

/// Project off span{(−k² real), (k imaginary)}: the A2 and A1 columns.
fn project(ks: &[f64], wk: &[f64], v: &DVector<f64>) -> DVector<f64> {
    let nk = ks.len();
    let mut out = v.clone();
    let (a2, a1) = a2_a1(ks, wk, v);
    for (r, (k, w)) in ks.iter().zip(wk).enumerate() {
        out[r] -= a2 * (-w * k * k);
        out[nk + r] -= a1 * w * k;
    }
    out
}

fn residual_data(table: &GafTable, wk: &[f64], i: usize, j: usize) -> DVector<f64> {
    let ks = &table.k[1..];
    let a0 = table.q[0][(i, j)].re;
    let nk = ks.len();
    let mut v = DVector::zeros(2 * nk);
    for (r, q) in table.q[1..].iter().enumerate() {
        v[r] = wk[r] * (q[(i, j)].re - a0);
        v[nk + r] = wk[r] * q[(i, j)].im;
    }
    v
}

impl Projected {
    fn new(table: &GafTable, lags: &[f64], w: &DMatrix<f64>) -> Projected {
        let n = table.n();
        let nl = lags.len();
        let ks = &table.k[1..];
        let wk = table.nonzero_k_weights();
        let tau: Vec<DVector<f64>> = lags
            .iter()
            .map(|&g| project(ks, &wk, &stack(ks, &wk, |k| super::lag_term(k, g))))
            .collect();
        let g = DMatrix::from_fn(nl, nl, |l, m| tau[l].dot(&tau[m]));
        let mut h = Vec::with_capacity(n * n);
        let mut bb = DMatrix::zeros(n, n);
        for j in 0..n {
            for i in 0..n {
                let b = project(ks, &wk, &residual_data(table, &wk, i, j));
                bb[(i, j)] = b.dot(&b);
                h.push(DVector::from_fn(nl, |l, _| tau[l].dot(&b)));
            }
        }
        Projected {
            n,
            nl,
            g,
            h,
            bb,
            w2: w.map(|v| v * v),
        }
    }

    fn h(&self, i: usize, j: usize) -> &DVector<f64> {
        &self.h[i + self.n * j]
    }

    /// Weighted cost Σ W² ‖b̂ − Σ_l D_il E_lj τ̂_l‖².
    fn cost(&self, d: &DMatrix<f64>, e: &DMatrix<f64>) -> f64 {
        let mut c = 0.0;
        for i in 0..self.n {
            for j in 0..self.n {
                let cv = DVector::from_fn(self.nl, |l, _| d[(i, l)] * e[(l, j)]);
                let r = self.bb[(i, j)] - 2.0 * cv.dot(self.h(i, j)) + (cv.transpose() * &self.g * &cv)[0];
                c += self.w2[(i, j)] * r.max(0.0);
            }
        }
        c
    }

    /// Solve (Σ w² (x xᵀ) ∘ G) y = Σ w² x ∘ h over the given (x, w², h) triples.
    fn solve(&self, terms: impl Iterator<Item = (DVector<f64>, f64, DVector<f64>)>) -> Option<DVector<f64>> {
        let mut m = DMatrix::<f64>::zeros(self.nl, self.nl);
        let mut r = DVector::<f64>::zeros(self.nl);
        for (x, w2, h) in terms {
            m += (&x * x.transpose()).component_mul(&self.g) * w2;
            r += x.component_mul(&h) * w2;
        }
        let scale = m.diagonal().max();
        if scale.is_nan() || scale <= 0.0 {
            return Some(DVector::zeros(self.nl));
        }
        // a tiny ridge keeps a lag the data do not excite from making the system singular
        for l in 0..self.nl {
            m[(l, l)] += 1e-13 * scale;
        }
        m.cholesky().map(|c| c.solve(&r))
    }
}

/// Smallest ratio between two lag roots the automatic choice accepts.
pub const MIN_LAG_RATIO: f64 = 1.25;

/// Result of the alternating least squares: D, E, iterations, weighted cost, converged, and the
/// last relative change of the cost (what a "did not converge" message reports).
type AlsResult = (DMatrix<f64>, DMatrix<f64>, usize, f64, bool, f64);

/// Alternating least squares from Roger's start: (D, E, iterations, weighted cost, converged).
fn als(
    table: &GafTable,
    lags: &[f64],
    settings: &RfaSettings,
    w: &DMatrix<f64>,
    max_iterations: usize,
    tolerance: f64,
) -> Result<AlsResult, AeroError> {
    let nl = lags.len();
    let n = table.n();
    let roger = RogerFit::fit(table, lags, settings)?;
    // start: A_l ≈ σ u vᵀ → D[:, l] = σ u, E[l, :] = vᵀ
    let mut d = DMatrix::<f64>::zeros(n, nl);
    let mut e = DMatrix::<f64>::zeros(nl, n);
    for l in 0..nl {
        let a = from_real_rows(&roger.a_lag[l]);
        let svd = a.svd(true, true);
        let (Some(u), Some(vt)) = (svd.u.as_ref(), svd.v_t.as_ref()) else {
            return Err(AeroError::SingularFit {
                what: "minimum-state start".into(),
            });
        };
        let imax = svd.singular_values.imax();
        let s = svd.singular_values[imax];
        for i in 0..n {
            d[(i, l)] = s * u[(i, imax)];
            e[(l, i)] = vt[(imax, i)];
        }
    }
    let p = Projected::new(table, lags, w);
    let singular = || AeroError::SingularFit {
        what: "minimum-state alternating least squares".into(),
    };
    let mut cost = p.cost(&d, &e);
    let mut iterations = 0;
    let mut change = f64::INFINITY;
    while iterations < max_iterations {
        iterations += 1;
        // rows of D with E fixed
        for i in 0..n {
            let row = p
                .solve((0..n).map(|j| (e.column(j).into_owned(), p.w2[(i, j)], p.h(i, j).clone())))
                .ok_or_else(singular)?;
            d.row_mut(i).copy_from(&row.transpose());
        }
        // columns of E with D fixed
        for j in 0..n {
            let col = p
                .solve((0..n).map(|i| (d.row(i).transpose(), p.w2[(i, j)], p.h(i, j).clone())))
                .ok_or_else(singular)?;
            e.column_mut(j).copy_from(&col);
        }
        // fix the scale freedom D diag(s), diag(1/s) E: unit rows of E
        for l in 0..nl {
            let s = e.row(l).norm();
            if s > 0.0 {
                e.row_mut(l).scale_mut(1.0 / s);
                d.column_mut(l).scale_mut(s);
            }
        }
        let c = p.cost(&d, &e);
        change = (cost - c).abs() / cost.max(f64::MIN_POSITIVE);
        cost = c;
        if change <= tolerance || cost <= 1e-28 {
            return Ok((d, e, iterations, cost, true, change));
        }
    }
    Ok((d, e, iterations, cost, false, change))
}

/// Lags for the minimum-state fit: the best geometric sequence of a coarse search (by the
/// weighted minimum-state cost), refined lag by lag by a shrinking multiplicative pattern
/// search. Neighbouring lags are kept at least a factor `MIN_LAG_RATIO` apart: nearly equal
/// lags fit marginally better but make D and E large and cancelling (an ill-conditioned
/// state space). Roger is then reported with the same lags.
pub fn choose_lags(table: &GafTable, settings: &RfaSettings) -> Result<Vec<f64>, AeroError> {
    if let Some(l) = &settings.lags {
        return Ok(l.clone());
    }
    let n = settings.n_lags;
    table.check(2 + n)?;
    let w = table.weights(settings.weighting, settings.significance);
    let kmax = table.k.iter().cloned().fold(0.0, f64::max);
    let eval = |lags: &[f64]| -> f64 {
        match als(table, lags, settings, &w, 200, 1e-6) {
            Ok((_, _, _, c, _, _)) if c.is_finite() => c,
            _ => f64::INFINITY,
        }
    };
    let grid: Vec<f64> = (0..10).map(|i| kmax * 0.05 * 60f64.powf(i as f64 / 9.0)).collect();
    let mut best = (f64::INFINITY, Vec::new());
    for (a, &g0) in grid.iter().enumerate() {
        for &g1 in &grid[a..] {
            if n > 1 && g1 < g0 * MIN_LAG_RATIO.powi(n as i32 - 1) {
                continue;
            }
            let lags = super::roger::geometric(n, g0, g1);
            let c = eval(&lags);
            if c < best.0 {
                best = (c, lags);
            }
            if n == 1 {
                break;
            }
        }
    }
    if !best.0.is_finite() {
        return Err(AeroError::SingularFit {
            what: "minimum-state lag search".into(),
        });
    }
    let mut step = 1.3;
    while step > 1.02 {
        let mut improved = false;
        for l in 0..n {
            for f in [step, 1.0 / step] {
                let mut t = best.1.clone();
                t[l] *= f;
                if t[..l]
                    .iter()
                    .chain(&t[l + 1..])
                    .any(|&g| g.max(t[l]) < MIN_LAG_RATIO * g.min(t[l]))
                {
                    continue;
                }
                let c = eval(&t);
                if c < best.0 {
                    best = (c, t);
                    improved = true;
                }
            }
        }
        if !improved {
            step = step.sqrt();
        }
    }
    let mut lags = best.1;
    lags.sort_by(f64::total_cmp);
    Ok(lags)
}

impl MinimumStateFit {
    /// The fit with the smallest worst-element error over the reweighting passes. A pass whose
    /// alternating least squares does not converge ends the reweighting and the best earlier pass is
    /// kept; only a first pass that does not converge is an error.
    pub fn fit(table: &GafTable, lags: &[f64], settings: &RfaSettings) -> Result<MinimumStateFit, AeroError> {
        Self::fit_passes(table, lags, settings, true)
    }

    /// As `fit`, but an unconverged first pass is kept too (its report says how good it is): the loop's
    /// aero model judges a fit by its errors, not by whether the iteration met its tolerance.
    pub fn fit_lenient(table: &GafTable, lags: &[f64], settings: &RfaSettings) -> Result<MinimumStateFit, AeroError> {
        Self::fit_passes(table, lags, settings, false)
    }

    fn fit_passes(
        table: &GafTable,
        lags: &[f64],
        settings: &RfaSettings,
        need_convergence: bool,
    ) -> Result<MinimumStateFit, AeroError> {
        table.check(2 + lags.len())?;
        let base = table.weights(settings.weighting, settings.significance);
        let mut w = base.clone();
        let mut best: Option<MinimumStateFit> = None;
        // Least squares spreads the error; a few passes that raise the weight of the elements
        // with the largest relative error (w ← w (e/ē)^½) lower the worst element's error, which
        // is what the fit report (and a loop that must hold every element) judges.
        for _pass in 0..=settings.reweight_passes {
            let (d, e, iterations, _cost, converged, change) =
                als(table, lags, settings, &w, settings.max_iterations, settings.tolerance)?;
            if !converged && best.is_some() {
                break;
            }
            if !converged && need_convergence {
                return Err(AeroError::NoConvergence {
                    what: format!("minimum-state RFA with {} lags (alternating least squares)", lags.len()),
                    iterations,
                    change,
                    tolerance: settings.tolerance,
                });
            }
            let fit = Self::finish(table, lags, settings, d, e, iterations);
            if !converged {
                // lenient: the unconverged first pass is the fit; reweighting it would not converge either
                return Ok(fit);
            }
            let err = crate::aero::gaf::from_real_rows(&fit.report.max_rel_error);
            let sig = fit.report.significant.clone();
            let (mut sum, mut count) = (0.0, 0.0);
            for i in 0..err.nrows() {
                for j in 0..err.ncols() {
                    if sig[i][j] {
                        sum += err[(i, j)];
                        count += 1.0;
                    }
                }
            }
            let mean = if count > 0.0 { sum / count } else { 0.0 };
            if best
                .as_ref()
                .is_none_or(|b| fit.report.worst_max_rel_error < b.report.worst_max_rel_error)
            {
                best = Some(fit);
            }
            if mean <= 0.0 {
                break;
            }
            for i in 0..w.nrows() {
                for j in 0..w.ncols() {
                    if sig[i][j] {
                        w[(i, j)] *= (err[(i, j)] / mean).max(0.25).sqrt();
                    }
                }
            }
        }
        best.ok_or_else(|| AeroError::SingularFit {
            what: "minimum-state RFA".into(),
        })
    }

    /// A1, A2 from the element-wise projection, then the report.
    fn finish(
        table: &GafTable,
        lags: &[f64],
        settings: &RfaSettings,
        d: DMatrix<f64>,
        e: DMatrix<f64>,
        iterations: usize,
    ) -> MinimumStateFit {
        let n = table.n();
        let ks = &table.k[1..];
        let wk = table.nonzero_k_weights();
        let mut a1 = DMatrix::zeros(n, n);
        let mut a2 = DMatrix::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                let mut b = residual_data(table, &wk, i, j);
                for (l, &g) in lags.iter().enumerate() {
                    b -= stack(ks, &wk, |k| super::lag_term(k, g)) * (d[(i, l)] * e[(l, j)]);
                }
                (a2[(i, j)], a1[(i, j)]) = a2_a1(ks, &wk, &b);
            }
        }
        let a0 = table.q[0].map(|v| v.re);
        let rep = report("minimum-state", lags, table, settings.significance, iterations, |k| {
            eval_parts(&a0, &a1, &a2, &d, &e, lags, C64::new(0.0, k))
        });
        MinimumStateFit {
            lags: lags.to_vec(),
            a0: real_rows(&a0),
            a1: real_rows(&a1),
            a2: real_rows(&a2),
            d: real_rows(&d),
            e: real_rows(&e),
            report: rep,
        }
    }

    /// Q̃(p) = A0 + A1 p + A2 p² + D (pI − R)⁻¹ E p at p = ik.
    pub fn eval(&self, k: f64) -> DMatrix<C64> {
        self.eval_p(C64::new(0.0, k))
    }

    /// Q̃ at any complex p (e.g. for p-k or root locus).
    pub fn eval_p(&self, p: C64) -> DMatrix<C64> {
        let m = from_real_rows;
        eval_parts(
            &m(&self.a0),
            &m(&self.a1),
            &m(&self.a2),
            &m(&self.d),
            &m(&self.e),
            &self.lags,
            p,
        )
    }

    /// The time-domain aero model at flight speed V (m/s), density ρ (kg/m³), semi-chord b (m).
    #[allow(non_snake_case)]
    pub fn state_space(&self, speed_m_s: f64, density_kg_m3: f64, b_ref_m: f64) -> AeroStateSpace {
        let q_dyn_pa = 0.5 * density_kg_m3 * speed_m_s * speed_m_s;
        let tb = b_ref_m / speed_m_s;
        let scale = |rows: &[Vec<f64>], s: f64| real_rows(&(from_real_rows(rows) * s));
        AeroStateSpace {
            speed_m_s,
            density_kg_m3,
            b_ref_m,
            q_dyn_pa,
            lag_rates_1_s: self.lags.iter().map(|g| -g / tb).collect(),
            e: self.e.clone(),
            k0: scale(&self.a0, q_dyn_pa),
            k1: scale(&self.a1, q_dyn_pa * tb),
            k2: scale(&self.a2, q_dyn_pa * tb * tb),
            c: scale(&self.d, q_dyn_pa),
        }
    }
}

/// A0 + A1 p + A2 p² + D diag(p/(p + γ)) E.
fn eval_parts(
    a0: &DMatrix<f64>,
    a1: &DMatrix<f64>,
    a2: &DMatrix<f64>,
    d: &DMatrix<f64>,
    e: &DMatrix<f64>,
    lags: &[f64],
    p: C64,
) -> DMatrix<C64> {
    let c = |m: &DMatrix<f64>| m.map(|v| C64::new(v, 0.0));
    let lag = DMatrix::from_diagonal(&DVector::from_iterator(lags.len(), lags.iter().map(|&g| p / (p + g))));
    c(a0) + c(a1) * p + c(a2) * (p * p) + c(d) * lag * c(e)
}

/// ẋ_a = diag(lag_rates) x_a + E q̇;  f̄ = K0 q + K1 q̇ + K2 q̈ + C x_a  (SI, at one V and ρ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AeroStateSpace {
    pub speed_m_s: f64,
    pub density_kg_m3: f64,
    pub b_ref_m: f64,
    pub q_dyn_pa: f64,
    /// (V/b) R: −γ_l V/b (1/s).
    pub lag_rates_1_s: Vec<f64>,
    pub e: Vec<Vec<f64>>,
    /// q∞ A0, q∞ (b/V) A1, q∞ (b/V)² A2, q∞ D.
    pub k0: Vec<Vec<f64>>,
    pub k1: Vec<Vec<f64>>,
    pub k2: Vec<Vec<f64>>,
    pub c: Vec<Vec<f64>>,
}

impl AeroStateSpace {
    /// As an LTI block: inputs [q; q̇; q̈] (3n), outputs f̄ (n), states x_a (feeds through K0, K1, K2).
    pub fn lti(&self) -> crate::lti::StateSpace {
        let e = from_real_rows(&self.e);
        let (nl, n) = e.shape();
        let mut b = DMatrix::zeros(nl, 3 * n);
        b.view_mut((0, n), (nl, n)).copy_from(&e);
        let mut d = DMatrix::zeros(n, 3 * n);
        d.view_mut((0, 0), (n, n)).copy_from(&from_real_rows(&self.k0));
        d.view_mut((0, n), (n, n)).copy_from(&from_real_rows(&self.k1));
        d.view_mut((0, 2 * n), (n, n)).copy_from(&from_real_rows(&self.k2));
        crate::lti::StateSpace {
            a: DMatrix::from_diagonal(&DVector::from_column_slice(&self.lag_rates_1_s)),
            b,
            c: from_real_rows(&self.c),
            d,
        }
    }

    /// Frequency response f̄/q at angular frequency ω (rad/s): q∞ Q̃(i ω b/V).
    pub fn response(&self, omega: f64) -> DMatrix<C64> {
        let s = C64::new(0.0, omega);
        let c = |m: &[Vec<f64>]| from_real_rows(m).map(|v| C64::new(v, 0.0));
        let lag = DMatrix::from_diagonal(&DVector::from_iterator(
            self.lag_rates_1_s.len(),
            self.lag_rates_1_s.iter().map(|&r| s / (s - r)),
        ));
        c(&self.k0) + c(&self.k1) * s + c(&self.k2) * (s * s) + c(&self.c) * lag * c(&self.e)
    }
}

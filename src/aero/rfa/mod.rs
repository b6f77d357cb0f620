//! Rational function approximations of Q(ik) in the Laplace variable p = s b / V (paper eq 21;
//! docs/physics.md): Roger's (one lag matrix per lag root) and Karpel's minimum-state
//! (Q ≈ A0 + A1 p + A2 p² + D (pI − R)⁻¹ E p, R = −diag(γ)). Both fit A0 = Q(0) exactly, so the
//! k list must start at 0. Errors are reported per element over the k list, relative to the
//! element's largest magnitude max_k |Q_ij(ik)| (a pointwise relative error is meaningless where
//! an element crosses zero).

pub mod minimum_state;
pub mod roger;

pub use minimum_state::{AeroStateSpace, MinimumStateFit};
pub use roger::RogerFit;

use super::error::{invalid, AeroError};
use super::C64;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// How elements are weighted in the fits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Weighting {
    /// 1 / max_k |Q_ij| (floored at `significance` × max |Q|): every element fitted to the same
    /// relative accuracy.
    #[default]
    Relative,
    /// All elements alike (absolute error).
    Uniform,
}

fn d_lags() -> usize {
    4
}
fn d_tol() -> f64 {
    1e-7
}
fn d_iter() -> usize {
    5000
}
fn d_sig() -> f64 {
    0.01
}
fn d_reweight() -> usize {
    15
}

/// RFA settings (the `[aero.rfa]` table of a case).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RfaSettings {
    /// Number of lag roots (aerodynamic lag states of the minimum-state model).
    #[serde(default = "d_lags")]
    pub n_lags: usize,
    /// Lag roots γ_l > 0 (in units of k); chosen automatically when absent.
    #[serde(default)]
    pub lags: Option<Vec<f64>>,
    /// Minimum-state alternating least squares: stop when the weighted cost changes by less
    /// than this fraction between iterations.
    #[serde(default = "d_tol")]
    pub tolerance: f64,
    #[serde(default = "d_iter")]
    pub max_iterations: usize,
    #[serde(default)]
    pub weighting: Weighting,
    /// An element is significant when max_k |Q_ij| >= significance × max |Q|.
    #[serde(default = "d_sig")]
    pub significance: f64,
    /// Minimum-state refits that raise the weights of the worst-fitted elements (0: plain
    /// weighted least squares); the fit with the smallest worst-element error is kept.
    #[serde(default = "d_reweight")]
    pub reweight_passes: usize,
}

impl Default for RfaSettings {
    fn default() -> Self {
        RfaSettings {
            n_lags: d_lags(),
            lags: None,
            tolerance: d_tol(),
            max_iterations: d_iter(),
            weighting: Weighting::Relative,
            significance: d_sig(),
            reweight_passes: d_reweight(),
        }
    }
}

impl RfaSettings {
    pub fn validate(&self) -> Result<(), AeroError> {
        if self.n_lags == 0 || self.n_lags > 20 {
            return Err(invalid("rfa.n_lags", self.n_lags, "must be in 1..=20"));
        }
        if let Some(l) = &self.lags {
            if l.len() != self.n_lags {
                return Err(invalid(
                    "rfa.lags",
                    format!("{} values", l.len()),
                    format!("must give n_lags = {} values", self.n_lags),
                ));
            }
            for (i, &g) in l.iter().enumerate() {
                if !(g.is_finite() && g > 0.0) {
                    return Err(invalid(format!("rfa.lags[{}]", i + 1), g, "must be finite and > 0"));
                }
                if l[..i].contains(&g) {
                    return Err(invalid(format!("rfa.lags[{}]", i + 1), g, "lag roots must differ"));
                }
            }
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(invalid("rfa.tolerance", self.tolerance, "must be finite and > 0"));
        }
        if self.max_iterations == 0 {
            return Err(invalid("rfa.max_iterations", 0, "must be >= 1"));
        }
        if self.reweight_passes > 50 {
            return Err(invalid(
                "rfa.reweight_passes",
                self.reweight_passes,
                "must be in 0..=50",
            ));
        }
        if !(self.significance.is_finite() && (0.0..1.0).contains(&self.significance)) {
            return Err(invalid("rfa.significance", self.significance, "must be in [0, 1)"));
        }
        Ok(())
    }
}

/// Tabulated Q(ik) at one Mach number.
#[derive(Debug, Clone)]
pub struct GafTable {
    pub k: Vec<f64>,
    pub q: Vec<DMatrix<C64>>,
    /// Weight of each k in the minimum-state fit (same length as `k`; None: all alike). The loop's aero
    /// model weights the flutter region above the high-k tail that only has to keep the loop stable.
    pub k_weights: Option<Vec<f64>>,
}

impl GafTable {
    /// Check the table is fit for an RFA with `n_lags` lags: starts at k = 0, enough k values.
    pub fn check(&self, n_params: usize) -> Result<(), AeroError> {
        if self.k.len() != self.q.len() || self.k.is_empty() {
            return Err(invalid(
                "reduced_frequencies",
                format!("{} values", self.k.len()),
                "no GAFs to fit",
            ));
        }
        if self.k[0] != 0.0 {
            return Err(invalid(
                "reduced_frequencies[1]",
                self.k[0],
                "the RFA fits A0 = Q(0) exactly: the k list must start at 0",
            ));
        }
        if let Some(w) = &self.k_weights {
            if w.len() != self.k.len() || w.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(invalid(
                    "k_weights",
                    format!("{} values", w.len()),
                    format!("need one finite weight > 0 per k ({})", self.k.len()),
                ));
            }
        }
        let n_eq = 2 * (self.k.len() - 1);
        if n_eq < n_params {
            return Err(invalid(
                "reduced_frequencies",
                format!("{} values", self.k.len()),
                format!(
                    "too few for the fit: {n_params} real unknowns per element need at least {} nonzero k values",
                    n_params.div_ceil(2)
                ),
            ));
        }
        Ok(())
    }

    pub fn n(&self) -> usize {
        self.q[0].nrows()
    }

    /// The k weights of the nonzero k (ones when none are given).
    pub fn nonzero_k_weights(&self) -> Vec<f64> {
        match &self.k_weights {
            Some(w) => w[1..].to_vec(),
            None => vec![1.0; self.k.len().saturating_sub(1)],
        }
    }

    /// max_k w_k |Q_ij(ik)| per element (w_k the k weights, 1 without them).
    pub fn element_scale(&self) -> DMatrix<f64> {
        let n = self.n();
        let w = self.k_weights.clone().unwrap_or_else(|| vec![1.0; self.k.len()]);
        DMatrix::from_fn(n, n, |i, j| {
            self.q
                .iter()
                .zip(&w)
                .map(|(m, w)| w * m[(i, j)].norm())
                .fold(0.0, f64::max)
        })
    }

    /// Per-element weights of the fits.
    pub fn weights(&self, w: Weighting, significance: f64) -> DMatrix<f64> {
        let s = self.element_scale();
        let max = s.max();
        match w {
            Weighting::Uniform => s.map(|_| 1.0 / max.max(f64::MIN_POSITIVE)),
            Weighting::Relative => {
                let floor = (significance * max).max(1e-12 * max).max(f64::MIN_POSITIVE);
                s.map(|v| 1.0 / v.max(floor))
            }
        }
    }
}

/// Fit errors per element over the k list, relative to max_k |Q_ij|.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    pub method: String,
    pub lags: Vec<f64>,
    /// max_k |Q̃_ij − Q_ij| / max_k |Q_ij|.
    pub max_rel_error: Vec<Vec<f64>>,
    /// sqrt(mean_k |Q̃_ij − Q_ij|²) / max_k |Q_ij|.
    pub rms_rel_error: Vec<Vec<f64>>,
    /// max_k |Q_ij| >= significance × max |Q|.
    pub significant: Vec<Vec<bool>>,
    pub significance: f64,
    /// Worst max_rel_error over the significant elements, and where (1-based row, column).
    pub worst_max_rel_error: f64,
    pub worst_element: [usize; 2],
    /// Worst rms_rel_error over the significant elements.
    pub worst_rms_rel_error: f64,
    /// Iterations the fit took (minimum state), 0 for a direct fit.
    pub iterations: usize,
}

/// Compare a model `eval(k)` with the table.
pub fn report(
    method: &str,
    lags: &[f64],
    table: &GafTable,
    significance: f64,
    iterations: usize,
    eval: impl Fn(f64) -> DMatrix<C64>,
) -> FitReport {
    let n = table.n();
    let scale = table.element_scale();
    let max = scale.max();
    let mut emax = DMatrix::<f64>::zeros(n, n);
    let mut erms = DMatrix::<f64>::zeros(n, n);
    // with k weights, errors and scales are both weighted (what the fit minimised)
    let wk = table.k_weights.clone().unwrap_or_else(|| vec![1.0; table.k.len()]);
    for ((k, q), w) in table.k.iter().zip(&table.q).zip(&wk) {
        let f = eval(*k);
        for i in 0..n {
            for j in 0..n {
                let e = w * (f[(i, j)] - q[(i, j)]).norm();
                emax[(i, j)] = emax[(i, j)].max(e);
                erms[(i, j)] += e * e;
            }
        }
    }
    let nk = table.k.len() as f64;
    let mut worst = (0.0, [1, 1], 0.0);
    let mut sig = vec![vec![false; n]; n];
    for i in 0..n {
        for j in 0..n {
            let s = scale[(i, j)].max(f64::MIN_POSITIVE);
            emax[(i, j)] /= s;
            erms[(i, j)] = (erms[(i, j)] / nk).sqrt() / s;
            sig[i][j] = scale[(i, j)] >= significance * max && scale[(i, j)] > 0.0;
            if sig[i][j] {
                if emax[(i, j)] > worst.0 {
                    worst.0 = emax[(i, j)];
                    worst.1 = [i + 1, j + 1];
                }
                worst.2 = f64::max(worst.2, erms[(i, j)]);
            }
        }
    }
    FitReport {
        method: method.to_string(),
        lags: lags.to_vec(),
        max_rel_error: super::gaf::real_rows(&emax),
        rms_rel_error: super::gaf::real_rows(&erms),
        significant: sig,
        significance,
        worst_max_rel_error: worst.0,
        worst_element: worst.1,
        worst_rms_rel_error: worst.2,
        iterations,
    }
}

/// Solve min ‖A x − b‖ for several right-hand sides by SVD; an error if A is rank deficient.
pub fn least_squares(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>, AeroError> {
    // Column scaling keeps the SVD's rank decision independent of the units of each unknown.
    let scale: Vec<f64> = (0..a.ncols())
        .map(|j| {
            let n = a.column(j).norm();
            if n > 0.0 {
                1.0 / n
            } else {
                1.0
            }
        })
        .collect();
    let mut asc = a.clone();
    for (j, s) in scale.iter().enumerate() {
        asc.column_mut(j).scale_mut(*s);
    }
    let svd = asc.svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    if smax.is_nan() || smax <= 0.0 || smin <= 1e-12 * smax {
        return Err(AeroError::SingularFit { what: what.to_string() });
    }
    let mut x = svd
        .solve(b, 0.0)
        .map_err(|_| AeroError::SingularFit { what: what.to_string() })?;
    for (j, s) in scale.iter().enumerate() {
        x.row_mut(j).scale_mut(*s);
    }
    Ok(x)
}

/// p/(p + γ) at p = ik.
#[inline]
pub fn lag_term(k: f64, g: f64) -> C64 {
    let p = C64::new(0.0, k);
    p / (p + g)
}

pub const RFA_FORMAT: &str = "dwt-rfa/1";

/// Both fits at one Mach number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RfaAtMach {
    pub mach: f64,
    pub minimum_state: MinimumStateFit,
    pub roger: RogerFit,
}

/// The fitted RFAs of a GAF set, one entry per Mach number: what the flutter solver and the DWT
/// loop consume (the minimum-state fit gives the time-domain model, `MinimumStateFit::state_space`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RfaSet {
    pub format: String,
    pub b_ref_m: f64,
    pub n_modes: usize,
    pub settings: RfaSettings,
    pub fits: Vec<RfaAtMach>,
}

/// Fit every Mach number of a GAF set: lags chosen once per Mach (or given), minimum-state and
/// Roger with the same lags.
pub fn fit_gaf_set(gaf: &super::GafSet, settings: &RfaSettings) -> Result<RfaSet, AeroError> {
    settings.validate()?;
    let mut fits = Vec::new();
    for (m, &mach) in gaf.mach.iter().enumerate() {
        let table = GafTable {
            k: gaf.k.clone(),
            q: (0..gaf.k.len()).map(|i| gaf.q_matrix(m, i)).collect(),
            k_weights: None,
        };
        table.check(2 + settings.n_lags)?;
        let lags = minimum_state::choose_lags(&table, settings)?;
        let roger = RogerFit::fit(&table, &lags, settings)?;
        let minimum_state = MinimumStateFit::fit(&table, &lags, settings)?;
        fits.push(RfaAtMach {
            mach,
            minimum_state,
            roger,
        });
    }
    Ok(RfaSet {
        format: RFA_FORMAT.to_string(),
        b_ref_m: gaf.b_ref_m,
        n_modes: gaf.n_modes,
        settings: settings.clone(),
        fits,
    })
}

fn check_rows(field: &str, rows: &[Vec<f64>], r: usize, c: usize) -> Result<(), AeroError> {
    if rows.len() != r
        || rows
            .iter()
            .any(|row| row.len() != c || row.iter().any(|v| !v.is_finite()))
    {
        return Err(invalid(field, "matrix", format!("must be {r} x {c} and finite")));
    }
    Ok(())
}

impl RfaSet {
    /// Check a set read from a file before use: every matrix has the size its fit implies.
    pub fn validate(&self) -> Result<(), AeroError> {
        if self.format != RFA_FORMAT {
            return Err(invalid("format", &self.format, format!("expected \"{RFA_FORMAT}\"")));
        }
        let n = self.n_modes;
        for (m, f) in self.fits.iter().enumerate() {
            let p = format!("fits[{}]", m + 1);
            let ms = &f.minimum_state;
            let nl = ms.lags.len();
            if nl == 0 || ms.lags.iter().any(|g| !(g.is_finite() && *g > 0.0)) {
                return Err(invalid(
                    format!("{p}.minimum_state.lags"),
                    format!("{:?}", ms.lags),
                    "must be > 0",
                ));
            }
            for (name, rows) in [("a0", &ms.a0), ("a1", &ms.a1), ("a2", &ms.a2)] {
                check_rows(&format!("{p}.minimum_state.{name}"), rows, n, n)?;
            }
            check_rows(&format!("{p}.minimum_state.d"), &ms.d, n, nl)?;
            check_rows(&format!("{p}.minimum_state.e"), &ms.e, nl, n)?;
            let ro = &f.roger;
            for (name, rows) in [("a0", &ro.a0), ("a1", &ro.a1), ("a2", &ro.a2)] {
                check_rows(&format!("{p}.roger.{name}"), rows, n, n)?;
            }
            if ro.a_lag.len() != ro.lags.len() {
                return Err(invalid(
                    format!("{p}.roger.a_lag"),
                    ro.a_lag.len(),
                    "needs one matrix per lag",
                ));
            }
            for (l, a) in ro.a_lag.iter().enumerate() {
                check_rows(&format!("{p}.roger.a_lag[{}]", l + 1), a, n, n)?;
            }
        }
        Ok(())
    }

    /// Read and check an RFA set (`dwt-rfa/1` JSON).
    pub fn from_json_str(text: &str) -> Result<RfaSet, AeroError> {
        let r: RfaSet = serde_json::from_str(text).map_err(|e| invalid("rfa.json", "text", e.to_string()))?;
        r.validate()?;
        Ok(r)
    }
}

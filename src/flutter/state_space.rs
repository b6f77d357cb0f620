//! The state-space flutter model (docs/physics.md): structure plus the minimum-state RFA's lag states,
//!   M q̈ + C q̇ + K q = q∞ [A0 q + (b/V) A1 q̇ + (b/V)² A2 q̈ + D x_a],  ẋ_a = −(V/b) diag(γ) x_a + E q̇,
//! whose eigenvalues at each V are the aeroelastic roots. Tracking uses the same Newton
//! continuation as p-k on the equivalent T(s) = M s² + C s + K − q∞ Q̃(s b/V), which is
//! analytic in s, with the full (2n + n_lags) spectrum for seeding.

use super::error::{at_velocity, numerical, FlutterError};
use super::roots::{null_vector, upper_half};
use super::structure::Structure;
use super::tracking::RootProblem;
use crate::aero::gaf::from_real_rows;
use crate::aero::rfa::minimum_state::MinimumStateFit;
use crate::aero::C64;
use crate::linalg::eigenvalues;
use nalgebra::{DMatrix, DVector};

pub struct StateSpaceProblem<'a> {
    pub st: &'a Structure,
    pub b_ref_m: f64,
    a0: DMatrix<f64>,
    a1: DMatrix<f64>,
    a2: DMatrix<f64>,
    d: DMatrix<f64>,
    e: DMatrix<f64>,
    lags: Vec<f64>,
    /// Fitted k range (the RFA is trusted inside it).
    k_max: f64,
}

impl<'a> StateSpaceProblem<'a> {
    pub fn new(st: &'a Structure, fit: &MinimumStateFit, b_ref_m: f64, k_max: f64) -> StateSpaceProblem<'a> {
        StateSpaceProblem {
            st,
            b_ref_m,
            a0: from_real_rows(&fit.a0),
            a1: from_real_rows(&fit.a1),
            a2: from_real_rows(&fit.a2),
            d: from_real_rows(&fit.d),
            e: from_real_rows(&fit.e),
            lags: fit.lags.clone(),
            k_max,
        }
    }

    pub fn a0(&self) -> &DMatrix<f64> {
        &self.a0
    }

    /// The real state matrix over [q; q̇; x_a] at (V, ρ). An error when the aero-augmented mass
    /// M − q∞ (b/V)² A2 = M − ½ρb² A2 cannot be inverted to working accuracy (the fitted A2
    /// cancels the structural mass), rather than a matrix of NaN fed to the eigen solver.
    pub fn state_matrix(&self, v: f64, rho: f64) -> Result<DMatrix<f64>, FlutterError> {
        let n = self.st.n();
        let nl = self.lags.len();
        let q = 0.5 * rho * v * v;
        let tb = self.b_ref_m / v;
        let ma = &self.st.m - &self.a2 * (q * tb * tb);
        let ca = &self.st.c - &self.a1 * (q * tb);
        let ka = &self.st.k - &self.a0 * q;
        let mi = invert_augmented_mass(&ma).map_err(|why| {
            numerical(
                format!("state_space at V = {v} m/s, density {rho} kg/m³"),
                format!(
                    "the aero-augmented mass matrix M - ½ρb²·A2 is {why}: the RFA's A2 term cancels the structural \
                     mass; refit with aero.rfa.n_lags changed or check the modal masses"
                ),
            )
        })?;
        let mut a = DMatrix::zeros(2 * n + nl, 2 * n + nl);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-(&mi * ka)));
        a.view_mut((n, n), (n, n)).copy_from(&(-(&mi * ca)));
        a.view_mut((n, 2 * n), (n, nl)).copy_from(&(&mi * &self.d * q));
        a.view_mut((2 * n, n), (nl, n)).copy_from(&self.e);
        for (l, g) in self.lags.iter().enumerate() {
            a[(2 * n + l, 2 * n + l)] = -g / tb;
        }
        Ok(a)
    }
}

impl StateSpaceProblem<'_> {
    /// The aeroelastic system at (V, ρ) as an autonomous LTI system (no inputs; the states are the outputs),
    /// so the flutter stage's model and the DWT loop's blocks share one type.
    pub fn lti(&self, v: f64, rho: f64) -> Result<crate::lti::StateSpace, FlutterError> {
        let a = self.state_matrix(v, rho)?;
        let n = a.nrows();
        Ok(crate::lti::StateSpace {
            b: DMatrix::zeros(n, 0),
            c: DMatrix::identity(n, n),
            d: DMatrix::zeros(n, 0),
            a,
        })
    }
}

/// Reciprocal 1-norm condition number below which M_a counts as singular: beyond it the inverse
/// carries no correct digit.
const MIN_RCOND: f64 = 1e-14;

/// M_a⁻¹, or why it has none ("singular", "ill-conditioned (1-norm condition 3e16)").
fn invert_augmented_mass(ma: &DMatrix<f64>) -> Result<DMatrix<f64>, String> {
    let norm1 = |m: &DMatrix<f64>| m.column_iter().map(|c| c.lp_norm(1)).fold(0.0, f64::max);
    let inv = ma.clone().try_inverse().ok_or_else(|| "singular".to_string())?;
    let cond = norm1(ma) * norm1(&inv);
    if !cond.is_finite() || cond * MIN_RCOND > 1.0 {
        return Err(format!("singular to working precision (1-norm condition {cond:.3e})"));
    }
    Ok(inv)
}

impl RootProblem for StateSpaceProblem<'_> {
    fn t(&self, v: f64, rho: f64, s: C64) -> (DMatrix<C64>, DMatrix<C64>) {
        let q = 0.5 * rho * v * v;
        let tb = self.b_ref_m / v;
        let p = s * tb;
        let n = self.st.n();
        let nl = self.lags.len();
        let mut t = DMatrix::zeros(n, n);
        let mut dt = DMatrix::zeros(n, n);
        // D diag(p/(p+γ)) E and its s-derivative D diag(tb γ/(p+γ)²) E
        let lag: Vec<C64> = self.lags.iter().map(|&g| p / (p + g)).collect();
        let dlag: Vec<C64> = self
            .lags
            .iter()
            .map(|&g| C64::from(tb * g) / ((p + g) * (p + g)))
            .collect();
        for i in 0..n {
            for j in 0..n {
                let (mut de, mut dde) = (C64::from(0.0), C64::from(0.0));
                for l in 0..nl {
                    let w = self.d[(i, l)] * self.e[(l, j)];
                    de += lag[l] * w;
                    dde += dlag[l] * w;
                }
                let qa = C64::from(self.a0[(i, j)]) + p * self.a1[(i, j)] + p * p * self.a2[(i, j)] + de;
                let dqa = C64::from(self.a1[(i, j)] * tb) + p * (2.0 * self.a2[(i, j)] * tb) + dde;
                t[(i, j)] = s * s * self.st.m[(i, j)] + s * self.st.c[(i, j)] + self.st.k[(i, j)] - qa * q;
                dt[(i, j)] = s * (2.0 * self.st.m[(i, j)]) + self.st.c[(i, j)] - dqa * q;
            }
        }
        (t, dt)
    }

    fn candidates(&self, v: f64, rho: f64, _hint: C64) -> Result<Vec<(C64, DVector<C64>)>, FlutterError> {
        let a = self.state_matrix(v, rho)?;
        let ev = eigenvalues(&a, "state-space flutter matrix").map_err(|e| at_velocity(e, "state_space", v))?;
        Ok(upper_half(ev.into_iter())
            .into_iter()
            .filter_map(|s| null_vector(&self.t(v, rho, s).0).map(|x| (s, x)))
            .collect())
    }

    fn k_in_list(&self, v: f64, s: C64) -> bool {
        s.im.abs() * self.b_ref_m / v <= self.k_max * (1.0 + 1e-9)
    }
}

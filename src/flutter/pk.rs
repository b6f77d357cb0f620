//! The p-k method as NASTRAN does it (Rodden's form, NASTRAN Aeroelastic Analysis User's Guide
//! §2.6): for s = σ + iω near mode j,
//!   [M s² + (C − q∞ (b/V) Q_I(k)/k) s + (K − q∞ Q_R(k))] x = 0,   k = ω b / V,
//! aerodynamic stiffness from Re Q, aerodynamic damping from Im Q, iterated on k until the root's
//! own frequency gives the k the GAFs were taken at. Q(ik) comes from the cubic spline through the
//! tabulated GAFs; Q_I/k at k → 0 is the spline's slope of Im Q.

use super::error::{at_velocity, FlutterError};
use super::gaf_spline::GafSpline;
use super::roots::{null_vector, quadratic_roots};
use super::structure::Structure;
use super::tracking::RootProblem;
use crate::aero::C64;
use nalgebra::{DMatrix, DVector};

pub struct PkProblem<'a> {
    pub st: &'a Structure,
    pub gaf: &'a GafSpline,
    pub b_ref_m: f64,
    /// Pure delay τ on the aerodynamic forces (s): Q(ik) e^{−iωτ}, ω = kV/b (a DWT loop's delay).
    pub delay_s: f64,
    minv: DMatrix<f64>,
}

impl<'a> PkProblem<'a> {
    pub fn new(st: &'a Structure, gaf: &'a GafSpline, b_ref_m: f64) -> PkProblem<'a> {
        let minv =
            st.m.clone()
                .try_inverse()
                .expect("M is positive definite (checked in Structure::build)");
        PkProblem {
            st,
            gaf,
            b_ref_m,
            delay_s: 0.0,
            minv,
        }
    }

    /// The effective damping and stiffness at (V, ρ, k).
    pub fn matrices(&self, v: f64, rho: f64, k: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let q = 0.5 * rho * v * v;
        let kmax = self.gaf.k_range().1;
        // the delay's phase e^{−ikc}, c = Vτ/b
        let c_delay = v * self.delay_s / self.b_ref_m;
        let (qk, qi_over_k) = if k > 1e-9 * kmax {
            let mut qk = self.gaf.value(k);
            if c_delay != 0.0 {
                qk *= C64::from_polar(1.0, -k * c_delay);
            }
            let qi = qk.map(|z| z.im / k);
            (qk, qi)
        } else {
            let (mut qk, mut dqk) = self.gaf.eval(k);
            if c_delay != 0.0 {
                // d/dk [Q e^{−ikc}] = (dQ − i c Q) e^{−ikc}
                let ph = C64::from_polar(1.0, -k * c_delay);
                dqk = (&dqk - &qk * C64::new(0.0, c_delay)) * ph;
                qk *= ph;
            }
            (qk, dqk.map(|z| z.im))
        };
        let c = &self.st.c - qi_over_k * (q * self.b_ref_m / v);
        let kk = &self.st.k - qk.map(|z| z.re) * q;
        (c, kk)
    }

    fn k_of(&self, v: f64, s: C64) -> f64 {
        s.im.abs() * self.b_ref_m / v
    }
}

/// The quadratic eigenproblem's matrix M s² + C s + K at s.
pub(crate) fn quadratic(m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>, s: C64) -> DMatrix<C64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| {
        C64::from(m[(i, j)]) * s * s + C64::from(c[(i, j)]) * s + C64::from(k[(i, j)])
    })
}

impl RootProblem for PkProblem<'_> {
    fn t(&self, v: f64, rho: f64, s: C64) -> (DMatrix<C64>, DMatrix<C64>) {
        let (c, k) = self.matrices(v, rho, self.k_of(v, s));
        let m = &self.st.m;
        let t = quadratic(m, &c, &k, s);
        let dt = DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| C64::from(2.0 * m[(i, j)]) * s + c[(i, j)]);
        (t, dt)
    }

    fn candidates(&self, v: f64, rho: f64, hint: C64) -> Result<Vec<(C64, DVector<C64>)>, FlutterError> {
        let (c, k) = self.matrices(v, rho, self.k_of(v, hint));
        let roots = quadratic_roots(&self.minv, &c, &k).map_err(|e| at_velocity(e, "p-k", v))?;
        Ok(roots
            .into_iter()
            .filter_map(|s| null_vector(&quadratic(&self.st.m, &c, &k, s)).map(|x| (s, x)))
            .collect())
    }

    fn k_in_list(&self, v: f64, s: C64) -> bool {
        self.gaf.in_range(self.k_of(v, s))
    }
}

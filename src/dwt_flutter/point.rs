//! Neutral-stability points by continuation: from the truth's flutter point (ω_f, V_f) to the point where the
//! loop's operator T(iω, V) = −ω²M + iωC + K − q∞(V) Q_dwt(ωb/V, ω) is singular.
//!
//! At σ = 0 the p-k and k methods solve the same equation, so a neutral point of the loop is found by Newton
//! on two real unknowns (ω, V) with the scalar φ(ω, V) = 1 / (yᴴ T⁻¹ x) (x, y: the previous point's right and
//! left null vectors), which vanishes exactly where T is singular. The operator is deformed from the truth's
//! (λ = 0) to the loop's (λ = 1) in steps that halve when Newton fails. This finds the loop's neutral point on
//! the branch that flutters in the truth; a full p-k sweep (flutter::solve) also sees other branches, and is
//! what reported numbers come from when a study can afford it.

use crate::aero::C64;
use crate::flutter::gaf_spline::GafSpline;
use crate::flutter::roots::null_vector;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlutterPoint {
    pub velocity_m_s: f64,
    pub omega_rad_s: f64,
}

impl FlutterPoint {
    pub fn frequency_hz(&self) -> f64 {
        self.omega_rad_s / (2.0 * std::f64::consts::PI)
    }
}

/// Newton iterations per continuation step, and the smallest step in λ before giving up.
const NEWTON_ITERATIONS: usize = 30;
const MIN_STEP: f64 = 1.0 / 256.0;

/// The truth structure, its GAFs at one Mach number and the air, for neutral points of modified operators.
pub struct NeutralPointSolver<'a> {
    pub m: &'a DMatrix<f64>,
    pub c: &'a DMatrix<f64>,
    pub k: &'a DMatrix<f64>,
    pub spline: &'a GafSpline,
    pub b_ref_m: f64,
    pub density_kg_m3: f64,
}

/// The aerodynamic operator as a function of (k, ω): the truth's Q(k) → what the loop applies.
pub type AeroMap<'f> = &'f dyn Fn(&DMatrix<C64>, f64) -> DMatrix<C64>;

impl NeutralPointSolver<'_> {
    fn operator(&self, map: Option<AeroMap>, lambda: f64, omega: f64, v: f64) -> DMatrix<C64> {
        let q_truth = self.spline.value(omega * self.b_ref_m / v);
        let q = match map {
            Some(f) if lambda > 0.0 => {
                let loop_q = f(&q_truth, omega);
                if lambda >= 1.0 {
                    loop_q
                } else {
                    &q_truth + (loop_q - &q_truth) * C64::from(lambda)
                }
            }
            _ => q_truth,
        };
        let q_dyn = 0.5 * self.density_kg_m3 * v * v;
        let s = C64::new(0.0, omega);
        DMatrix::from_fn(self.m.nrows(), self.m.ncols(), |i, j| {
            C64::from(self.m[(i, j)]) * s * s + C64::from(self.c[(i, j)]) * s + C64::from(self.k[(i, j)])
                - q[(i, j)] * q_dyn
        })
    }

    fn phi(&self, t: DMatrix<C64>, x: &DVector<C64>, y: &DVector<C64>) -> Option<C64> {
        let z = t.lu().solve(x)?;
        let d = (y.adjoint() * z)[(0, 0)];
        let r = C64::new(1.0, 0.0) / d;
        (r.re.is_finite() && r.im.is_finite()).then_some(r)
    }

    /// Newton on (ω, V) at fixed λ from `p`; None when it does not converge.
    fn newton(
        &self,
        map: Option<AeroMap>,
        lambda: f64,
        p: FlutterPoint,
        x: &DVector<C64>,
        y: &DVector<C64>,
    ) -> Option<FlutterPoint> {
        let (mut w, mut v) = (p.omega_rad_s, p.velocity_m_s);
        for _ in 0..NEWTON_ITERATIONS {
            let f0 = self.phi(self.operator(map, lambda, w, v), x, y)?;
            let (hw, hv) = (1e-7 * w, 1e-7 * v);
            let fw = (self.phi(self.operator(map, lambda, w + hw, v), x, y)? - f0) / hw;
            let fv = (self.phi(self.operator(map, lambda, w, v + hv), x, y)? - f0) / hv;
            // [Re fw, Re fv; Im fw, Im fv] [dw; dv] = −[Re f0; Im f0]
            let det = fw.re * fv.im - fv.re * fw.im;
            if !(det.is_finite() && det.abs() > 0.0) {
                return None;
            }
            let mut dw = (-f0.re * fv.im + fv.re * f0.im) / det;
            let mut dv = (-fw.re * f0.im + f0.re * fw.im) / det;
            // at most 20 % per iteration in either unknown
            let scale = (dw.abs() / (0.2 * w)).max(dv.abs() / (0.2 * v)).max(1.0);
            dw /= scale;
            dv /= scale;
            w += dw;
            v += dv;
            if !(w > 0.0 && v > 0.0 && w.is_finite() && v.is_finite()) {
                return None;
            }
            if dw.abs() < 1e-11 * w && dv.abs() < 1e-11 * v {
                return Some(FlutterPoint {
                    velocity_m_s: v,
                    omega_rad_s: w,
                });
            }
        }
        None
    }

    fn null_vectors(&self, map: Option<AeroMap>, lambda: f64, p: FlutterPoint) -> Option<(DVector<C64>, DVector<C64>)> {
        let t = self.operator(map, lambda, p.omega_rad_s, p.velocity_m_s);
        Some((null_vector(&t)?, null_vector(&t.adjoint())?))
    }

    /// Refine a neutral point of the truth itself (λ = 0) from an estimate, e.g. a p-k onset.
    pub fn refine(&self, start: FlutterPoint) -> Option<FlutterPoint> {
        let (x, y) = self.null_vectors(None, 0.0, start)?;
        self.newton(None, 0.0, start, &x, &y)
    }

    /// Continue the truth's neutral point `start` to that of the operator `map` gives.
    pub fn continue_to(&self, start: FlutterPoint, map: AeroMap) -> Option<FlutterPoint> {
        let mut p = start;
        let mut lambda = 0.0;
        let mut step = 1.0f64;
        let (mut x, mut y) = self.null_vectors(Some(map), 0.0, p)?;
        while lambda < 1.0 {
            let next = (lambda + step).min(1.0);
            match self.newton(Some(map), next, p, &x, &y) {
                Some(q) => {
                    p = q;
                    lambda = next;
                    if let Some((a, b)) = self.null_vectors(Some(map), lambda, p) {
                        x = a;
                        y = b;
                    }
                    step = (step * 2.0).min(1.0);
                }
                None => {
                    step /= 2.0;
                    if step < MIN_STEP {
                        return None;
                    }
                }
            }
        }
        Some(p)
    }
}

impl NeutralPointSolver<'_> {
    /// The loop's neutral point with ideal actuation: Q_dwt(ik) = P Q_mm(ik) T e^{−iωτ}, continued from the
    /// truth's flutter point `start`.
    pub fn dwt_point(
        &self,
        start: FlutterPoint,
        eq: &crate::equivalence::Equivalence,
        delay_s: f64,
    ) -> Option<FlutterPoint> {
        let p = eq.p.map(C64::from);
        let t = eq.t.map(C64::from);
        let map = |q: &DMatrix<C64>, omega: f64| &p * eq.q_mm(q) * &t * C64::from_polar(1.0, -omega * delay_s);
        self.continue_to(start, &map)
    }

    /// The same with a frequency-dependent force path between the references and the applied forces,
    /// f = H(ω) f_ref (j × j: a delay, a band limit, or the force loop's tracking T(iω) of real exciters):
    /// Q_loop(ik, ω) = Φ_jᵀ H(ω) (Φ̂_jᵀ)⁺ Q_mm(ik) T.
    pub fn dwt_point_path(
        &self,
        start: FlutterPoint,
        eq: &crate::equivalence::Equivalence,
        path: &dyn Fn(f64) -> DMatrix<C64>,
    ) -> Option<FlutterPoint> {
        let pt = eq.phi_j.transpose().map(C64::from);
        let fm = eq.force_map.map(C64::from);
        let t = eq.t.map(C64::from);
        let map = |q: &DMatrix<C64>, omega: f64| &pt * path(omega) * &fm * eq.q_mm(q) * &t;
        self.continue_to(start, &map)
    }
}

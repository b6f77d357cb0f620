//! Landahl's integrals (Rodden et al. 1971, eqs 13-14)
//!   I1(u1, k1) = ∫_{u1}^{∞} e^{−i k1 u} (1 + u²)^{−3/2} du,
//!   I2(u1, k1) = ∫_{u1}^{∞} e^{−i k1 u} (1 + u²)^{−5/2} du,
//! with 1 − u/√(1+u²) ≈ Σ a_n e^{−q_n u} (u ≥ 0) and integration by parts (Rodden 1971, App. A):
//!   I1 = [1 − u1/√(1+u1²) − i k1 Σ a_n e^{−q_n u1}/p_n] e^{−i k1 u1},                 (A.1, A.4)
//!   3 I2 = [(2 + i k1 u1)(1 − u1/√(1+u1²)) − u1/(1+u1²)^{3/2}
//!           − i k1 Σ a_n e^{−q_n u1}/p_n + k1² Σ a_n e^{−q_n u1}(1 + p_n u1)/p_n²] e^{−i k1 u1},  (A.6, A.8)
//! where p_n = q_n + i k1. For u1 < 0: I(u1) = 2 Re I(0) − Re I(−u1) + i Im I(−u1)  (A.5, A.9).

use crate::aero::C64;

/// Laschka's 11-term fit: q_n = n c, c = 0.372 (Rodden 1971 eq A.4; Blair 1992 p. 89).
const LASCHKA_A: [f64; 11] = [
    0.24186198, -2.7918027, 24.991079, -111.59196, 271.43549, -305.75288, -41.183630, 545.98537, -644.78155, 328.72755,
    -64.279511,
];
const LASCHKA_C: f64 = 0.372;

/// Desmarais' 12-term fit: q_n = 2^n b, b = 0.009054814793 (Rodden, Taylor & McIntosh 1998).
const DESMARAIS_A: [f64; 12] = [
    0.000319759140,
    -0.000055461471,
    0.002726074362,
    0.005749551566,
    0.031455895072,
    0.106031126212,
    0.406838011567,
    0.798112357155,
    -0.417749229098,
    0.077480713894,
    -0.012677284771,
    0.001787032960,
];
const DESMARAIS_B: f64 = 0.009054814793;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntegralApprox {
    Laschka,
    Desmarais,
}

/// (Σ a e^{−q u}/p, Σ a e^{−q u}(1 + p u)/p²) for u ≥ 0.
#[inline]
fn sums(u: f64, k1: f64, approx: IntegralApprox) -> (C64, C64) {
    let mut s0 = C64::new(0.0, 0.0);
    let mut s1 = C64::new(0.0, 0.0);
    let k2 = k1 * k1;
    let mut term = |a: f64, q: f64, eq: f64| {
        // 1/p = (q − i k1)/(q² + k1²)
        let d = 1.0 / (q * q + k2);
        let inv_p = C64::new(q * d, -k1 * d);
        let ae = a * eq;
        let t0 = inv_p * ae;
        s0 += t0;
        // (1 + p u)/p² = (1/p)² + u/p
        s1 += t0 * (inv_p + u);
    };
    match approx {
        IntegralApprox::Laschka => {
            let x = (-LASCHKA_C * u).exp();
            let mut xn = 1.0;
            for (n, &a) in LASCHKA_A.iter().enumerate() {
                xn *= x;
                term(a, (n + 1) as f64 * LASCHKA_C, xn);
            }
        }
        IntegralApprox::Desmarais => {
            let mut q = 2.0 * DESMARAIS_B;
            let mut xn = (-q * u).exp();
            for &a in DESMARAIS_A.iter() {
                term(a, q, xn);
                q *= 2.0;
                xn *= xn;
            }
        }
    }
    (s0, s1)
}

/// (I1, 3 I2) for u1 ≥ 0.
#[inline]
fn positive(u1: f64, k1: f64, approx: IntegralApprox) -> (C64, C64) {
    let (s0, s1) = sums(u1, k1, approx);
    let s2 = 1.0 + u1 * u1;
    let s = s2.sqrt();
    let f = 1.0 - u1 / s;
    let ik1 = C64::new(0.0, k1);
    let eku = C64::new((k1 * u1).cos(), -(k1 * u1).sin());
    let i1 = (C64::new(f, 0.0) - ik1 * s0) * eku;
    let i2 = (C64::new(2.0, k1 * u1) * f - u1 / (s2 * s) - ik1 * s0 + s1 * (k1 * k1)) * eku;
    (i1, i2)
}

/// (I1, 3 I2) for any u1.
#[inline]
pub fn i1_3i2(u1: f64, k1: f64, approx: IntegralApprox) -> (C64, C64) {
    if u1 >= 0.0 {
        positive(u1, k1, approx)
    } else {
        let (a1, a2) = positive(0.0, k1, approx);
        let (b1, b2) = positive(-u1, k1, approx);
        (
            C64::new(2.0 * a1.re - b1.re, b1.im),
            C64::new(2.0 * a2.re - b2.re, b2.im),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Composite Simpson of f over [a, b] with n (even) panels.
    fn simpson(f: impl Fn(f64) -> C64, a: f64, b: f64, n: usize) -> C64 {
        let h = (b - a) / n as f64;
        let mut s = f(a) + f(b);
        for i in 1..n {
            s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * (h / 3.0)
    }

    /// The integrals by quadrature over [u1, 2000] (the tail beyond is below 1e-7).
    fn reference(u1: f64, k1: f64) -> (C64, C64) {
        let f1 = |u: f64| C64::new(0.0, -k1 * u).exp() / (1.0 + u * u).powf(1.5);
        let f2 = |u: f64| C64::new(0.0, -k1 * u).exp() / (1.0 + u * u).powf(2.5);
        // substitute u = u1 + s², which clusters points near u1 and handles the long tail
        let top = (2000.0 - u1).sqrt();
        let g1 = |s: f64| f1(u1 + s * s) * (2.0 * s);
        let g2 = |s: f64| f2(u1 + s * s) * (2.0 * s);
        (simpson(g1, 0.0, top, 400_000), simpson(g2, 0.0, top, 400_000) * 3.0)
    }

    #[test]
    fn approximations_match_quadrature() {
        for &(u1, k1) in &[(0.0, 0.0), (0.3, 0.5), (2.0, 1.0), (-1.5, 0.7), (-6.0, 0.2), (0.5, 3.0)] {
            let (r1, r2) = reference(u1, k1);
            // Laschka's 11-term fit is good to ~0.6 %, Desmarais' 12-term fit to ~3e-4.
            for (approx, tol) in [(IntegralApprox::Desmarais, 5e-4), (IntegralApprox::Laschka, 1e-2)] {
                let (a1, a2) = i1_3i2(u1, k1, approx);
                assert!((a1 - r1).norm() < tol, "{approx:?} I1({u1},{k1}) = {a1} vs {r1}");
                assert!((a2 - r2).norm() < tol, "{approx:?} 3I2({u1},{k1}) = {a2} vs {r2}");
            }
        }
    }
}

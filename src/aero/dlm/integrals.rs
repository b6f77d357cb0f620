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

/// Sums of the exponential fit at u ≥ 0 and, when `at_zero`, at 0 too:
/// [Σ a e^{−q u}/p, Σ a e^{−q u}(1 + p u)/p², Σ a/p, Σ a/p²], the second and fourth only
/// `with_i2` (the nonplanar kernel). Written as real sums over fixed-length arrays, with
/// 1/p = (q − i k1) d and 1/p² = (q² − k1² − 2 i q k1) d², d = 1/(q² + k1²), so that the
/// compiler vectorises them (this is the inner loop of the AIC).
#[inline(always)]
fn sums_n<const N: usize>(
    u: f64,
    k1: f64,
    a: &[f64; N],
    q: &[f64; N],
    x: &[f64; N],
    with_i2: bool,
    at_zero: bool,
) -> [C64; 4] {
    let k2 = k1 * k1;
    let mut d = [0.0; N];
    for n in 0..N {
        d[n] = 1.0 / (q[n] * q[n] + k2);
    }
    let (mut sa, mut sb) = (0.0, 0.0);
    for n in 0..N {
        let w = a[n] * x[n] * d[n];
        sa += w * q[n];
        sb += w;
    }
    let zero = C64::new(0.0, 0.0);
    let s0 = C64::new(sa, -k1 * sb);
    let mut s1 = zero;
    if with_i2 {
        let (mut sc, mut se) = (0.0, 0.0);
        for n in 0..N {
            let w = a[n] * x[n] * d[n] * d[n];
            sc += w * (q[n] * q[n] - k2);
            se += w * q[n];
        }
        s1 = C64::new(sc + u * sa, -(2.0 * k1 * se + u * k1 * sb));
    }
    let (mut z0, mut z1) = (zero, zero);
    if at_zero {
        let (mut za, mut zb) = (0.0, 0.0);
        for n in 0..N {
            let w = a[n] * d[n];
            za += w * q[n];
            zb += w;
        }
        z0 = C64::new(za, -k1 * zb);
        if with_i2 {
            let (mut zc, mut ze) = (0.0, 0.0);
            for n in 0..N {
                let w = a[n] * d[n] * d[n];
                zc += w * (q[n] * q[n] - k2);
                ze += w * q[n];
            }
            z1 = C64::new(zc, -2.0 * k1 * ze);
        }
    }
    [s0, s1, z0, z1]
}

const fn laschka_q() -> [f64; 11] {
    let mut q = [0.0; 11];
    let mut n = 0;
    while n < 11 {
        q[n] = (n + 1) as f64 * LASCHKA_C;
        n += 1;
    }
    q
}

const fn desmarais_q() -> [f64; 12] {
    let mut q = [0.0; 12];
    let mut n = 0;
    let mut v = 2.0 * DESMARAIS_B;
    while n < 12 {
        q[n] = v;
        v *= 2.0;
        n += 1;
    }
    q
}

const LASCHKA_Q: [f64; 11] = laschka_q();
const DESMARAIS_Q: [f64; 12] = desmarais_q();

#[inline(always)]
fn sums(u: f64, k1: f64, approx: IntegralApprox, with_i2: bool, at_zero: bool) -> [C64; 4] {
    match approx {
        IntegralApprox::Laschka => {
            let e = (-LASCHKA_C * u).exp();
            let mut x = [0.0; 11];
            let mut xn = 1.0;
            for v in x.iter_mut() {
                xn *= e;
                *v = xn;
            }
            sums_n(u, k1, &LASCHKA_A, &LASCHKA_Q, &x, with_i2, at_zero)
        }
        IntegralApprox::Desmarais => {
            let mut x = [0.0; 12];
            let mut xn = (-DESMARAIS_Q[0] * u).exp();
            for v in x.iter_mut() {
                *v = xn;
                xn *= xn;
            }
            sums_n(u, k1, &DESMARAIS_A, &DESMARAIS_Q, &x, with_i2, at_zero)
        }
    }
}

/// (I1, 3 I2) at u ≥ 0 from the sums S0 = Σ a e^{−qu}/p and S1 = Σ a e^{−qu}(1 + pu)/p², with
/// the phase `eku` = e^{−i k1 u} given.
#[inline(always)]
fn assemble(u1: f64, k1: f64, s0: C64, s1: C64, eku: C64, with_i2: bool) -> (C64, C64) {
    let s2 = 1.0 + u1 * u1;
    let s = s2.sqrt();
    let f = 1.0 - u1 / s;
    let ik1 = C64::new(0.0, k1);
    let i1 = (C64::new(f, 0.0) - ik1 * s0) * eku;
    if !with_i2 {
        return (i1, C64::new(0.0, 0.0));
    }
    let i2 = (C64::new(2.0, k1 * u1) * f - u1 / (s2 * s) - ik1 * s0 + s1 * (k1 * k1)) * eku;
    (i1, i2)
}

/// (I1, 3 I2) for any u1; 3 I2 is computed only `with_i2` (else returned as 0).
#[inline]
pub fn i1_3i2(u1: f64, k1: f64, approx: IntegralApprox, with_i2: bool) -> (C64, C64) {
    let (sn, cs) = (k1 * u1.abs()).sin_cos();
    i1_3i2_phase(u1, k1, C64::new(cs, -sn), approx, with_i2)
}

/// As `i1_3i2`, with `e_abs` = e^{−i k1 |u1|} computed by the caller (the kernel needs it too).
#[inline(always)]
pub fn i1_3i2_phase(u1: f64, k1: f64, e_abs: C64, approx: IntegralApprox, with_i2: bool) -> (C64, C64) {
    if u1 >= 0.0 {
        let s = sums(u1, k1, approx, with_i2, false);
        assemble(u1, k1, s[0], s[1], e_abs, with_i2)
    } else {
        let s = sums(-u1, k1, approx, with_i2, true);
        let one = C64::new(1.0, 0.0);
        let (a1, a2) = assemble(0.0, k1, s[2], s[3], one, with_i2);
        let (b1, b2) = assemble(-u1, k1, s[0], s[1], e_abs, with_i2);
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
                let (a1, a2) = i1_3i2(u1, k1, approx, true);
                assert!((a1 - r1).norm() < tol, "{approx:?} I1({u1},{k1}) = {a1} vs {r1}");
                assert!((a2 - r2).norm() < tol, "{approx:?} 3I2({u1},{k1}) = {a2} vs {r2}");
            }
        }
    }
}

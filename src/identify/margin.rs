//! Flutter margins of a coupling pair of modes: Zimmerman and Weissenburger's continuous-time margin
//! ("Prediction of flutter onset speed based on flight testing at subcritical speeds", J. Aircraft, 1964)
//! from the pair's poles, and the discrete-time margin of an autoregressive model's roots (Matsuzaki and
//! Ando's Jury-criterion margin, as Torii and Matsuzaki use it on ARMA models of the response: "Flutter
//! margin for multi-mode unsteady aerodynamic systems", J. Aircraft, 2001).

use nalgebra::{Complex, DMatrix};

/// Zimmerman-Weissenburger flutter margin of the pair s = β₁ ± iω₁, β₂ ± iω₂: with the pair's quartic
/// s⁴ + a₃s³ + a₂s² + a₁s + a₀, F = −(a₁/a₃)² + a₂(a₁/a₃) − a₀ (Routh's last test function over a₃²).
/// F > 0 while both decay, F = 0 exactly when one pair reaches the imaginary axis. Units (rad/s)⁴.
pub fn zimmerman_weissenburger(s1: Complex<f64>, s2: Complex<f64>) -> f64 {
    let (b1, w1) = (s1.re, s1.im);
    let (b2, w2) = (s2.re, s2.im);
    let (m1, m2) = (b1 * b1 + w1 * w1, b2 * b2 + w2 * w2);
    let a3 = -2.0 * (b1 + b2);
    let a2 = m1 + m2 + 4.0 * b1 * b2;
    let a1 = -2.0 * (b1 * m2 + b2 * m1);
    let a0 = m1 * m2;
    let r = a1 / a3;
    -r * r + a2 * r - a0
}

/// Discrete-time flutter margin of the pair z₁, z̄₁, z₂, z̄₂ (discrete poles, |z| < 1 stable): the Jury
/// inner determinant det(X₃ − Y₃) of their monic quartic, which equals ∏_{i<j}(1 − z_i z_j) (tested
/// against the determinant). Positive while stable, zero when a pair reaches the unit circle.
pub fn discrete(z1: Complex<f64>, z2: Complex<f64>) -> f64 {
    let roots = [z1, z1.conj(), z2, z2.conj()];
    let mut p = Complex::new(1.0, 0.0);
    for i in 0..4 {
        for j in i + 1..4 {
            p *= Complex::new(1.0, 0.0) - roots[i] * roots[j];
        }
    }
    p.re
}

/// det(X₃ − Y₃) of the monic quartic z⁴ + c₁z³ + c₂z² + c₃z + c₄ (Jury's inners), the definition the
/// product form of `discrete` is checked against.
pub fn jury_inner(c: [f64; 4]) -> f64 {
    let x = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, c[0], 1.0, 0.0, c[1], c[0], 1.0]);
    let y = DMatrix::from_row_slice(3, 3, &[0.0, 0.0, c[3], 0.0, c[3], c[2], c[3], c[2], c[1]]);
    (x - y).determinant()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quartic(z1: Complex<f64>, z2: Complex<f64>) -> [f64; 4] {
        let (s1, p1) = (2.0 * z1.re, z1.norm_sqr());
        let (s2, p2) = (2.0 * z2.re, z2.norm_sqr());
        // (z² − s1 z + p1)(z² − s2 z + p2)
        [-(s1 + s2), p1 + p2 + s1 * s2, -(s1 * p2 + s2 * p1), p1 * p2]
    }

    #[test]
    fn discrete_margin_is_the_jury_determinant_and_vanishes_on_the_unit_circle() {
        for (z1, z2) in [
            (Complex::from_polar(0.97, 0.3), Complex::from_polar(0.9, 0.8)),
            (Complex::from_polar(0.5, 1.3), Complex::from_polar(0.99, 0.1)),
            (Complex::from_polar(1.0, 0.4), Complex::from_polar(0.8, 0.9)),
        ] {
            let d = discrete(z1, z2);
            let j = jury_inner(quartic(z1, z2));
            assert!((d - j).abs() < 1e-12 * (1.0 + j.abs()), "{d} vs {j}");
        }
        assert!(discrete(Complex::from_polar(1.0, 0.4), Complex::from_polar(0.8, 0.9)).abs() < 1e-14);
        assert!(discrete(Complex::from_polar(0.95, 0.4), Complex::from_polar(0.8, 0.9)) > 0.0);
    }

    /// F of a neutral pair is zero for any partner; a decaying pair gives F > 0.
    #[test]
    fn zw_margin_is_zero_on_the_axis_and_positive_when_stable() {
        let s2 = Complex::new(-3.0, 90.0);
        assert!(zimmerman_weissenburger(Complex::new(0.0, 60.0), s2).abs() < 1e-6);
        assert!(zimmerman_weissenburger(Complex::new(-0.5, 60.0), s2) > 0.0);
        assert!(zimmerman_weissenburger(Complex::new(0.5, 60.0), s2) < 0.0);
    }
}

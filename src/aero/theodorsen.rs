//! Theodorsen's two-dimensional unsteady aerodynamics of a thin aerofoil in harmonic heave and
//! pitch (Theodorsen 1935; Bisplinghoff, Ashley & Halfman 1955, Sect. 5-6), incompressible.
//!
//! Coordinates of a section with semi-chord b: h̄ = h/b (heave, UP positive, unlike Theodorsen's
//! downward h), α (pitch, nose up), pitch axis at x = a b aft of midchord. With k = ω b/V the
//! forces per unit span, per unit dynamic pressure, on the coordinates (h̄, α) (lift × b, and the
//! nose-up moment about the pitch axis) are Q_2D(k) [h̄, α]ᵀ with (C = C(k)):
//!   Q_hh = 2π b² (k² − 2 i k C)
//!   Q_hα = 2π b² (i k + a k² + 2 C (1 + i k (½ − a)))
//!   Q_αh = 2π b² (a k² − 2 i k (a + ½) C)
//!   Q_αα = 2π b² ((⅛ + a²) k² − i k (½ − a) + 2 (a + ½) C (1 + i k (½ − a)))
//! C(k) = H1⁽²⁾(k) / (H1⁽²⁾(k) + i H0⁽²⁾(k)), H_n⁽²⁾ = J_n − i Y_n, with our own Bessel functions
//! (power series below x = 12, Hankel's asymptotic expansion above).

use super::C64;
use nalgebra::Matrix2;
use std::f64::consts::PI;

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// (J0, J1, Y0, Y1) at x > 0.
pub fn bessel_01(x: f64) -> (f64, f64, f64, f64) {
    if x <= 12.0 {
        series(x)
    } else {
        asymptotic(x)
    }
}

/// Power series (A&S 9.1.10-9.1.11).
fn series(x: f64) -> (f64, f64, f64, f64) {
    let h = x / 2.0;
    let q = -h * h;
    let (mut j0, mut j1) = (0.0, 0.0);
    let (mut s0, mut s1) = (0.0, 0.0);
    let mut t0 = 1.0; // (−x²/4)^m / (m!)²
    let mut t1 = h; // (x/2) (−x²/4)^m / (m! (m+1)!)
    let mut hm = 0.0; // harmonic number H_m
    for m in 0..200 {
        let hm1 = hm + 1.0 / (m as f64 + 1.0);
        j0 += t0;
        j1 += t1;
        s0 += hm * t0;
        s1 += (hm + hm1) * t1;
        if t0.abs() < 1e-18 * j0.abs().max(1e-300) && m > 2 && t1.abs() < 1e-18 {
            break;
        }
        let mf = m as f64;
        t0 *= q / ((mf + 1.0) * (mf + 1.0));
        t1 *= q / ((mf + 1.0) * (mf + 2.0));
        hm = hm1;
    }
    let lg = (h).ln() + EULER_GAMMA;
    let y0 = 2.0 / PI * (lg * j0 - s0);
    // Y1 = (2/π) ln(x/2) J1 − 2/(π x) − (1/π) Σ (ψ(m+1) + ψ(m+2)) ..., ψ(m+1) = H_m − γ
    let y1 = 2.0 / PI * (h.ln() * j1) - 2.0 / (PI * x) - (s1 - 2.0 * EULER_GAMMA * j1) / PI;
    (j0, j1, y0, y1)
}

/// Hankel's expansion (A&S 9.2.5-9.2.10) for large x.
fn asymptotic(x: f64) -> (f64, f64, f64, f64) {
    let pq = |nu: f64| {
        let mu = 4.0 * nu * nu;
        let (mut p, mut q) = (1.0, 0.0);
        let mut term = 1.0;
        let mut last = f64::INFINITY;
        for k in 1..40 {
            let j = (2 * k - 1) as f64;
            term *= (mu - j * j) / (k as f64 * 8.0 * x);
            if term.abs() > last || term.abs() < 1e-17 {
                break;
            }
            last = term.abs();
            match k % 4 {
                1 => q += term,
                2 => p -= term,
                3 => q -= term,
                _ => p += term,
            }
        }
        (p, q)
    };
    let amp = (2.0 / (PI * x)).sqrt();
    let (p0, q0) = pq(0.0);
    let (p1, q1) = pq(1.0);
    let c0 = x - PI / 4.0;
    let c1 = x - 3.0 * PI / 4.0;
    (
        amp * (p0 * c0.cos() - q0 * c0.sin()),
        amp * (p1 * c1.cos() - q1 * c1.sin()),
        amp * (p0 * c0.sin() + q0 * c0.cos()),
        amp * (p1 * c1.sin() + q1 * c1.cos()),
    )
}

/// Theodorsen's function C(k) (C(0) = 1).
pub fn theodorsen_c(k: f64) -> C64 {
    if k <= 0.0 {
        return C64::new(1.0, 0.0);
    }
    let (j0, j1, y0, y1) = bessel_01(k);
    let h0 = C64::new(j0, -y0);
    let h1 = C64::new(j1, -y1);
    h1 / (h1 + C64::new(0.0, 1.0) * h0)
}

/// Q_2D(k) of a section of semi-chord b with pitch axis at a (module doc), per unit span and q∞.
pub fn section_q(k: f64, a: f64, b: f64) -> Matrix2<C64> {
    let c = theodorsen_c(k);
    let i = C64::new(0.0, 1.0);
    let s = 2.0 * PI * b * b;
    let kc = C64::new(k * k, 0.0);
    let circ = c * 2.0 * (1.0 + i * k * (0.5 - a)); // 2 C (1 + i k (½ − a))
    Matrix2::new(
        (kc - i * k * 2.0 * c) * s,
        (i * k + a * k * k + circ) * s,
        (kc * a - i * k * 2.0 * (a + 0.5) * c) * s,
        (kc * (0.125 + a * a) - i * k * (0.5 - a) + circ * (a + 0.5)) * s,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bessel_functions_match_scipy() {
        // scipy.special j0, j1, y0, y1
        let table = [
            (
                0.3,
                0.9776262465382961,
                0.148318816273104,
                -0.8072735778045195,
                -2.2931051383885293,
            ),
            (
                2.5,
                -0.04838377646819804,
                0.497094102464274,
                0.498070359615232,
                0.14591813796678577,
            ),
            (
                11.9,
                0.02504944169958986,
                -0.22898324966192404,
                -0.2298332139433751,
                -0.03471149833403043,
            ),
            (
                12.1,
                0.06966677360680752,
                -0.21574897337692486,
                -0.21843838055092546,
                -0.07873693145139557,
            ),
            (
                30.0,
                -0.08636798358104031,
                -0.11875106261662305,
                -0.11729573168666398,
                0.08442557066174713,
            ),
        ];
        for (x, j0, j1, y0, y1) in table {
            let g = bessel_01(x);
            for (a, b) in [(g.0, j0), (g.1, j1), (g.2, y0), (g.3, y1)] {
                assert!((a - b).abs() < 1e-10, "x = {x}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn theodorsen_function_matches_scipy() {
        // hankel2(1,k)/(hankel2(1,k) + 1j hankel2(0,k)) from scipy.special
        let table = [
            (0.01, 0.9824215028330961, -0.04565209274931734),
            (0.1, 0.8319241049652761, -0.172302228734195),
            (0.5, 0.5979360642501321, -0.15070950316263532),
            (1.0, 0.539434871077794, -0.10027290286410774),
            (2.0, 0.5129548124291315, -0.057691283421679916),
            (5.0, 0.502397311392114, -0.024598525942631306),
            (20.0, 0.500155791262332, -0.006243206957444722),
        ];
        for (k, f, g) in table {
            let c = theodorsen_c(k);
            assert!((c.re - f).abs() < 1e-10 && (c.im - g).abs() < 1e-10, "k = {k}: {c}");
        }
    }

    #[test]
    fn steady_section_has_lift_slope_two_pi_at_quarter_chord() {
        let q = section_q(0.0, -0.5, 0.5);
        // lift per unit α = Q_hα / b = 2π c q∞ ... per q∞ and unit span: 2π c = 2π
        assert!((q[(0, 1)].re / 0.5 - 2.0 * PI).abs() < 1e-12);
        // no moment about the quarter chord
        assert!(q[(1, 1)].norm() < 1e-12);
    }
}

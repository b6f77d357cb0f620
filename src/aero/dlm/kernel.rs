//! The oscillatory increment of Landahl's kernel at one point of a sending doublet line, in the
//! sending box's local axes (Rodden, Giesing & Kálmán 1971; Rodden, Taylor & McIntosh 1998).
//! We keep the 1968 sign convention of K1, K2 (the 1971 paper switches it), as PanelAero does,
//! so that D1 + D2 adds to the vortex-lattice D0 directly.

use super::integrals::{i1_3i2_phase, IntegralApprox};
use crate::aero::C64;

/// Geometry of one (receiving point, doublet-line point) pair.
#[derive(Debug, Clone, Copy)]
pub struct KernelPoint {
    /// x0 = x̄ − η tan Λ: streamwise distance from the doublet point to the receiving point.
    pub x0: f64,
    /// y0 = ȳ − η: spanwise distance in the sending box's plane.
    pub y0: f64,
    /// z̄: distance normal to the sending box's plane.
    pub z: f64,
}

/// Flow and box-pair constants shared by all points of one pair.
#[derive(Debug, Clone, Copy)]
pub struct KernelConsts {
    pub mach: f64,
    /// ω/V (1/m) = k/b.
    pub omega_v: f64,
    /// cos and sin of γr − γs (relative dihedral of receiving and sending box).
    pub cos_g: f64,
    pub sin_g: f64,
    pub approx: IntegralApprox,
}

/// (P1, P2): planar and nonplanar numerators of the incremental kernel, with the steady parts
/// K10, K20 taken out (eqs 15-16 of Rodden 1971), so that they vanish at ω = 0:
///   P1 = −(K1 e^{−i ω x0/V} − K10) T1,   T1 = cos(γr − γs)                       (1971 eq 27b, 5)
///   P2 = −(K2 e^{−i ω x0/V} − K20) T2,   T2 = z̄ (z̄ cos(γr − γs) − y0 sin(γr − γs)) (eq 36b, 21a ×r1²)
#[inline]
pub fn incremental_numerators(p: KernelPoint, c: &KernelConsts, need_p2: bool) -> (C64, C64) {
    let (sx, cx) = (c.omega_v * p.x0).sin_cos();
    incremental_numerators_phase(p, c, C64::new(cx, -sx), need_p2)
}

/// As `incremental_numerators`, with the phase `ekx` = e^{−i ω x0/V} given (the AIC assembly
/// factors it as e^{−i ω x_r/V} e^{+i ω x_q/V} and saves a sine and cosine per point).
#[inline]
pub fn incremental_numerators_phase(p: KernelPoint, c: &KernelConsts, ekx: C64, need_p2: bool) -> (C64, C64) {
    let m = c.mach;
    let beta2 = 1.0 - m * m; // eq 9
    let r1sq = p.y0 * p.y0 + p.z * p.z;
    let r1 = r1sq.sqrt(); // eq 4
    let t1 = c.cos_g;
    let t2 = p.z * (p.z * c.cos_g - p.y0 * c.sin_g);
    let scale = p.x0.abs().max(1e-300);
    if r1 <= 1e-12 * scale {
        // On the doublet point's own streamline: K1 → −2, K2 → 4 downstream, 0 upstream
        // (limits of eqs 7-8 as r1 → 0); K10, K20 have the same limits.
        return if p.x0 >= 0.0 {
            let d = ekx - 1.0;
            (d * (2.0 * t1), d * (-4.0 * t2))
        } else {
            (C64::new(0.0, 0.0), C64::new(0.0, 0.0))
        };
    }
    let r = (p.x0 * p.x0 + beta2 * r1sq).sqrt(); // eq 10
    let u1 = (m * r - p.x0) / (beta2 * r1); // eq 11
    let k1 = c.omega_v * r1; // eq 12 (ω/V, not NASTRAN's reduced frequency)
    let (su, cu) = (k1 * u1.abs()).sin_cos();
    let e_abs = C64::new(cu, -su); // e^{−i k1 |u1|}
    let (i1, i2x3) = i1_3i2_phase(u1, k1, e_abs, c.approx, need_p2);
    let s2 = 1.0 + u1 * u1;
    let s = s2.sqrt();
    let eku = if u1 >= 0.0 { e_abs } else { e_abs.conj() };
    let mr1_r = m * r1 / r;
    // eq 7 (Landahl): K1 = −I1 − M r1 e^{−i k1 u1} / (R √(1+u1²))
    let k1_kernel = -i1 - eku * (mr1_r / s);
    let k10 = -1.0 - p.x0 / r; // eq 15
    let p1 = -(k1_kernel * ekx - k10) * t1;
    if !need_p2 {
        return (p1, C64::new(0.0, 0.0));
    }
    // eq 8: K2 = 3 I2 + i k1 M² r1² e/(R² √(1+u1²)) + M r1 e [(1+u1²) β² r1²/R² + 2 + M r1 u1/R] / (R (1+u1²)^{3/2})
    let k2_kernel = i2x3
        + eku * C64::new(0.0, k1 * mr1_r * mr1_r / s)
        + eku * (mr1_r * (s2 * beta2 * r1sq / (r * r) + 2.0 + mr1_r * u1) / (s2 * s));
    let k20 = 2.0 + p.x0 * (2.0 + beta2 * r1sq / (r * r)) / r; // eq 16
    let p2 = -(k2_kernel * ekx - k20) * t2;
    (p1, p2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn increment_vanishes_at_zero_frequency() {
        for approx in [IntegralApprox::Laschka, IntegralApprox::Desmarais] {
            let c = KernelConsts {
                mach: 0.6,
                omega_v: 0.0,
                cos_g: 0.8,
                sin_g: 0.6,
                approx,
            };
            for &(x0, y0, z) in &[(0.3, 0.2, 0.1), (-1.0, 0.5, -0.3), (2.0, -0.1, 0.4)] {
                let (p1, p2) = incremental_numerators(KernelPoint { x0, y0, z }, &c, true);
                // the integral fits are accurate to ~1e-4 (Desmarais) / 1e-3 (Laschka)
                assert!(p1.norm() < 5e-3 && p2.norm() < 5e-3, "{approx:?} {p1} {p2}");
            }
        }
    }

    #[test]
    fn streamline_limit_is_continuous() {
        let c = KernelConsts {
            mach: 0.5,
            omega_v: 1.3,
            cos_g: 1.0,
            sin_g: 0.0,
            approx: IntegralApprox::Desmarais,
        };
        let (a, _) = incremental_numerators(
            KernelPoint {
                x0: 0.4,
                y0: 0.0,
                z: 0.0,
            },
            &c,
            false,
        );
        let (b, _) = incremental_numerators(
            KernelPoint {
                x0: 0.4,
                y0: 1e-7,
                z: 0.0,
            },
            &c,
            false,
        );
        assert!((a - b).norm() < 1e-4, "{a} {b}");
    }
}

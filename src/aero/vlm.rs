//! Steady part: the vortex lattice (a horseshoe per box: bound vortex on the doublet line, trailing
//! legs to x = +∞) with Prandtl-Glauert compressibility by stretching x by 1/β (Hedman 1965;
//! Katz & Plotkin 2001, Sect. 10.4.5-10.4.7, Biot-Savart for finite and semi-infinite segments).
//!
//! Kutta-Joukowski relates the circulation to the pressure jump, Γ/V = Δcp c/2, with c the box's
//! real (unstretched) chord: in the stretched space the chord is c/β but Δcp = Δcp_inc/β, so the
//! factor c/2 holds unchanged. `dlm::aic` assembles `D0[r, s]` from these pieces: normalwash at
//! collocation point r per unit Δcp on box s (the steady part of D in `aero/mod.rs`).

use super::geometry::mesh::P3;

/// Induced velocity of a unit-circulation segment a→b at p (Biot-Savart).
#[inline]
pub fn segment(p: P3, a: P3, b: P3, cutoff2: f64) -> P3 {
    let r1 = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let r2 = [p[0] - b[0], p[1] - b[1], p[2] - b[2]];
    let c = [
        r1[1] * r2[2] - r1[2] * r2[1],
        r1[2] * r2[0] - r1[0] * r2[2],
        r1[0] * r2[1] - r1[1] * r2[0],
    ];
    let c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let n1 = (r1[0] * r1[0] + r1[1] * r1[1] + r1[2] * r1[2]).sqrt();
    let n2 = (r2[0] * r2[0] + r2[1] * r2[1] + r2[2] * r2[2]).sqrt();
    if c2 <= cutoff2 || n1 * n1 <= cutoff2 || n2 * n2 <= cutoff2 {
        return [0.0; 3];
    }
    let r0 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let f = (r0[0] * (r1[0] / n1 - r2[0] / n2) + r0[1] * (r1[1] / n1 - r2[1] / n2) + r0[2] * (r1[2] / n1 - r2[2] / n2))
        / (4.0 * std::f64::consts::PI * c2);
    [c[0] * f, c[1] * f, c[2] * f]
}

/// Induced velocity at p of a unit vortex from `a` to x = +∞ along +x.
#[inline]
pub fn semi_infinite(p: P3, a: P3, cutoff2: f64) -> P3 {
    let r = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    // d × r with d = x̂: (0, −r_z, r_y)
    let h2 = r[1] * r[1] + r[2] * r[2];
    let nr = (r[0] * r[0] + h2).sqrt();
    if h2 <= cutoff2 || nr * nr <= cutoff2 {
        return [0.0; 3];
    }
    let f = (1.0 + r[0] / nr) / (4.0 * std::f64::consts::PI * h2);
    [0.0, -r[2] * f, r[1] * f]
}

/// Normalwash at `p` (normal `n`) of a unit-Γ horseshoe on box `s`, all x already divided by β.
#[inline]
pub fn horseshoe_normalwash(p: P3, n: P3, a: P3, b: P3, cutoff2: f64) -> f64 {
    let vb = segment(p, a, b, cutoff2);
    let vo = semi_infinite(p, b, cutoff2); // leaving b downstream
    let vi = semi_infinite(p, a, cutoff2); // arriving at a from downstream: reversed
    (0..3).map(|i| (vb[i] + vo[i] - vi[i]) * n[i]).sum()
}

/// Stretch x by 1/β (Prandtl-Glauert).
#[inline]
pub fn stretch(p: P3, beta: f64) -> P3 {
    [p[0] / beta, p[1], p[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infinite_line_limit() {
        // A long bound segment along y at distance h below p: |v| = 1/(2π h).
        let v = segment([0.0, 0.0, 1.0], [0.0, -1e6, 0.0], [0.0, 1e6, 0.0], 0.0);
        assert!((v[0].abs() - 1.0 / (2.0 * std::f64::consts::PI)).abs() < 1e-9, "{v:?}");
        // Semi-infinite line seen from its start plane: half of the infinite line.
        let w = semi_infinite([0.0, 1.0, 0.0], [0.0, 0.0, 0.0], 0.0);
        assert!((w[2] - 1.0 / (4.0 * std::f64::consts::PI)).abs() < 1e-15, "{w:?}");
    }

    #[test]
    fn own_horseshoe_induces_downwash() {
        let w = horseshoe_normalwash(
            [0.5, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, -0.5, 0.0],
            [0.0, 0.5, 0.0],
            1e-14,
        );
        assert!(w < 0.0);
    }
}

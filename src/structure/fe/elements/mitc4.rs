//! MITC4 flat shell quadrilateral (Dvorkin & Bathe 1984): bilinear membrane and bending, with
//! the transverse shear strains interpolated from the edge midpoints ("mixed interpolation of
//! tensorial components"), which removes shear locking for thin plates on distorted meshes.
//!
//! Natural coordinates (r, s) ∈ [−1, 1]², nodes 1..4 at (−1,−1), (1,−1), (1,1), (−1,1),
//! N_a = ¼ (1 + r r_a)(1 + s s_a). Covariant shear strains γ_r = ∂w/∂r + β·∂x/∂r and
//! γ_s = ∂w/∂s + β·∂x/∂s are sampled at the tying points A (0, −1), C (0, 1) for γ_r and
//! D (−1, 0), B (1, 0) for γ_s, then
//! ```text
//! γ_r(r, s) = ½ (1 − s) γ_r^A + ½ (1 + s) γ_r^C,   γ_s(r, s) = ½ (1 − r) γ_s^D + ½ (1 + r) γ_s^B,
//! [γ_xz, γ_yz]ᵀ = J⁻¹ [γ_r, γ_s]ᵀ,   J = [x_r y_r; x_s y_s].
//! ```
//! Stiffness K = ∫ (B_mᵀ D_m B_m + B_bᵀ D_b B_b + B_sᵀ kGh B_s) dA and consistent mass
//! M = ∫ ρh Nᵀ N (u, v, w) + ρh³/12 Nᵀ N (θx, θy) dA, both by 2 × 2 Gauss (exact for the mass);
//! a laminate adds the B coupling (one 6 × 6 [A B; B D] over membrane strains and curvatures) and
//! the mass moment ∫ρz dz.
//! The drilling rotation θz has no mass and only the small Hughes-Brezzi penalty of `shell.rs`.

use nalgebra::{DMatrix, Vector3};

use super::shell::{self, add_drilling, add_mass, frame, jacobian, to_global, ShellSection, TX, TY, U, V};
use super::ElementMatrices;
use crate::structure::fe::error::{invalid, FeError};

const NODE_RS: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// N, ∂N/∂r, ∂N/∂s at (r, s).
fn shape(r: f64, s: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let mut n = [0.0; 4];
    let mut nr = [0.0; 4];
    let mut ns = [0.0; 4];
    for (a, [ra, sa]) in NODE_RS.iter().enumerate() {
        n[a] = 0.25 * (1.0 + r * ra) * (1.0 + s * sa);
        nr[a] = 0.25 * ra * (1.0 + s * sa);
        ns[a] = 0.25 * sa * (1.0 + r * ra);
    }
    (n, nr, ns)
}

/// Row of the covariant shear strain along direction `d` (0: r, 1: s) at (r, s), over the 24
/// local DOFs.
fn covariant_shear_row(xy: &[[f64; 2]], r: f64, s: f64, d: usize) -> [f64; 24] {
    let (n, nr, ns) = shape(r, s);
    let mut row = [0.0; 24];
    shell::covariant_shear_row(&mut row, &jacobian(xy, &nr, &ns), &n, &nr, &ns, d);
    row
}

/// Element matrices in global axes; `key` names the element in errors.
pub fn matrices(points: &[Vector3<f64>; 4], section: &ShellSection, key: &str) -> Result<ElementMatrices, FeError> {
    let fr = frame(points, key)?;
    let section = &section.in_frame(&fr.rotation, key)?;
    let blocks = section.stiffness_blocks();
    let xy = &fr.local_xy;
    // Convex and not degenerate: every corner turns the same way.
    let size2 = (0..4)
        .map(|a| {
            let b = (a + 2) % 4;
            (xy[a][0] - xy[b][0]).powi(2) + (xy[a][1] - xy[b][1]).powi(2)
        })
        .fold(0.0, f64::max);
    let corner = |a: usize| {
        let p = xy[(a + 3) % 4];
        let q = xy[a];
        let r = xy[(a + 1) % 4];
        (q[0] - p[0]) * (r[1] - q[1]) - (q[1] - p[1]) * (r[0] - q[0])
    };
    let turns: Vec<f64> = (0..4).map(corner).collect();
    let all_pos = turns.iter().all(|&t| t > 1e-10 * size2);
    let all_neg = turns.iter().all(|&t| t < -1e-10 * size2);
    if !(all_pos || all_neg) {
        return Err(invalid(
            format!("{key}.nodes"),
            format!("corner turns {turns:?}"),
            "zero-area or non-convex quadrilateral (check the node order: around the element, not across)",
        ));
    }
    // Tying-point strain rows (geometry at the tying point).
    let g_ra = covariant_shear_row(xy, 0.0, -1.0, 0);
    let g_rc = covariant_shear_row(xy, 0.0, 1.0, 0);
    let g_sd = covariant_shear_row(xy, -1.0, 0.0, 1);
    let g_sb = covariant_shear_row(xy, 1.0, 0.0, 1);

    let mut k = DMatrix::zeros(24, 24);
    let mut m = DMatrix::zeros(24, 24);
    let g = 1.0 / 3.0_f64.sqrt();
    for (r, s) in [(-g, -g), (g, -g), (g, g), (-g, g)] {
        let (n, nr, ns) = shape(r, s);
        let j = jacobian(xy, &nr, &ns);
        let det = j.determinant();
        if !(det > 0.0) {
            return Err(invalid(
                format!("{key}.nodes"),
                format!("det J = {det:.3e}"),
                "zero-area or inverted element",
            ));
        }
        let jinv = j
            .try_inverse()
            .ok_or_else(|| invalid(format!("{key}.nodes"), "det J = 0", "zero-area element"))?;
        // [N_x; N_y] = J⁻¹ [N_r; N_s]
        let nx: Vec<f64> = (0..4).map(|a| jinv[(0, 0)] * nr[a] + jinv[(0, 1)] * ns[a]).collect();
        let ny: Vec<f64> = (0..4).map(|a| jinv[(1, 0)] * nr[a] + jinv[(1, 1)] * ns[a]).collect();
        let mut bm = DMatrix::zeros(3, 24);
        let mut bb = DMatrix::zeros(3, 24);
        for a in 0..4 {
            bm[(0, 6 * a + U)] = nx[a];
            bm[(1, 6 * a + V)] = ny[a];
            bm[(2, 6 * a + U)] = ny[a];
            bm[(2, 6 * a + V)] = nx[a];
            // κxx = ∂θy/∂x, κyy = −∂θx/∂y, κxy = ∂θy/∂y − ∂θx/∂x
            bb[(0, 6 * a + TY)] = nx[a];
            bb[(1, 6 * a + TX)] = -ny[a];
            bb[(2, 6 * a + TY)] = ny[a];
            bb[(2, 6 * a + TX)] = -nx[a];
        }
        // Assumed covariant shear at (r, s), then Cartesian.
        let mut bs = DMatrix::zeros(3, 24);
        for c in 0..24 {
            let gr = 0.5 * (1.0 - s) * g_ra[c] + 0.5 * (1.0 + s) * g_rc[c];
            let gs = 0.5 * (1.0 - r) * g_sd[c] + 0.5 * (1.0 + r) * g_sb[c];
            bs[(0, c)] = jinv[(0, 0)] * gr + jinv[(0, 1)] * gs;
            bs[(1, c)] = jinv[(1, 0)] * gr + jinv[(1, 1)] * gs;
        }
        blocks.add(&mut k, &bm, &bb, &bs, det);
        add_drilling(&mut k, &n, &nx, &ny, section.drilling, det);
        add_mass(&mut m, &n, section, det);
    }
    Ok(ElementMatrices {
        k: to_global(&k, &fr.rotation),
        m: to_global(&m, &fr.rotation),
    })
}

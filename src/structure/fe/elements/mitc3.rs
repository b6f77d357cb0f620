//! MITC3 flat shell triangle (Lee & Bathe 2004): linear membrane (constant strain) and bending,
//! with the transverse shear tied to the edges. For meshes that need triangles; on the same node
//! count it is stiffer than MITC4, so prefer quadrilaterals where they fit.
//!
//! Natural coordinates (r, s), N = (1 − r − s, r, s). Covariant shear strains γ_r, γ_s
//! (as in MITC4) are sampled at (1) (½, 0) for γ_r, (2) (0, ½) for γ_s and (3) (½, ½) for
//! γ_s − γ_r (the hypotenuse's tangential strain), then
//! ```text
//! γ_r = γ_r⁽¹⁾ + c s,   γ_s = γ_s⁽²⁾ − c r,   c = (γ_s⁽²⁾ − γ_r⁽¹⁾) − (γ_s⁽³⁾ − γ_r⁽³⁾),
//! ```
//! constant tangential shear along each edge. Shear and mass by the 3-point rule (exact), the
//! constant membrane and bending strains by one point; drilling penalty as in `shell.rs`.

use nalgebra::{DMatrix, Matrix2, Vector3};

use super::shell::{self, add_btdb, add_drilling, add_mass, frame, jacobian, to_global, ShellSection, TX, TY, U, V};
use super::ElementMatrices;
use crate::structure::fe::error::{invalid, FeError};

fn shape(r: f64, s: f64) -> [f64; 3] {
    [1.0 - r - s, r, s]
}
const NR: [f64; 3] = [-1.0, 1.0, 0.0];
const NS: [f64; 3] = [-1.0, 0.0, 1.0];

fn covariant_shear_row(j: &Matrix2<f64>, r: f64, s: f64, d: usize) -> [f64; 18] {
    let mut row = [0.0; 18];
    shell::covariant_shear_row(&mut row, j, &shape(r, s), &NR, &NS, d);
    row
}

pub fn matrices(points: &[Vector3<f64>; 3], section: &ShellSection, key: &str) -> Result<ElementMatrices, FeError> {
    let fr = frame(points, key)?;
    let section = &section.in_frame(&fr.rotation, key)?;
    let blocks = section.stiffness_blocks();
    let xy = &fr.local_xy;
    let j = jacobian(xy, &NR, &NS);
    let det = j.determinant();
    let size2 = (0..3)
        .map(|a| {
            let b = (a + 1) % 3;
            (xy[a][0] - xy[b][0]).powi(2) + (xy[a][1] - xy[b][1]).powi(2)
        })
        .fold(0.0, f64::max);
    if !(det > 1e-10 * size2) {
        return Err(invalid(
            format!("{key}.nodes"),
            format!("2 A = {det:.3e}"),
            "zero-area triangle",
        ));
    }
    let jinv = j
        .try_inverse()
        .ok_or_else(|| invalid(format!("{key}.nodes"), "det J = 0", "zero-area triangle"))?;
    let area = 0.5 * det;
    let nx: Vec<f64> = (0..3).map(|a| jinv[(0, 0)] * NR[a] + jinv[(0, 1)] * NS[a]).collect();
    let ny: Vec<f64> = (0..3).map(|a| jinv[(1, 0)] * NR[a] + jinv[(1, 1)] * NS[a]).collect();
    let mut k = DMatrix::zeros(18, 18);
    let mut m = DMatrix::zeros(18, 18);
    let mut bm = DMatrix::zeros(3, 18);
    let mut bb = DMatrix::zeros(3, 18);
    for a in 0..3 {
        bm[(0, 6 * a + U)] = nx[a];
        bm[(1, 6 * a + V)] = ny[a];
        bm[(2, 6 * a + U)] = ny[a];
        bm[(2, 6 * a + V)] = nx[a];
        bb[(0, 6 * a + TY)] = nx[a];
        bb[(1, 6 * a + TX)] = -ny[a];
        bb[(2, 6 * a + TY)] = ny[a];
        bb[(2, 6 * a + TX)] = -nx[a];
    }
    blocks.add_membrane_bending(&mut k, &bm, &bb, area);

    let g1 = covariant_shear_row(&j, 0.5, 0.0, 0);
    let g2 = covariant_shear_row(&j, 0.0, 0.5, 1);
    let g3r = covariant_shear_row(&j, 0.5, 0.5, 0);
    let g3s = covariant_shear_row(&j, 0.5, 0.5, 1);
    for (r, s) in [(1.0 / 6.0, 1.0 / 6.0), (2.0 / 3.0, 1.0 / 6.0), (1.0 / 6.0, 2.0 / 3.0)] {
        let w = area / 3.0;
        let mut bs = DMatrix::zeros(3, 18);
        for col in 0..18 {
            let c = (g2[col] - g1[col]) - (g3s[col] - g3r[col]);
            let gr = g1[col] + c * s;
            let gs = g2[col] - c * r;
            bs[(0, col)] = jinv[(0, 0)] * gr + jinv[(0, 1)] * gs;
            bs[(1, col)] = jinv[(1, 0)] * gr + jinv[(1, 1)] * gs;
        }
        add_btdb(&mut k, &bs, &blocks.shear, w);
        let n = shape(r, s);
        add_drilling(&mut k, &n, &nx, &ny, section.drilling, w);
        add_mass(&mut m, &n, section, w);
    }
    Ok(ElementMatrices {
        k: to_global(&k, &fr.rotation),
        m: to_global(&m, &fr.rotation),
    })
}

//! 3-D Euler-Bernoulli beam (12 DOFs, Hermite cubic bending, linear axial and torsion) with
//! consistent mass and rigid end offsets.
//!
//! Local axes: x̂ from end a to end b (ends = nodes + offsets), ẑ = x̂ × v̂ / |x̂ × v̂| for the
//! orientation vector v, ŷ = ẑ × x̂. Local DOFs per end (u, v, w, θx, θy, θz). Bending in the
//! x-y plane (v, θz = v') uses EI_z; in the x-z plane (w, θy = −w') EI_y:
//! ```text
//! K_v = EI_z/L³ [12 6L −12 6L; 6L 4L² −6L 2L²; −12 −6L 12 −6L; 6L 2L² −6L 4L²]  over (v_a θz_a v_b θz_b)
//! M_v = mL/420 [156 22L 54 −13L; 22L 4L² 13L −3L²; 54 13L 156 −22L; −13L −3L² −22L 4L²]
//! ```
//! and the x-z blocks are the same with the sign of every w-θ coupling flipped. Axial EA/L,
//! torsion GJ/L, their masses mL/6 [2 1; 1 2] and I_p L/6 [2 1; 1 2].
//! An offset o from the node to the beam end makes u_end = u_node + θ × o, i.e.
//! T = [I −[o]×; 0 I] per end, K_node = Tᵀ K_end T.

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::ElementMatrices;
use crate::structure::fe::error::{invalid, FeError};
use crate::structure::fe::mesh::BeamSection;

/// Skew matrix [o]× with [o]× a = o × a.
pub fn skew(o: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -o.z, o.y, o.z, 0.0, -o.x, -o.y, o.x, 0.0)
}

/// Local 12×12 stiffness and mass of a beam of length L.
#[allow(non_snake_case)]
pub fn local_matrices(sec: &BeamSection, L: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut k = DMatrix::zeros(12, 12);
    let mut m = DMatrix::zeros(12, 12);
    let put = |a: &mut DMatrix<f64>, idx: &[usize], blk: &[f64], f: f64| {
        let n = idx.len();
        for i in 0..n {
            for j in 0..n {
                a[(idx[i], idx[j])] += f * blk[i * n + j];
            }
        }
    };
    let bar = [1.0, -1.0, -1.0, 1.0];
    let bar_m = [2.0, 1.0, 1.0, 2.0];
    put(&mut k, &[0, 6], &bar, sec.ea_n / L);
    put(&mut k, &[3, 9], &bar, sec.gj_n_m2 / L);
    put(&mut m, &[0, 6], &bar_m, sec.mass_per_length_kg_m * L / 6.0);
    put(&mut m, &[3, 9], &bar_m, sec.polar_inertia_kg_m * L / 6.0);
    let l = L;
    let kb = |s: f64| {
        [
            12.0,
            s * 6.0 * l,
            -12.0,
            s * 6.0 * l,
            s * 6.0 * l,
            4.0 * l * l,
            -s * 6.0 * l,
            2.0 * l * l,
            -12.0,
            -s * 6.0 * l,
            12.0,
            -s * 6.0 * l,
            s * 6.0 * l,
            2.0 * l * l,
            -s * 6.0 * l,
            4.0 * l * l,
        ]
    };
    let mb = |s: f64| {
        [
            156.0,
            s * 22.0 * l,
            54.0,
            -s * 13.0 * l,
            s * 22.0 * l,
            4.0 * l * l,
            s * 13.0 * l,
            -3.0 * l * l,
            54.0,
            s * 13.0 * l,
            156.0,
            -s * 22.0 * l,
            -s * 13.0 * l,
            -3.0 * l * l,
            -s * 22.0 * l,
            4.0 * l * l,
        ]
    };
    // x-y plane: (v, θz) with θz = +v'; x-z plane: (w, θy) with θy = −w'.
    put(&mut k, &[1, 5, 7, 11], &kb(1.0), sec.ei_z_n_m2 / l.powi(3));
    put(&mut k, &[2, 4, 8, 10], &kb(-1.0), sec.ei_y_n_m2 / l.powi(3));
    let mm = sec.mass_per_length_kg_m * l / 420.0;
    put(&mut m, &[1, 5, 7, 11], &mb(1.0), mm);
    put(&mut m, &[2, 4, 8, 10], &mb(-1.0), mm);
    (k, m)
}

/// Global matrices over the two nodes' 12 DOFs.
pub fn matrices(
    node_xyz: [Vector3<f64>; 2],
    offsets: [Vector3<f64>; 2],
    orientation: Vector3<f64>,
    sec: &BeamSection,
    key: &str,
) -> Result<ElementMatrices, FeError> {
    let a = node_xyz[0] + offsets[0];
    let b = node_xyz[1] + offsets[1];
    let len = (b - a).norm();
    let scale = a.norm().max(b.norm()).max(1.0);
    if !(len > 1e-9 * scale) {
        return Err(invalid(
            format!("{key}.nodes"),
            format!("length {len:.3e} m"),
            "zero-length beam (its ends coincide)",
        ));
    }
    let ex = (b - a) / len;
    let ez = ex.cross(&orientation);
    if ez.norm() < 1e-6 * orientation.norm() {
        return Err(invalid(
            format!("{key}.orientation"),
            format!("[{}, {}, {}]", orientation.x, orientation.y, orientation.z),
            "the orientation vector is parallel to the beam",
        ));
    }
    let ez = ez.normalize();
    let ey = ez.cross(&ex);
    let r = Matrix3::from_rows(&[ex.transpose(), ey.transpose(), ez.transpose()]);
    let (kl, ml) = local_matrices(sec, len);
    // T = diag(R, R, R, R) · offsets (end DOFs from node DOFs)
    let mut t = DMatrix::zeros(12, 12);
    for (e, o) in offsets.iter().enumerate() {
        let off = DMatrix::from_fn(3, 3, |i, j| -skew(o)[(i, j)]);
        let rr = DMatrix::from_fn(3, 3, |i, j| r[(i, j)]);
        t.view_mut((6 * e, 6 * e), (3, 3)).copy_from(&rr);
        t.view_mut((6 * e, 6 * e + 3), (3, 3)).copy_from(&(&rr * off));
        t.view_mut((6 * e + 3, 6 * e + 3), (3, 3)).copy_from(&rr);
    }
    Ok(ElementMatrices {
        k: t.transpose() * kl * &t,
        m: t.transpose() * ml * &t,
    })
}

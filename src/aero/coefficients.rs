//! Rigid-body lift and moment coefficients of a mesh in harmonic pitch and plunge: the numbers a
//! panel code is checked against (docs/references.md; PanelAero live in tests/python).
//!
//! Pitch: amplitude α (rad, nose up) about x = x_ref: d = −(x − x_ref) α, so
//! w = α [1 + i (k/b)(x − x_ref)]. Plunge: d = h (m, up), w = −i (k/b) h/b per unit h/b.
//! CL = Σ Δcp A n_z / S, CM = −Σ Δcp A n_z (x_load − x_ref) / (S c_ref) (nose up positive),
//! per unit α or h/b. For a half-span model S is the half area (CL is the same as full span).

use super::dlm::{Aic, DlmKernel};
use super::error::AeroError;
use super::geometry::mesh::AeroMesh;
use super::C64;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RigidCoefficients {
    pub mach: f64,
    pub k: f64,
    /// [re, im] per unit pitch angle.
    pub cl_pitch: [f64; 2],
    pub cm_pitch: [f64; 2],
    /// [re, im] per unit plunge h/b.
    pub cl_plunge: [f64; 2],
    pub cm_plunge: [f64; 2],
}

/// Pressure distributions Δcp of pitch (column 0) and plunge (column 1).
pub fn rigid_pressures(mesh: &AeroMesh, aic: &Aic, b_ref: f64, x_ref: f64) -> Result<DMatrix<C64>, AeroError> {
    let n = mesh.n_boxes();
    let kb = aic.k / b_ref;
    let mut w = DMatrix::<C64>::zeros(n, 2);
    for (i, b) in mesh.boxes.iter().enumerate() {
        let x = b.collocation[0];
        // normal displacement per unit α: d = −(x − x_ref) n_z, slope −n_z
        let nz = b.normal[2];
        w[(i, 0)] = C64::new(nz, kb * (x - x_ref) * nz);
        // plunge h = b: d = b n_z
        w[(i, 1)] = C64::new(0.0, -kb * b_ref * nz);
    }
    aic.pressures(&w)
}

/// CL and CM of pitch and plunge at one (M, k), reference chord c_ref = 2 b_ref.
pub fn rigid_coefficients(
    mesh: &AeroMesh,
    mach: f64,
    k: f64,
    b_ref: f64,
    x_ref: f64,
    kernel: DlmKernel,
) -> Result<RigidCoefficients, AeroError> {
    let aic = Aic::new(mesh, mach, k, b_ref, kernel)?;
    let cp = rigid_pressures(mesh, &aic, b_ref, x_ref)?;
    let s = mesh.area_m2();
    let c_ref = 2.0 * b_ref;
    let mut cl = [C64::new(0.0, 0.0); 2];
    let mut cm = [C64::new(0.0, 0.0); 2];
    for (i, b) in mesh.boxes.iter().enumerate() {
        for j in 0..2 {
            let f = cp[(i, j)] * (b.area_m2 * b.normal[2]);
            cl[j] += f / s;
            cm[j] -= f * (b.load_point[0] - x_ref) / (s * c_ref);
        }
    }
    Ok(RigidCoefficients {
        mach,
        k,
        cl_pitch: [cl[0].re, cl[0].im],
        cm_pitch: [cm[0].re, cm[0].im],
        cl_plunge: [cl[1].re, cl[1].im],
        cm_plunge: [cm[1].re, cm[1].im],
    })
}

//! Strip theory: Theodorsen's two-dimensional forces (`theodorsen::section_q`) on every spanwise
//! strip of boxes, behind the same interface as the DLM (a `GafSet` from the same mesh, spline
//! and modes). For typical sections and high-aspect-ratio beam wings.
//!
//! Each strip (the n_chord boxes at one spanwise station) has chord c_s = Σ box chords, semi-chord
//! b_s = c_s/2, width Δs and midchord x_s. A mode's motion on the strip is the least-squares line
//! through its normal displacements at the boxes' load and collocation points,
//! d(x) ≈ h + (x − x_s) ∂d/∂x, so h̄ = h/b_s and α = −∂d/∂x about the midchord (a = 0). Then
//!   Q_ij = Σ_strips Δs [h̄_i, α_i] Q_2D(k b_s/b_ref; a = 0, b_s) [h̄_j, α_j]ᵀ.
//! Theodorsen's theory is incompressible: a Mach number other than 0 is refused (`check_mach`), since
//! forces computed without compressibility would be labelled as if they had it. No tip loss, no
//! symmetry image (2-D).

use super::error::AeroError;
use super::gaf::{check_lists, ComplexMatrix, GafSet, GAF_FORMAT};
use super::geometry::mesh::{AeroMesh, Symmetry};
use super::geometry::surface::Surface;
use super::theodorsen::section_q;
use super::C64;
use crate::structure::modal_model::ModalModel;
use nalgebra::DMatrix;

/// One strip and the motion of every mode on it.
#[derive(Debug, Clone)]
pub struct Strip {
    pub width_m: f64,
    pub semichord_m: f64,
    pub x_mid_m: f64,
    /// h̄ and α of each mode.
    pub heave: Vec<f64>,
    pub pitch: Vec<f64>,
}

pub struct StripSolver {
    pub b_ref: f64,
    pub strips: Vec<Strip>,
    pub n_modes: usize,
}

impl StripSolver {
    /// From a mesh and its spline applied to the modes (G Φ at load and collocation points).
    pub fn new(mesh: &AeroMesh, b_ref: f64, load_modes: &DMatrix<f64>, colloc_modes: &DMatrix<f64>) -> StripSolver {
        let n_modes = load_modes.ncols();
        let mut strips = Vec::new();
        for (si, range) in mesh.surface_boxes.iter().enumerate() {
            let nc = mesh.surfaces[si].n_chord;
            for start in range.clone().step_by(nc) {
                let boxes = &mesh.boxes[start..start + nc];
                let chord: f64 = boxes.iter().map(|b| b.chord_m).sum();
                let area: f64 = boxes.iter().map(|b| b.area_m2).sum();
                let c = boxes[0].corners;
                let x_le = 0.5 * (c[0][0] + c[3][0]);
                let x_mid = x_le + 0.5 * chord;
                // least-squares line through 2 nc points
                let pts: Vec<(usize, f64, bool)> = (0..nc)
                    .flat_map(|i| {
                        [
                            (start + i, boxes[i].load_point[0] - x_mid, true),
                            (start + i, boxes[i].collocation[0] - x_mid, false),
                        ]
                    })
                    .collect();
                let np = pts.len() as f64;
                let sx: f64 = pts.iter().map(|p| p.1).sum();
                let sxx: f64 = pts.iter().map(|p| p.1 * p.1).sum();
                let det = np * sxx - sx * sx;
                let mut heave = vec![0.0; n_modes];
                let mut pitch = vec![0.0; n_modes];
                for m in 0..n_modes {
                    let val = |p: &(usize, f64, bool)| {
                        if p.2 {
                            load_modes[(p.0, m)]
                        } else {
                            colloc_modes[(p.0, m)]
                        }
                    };
                    let sy: f64 = pts.iter().map(val).sum();
                    let sxy: f64 = pts.iter().map(|p| p.1 * val(p)).sum();
                    let slope = (np * sxy - sx * sy) / det;
                    let h = (sy - slope * sx) / np;
                    heave[m] = h / (0.5 * chord);
                    pitch[m] = -slope;
                }
                strips.push(Strip {
                    width_m: area / chord,
                    semichord_m: 0.5 * chord,
                    x_mid_m: x_mid,
                    heave,
                    pitch,
                });
            }
        }
        StripSolver { b_ref, strips, n_modes }
    }

    /// Q(ik) by strip theory.
    pub fn q_at(&self, k: f64) -> DMatrix<C64> {
        let n = self.n_modes;
        let mut q = DMatrix::<C64>::zeros(n, n);
        for s in &self.strips {
            let q2 = section_q(k * s.semichord_m / self.b_ref, 0.0, s.semichord_m);
            for i in 0..n {
                for j in 0..n {
                    let vi = [s.heave[i], s.pitch[i]];
                    let vj = [s.heave[j], s.pitch[j]];
                    let mut v = C64::new(0.0, 0.0);
                    for r in 0..2 {
                        for c in 0..2 {
                            v += q2[(r, c)] * (vi[r] * vj[c]);
                        }
                    }
                    q[(i, j)] += v * s.width_m;
                }
            }
        }
        q
    }
}

/// Strip theory has no Mach number: anything but M = 0 would be incompressible forces under a
/// compressible label, so it is an error naming `mach` and what to use instead.
pub fn check_mach(machs: &[f64]) -> Result<(), AeroError> {
    match machs.iter().find(|&&m| m != 0.0) {
        Some(&m) => Err(super::error::invalid(
            "mach",
            m,
            "strip theory (aero.method = \"strip\") is Theodorsen's incompressible aerodynamics and has no Mach number: use mach = [0.0], or aero.method = \"dlm\" for compressible forces",
        )),
        None => Ok(()),
    }
}

/// The strip-theory GAF set of a modal model on the given surfaces.
#[allow(clippy::too_many_arguments)]
pub fn gaf_set_for(
    surfaces: &[Surface],
    symmetry: Symmetry,
    b_ref_m: f64,
    modal: &ModalModel,
    n_modes: usize,
    machs: &[f64],
    ks: &[f64],
    mode_frequencies_hz: &[f64],
) -> Result<GafSet, AeroError> {
    check_lists(machs, ks)?;
    check_mach(machs)?;
    let mesh = AeroMesh::new(surfaces, symmetry)?;
    let spline = super::model::spline_for(&mesh, modal)?;
    let phi = super::model::nodal_dofs(modal, n_modes)?;
    let [load, colloc, _] = spline.times_modes(&phi);
    let solver = StripSolver::new(&mesh, b_ref_m, &load, &colloc);
    let row: Vec<ComplexMatrix> = ks
        .iter()
        .map(|&k| ComplexMatrix::from_matrix(&solver.q_at(k)))
        .collect();
    Ok(GafSet {
        format: GAF_FORMAT.to_string(),
        method: "strip-theodorsen".into(),
        b_ref_m,
        mach: machs.to_vec(),
        k: ks.to_vec(),
        n_modes,
        mode_frequencies_hz: mode_frequencies_hz.to_vec(),
        n_boxes: mesh.n_boxes(),
        q: machs.iter().map(|_| row.clone()).collect(),
    })
}

#[cfg(test)]
mod mach_tests {
    use super::check_mach;

    #[test]
    fn only_mach_zero_is_taken() {
        assert!(check_mach(&[0.0]).is_ok());
        let e = check_mach(&[0.0, 0.5]).unwrap_err().to_string();
        assert!(
            e.contains("mach") && e.contains("0.5") && e.contains("incompressible"),
            "{e}"
        );
    }
}

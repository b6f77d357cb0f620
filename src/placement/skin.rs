//! Candidate points on the lifting surface (the skin a rig measures and pushes on): the centre of every
//! aero box, its mode shapes through the model's own aero spline, Φ_skin = S Φ (the beam spline of a
//! stick wing sees torsion there, the beam nodes' tz does not). A force f at the points loads the
//! structure with Sᵀ f (virtual work), so its generalised force is Φ_skinᵀ f = Φᵀ Sᵀ f.

use super::candidates::{Candidates, PointSpline};
use super::error::{invalid, PlacementError};
use crate::aero::geometry::mesh::{AeroMesh, Symmetry};
use crate::aero::geometry::surface::Surface;
use crate::aero::model::nodal_dofs;
use crate::aero::point_spline::point_spline;
use crate::structure::modal_model::ModalModel;

/// Surface point ids are this plus the 1-based box number (boxes numbered surface by surface, chordwise
/// first, as the aero mesh orders them): stable for a given [aero] mesh, and printable.
pub const SURFACE_POINT_ID_BASE: u32 = 100_000;

/// A row below this fraction of the largest |φ| counts as not moving (as for the structure's nodes).
const CLAMPED_FRACTION: f64 = 1e-12;

impl Candidates {
    /// One candidate at the centre of every box of the surfaces' mesh, with its normal displacement in
    /// every mode of `model` through the surfaces' splines. Points that move in no mode are left out.
    pub fn on_surface(model: &ModalModel, surfaces: &[Surface], symmetry: Symmetry) -> Result<Self, PlacementError> {
        let stage = |e: crate::aero::AeroError| invalid("loop.candidates", "surface", format!("aero spline: {e}"));
        let mesh = AeroMesh::new(surfaces, symmetry).map_err(stage)?;
        let n_box = mesh.n_boxes() as u32;
        if SURFACE_POINT_ID_BASE.checked_add(n_box).is_none() {
            return Err(invalid(
                "loop.candidates",
                "surface",
                format!("{n_box} boxes: too many to number"),
            ));
        }
        let targets: Vec<(usize, [f64; 3])> = mesh
            .boxes
            .iter()
            .map(|b| {
                let c = b.corners;
                let mid = |k: usize| 0.25 * (c[0][k] + c[1][k] + c[2][k] + c[3][k]);
                (b.surface, [mid(0), mid(1), mid(2)])
            })
            .collect();
        let s = point_spline(&mesh, model, &targets).map_err(stage)?;
        let phi_all = &s * nodal_dofs(model, model.n_modes()).map_err(stage)?;
        let scale = phi_all.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        let (moving, still): (Vec<usize>, Vec<usize>) =
            (0..targets.len()).partition(|&r| phi_all.row(r).iter().any(|v| v.abs() > CLAMPED_FRACTION * scale));
        let id = |r: usize| SURFACE_POINT_ID_BASE + 1 + r as u32;
        Ok(Candidates {
            node_ids: moving.iter().map(|&r| id(r)).collect(),
            coordinates_m: moving.iter().map(|&r| targets[r].1).collect(),
            phi: phi_all.select_rows(&moving),
            clamped_node_ids: still.iter().map(|&r| id(r)).collect(),
            spline: Some(PointSpline {
                structure_node_ids: model.nodes.iter().map(|n| n.id).collect(),
                s: s.select_rows(&moving),
            }),
        })
    }
}

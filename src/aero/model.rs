//! From a modal model to the GAF solver: mesh, spline node sets, nodal translations Φ.

use super::dlm::DlmKernel;
use super::error::{invalid, AeroError};
use super::gaf::GafSolver;
use super::geometry::mesh::{AeroMesh, Symmetry};
use super::geometry::surface::Surface;
use super::spline::{mesh_spline, SplineMatrices, SplineNode};
use crate::structure::modal_model::{Component, ModalModel};
use nalgebra::DMatrix;

/// Nodal translations of the first `n_modes` modes: 3 n_node × n_modes (tx, ty, tz per node;
/// components the model does not hold are 0). `tz` is required.
pub fn nodal_translations(modal: &ModalModel, n_modes: usize) -> Result<DMatrix<f64>, AeroError> {
    if modal.component_index(Component::Tz).is_none() {
        return Err(invalid(
            "structure.modal_model",
            &modal.name,
            "the aero spline needs the tz component of the mode shapes",
        ));
    }
    if n_modes == 0 || n_modes > modal.n_modes() {
        return Err(invalid(
            "n_modes",
            n_modes,
            format!("must be in 1..={} (the modes of '{}')", modal.n_modes(), modal.name),
        ));
    }
    let cols = [Component::Tx, Component::Ty, Component::Tz].map(|c| modal.component_index(c));
    let nn = modal.n_nodes();
    Ok(DMatrix::from_fn(3 * nn, n_modes, |r, m| {
        let (node, c) = (r / 3, r % 3);
        cols[c].map_or(0.0, |ci| modal.modes[m].shape[node][ci])
    }))
}

/// Spline node sets per surface: the listed ids, or every node.
pub fn node_sets(surfaces: &[Surface], modal: &ModalModel) -> Result<Vec<Vec<usize>>, AeroError> {
    surfaces
        .iter()
        .enumerate()
        .map(|(si, s)| match &s.spline_nodes {
            None => Ok((0..modal.n_nodes()).collect()),
            Some(ids) => ids
                .iter()
                .enumerate()
                .map(|(k, &id)| {
                    modal.node_index(id).ok_or_else(|| {
                        invalid(
                            format!("surfaces[{}].spline_nodes[{}]", si + 1, k + 1),
                            id,
                            format!("modal model '{}' has no such node", modal.name),
                        )
                    })
                })
                .collect(),
        })
        .collect()
}

/// The spline of a mesh from a modal model's nodes.
pub fn spline_for(mesh: &AeroMesh, modal: &ModalModel) -> Result<SplineMatrices, AeroError> {
    let nodes: Vec<SplineNode> = modal
        .nodes
        .iter()
        .map(|n| SplineNode {
            id: n.id,
            pos: [n.x_m, n.y_m, n.z_m],
        })
        .collect();
    let sets = node_sets(&mesh.surfaces, modal)?;
    mesh_spline(mesh, &nodes, &sets)
}

/// Mesh + spline + modes → DLM GAF solver.
pub fn dlm_solver(
    surfaces: &[Surface],
    symmetry: Symmetry,
    kernel: DlmKernel,
    b_ref_m: f64,
    modal: &ModalModel,
    n_modes: usize,
) -> Result<GafSolver, AeroError> {
    let mesh = AeroMesh::new(surfaces, symmetry)?;
    let spline = spline_for(&mesh, modal)?;
    let phi = nodal_translations(modal, n_modes)?;
    GafSolver::new(mesh, kernel, b_ref_m, &spline, &phi)
}

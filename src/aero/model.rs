//! From a modal model to the GAF solver: mesh, spline node sets, nodal DOFs Φ (6 per node).

use super::dlm::DlmKernel;
use super::error::{invalid, AeroError};
use super::gaf::GafSolver;
use super::geometry::mesh::{AeroMesh, Symmetry};
use super::geometry::surface::Surface;
use super::spline::{mesh_spline, SplineMatrices, SplineNode};
use crate::structure::modal_model::{Component, ModalModel};
use nalgebra::DMatrix;

/// Nodal DOFs of the first `n_modes` modes: 6 n_node × n_modes (tx, ty, tz, rx, ry, rz per node;
/// components the model does not hold are 0, which only the beam spline reads). `tz` is required.
pub fn nodal_dofs(modal: &ModalModel, n_modes: usize) -> Result<DMatrix<f64>, AeroError> {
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
    let cols = [
        Component::Tx,
        Component::Ty,
        Component::Tz,
        Component::Rx,
        Component::Ry,
        Component::Rz,
    ]
    .map(|c| modal.component_index(c));
    let nn = modal.n_nodes();
    Ok(DMatrix::from_fn(6 * nn, n_modes, |r, m| {
        let (node, c) = (r / 6, r % 6);
        cols[c].map_or(0.0, |ci| modal.modes[m].shape[node][ci])
    }))
}

/// Spline node sets per surface: the listed ids or, by default, the nodes that lie on the
/// surface: within 1 % of its size of its plane and inside its planform grown by 10 % of the
/// local chord and of the span (so a support structure's nodes off the plate, or another
/// surface's, do not enter its spline).
pub fn node_sets(surfaces: &[Surface], modal: &ModalModel) -> Result<Vec<Vec<usize>>, AeroError> {
    surfaces
        .iter()
        .enumerate()
        .map(|(si, s)| match (&s.beam_spline, &s.spline_nodes) {
            (Some(b), _) => beam_nodes(si, &b.nodes, modal),
            (None, None) => {
                let set: Vec<usize> = (0..modal.n_nodes())
                    .filter(|&i| {
                        let n = &modal.nodes[i];
                        on_surface(s, [n.x_m, n.y_m, n.z_m])
                    })
                    .collect();
                if set.len() < 3 {
                    return Err(invalid(
                        format!("surfaces[{}]", si + 1),
                        format!("{} nodes on it", set.len()),
                        format!(
                            "fewer than 3 nodes of modal model '{}' lie on this surface; list them in spline_nodes",
                            modal.name
                        ),
                    ));
                }
                Ok(set)
            }
            (None, Some(ids)) => ids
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

/// The node indices of a surface's beam line. Its rotations must be in the modal model: without
/// them a stick wing's torsion would silently never reach the boxes.
fn beam_nodes(si: usize, ids: &[u32], modal: &ModalModel) -> Result<Vec<usize>, AeroError> {
    let field = format!("surfaces[{}].beam_spline", si + 1);
    for c in [Component::Rx, Component::Ry, Component::Rz] {
        if modal.component_index(c).is_none() {
            return Err(invalid(
                format!("{field}.nodes"),
                format!("{ids:?}"),
                format!(
                    "the beam spline needs the rotations of the mode shapes, and modal model '{}' has no {}",
                    modal.name,
                    c.name()
                ),
            ));
        }
    }
    ids.iter()
        .enumerate()
        .map(|(k, &id)| {
            modal.node_index(id).ok_or_else(|| {
                invalid(
                    format!("{field}.nodes[{}]", k + 1),
                    id,
                    format!("modal model '{}' has no such node", modal.name),
                )
            })
        })
        .collect()
}

/// Is point p on the (slightly grown) planform of surface s?
fn on_surface(s: &Surface, p: [f64; 3]) -> bool {
    let g = s.dihedral_deg.to_radians();
    let (cg, sg) = (g.cos(), g.sin());
    let o = s.root_le_m;
    let along = (p[1] - o[1]) * cg + (p[2] - o[2]) * sg;
    let normal = (p[2] - o[2]) * cg - (p[1] - o[1]) * sg;
    let size = s.span_m.max(s.root_chord_m).max(s.tip_chord_m);
    if normal.abs() > 0.01 * size {
        return false;
    }
    let eta = along / s.span_m;
    if !(-0.1..=1.1).contains(&eta) {
        return false;
    }
    let e = eta.clamp(0.0, 1.0);
    let chord = s.root_chord_m + e * (s.tip_chord_m - s.root_chord_m);
    let le = o[0] + e * s.tip_le_offset();
    let xi = (p[0] - le) / chord.max(1e-12 * size);
    (-0.1..=1.1).contains(&xi)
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
    let phi = nodal_dofs(modal, n_modes)?;
    GafSolver::new(mesh, kernel, b_ref_m, &spline, &phi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::modal_model::{Mode, Node, MODAL_MODEL_FORMAT};
    use nalgebra::DVector;

    /// 4 x 3 nodes on a 1 x 2 m plate plus one support node below it and one far away.
    fn model() -> ModalModel {
        let mut nodes = Vec::new();
        for j in 0..3 {
            for i in 0..4 {
                nodes.push(Node {
                    id: (1 + i + 4 * j) as u32,
                    x_m: i as f64 / 3.0,
                    y_m: j as f64,
                    z_m: 0.0,
                });
            }
        }
        nodes.push(Node {
            id: 100,
            x_m: 1.0 / 3.0,
            y_m: 0.0,
            z_m: -0.5,
        });
        nodes.push(Node {
            id: 101,
            x_m: 5.0,
            y_m: 1.0,
            z_m: 0.0,
        });
        let shape: Vec<Vec<f64>> = nodes
            .iter()
            .map(|n| vec![n.y_m * n.y_m * 0.25 + 0.1 * n.x_m * n.y_m])
            .collect();
        ModalModel {
            format: MODAL_MODEL_FORMAT.into(),
            name: "t".into(),
            description: String::new(),
            nodes,
            components: vec![Component::Tz],
            modes: vec![Mode {
                frequency_hz: 1.0,
                damping_ratio: 0.0,
                modal_mass_kg: 1.0,
                shape,
            }],
        }
    }

    #[test]
    fn default_spline_nodes_are_the_ones_on_the_surface() {
        let m = model();
        let s = Surface::rectangle(1.0, 2.0, 3, 4);
        let sets = node_sets(&[s], &m).unwrap();
        assert_eq!(
            sets[0],
            (0..12).collect::<Vec<_>>(),
            "support node and far node left out"
        );
    }

    /// Forces back to the nodes by the transpose do the same virtual work as on the boxes.
    #[test]
    fn forces_to_nodes_conserve_virtual_work() {
        let m = model();
        let mesh = AeroMesh::new(&[Surface::rectangle(1.0, 2.0, 3, 4)], Symmetry::None).unwrap();
        let sp = spline_for(&mesh, &m).unwrap();
        let f_box = DVector::from_fn(mesh.n_boxes(), |i, _| (i as f64 * 0.7).cos());
        let u = DVector::from_fn(6 * m.n_nodes(), |i, _| (i as f64 * 0.31).sin());
        let f_nodes = sp.forces_to_nodes(&f_box);
        let d_box = &sp.load * &u;
        assert!((f_nodes.dot(&u) - f_box.dot(&d_box)).abs() < 1e-12 * f_box.norm() * d_box.norm().max(1.0));
        // the plate spline is exact for linear fields (spline.rs); this quadratic-in-y mode on
        // only three node rows comes out within 5 % of its maximum
        let phi = nodal_dofs(&m, 1).unwrap();
        let d = &sp.load * &phi;
        for (i, b) in mesh.boxes.iter().enumerate() {
            let (x, y) = (b.load_point[0], b.load_point[1]);
            let want = y * y * 0.25 + 0.1 * x * y;
            assert!(
                (d[(i, 0)] - want).abs() < 0.05 * 1.2,
                "box {i}: {} vs {want}",
                d[(i, 0)]
            );
        }
    }
}

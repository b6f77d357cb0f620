//! The aero spline evaluated at any points on the surfaces (the rig's skin points): the normal
//! displacement there from the structure's nodal DOFs, with the same beam or plate spline per surface
//! that carries the modes to the boxes (src/aero/spline.rs). Forces at the points go back to the nodes
//! by the transpose (virtual work), as the box forces do.

use super::error::{invalid, AeroError};
use super::geometry::mesh::{AeroMesh, P3};
use super::model::node_sets;
use super::spline::{beam::beam_spline, plate_spline};
use crate::structure::modal_model::ModalModel;
use nalgebra::DMatrix;

/// S: normal displacement at each target over the 6 DOFs per node of `modal` (tx, ty, tz, rx, ry, rz):
/// n_target × 6 n_node. `targets[i] = (surface index, point)`; the surface's spline decides the row.
pub fn point_spline(mesh: &AeroMesh, modal: &ModalModel, targets: &[(usize, P3)]) -> Result<DMatrix<f64>, AeroError> {
    if let Some(r) = (0..targets.len()).find(|&r| targets[r].0 >= mesh.surfaces.len()) {
        return Err(invalid(
            format!("points[{}].surface", r + 1),
            targets[r].0 + 1,
            format!("the mesh has {} surfaces", mesh.surfaces.len()),
        ));
    }
    let sets = node_sets(&mesh.surfaces, modal)?;
    let mut s = DMatrix::zeros(targets.len(), 6 * modal.n_nodes());
    for (si, surf) in mesh.surfaces.iter().enumerate() {
        let rows: Vec<usize> = (0..targets.len()).filter(|&r| targets[r].0 == si).collect();
        if rows.is_empty() {
            continue;
        }
        let set = &sets[si];
        let ids: Vec<u32> = set.iter().map(|&i| modal.nodes[i].id).collect();
        let pos = |i: usize| {
            let n = &modal.nodes[i];
            [n.x_m, n.y_m, n.z_m]
        };
        // the surface's normal, as its boxes have it
        let normal = mesh.boxes[mesh.surface_boxes[si].clone()]
            .first()
            .map_or([0.0, 0.0, 1.0], |b| b.normal);
        if let Some(spec) = &surf.beam_spline {
            let pts: Vec<P3> = set.iter().map(|&i| pos(i)).collect();
            let tg: Vec<P3> = rows.iter().map(|&r| targets[r].1).collect();
            let field = format!("surfaces[{}].beam_spline", si + 1);
            let (g, _) = beam_spline(&pts, &ids, spec.axis_direction, normal, &tg, &field)?;
            for (k, &r) in rows.iter().enumerate() {
                for (a, &node) in set.iter().enumerate() {
                    for c in 0..6 {
                        s[(r, 6 * node + c)] += g[(k, 6 * a + c)];
                    }
                }
            }
            continue;
        }
        // the plate spline in the surface's plane, as mesh_spline sets it up
        let g = surf.dihedral_deg.to_radians();
        let (cg, sg) = (g.cos(), g.sin());
        let o = surf.root_le_m;
        let local = |p: P3| [p[0], (p[1] - o[1]) * cg + (p[2] - o[2]) * sg];
        let pts: Vec<[f64; 2]> = set.iter().map(|&i| local(pos(i))).collect();
        let tg: Vec<[f64; 2]> = rows.iter().map(|&r| local(targets[r].1)).collect();
        let field = format!("surfaces[{}].spline_nodes", si + 1);
        let (gv, _) = plate_spline(&pts, &ids, &tg, &field)?;
        for (k, &r) in rows.iter().enumerate() {
            for (a, &node) in set.iter().enumerate() {
                for (c, nc) in normal.iter().enumerate() {
                    s[(r, 6 * node + c)] += gv[(k, a)] * nc;
                }
            }
        }
    }
    Ok(s)
}

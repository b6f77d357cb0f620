//! Candidate DOFs for the points: the out-of-plane translation of the structure's free nodes, or points
//! on the lifting surface through the aero spline (src/placement/skin.rs). Later stages see only this
//! data (ids, coordinates, Φ rows), never the structure's nodes.

use super::error::{invalid, PlacementError};
use crate::structure::modal_model::{Component, ModalModel};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// A row of a mode shape below this fraction of the largest |φ| of any mode counts as clamped.
const CLAMPED_FRACTION: f64 = 1e-12;

/// The spline of surface candidates: S (candidates × 6 structure nodes, tx ty tz rx ry rz per node) maps
/// the structure's nodal DOFs to the points' normal displacement, so Φ_skin = S Φ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointSpline {
    /// The structure's node ids, in the order of S's column blocks.
    pub structure_node_ids: Vec<u32>,
    pub s: DMatrix<f64>,
}

/// The candidate DOFs (node ids, all in tz; or surface point ids, normal displacement) and their
/// mode-shape rows Φ (candidates × modes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidates {
    /// Structure node ids, or surface point ids (skin::SURFACE_POINT_ID_BASE + box number).
    pub node_ids: Vec<u32>,
    /// Node coordinates [x, y, z] in m, for plots and reports.
    pub coordinates_m: Vec<[f64; 3]>,
    /// Φ restricted to the candidates: row i is node_ids[i]'s tz in every mode of the model.
    pub phi: DMatrix<f64>,
    /// Nodes of the structure whose tz does not move in any mode (clamped or constrained there).
    #[serde(default)]
    pub clamped_node_ids: Vec<u32>,
    /// For points on the surface: the spline they hang on (None: the structure's own nodes).
    #[serde(default)]
    pub spline: Option<PointSpline>,
}

impl Candidates {
    /// Every node of `model` whose tz moves in at least one mode. `only`: restrict to these node ids
    /// (each must exist and move; given by the case or the user).
    pub fn out_of_plane(model: &ModalModel, only: Option<&[u32]>) -> Result<Self, PlacementError> {
        let tz = model.component_index(Component::Tz).ok_or_else(|| {
            invalid(
                "structure.components",
                format!("{:?}", model.components.iter().map(|c| c.name()).collect::<Vec<_>>()),
                "the points measure and excite the out-of-plane translation tz, which the modal model lacks",
            )
        })?;
        let scale = model
            .modes
            .iter()
            .flat_map(|m| m.shape.iter().map(move |row| row[tz].abs()))
            .fold(0.0, f64::max);
        let moves = |i: usize| {
            model
                .modes
                .iter()
                .any(|m| m.shape[i][tz].abs() > CLAMPED_FRACTION * scale)
        };
        let indices: Vec<usize> = match only {
            None => (0..model.n_nodes()).filter(|&i| moves(i)).collect(),
            Some(ids) => {
                let mut out = Vec::with_capacity(ids.len());
                for (k, &id) in ids.iter().enumerate() {
                    let field = format!("points[{}]", k + 1);
                    let i = model
                        .node_index(id)
                        .ok_or_else(|| invalid(&field, id, "no such node in the structure"))?;
                    if !moves(i) {
                        return Err(invalid(
                            &field,
                            id,
                            "the node does not move out of plane (tz is constrained): an exciter there would push on ground",
                        ));
                    }
                    if ids[..k].contains(&id) {
                        return Err(invalid(&field, id, "node given twice"));
                    }
                    out.push(i);
                }
                out
            }
        };
        let n_modes = model.n_modes();
        let clamped_node_ids = (0..model.n_nodes())
            .filter(|&i| !moves(i))
            .map(|i| model.nodes[i].id)
            .collect();
        let phi = DMatrix::from_fn(indices.len(), n_modes, |r, c| model.modes[c].shape[indices[r]][tz]);
        Ok(Candidates {
            node_ids: indices.iter().map(|&i| model.nodes[i].id).collect(),
            coordinates_m: indices
                .iter()
                .map(|&i| {
                    let n = &model.nodes[i];
                    [n.x_m, n.y_m, n.z_m]
                })
                .collect(),
            phi,
            clamped_node_ids,
            spline: None,
        })
    }

    /// Why `id` is no candidate: clamped in tz, or not a node of the structure at all.
    pub fn why_not(&self, id: u32) -> &'static str {
        if self.spline.is_some() {
            return if self.clamped_node_ids.contains(&id) {
                "the surface point does not move in any mode: an exciter would push on ground"
            } else {
                "no such surface point (the candidates are the aero boxes' centres, ids 100001 + box index: see dwt place's candidates.json)"
            };
        }
        if self.clamped_node_ids.contains(&id) {
            "the node does not move out of plane (tz is constrained there): an exciter would push on ground"
        } else {
            "no such node in the structure"
        }
    }

    /// What the candidates are, for listings.
    pub fn describe(&self) -> &'static str {
        if self.spline.is_some() {
            "normal displacement at every aero box's centre, through the aero spline"
        } else {
            "tz of every free node"
        }
    }

    /// The structure's loads from forces `f` at the candidates (one per candidate, along tz or the surface
    /// normal): 6 per structure node (tx ty tz rx ry rz) by the transpose of the spline, Sᵀ f, for surface
    /// points; None for the structure's own nodes (the force is on the node's tz itself).
    pub fn forces_to_structure(&self, f: &DVector<f64>) -> Option<DVector<f64>> {
        self.spline.as_ref().map(|sp| sp.s.transpose() * f)
    }

    pub fn len(&self) -> usize {
        self.node_ids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.node_ids.is_empty()
    }

    /// Row of node `id` among the candidates.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.node_ids.iter().position(|&n| n == id)
    }
}

//! Candidate DOFs for the points: the out-of-plane translation of the structure's free nodes.

use super::error::{invalid, PlacementError};
use crate::structure::modal_model::{Component, ModalModel};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// A row of a mode shape below this fraction of the largest |φ| of any mode counts as clamped.
const CLAMPED_FRACTION: f64 = 1e-12;

/// The candidate DOFs (node ids, all in tz) and their mode-shape rows Φ (candidates × modes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidates {
    pub node_ids: Vec<u32>,
    /// Node coordinates [x, y, z] in m, for plots and reports.
    pub coordinates_m: Vec<[f64; 3]>,
    /// Φ restricted to the candidates: row i is node_ids[i]'s tz in every mode of the model.
    pub phi: DMatrix<f64>,
    /// Nodes of the structure whose tz does not move in any mode (clamped or constrained there).
    #[serde(default)]
    pub clamped_node_ids: Vec<u32>,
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
        })
    }

    /// Why `id` is no candidate: clamped in tz, or not a node of the structure at all.
    pub fn why_not(&self, id: u32) -> &'static str {
        if self.clamped_node_ids.contains(&id) {
            "the node does not move out of plane (tz is constrained there): an exciter would push on ground"
        } else {
            "no such node in the structure"
        }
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

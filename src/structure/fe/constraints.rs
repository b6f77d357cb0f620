//! Which DOFs are free: the single-point constraints of the model plus, optionally, DOFs that
//! no element gives stiffness or mass (a flat shell's drilling rotation with nothing else at the
//! node, NASTRAN's AUTOSPC). Free DOFs are numbered node-major in the order of `FeModel::nodes`.

use serde::{Deserialize, Serialize};

use super::mesh::{component_dof, FeModel, NodeIndex, ALL_COMPONENTS};
use crate::structure::modal_model::Component;

/// Why a DOF is not in the solved system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DofState {
    Free,
    Constrained,
    /// No stiffness and no mass at this DOF: removed automatically.
    Empty,
}

/// Map from the full 6-per-node DOF list to equation numbers of the reduced system.
#[derive(Debug, Clone)]
pub struct DofMap {
    /// Per full DOF (6 · node position + component): equation number when free.
    pub equation: Vec<Option<usize>>,
    pub state: Vec<DofState>,
    /// Per equation: (node position, component).
    pub dofs: Vec<(usize, Component)>,
}

impl DofMap {
    /// `constrained[k]` marks full DOF k as constrained by the model; `empty[k]` as carrying
    /// no stiffness and no mass (only honoured when `auto_constrain`).
    pub fn new(constrained: &[bool], empty: &[bool], auto_constrain: bool) -> DofMap {
        let n = constrained.len();
        let mut equation = vec![None; n];
        let mut state = vec![DofState::Free; n];
        let mut dofs = Vec::new();
        for k in 0..n {
            if constrained[k] {
                state[k] = DofState::Constrained;
            } else if auto_constrain && empty[k] {
                state[k] = DofState::Empty;
            } else {
                equation[k] = Some(dofs.len());
                dofs.push((k / 6, ALL_COMPONENTS[k % 6]));
            }
        }
        DofMap { equation, state, dofs }
    }

    pub fn n_free(&self) -> usize {
        self.dofs.len()
    }

    pub fn n_constrained(&self) -> usize {
        self.state.iter().filter(|s| **s == DofState::Constrained).count()
    }

    pub fn n_empty(&self) -> usize {
        self.state.iter().filter(|s| **s == DofState::Empty).count()
    }
}

/// Full-DOF flags of the model's single-point constraints.
pub fn constrained_flags(model: &FeModel, idx: &NodeIndex) -> Vec<bool> {
    let mut flags = vec![false; model.n_dofs()];
    for c in &model.constraints {
        if let Some(p) = idx.get(c.node) {
            for &comp in &c.components {
                flags[6 * p + component_dof(comp)] = true;
            }
        }
    }
    flags
}

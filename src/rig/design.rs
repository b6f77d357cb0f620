//! The designed rig as plain data: what `fmu-build` writes into an FMU's `resources/` and what
//! `fmi2Instantiate` loads. No behaviour beyond checking itself.

use crate::exciters::ExciterParams;
use crate::structure::modal_model::{Component, ModalModel};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExciterPlacement {
    /// Structural node the rod is attached to (sensor at the same point), or the id of a point on the
    /// surface when `shape` is given.
    pub node_id: u32,
    /// Direction of excitation and measurement at that node.
    pub component: Component,
    pub params: ExciterParams,
    /// The point's mode-shape row (one value per mode of `modal`), when it is no node of the modal model
    /// (a point on the skin, through the aero spline: the loop's candidates carry it). The rod then
    /// pushes along the surface normal there and loads the modes with this row (virtual work).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<Vec<f64>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigDesign {
    pub name: String,
    /// Modes used by the rig (already truncated to the case's n_modes).
    pub modal: ModalModel,
    pub exciters: Vec<ExciterPlacement>,
    /// Fixed internal step of the exact zero-order-hold discretisation.
    pub internal_step_s: f64,
}

#[derive(Debug, thiserror::Error, PartialEq)]
#[error("rig design: {field} = {value}: {reason}")]
pub struct RigDesignError {
    pub field: String,
    pub value: String,
    pub reason: String,
}

pub(crate) fn design_error(
    field: impl Into<String>,
    value: impl ToString,
    reason: impl Into<String>,
) -> RigDesignError {
    RigDesignError {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

impl RigDesign {
    pub fn n_modes(&self) -> usize {
        self.modal.n_modes()
    }

    pub fn n_exciters(&self) -> usize {
        self.exciters.len()
    }

    pub fn validate(&self) -> Result<(), RigDesignError> {
        self.modal
            .validate()
            .map_err(|e| design_error("modal", &self.modal.name, e.to_string()))?;
        if !(self.internal_step_s.is_finite() && self.internal_step_s > 0.0) {
            return Err(design_error(
                "internal_step_s",
                self.internal_step_s,
                "must be finite and > 0",
            ));
        }
        if self.exciters.is_empty() {
            return Err(design_error(
                "exciters",
                "[]",
                "the rig needs at least one exciter: add an [[exciters]] entry with a node",
            ));
        }
        for (i, e) in self.exciters.iter().enumerate() {
            let field = format!("exciters[{}]", i + 1);
            if let Some(row) = &e.shape {
                if row.len() != self.n_modes() || row.iter().any(|v| !v.is_finite()) {
                    return Err(design_error(
                        format!("{field}.shape"),
                        format!("{} values", row.len()),
                        format!(
                            "one finite value per mode of modal model '{}' ({} modes)",
                            self.modal.name,
                            self.n_modes()
                        ),
                    ));
                }
            } else if self.modal.node_index(e.node_id).is_none() {
                return Err(design_error(
                    format!("{field}.node"),
                    e.node_id,
                    format!("no such node in modal model '{}'", self.modal.name),
                ));
            }
            if self.modal.component_index(e.component).is_none() {
                return Err(design_error(
                    format!("{field}.component"),
                    e.component.name(),
                    format!("modal model '{}' holds no such component", self.modal.name),
                ));
            }
            if let Some(j) = self.exciters[..i]
                .iter()
                .position(|o| o.node_id == e.node_id && o.component == e.component)
            {
                return Err(design_error(
                    format!("{field}.node"),
                    e.node_id,
                    format!("exciter {} already drives this node and direction", j + 1),
                ));
            }
            e.params
                .validate()
                .map_err(|msg| design_error(format!("{field}.params"), "", msg))?;
        }
        Ok(())
    }

    /// Φ_m: mode shapes at the exciter points, j × n (row i = exciter i, column r = mode r).
    pub fn point_mode_shapes(&self) -> nalgebra::DMatrix<f64> {
        let j = self.n_exciters();
        let n = self.n_modes();
        nalgebra::DMatrix::from_fn(j, n, |i, r| {
            let e = &self.exciters[i];
            if let Some(row) = &e.shape {
                return row[r];
            }
            let node = self.modal.node_index(e.node_id).expect("validated node");
            let comp = self.modal.component_index(e.component).expect("validated component");
            self.modal.modes[r].shape[node][comp]
        })
    }
}

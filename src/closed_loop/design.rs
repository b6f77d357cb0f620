//! A designed loop as plain data: everything the time-domain loop needs (the linear loop's blocks, the
//! discrete force controller, the loop rate), with no design work left, so it can be written to an FMU's
//! resources by `fmu-build` and loaded by `fmi2Instantiate` (docs/physics.md: the FMU never redoes design work).

use super::linear::LinearLoop;
use super::time_domain::TimeLoop;
use super::LoopError;
use crate::control::discretise::DiscreteController;
use serde::{Deserialize, Serialize};

pub const LOOP_DESIGN_FORMAT: &str = "dwt-loop-design/1";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopDesign {
    pub format: String,
    pub name: String,
    /// Node ids of the points (sensors = exciters), in channel order.
    pub points: Vec<u32>,
    pub linear: LinearLoop,
    /// The discrete H∞ controller of a controlled loop, at `step_s`.
    pub controller: Option<DiscreteController>,
    /// Loop sample time (s).
    pub step_s: f64,
}

impl LoopDesign {
    pub fn new(
        name: &str,
        points: Vec<u32>,
        linear: LinearLoop,
        controller: Option<DiscreteController>,
        step_s: f64,
    ) -> Self {
        LoopDesign {
            format: LOOP_DESIGN_FORMAT.to_string(),
            name: name.to_string(),
            points,
            linear,
            controller,
            step_s,
        }
    }

    /// The stepping form (checks the delay against the step and the controller's rate).
    pub fn time_loop(&self) -> Result<TimeLoop, LoopError> {
        TimeLoop::new(&self.linear, self.controller.as_ref(), self.step_s)
    }

    /// As JSON; a design holding a non-finite number (which JSON cannot carry) is an error, not a panic.
    pub fn to_json(&self) -> Result<String, LoopError> {
        serde_json::to_string(self)
            .map_err(|e| super::invalid("loop design", &self.name, format!("cannot be written as JSON: {e}")))
    }

    /// Read a design written by `to_json`; a wrong format or a malformed file is an error naming it.
    pub fn from_json(text: &str) -> Result<LoopDesign, LoopError> {
        let d: LoopDesign = serde_json::from_str(text)
            .map_err(|e| super::invalid("loop design", "JSON", format!("not a {LOOP_DESIGN_FORMAT} file: {e}")))?;
        if d.format != LOOP_DESIGN_FORMAT {
            return Err(super::invalid(
                "format",
                &d.format,
                format!("expected {LOOP_DESIGN_FORMAT}"),
            ));
        }
        if d.points.len() != d.linear.eq.n_points {
            return Err(super::invalid(
                "points",
                format!("{:?}", d.points),
                format!("the loop has {} channels", d.linear.eq.n_points),
            ));
        }
        Ok(d)
    }
}

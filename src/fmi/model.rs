//! What the FMI layer asks of a model: FMI-shaped calls on plain Rust types, every failure a
//! `Result`. The ABI in `ffi.rs` knows no model; `instance.rs` drives one through this trait and
//! checks every value against the variable table first (type, causality, variability, bounds), so a
//! model sees only references it declared, settable in the current phase, with values in range.

use super::state_bytes::{StateReader, StateWriter};
use super::variables::VariableTable;

/// A failed call, with the message the importer's logger receives.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct FmiError(pub String);

pub fn fmi_error(msg: impl Into<String>) -> FmiError {
    FmiError(msg.into())
}

/// The role of value reference `vr` in a model's table of roles (value references are 1-based positions).
pub fn role_at<R: Copy>(roles: &[R], vr: u32, model: &str) -> Result<R, FmiError> {
    (vr as usize)
        .checked_sub(1)
        .and_then(|i| roles.get(i))
        .copied()
        .ok_or_else(|| {
            fmi_error(format!(
                "unknown value reference {vr} ({model} has 1..={})",
                roles.len()
            ))
        })
}

/// A state that is no longer finite after a step: which one (its name in messages, 0-based index) and
/// its value. The shared layer ends the step with fmi2Error and a message naming it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonFinite {
    pub what: &'static str,
    /// Position in a vector of states (0-based), None for a scalar.
    pub index: Option<usize>,
    pub value: f64,
}

impl NonFinite {
    /// "what[i] = value" as the message names it (1-based like the FMU's array variables).
    pub fn describe(&self) -> String {
        match self.index {
            Some(i) => format!("{}[{}] = {}", self.what, i + 1, self.value),
            None => format!("{} = {}", self.what, self.value),
        }
    }
}

/// The first entry of `xs` that is NaN or infinite, as a `NonFinite` named `what` (no allocation).
pub fn first_non_finite(what: &'static str, xs: &[f64]) -> Option<NonFinite> {
    xs.iter().position(|x| !x.is_finite()).map(|i| NonFinite {
        what,
        index: Some(i),
        value: xs[i],
    })
}

/// A scalar state that is NaN or infinite.
pub fn non_finite_scalar(what: &'static str, x: f64) -> Option<NonFinite> {
    (!x.is_finite()).then_some(NonFinite {
        what,
        index: None,
        value: x,
    })
}

/// In which phase a value is being set: fixed parameters may change only before initialization ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    BeforeInitialization,
    Running,
}

/// What the model description's <CoSimulation> element promises for a model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capabilities {
    /// Any communication step (whole multiples of an internal step count as variable here: the
    /// model checks each step and says which multiples it takes).
    pub variable_step: bool,
    pub can_get_set_state: bool,
    pub can_serialize_state: bool,
}

impl Default for Capabilities {
    fn default() -> Self {
        Capabilities {
            variable_step: true,
            can_get_set_state: true,
            can_serialize_state: true,
        }
    }
}

pub trait FmuModel: Send {
    fn variables(&self) -> &VariableTable;

    /// The value of a declared variable of any type, as f64.
    fn get_value(&mut self, vr: u32) -> Result<f64, FmiError>;

    /// Several values at once (one fmi2Get call); models may override it to share work per call.
    fn get_values(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        for (vr, v) in vrs.iter().zip(values.iter_mut()) {
            *v = self.get_value(*vr)?;
        }
        Ok(())
    }

    /// Store a value the shared layer has checked against the table (settable now, in range).
    fn set_value(&mut self, vr: u32, value: f64, phase: Phase) -> Result<(), FmiError>;

    /// End of initialization: check the parameters together and build what stepping needs.
    fn exit_initialization(&mut self) -> Result<(), FmiError>;

    /// Advance from the current time by `step_s` with the inputs held.
    fn do_step(&mut self, step_s: f64) -> Result<(), FmiError>;

    /// After every step: the first state that is not finite, None if all are. Only the state vector
    /// (every output follows from it and the held inputs), without allocating: it runs each step.
    /// Required of every model, so none can report NaN as fmi2OK.
    fn non_finite_state(&self) -> Option<NonFinite>;

    /// Back to the state right after instantiation (start values, zero state).
    fn reset(&mut self) -> Result<(), FmiError>;

    /// For each output, in table order, the inputs it depends on directly (feed-through at a
    /// communication point). The model description's <Outputs> states exactly this.
    fn output_dependencies(&self) -> Vec<Vec<u32>> {
        self.variables().outputs().map(|_| Vec::new()).collect()
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities::default()
    }

    /// Write what changes while running (states, inputs, settable parameters) into an FMU
    /// state; the design itself stays out (masters that roll back call this every step).
    fn save_state(&self, w: &mut StateWriter);

    /// Read a payload written by `save_state` without applying it (fmi2DeSerializeFMUstate
    /// refuses a bad one before handing out a handle).
    fn check_state(&self, r: &mut StateReader) -> Result<(), FmiError>;

    /// Apply a payload written by `save_state`; nothing changes if it is refused.
    fn load_state(&mut self, r: &mut StateReader) -> Result<(), FmiError>;
}

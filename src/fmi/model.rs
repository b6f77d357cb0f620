//! What the FMI layer asks of a model: FMI-shaped calls on plain Rust types, every failure a
//! `Result`. The ABI in `ffi.rs` knows no model; `instance.rs` drives one through this trait.

use super::state_bytes::{StateReader, StateWriter};
use super::variables::VariableTable;

/// A failed call, with the message the importer's logger receives.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct FmiError(pub String);

pub fn fmi_error(msg: impl Into<String>) -> FmiError {
    FmiError(msg.into())
}

/// In which phase a value is being set: fixed parameters may change only before initialization ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    BeforeInitialization,
    Running,
}

pub trait FmuModel {
    fn variables(&self) -> &VariableTable;

    fn get_real(&mut self, vr: u32) -> Result<f64, FmiError>;

    /// Several values at once (fmi2GetReal); models may override it to share work per call.
    fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        for (vr, v) in vrs.iter().zip(values.iter_mut()) {
            *v = self.get_real(*vr)?;
        }
        Ok(())
    }

    fn set_real(&mut self, vr: u32, value: f64, phase: Phase) -> Result<(), FmiError>;

    /// End of initialization: check the parameters together and build what stepping needs.
    fn exit_initialization(&mut self) -> Result<(), FmiError>;

    /// Advance from the current time by `step_s` with the inputs held.
    fn do_step(&mut self, step_s: f64) -> Result<(), FmiError>;

    /// Back to the state right after instantiation (start values, zero state).
    fn reset(&mut self) -> Result<(), FmiError>;

    /// Write what changes while running (states, inputs, settable parameters) into an FMU
    /// state; the design itself stays out (masters that roll back call this every step).
    fn save_state(&self, w: &mut StateWriter);

    /// Read a payload written by `save_state` without applying it (fmi2DeSerializeFMUstate
    /// refuses a bad one before handing out a handle).
    fn check_state(&self, r: &mut StateReader) -> Result<(), FmiError>;

    /// Apply a payload written by `save_state`; nothing changes if it is refused.
    fn load_state(&mut self, r: &mut StateReader) -> Result<(), FmiError>;
}

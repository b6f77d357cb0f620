//! One FMU instance: the state machine, the clock and FMU-state snapshots around a model. Safe
//! Rust only; `ffi.rs` turns C arguments into calls on this type.

use super::model::{fmi_error, FmiError, FmuModel, Phase};
use super::model_description::LOG_CATEGORIES;
use super::resources::FmuResources;
use super::state::{is_allowed, FmiFunction, FmiState};
use super::state_bytes::{self, Header};
use super::types::Status;
use super::variables::{Causality, VarType, Variability, Variable};
use std::path::Path;

/// Sent to the importer's logger: (status, category, message).
pub type LogFn = Box<dyn Fn(Status, &str, &str)>;

/// Written at the head of every live instance, checked on every call.
pub const INSTANCE_MAGIC: u64 = 0x4457_545f_464d_5532; // "DWT_FMU2"

/// The log category of a message with this status; every one is declared in the model
/// description's <LogCategories> (a test holds the two together).
pub fn log_category(status: Status) -> &'static str {
    status.label()
}

/// Category of the call trace that fmi2SetDebugLogging switches on.
pub const LOG_CALLS: &str = "logCalls";

/// The bit of a declared log category in an instance's mask (its position in LOG_CATEGORIES).
fn category_bit(name: &str) -> Option<u32> {
    LOG_CATEGORIES.iter().position(|(n, _)| *n == name).map(|i| 1 << i)
}

const ALL_CATEGORIES: u32 = (1 << LOG_CATEGORIES.len()) - 1;

/// The categories on after fmi2Instantiate. Errors, warnings and fatal errors are on whatever
/// loggingOn says, as in the Reference FMUs (`comp->logErrors = true; // always log errors` in
/// createModelInstance), so a master that never calls fmi2SetDebugLogging still learns why a call
/// failed; fmi2SetDebugLogging can switch them off like any category. The call trace and Discard
/// messages need loggingOn (§2.1.3: without debug mode the logger "should not show a message" for
/// fmi2Discard).
fn initial_log_mask(logging_on: bool) -> u32 {
    if logging_on {
        return ALL_CATEGORIES;
    }
    ["logStatusError", "logStatusWarning", "logStatusFatal"]
        .iter()
        .filter_map(|c| category_bit(c))
        .fold(0, |m, b| m | b)
}

/// Relative tolerance on times: a step may end this far past stopTime (rounding of t + h).
const TIME_TOLERANCE: f64 = 1e-9;

/// Why a call failed. Either way the instance goes to the Error state (the policy in
/// `state.rs`); a failure that is not an illegal call sequence names its cause.
#[derive(Debug)]
pub enum CallError {
    IllegalCall(String),
    Failed(FmiError),
}

impl From<FmiError> for CallError {
    fn from(e: FmiError) -> Self {
        CallError::Failed(e)
    }
}

fn failed(msg: impl Into<String>) -> CallError {
    CallError::Failed(fmi_error(msg))
}

/// `repr(C)` keeps `magic` at offset 0, where `ffi.rs` checks it before trusting a pointer.
#[repr(C)]
pub struct Instance {
    pub magic: u64,
    pub name: String,
    pub guid: String,
    pub model_identifier: &'static str,
    log: LogFn,
    /// Which LOG_CATEGORIES are switched on, one bit each.
    log_mask: u32,
    pub state: FmiState,
    pub time: f64,
    /// From fmi2SetupExperiment when stopTimeDefined: no step may end past it (§2.1.6).
    pub stop_time: Option<f64>,
    model: Box<dyn FmuModel>,
    /// FMU states handed out by fmi2GetFMUstate; the handle is the slot index + 1.
    saved: Vec<Option<Vec<u8>>>,
}

impl Instance {
    /// fmi2Instantiate after the C arguments are read: check the type and GUID, load resources.
    pub fn new(
        name: String,
        fmu_type_is_cs: bool,
        guid: String,
        resource_dir: &Path,
        log: LogFn,
        logging_on: bool,
    ) -> Result<Instance, (LogFn, String)> {
        if name.is_empty() {
            return Err((log, "fmi2Instantiate: instanceName must not be empty".into()));
        }
        if !fmu_type_is_cs {
            return Err((
                log,
                "fmi2Instantiate: this FMU supports co-simulation only (fmuType must be fmi2CoSimulation)".into(),
            ));
        }
        let resources = match FmuResources::load_dir(resource_dir) {
            Ok(r) => r,
            Err(e) => return Err((log, format!("fmi2Instantiate: {e}"))),
        };
        let model = match resources.instantiate_model() {
            Ok(m) => m,
            Err(e) => {
                return Err((
                    log,
                    format!("fmi2Instantiate: resources do not describe a valid model: {e}"),
                ))
            }
        };
        let interface = resources.interface_of(model.as_ref());
        if interface.guid != guid {
            return Err((
                log,
                format!(
                    "fmi2Instantiate: GUID mismatch: the model description says {guid} but resources/ hold {} (FMU rebuilt or files mixed?)",
                    interface.guid
                ),
            ));
        }
        Ok(Instance {
            magic: INSTANCE_MAGIC,
            name,
            guid,
            model_identifier: resources.model_identifier(),
            log,
            log_mask: initial_log_mask(logging_on),
            state: FmiState::Instantiated,
            time: 0.0,
            stop_time: None,
            model,
            saved: Vec::new(),
        })
    }

    fn category_on(&self, category: &str) -> bool {
        category_bit(category).is_some_and(|b| self.log_mask & b != 0)
    }

    /// A message of `status`, if its category is switched on.
    pub fn log(&self, status: Status, message: &str) {
        let category = log_category(status);
        if self.category_on(category) {
            (self.log)(status, category, message);
        }
    }

    pub fn log_call(&self, message: &str) {
        if self.category_on(LOG_CALLS) {
            (self.log)(Status::Ok, LOG_CALLS, message);
        }
    }

    /// fmi2SetDebugLogging (§2.1.5). No categories: all on, or all off. With categories (each one
    /// declared in <LogCategories>, else fmi2Error naming it and nothing changes): loggingOn = true
    /// logs only those ("only debug messages according to the categories argument shall be
    /// printed"), loggingOn = false switches those off and leaves the others as they were.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[Option<String>]) -> Result<Status, CallError> {
        let mut named = 0;
        for (k, c) in categories.iter().enumerate() {
            let Some(c) = c else {
                return Err(failed(format!("fmi2SetDebugLogging: categories[{k}] is NULL")));
            };
            named |= category_bit(c).ok_or_else(|| {
                let declared: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                failed(format!(
                    "fmi2SetDebugLogging: categories[{k}] = \"{c}\" is not a log category of {} (declared: {})",
                    self.model_identifier,
                    declared.join(", ")
                ))
            })?;
        }
        self.log_mask = match (categories.is_empty(), logging_on) {
            (true, true) => ALL_CATEGORIES,
            (true, false) => 0,
            (false, true) => named,
            (false, false) => self.log_mask & !named,
        };
        Ok(Status::Ok)
    }

    pub fn check_allowed(&self, function: FmiFunction) -> Result<(), CallError> {
        if is_allowed(function, self.state) {
            Ok(())
        } else {
            Err(CallError::IllegalCall(format!(
                "{}: Illegal call sequence (the instance is in state {:?})",
                function.name(),
                self.state
            )))
        }
    }

    fn phase(&self) -> Phase {
        match self.state {
            FmiState::Instantiated | FmiState::InitializationMode => Phase::BeforeInitialization,
            _ => Phase::Running,
        }
    }

    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Result<Status, CallError> {
        if !start_time.is_finite() {
            return Err(failed(format!(
                "fmi2SetupExperiment: startTime = {start_time} must be finite"
            )));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return Err(failed(format!(
                    "fmi2SetupExperiment: stopTime = {stop} must be finite and >= startTime = {start_time}"
                )));
            }
        }
        self.time = start_time;
        self.stop_time = stop_time;
        Ok(Status::Ok)
    }

    pub fn enter_initialization(&mut self) -> Result<Status, CallError> {
        self.state = FmiState::InitializationMode;
        Ok(Status::Ok)
    }

    pub fn exit_initialization(&mut self) -> Result<Status, CallError> {
        self.model.exit_initialization()?;
        self.state = FmiState::StepComplete;
        Ok(Status::Ok)
    }

    pub fn terminate(&mut self) -> Result<Status, CallError> {
        self.state = FmiState::Terminated;
        Ok(Status::Ok)
    }

    pub fn reset(&mut self) -> Result<Status, CallError> {
        self.model.reset()?;
        self.time = 0.0;
        self.stop_time = None;
        self.state = FmiState::Instantiated;
        Ok(Status::Ok)
    }

    /// The declared variable behind `vr`, of type `kind`, or why not.
    fn variable(&self, vr: u32, kind: VarType) -> Result<&Variable, CallError> {
        let table = self.model.variables();
        let v = table.get(vr).ok_or_else(|| {
            failed(format!(
                "unknown value reference {vr} ({} has 1..={})",
                self.model_identifier,
                table.len()
            ))
        })?;
        if v.var_type != kind {
            return Err(failed(format!(
                "unknown value reference {vr} for {}: {}'s {vr} is {}, a {}",
                kind.name(),
                self.model_identifier,
                v.name,
                v.var_type.name()
            )));
        }
        Ok(v)
    }

    /// fmi2Get{Real,Integer,Boolean}: every reference checked against its type first.
    pub fn get_values(&mut self, kind: VarType, vrs: &[u32], values: &mut [f64]) -> Result<Status, CallError> {
        for vr in vrs {
            self.variable(*vr, kind)?;
        }
        self.model.get_values(vrs, values)?;
        Ok(Status::Ok)
    }

    /// fmi2Set{Real,Integer,Boolean}: the shared rules, then the model. Outputs are never set;
    /// fixed parameters only before initialization ends; tunable parameters and inputs any time;
    /// a value must be finite and within the declared min/max.
    pub fn set_values(&mut self, kind: VarType, vrs: &[u32], values: &[f64]) -> Result<Status, CallError> {
        let phase = self.phase();
        for (vr, value) in vrs.iter().zip(values.iter()) {
            let v = self.variable(*vr, kind)?;
            match (v.causality, v.variability) {
                (Causality::Output, _) => {
                    return Err(failed(format!("{} is an output and cannot be set", v.name)));
                }
                (Causality::Parameter, Variability::Fixed) if phase == Phase::Running => {
                    return Err(failed(format!(
                        "{} is a fixed parameter: set it before fmi2ExitInitializationMode (tried {value})",
                        v.name
                    )));
                }
                _ => {}
            }
            v.check(*value).map_err(failed)?;
            self.model.set_value(*vr, *value, phase)?;
        }
        Ok(Status::Ok)
    }

    /// String: no FMU here has String variables, so any reference is unknown.
    pub fn no_such_variables(&self, kind: &str, vrs: &[u32]) -> Result<Status, CallError> {
        match vrs.first() {
            None => Ok(Status::Ok),
            Some(vr) => Err(failed(format!(
                "unknown value reference {vr}: {} has no {kind} variables",
                self.model_identifier
            ))),
        }
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Status, CallError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(failed(format!(
                "fmi2DoStep: communication step size must be > 0 but was {h}"
            )));
        }
        let tol = 1e-9 * self.time.abs().max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tol {
            return Err(failed(format!(
                "fmi2DoStep: currentCommunicationPoint must be the current time {} but was {t}",
                self.time
            )));
        }
        if let Some(stop) = self.stop_time {
            let end = t + h;
            if end > stop + TIME_TOLERANCE * stop.abs().max(h) {
                return Err(failed(format!(
                    "fmi2DoStep: the step from {t} s by {h} s ends at {end} s, past stopTime = {stop} s set by fmi2SetupExperiment"
                )));
            }
        }
        self.model.do_step(h)?;
        self.time = t + h;
        if let Some(bad) = self.model.non_finite_state() {
            return Err(failed(format!(
                "fmi2DoStep: the model diverged: {} at t = {} s, the end of the step from {t} s; \
                 the instance is in Error (fmi2Reset, or fmi2SetFMUstate to a state taken before, goes on)",
                bad.describe(),
                self.time
            )));
        }
        Ok(Status::Ok)
    }

    pub fn real_status_last_successful_time(&self) -> f64 {
        self.time
    }

    /// Encode the current state into `out`, reusing its allocation.
    fn write_state(&self, out: &mut Vec<u8>) {
        let header = Header {
            time: self.time,
            fmi_state: self.state as u16,
        };
        state_bytes::encode(out, &self.guid, header, |w| self.model.save_state(w));
    }

    /// The stored FMI state of a checked header (only states a state can be taken in).
    fn stored_fmi_state(header: &Header) -> Result<FmiState, CallError> {
        FmiState::from_bits(header.fmi_state)
            .filter(|s| is_allowed(FmiFunction::GetFMUstate, *s))
            .ok_or_else(|| failed(format!("FMU state holds an invalid FMI state {:#x}", header.fmi_state)))
    }

    fn restore_bytes(&mut self, bytes: &[u8]) -> Result<(), CallError> {
        let (header, mut r) = state_bytes::decode(bytes, &self.guid)?;
        if !header.time.is_finite() {
            return Err(failed("FMU state holds a non-finite time"));
        }
        let fmi_state = Self::stored_fmi_state(&header)?;
        self.model.load_state(&mut r)?;
        self.time = header.time;
        // Back to where the state was taken (an Error is left behind, §2.1.8).
        self.state = fmi_state;
        Ok(())
    }

    fn slot(&self, handle: usize) -> Result<&Vec<u8>, CallError> {
        handle
            .checked_sub(1)
            .and_then(|i| self.saved.get(i))
            .and_then(|s| s.as_ref())
            .ok_or_else(|| {
                failed(format!(
                    "FMU state handle {handle:#x} was not made by this instance or was freed"
                ))
            })
    }

    /// fmi2GetFMUstate: fill `handle` (0 = new) and return it.
    pub fn get_fmu_state(&mut self, handle: usize) -> Result<usize, CallError> {
        if handle != 0 {
            self.slot(handle)?;
            let mut buf = self.saved[handle - 1].take().unwrap_or_default();
            self.write_state(&mut buf);
            self.saved[handle - 1] = Some(buf);
            return Ok(handle);
        }
        let mut buf = Vec::new();
        self.write_state(&mut buf);
        self.store(buf)
    }

    fn store(&mut self, bytes: Vec<u8>) -> Result<usize, CallError> {
        if let Some(i) = self.saved.iter().position(|s| s.is_none()) {
            self.saved[i] = Some(bytes);
            return Ok(i + 1);
        }
        self.saved.push(Some(bytes));
        Ok(self.saved.len())
    }

    pub fn set_fmu_state(&mut self, handle: usize) -> Result<Status, CallError> {
        self.slot(handle)?;
        // Out of its slot while restoring (no copy), put back whatever happens.
        let bytes = self.saved[handle - 1].take().expect("slot checked");
        let result = self.restore_bytes(&bytes);
        self.saved[handle - 1] = Some(bytes);
        result.map(|_| Status::Ok)
    }

    pub fn free_fmu_state(&mut self, handle: usize) -> Result<Status, CallError> {
        if handle == 0 {
            return Ok(Status::Ok); // freeing NULL is a no-op, as free(NULL)
        }
        self.slot(handle)?;
        self.saved[handle - 1] = None;
        Ok(Status::Ok)
    }

    pub fn serialized_size(&self, handle: usize) -> Result<usize, CallError> {
        Ok(self.slot(handle)?.len())
    }

    pub fn serialize(&self, handle: usize, out: &mut [u8]) -> Result<Status, CallError> {
        let bytes = self.slot(handle)?;
        if out.len() < bytes.len() {
            return Err(failed(format!(
                "fmi2SerializeFMUstate: buffer of {} bytes is smaller than fmi2SerializedFMUstateSize = {}",
                out.len(),
                bytes.len()
            )));
        }
        out[..bytes.len()].copy_from_slice(bytes);
        Ok(Status::Ok)
    }

    pub fn deserialize(&mut self, bytes: &[u8], handle: usize) -> Result<usize, CallError> {
        // Check it all before handing out a handle: header, checksum, GUID, the model's payload.
        let (header, mut r) =
            state_bytes::decode(bytes, &self.guid).map_err(|e| failed(format!("fmi2DeSerializeFMUstate: {e}")))?;
        Self::stored_fmi_state(&header)?;
        self.model.check_state(&mut r)?;
        if handle != 0 && self.slot(handle).is_ok() {
            self.saved[handle - 1] = Some(bytes.to_vec());
            return Ok(handle);
        }
        self.store(bytes.to_vec())
    }

    /// Leaves the instance after a failed call (a Fatal instance stays Fatal).
    pub fn mark_error(&mut self) {
        if self.state != FmiState::Fatal {
            self.state = FmiState::Error;
        }
    }

    /// After a caught panic: nothing is trusted any more, only fmi2FreeInstance is accepted.
    pub fn mark_fatal(&mut self) {
        self.state = FmiState::Fatal;
    }
}

//! The FMI 2.0 co-simulation state machine as a table of allowed states per function, after the
//! Reference FMUs: a call outside its mask is logged as "Illegal call sequence" and fails.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u16)]
pub enum FmiState {
    StartAndEnd = 1 << 0,
    Instantiated = 1 << 1,
    InitializationMode = 1 << 2,
    StepComplete = 1 << 3,
    StepInProgress = 1 << 4,
    StepFailed = 1 << 5,
    StepCanceled = 1 << 6,
    Terminated = 1 << 7,
    Error = 1 << 8,
    Fatal = 1 << 9,
}

use FmiState::*;

const fn mask(states: &[FmiState]) -> u16 {
    let mut m = 0;
    let mut i = 0;
    while i < states.len() {
        m |= states[i] as u16;
        i += 1;
    }
    m
}

const ALL: u16 = mask(&[
    StartAndEnd,
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
]);
const FREE: u16 = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
const GET: u16 = mask(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
const SET: u16 = mask(&[Instantiated, InitializationMode, StepComplete]);
const STATUS: u16 = mask(&[StepComplete, StepInProgress, StepFailed, Terminated]);

/// Allowed states of every FMI function an instance can receive.
pub fn allowed_states(function: &str) -> u16 {
    match function {
        "fmi2GetTypesPlatform" | "fmi2GetVersion" => ALL,
        "fmi2SetDebugLogging" => FREE | StepInProgress as u16,
        "fmi2FreeInstance" | "fmi2Reset" => FREE,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => Instantiated as u16,
        "fmi2ExitInitializationMode" => InitializationMode as u16,
        "fmi2Terminate" => mask(&[StepComplete, StepFailed]),
        "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" => GET,
        "fmi2SetReal" | "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" => SET,
        "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => FREE,
        "fmi2GetDirectionalDerivative" => GET,
        "fmi2SetRealInputDerivatives" => mask(&[Instantiated, InitializationMode, StepComplete]),
        "fmi2GetRealOutputDerivatives" => mask(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]),
        "fmi2DoStep" => StepComplete as u16,
        "fmi2CancelStep" => StepInProgress as u16,
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => STATUS,
        _ => 0,
    }
}

pub fn is_allowed(function: &str, state: FmiState) -> bool {
    allowed_states(function) & state as u16 != 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_after_initialization() {
        assert!(!is_allowed("fmi2DoStep", Instantiated));
        assert!(!is_allowed("fmi2DoStep", InitializationMode));
        assert!(is_allowed("fmi2DoStep", StepComplete));
        assert!(!is_allowed("fmi2DoStep", Terminated));
    }

    #[test]
    fn every_function_has_a_mask() {
        for f in super::super::FMI2_FUNCTIONS {
            if *f != "fmi2Instantiate" {
                assert_ne!(allowed_states(f), 0, "{f} has no mask");
            }
        }
    }
}

//! The FMI 2.0 co-simulation state machine as a table of allowed states per function: the table of
//! FMI 2.0 §4.2.4 ("State Machine of Calling Sequence from Master to Slave"), as the fmusdk and the
//! Reference FMUs encode it (`MASK_fmi2DoStep` ...). Each function is an enum variant with a constant
//! mask, checked by one function, so a misspelt function cannot silently get no mask.
//!
//! Error policy (the same for every FMU): any fmi2Error returned by a live instance, an illegal
//! call sequence included, leaves it in `Error`, where only reading values, the FMU-state functions
//! (get, set, free, serialize), fmi2SetDebugLogging, fmi2Reset and fmi2FreeInstance are accepted
//! (FMI 2.0 §2.1.3 and the table of §4.2.4). After a caught panic the instance is `Fatal`: only
//! fmi2FreeInstance is accepted, one more than the table's empty Fatal column, so that the importer
//! can still release the instance's memory.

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

impl FmiState {
    /// Every state, for table tests and for decoding a stored state.
    pub const ALL: [FmiState; 10] = [
        FmiState::StartAndEnd,
        FmiState::Instantiated,
        FmiState::InitializationMode,
        FmiState::StepComplete,
        FmiState::StepInProgress,
        FmiState::StepFailed,
        FmiState::StepCanceled,
        FmiState::Terminated,
        FmiState::Error,
        FmiState::Fatal,
    ];

    pub fn from_bits(bits: u16) -> Option<FmiState> {
        FmiState::ALL.into_iter().find(|s| *s as u16 == bits)
    }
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

/// States in which a model exists and no step is running (everything but the two ends).
const LIVE: u16 = mask(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
/// Where values can be read: from initialization mode on, also after an error (§2.1.3).
const GET: u16 = mask(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
const SET: u16 = mask(&[Instantiated, InitializationMode, StepComplete]);
/// fmi2Get*Status: while a step runs or after one (not in Error, not after a cancel).
const STATUS: u16 = mask(&[StepComplete, StepInProgress, StepFailed, Terminated]);

pub const MASK_SET_DEBUG_LOGGING: u16 = LIVE | StepInProgress as u16;
/// Free is the one call a Fatal instance accepts.
pub const MASK_FREE_INSTANCE: u16 = LIVE | Fatal as u16;
pub const MASK_SETUP_EXPERIMENT: u16 = Instantiated as u16;
pub const MASK_ENTER_INITIALIZATION_MODE: u16 = Instantiated as u16;
pub const MASK_EXIT_INITIALIZATION_MODE: u16 = InitializationMode as u16;
pub const MASK_TERMINATE: u16 = mask(&[StepComplete, StepFailed]);
pub const MASK_RESET: u16 = LIVE;
pub const MASK_GET: u16 = GET;
pub const MASK_SET: u16 = SET;
/// Also in Error: the table allows taking a state there (restoring it puts the instance back in Error).
pub const MASK_GET_FMU_STATE: u16 = LIVE;
pub const MASK_SET_FMU_STATE: u16 = LIVE;
pub const MASK_FREE_FMU_STATE: u16 = LIVE;
pub const MASK_SERIALIZED_FMU_STATE_SIZE: u16 = LIVE;
pub const MASK_SERIALIZE_FMU_STATE: u16 = LIVE;
pub const MASK_DESERIALIZE_FMU_STATE: u16 = LIVE;
pub const MASK_GET_DIRECTIONAL_DERIVATIVE: u16 = GET;
pub const MASK_SET_REAL_INPUT_DERIVATIVES: u16 = SET;
pub const MASK_GET_REAL_OUTPUT_DERIVATIVES: u16 = mask(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
pub const MASK_DO_STEP: u16 = StepComplete as u16;
pub const MASK_CANCEL_STEP: u16 = StepInProgress as u16;
pub const MASK_GET_STATUS: u16 = STATUS;

/// The fmi2 functions that take an instance (GetTypesPlatform, GetVersion and Instantiate do not).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiFunction {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl FmiFunction {
    pub const ALL: [FmiFunction; 31] = [
        FmiFunction::SetDebugLogging,
        FmiFunction::FreeInstance,
        FmiFunction::SetupExperiment,
        FmiFunction::EnterInitializationMode,
        FmiFunction::ExitInitializationMode,
        FmiFunction::Terminate,
        FmiFunction::Reset,
        FmiFunction::GetReal,
        FmiFunction::GetInteger,
        FmiFunction::GetBoolean,
        FmiFunction::GetString,
        FmiFunction::SetReal,
        FmiFunction::SetInteger,
        FmiFunction::SetBoolean,
        FmiFunction::SetString,
        FmiFunction::GetFMUstate,
        FmiFunction::SetFMUstate,
        FmiFunction::FreeFMUstate,
        FmiFunction::SerializedFMUstateSize,
        FmiFunction::SerializeFMUstate,
        FmiFunction::DeSerializeFMUstate,
        FmiFunction::GetDirectionalDerivative,
        FmiFunction::SetRealInputDerivatives,
        FmiFunction::GetRealOutputDerivatives,
        FmiFunction::DoStep,
        FmiFunction::CancelStep,
        FmiFunction::GetStatus,
        FmiFunction::GetRealStatus,
        FmiFunction::GetIntegerStatus,
        FmiFunction::GetBooleanStatus,
        FmiFunction::GetStringStatus,
    ];

    /// The C name, for messages.
    pub const fn name(self) -> &'static str {
        use FmiFunction as F;
        match self {
            F::SetDebugLogging => "fmi2SetDebugLogging",
            F::FreeInstance => "fmi2FreeInstance",
            F::SetupExperiment => "fmi2SetupExperiment",
            F::EnterInitializationMode => "fmi2EnterInitializationMode",
            F::ExitInitializationMode => "fmi2ExitInitializationMode",
            F::Terminate => "fmi2Terminate",
            F::Reset => "fmi2Reset",
            F::GetReal => "fmi2GetReal",
            F::GetInteger => "fmi2GetInteger",
            F::GetBoolean => "fmi2GetBoolean",
            F::GetString => "fmi2GetString",
            F::SetReal => "fmi2SetReal",
            F::SetInteger => "fmi2SetInteger",
            F::SetBoolean => "fmi2SetBoolean",
            F::SetString => "fmi2SetString",
            F::GetFMUstate => "fmi2GetFMUstate",
            F::SetFMUstate => "fmi2SetFMUstate",
            F::FreeFMUstate => "fmi2FreeFMUstate",
            F::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            F::SerializeFMUstate => "fmi2SerializeFMUstate",
            F::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            F::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            F::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            F::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            F::DoStep => "fmi2DoStep",
            F::CancelStep => "fmi2CancelStep",
            F::GetStatus => "fmi2GetStatus",
            F::GetRealStatus => "fmi2GetRealStatus",
            F::GetIntegerStatus => "fmi2GetIntegerStatus",
            F::GetBooleanStatus => "fmi2GetBooleanStatus",
            F::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    pub const fn mask(self) -> u16 {
        use FmiFunction as F;
        match self {
            F::SetDebugLogging => MASK_SET_DEBUG_LOGGING,
            F::FreeInstance => MASK_FREE_INSTANCE,
            F::SetupExperiment => MASK_SETUP_EXPERIMENT,
            F::EnterInitializationMode => MASK_ENTER_INITIALIZATION_MODE,
            F::ExitInitializationMode => MASK_EXIT_INITIALIZATION_MODE,
            F::Terminate => MASK_TERMINATE,
            F::Reset => MASK_RESET,
            F::GetReal | F::GetInteger | F::GetBoolean | F::GetString => MASK_GET,
            F::SetReal | F::SetInteger | F::SetBoolean | F::SetString => MASK_SET,
            F::GetFMUstate => MASK_GET_FMU_STATE,
            F::SetFMUstate => MASK_SET_FMU_STATE,
            F::FreeFMUstate => MASK_FREE_FMU_STATE,
            F::SerializedFMUstateSize => MASK_SERIALIZED_FMU_STATE_SIZE,
            F::SerializeFMUstate => MASK_SERIALIZE_FMU_STATE,
            F::DeSerializeFMUstate => MASK_DESERIALIZE_FMU_STATE,
            F::GetDirectionalDerivative => MASK_GET_DIRECTIONAL_DERIVATIVE,
            F::SetRealInputDerivatives => MASK_SET_REAL_INPUT_DERIVATIVES,
            F::GetRealOutputDerivatives => MASK_GET_REAL_OUTPUT_DERIVATIVES,
            F::DoStep => MASK_DO_STEP,
            F::CancelStep => MASK_CANCEL_STEP,
            F::GetStatus | F::GetRealStatus | F::GetIntegerStatus | F::GetBooleanStatus | F::GetStringStatus => {
                MASK_GET_STATUS
            }
        }
    }
}

/// The one legality check: may `function` be called in `state`?
pub const fn is_allowed(function: FmiFunction, state: FmiState) -> bool {
    function.mask() & state as u16 != 0
}

#[cfg(test)]
mod tests {
    use super::FmiFunction as F;
    use super::*;

    #[test]
    fn do_step_only_after_initialization() {
        assert!(!is_allowed(F::DoStep, Instantiated));
        assert!(!is_allowed(F::DoStep, InitializationMode));
        assert!(is_allowed(F::DoStep, StepComplete));
        assert!(!is_allowed(F::DoStep, Terminated));
        assert!(!is_allowed(F::DoStep, Error));
    }

    #[test]
    fn fatal_accepts_only_free_instance() {
        for f in FmiFunction::ALL {
            assert_eq!(is_allowed(f, Fatal), f == F::FreeInstance, "{}", f.name());
        }
    }

    /// The table of FMI 2.0 §4.2.4 for co-simulation, transcribed: one column per state in the order
    /// Instantiated, InitializationMode, StepComplete (slaveInitialized), StepInProgress, StepFailed,
    /// StepCanceled, Terminated, Error, Fatal; 'x' where the call is allowed.
    const STANDARD: &[(&str, &str)] = &[
        ("fmi2SetDebugLogging", "xxxxxxxx."),
        ("fmi2FreeInstance", "xxx.xxxx."),
        ("fmi2SetupExperiment", "x........"),
        ("fmi2EnterInitializationMode", "x........"),
        ("fmi2ExitInitializationMode", ".x......."),
        ("fmi2Terminate", "..x.x...."),
        ("fmi2Reset", "xxx.xxxx."),
        ("fmi2GetReal", ".xx.xxxx."),
        ("fmi2GetInteger", ".xx.xxxx."),
        ("fmi2GetBoolean", ".xx.xxxx."),
        ("fmi2GetString", ".xx.xxxx."),
        ("fmi2SetReal", "xxx......"),
        ("fmi2SetInteger", "xxx......"),
        ("fmi2SetBoolean", "xxx......"),
        ("fmi2SetString", "xxx......"),
        ("fmi2GetFMUstate", "xxx.xxxx."),
        ("fmi2SetFMUstate", "xxx.xxxx."),
        ("fmi2FreeFMUstate", "xxx.xxxx."),
        ("fmi2SerializedFMUstateSize", "xxx.xxxx."),
        ("fmi2SerializeFMUstate", "xxx.xxxx."),
        ("fmi2DeSerializeFMUstate", "xxx.xxxx."),
        ("fmi2GetDirectionalDerivative", ".xx.xxxx."),
        ("fmi2SetRealInputDerivatives", "xxx......"),
        ("fmi2GetRealOutputDerivatives", "..x.xxxx."),
        ("fmi2DoStep", "..x......"),
        ("fmi2CancelStep", "...x....."),
        ("fmi2GetStatus", "..xxx.x.."),
        ("fmi2GetRealStatus", "..xxx.x.."),
        ("fmi2GetIntegerStatus", "..xxx.x.."),
        ("fmi2GetBooleanStatus", "..xxx.x.."),
        ("fmi2GetStringStatus", "..xxx.x.."),
    ];
    const COLUMNS: [FmiState; 9] = [
        Instantiated,
        InitializationMode,
        StepComplete,
        StepInProgress,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
        Fatal,
    ];

    #[test]
    fn every_function_is_allowed_exactly_where_the_standard_table_allows_it() {
        assert_eq!(STANDARD.len(), FmiFunction::ALL.len());
        for f in FmiFunction::ALL {
            let row = STANDARD
                .iter()
                .find(|(name, _)| *name == f.name())
                .unwrap_or_else(|| panic!("{} not in the table", f.name()))
                .1;
            for (state, cell) in COLUMNS.into_iter().zip(row.chars()) {
                // the one deliberate extra: a Fatal instance can still be freed
                let want = cell == 'x' || (f == F::FreeInstance && state == Fatal);
                assert_eq!(is_allowed(f, state), want, "{} in {state:?}", f.name());
            }
            // no instance exists at the two ends
            assert!(!is_allowed(f, StartAndEnd), "{}", f.name());
        }
    }

    #[test]
    fn a_state_can_be_taken_in_the_error_state() {
        assert!(is_allowed(F::GetFMUstate, Error));
        assert!(!is_allowed(F::DoStep, Error));
        assert!(!is_allowed(F::GetRealStatus, Error));
    }

    #[test]
    fn every_exported_function_with_an_instance_has_one_variant_and_a_mask() {
        let with_instance: Vec<&str> = super::super::FMI2_FUNCTIONS
            .iter()
            .copied()
            .filter(|f| !matches!(*f, "fmi2GetTypesPlatform" | "fmi2GetVersion" | "fmi2Instantiate"))
            .collect();
        let names: Vec<&str> = FmiFunction::ALL.iter().map(|f| f.name()).collect();
        assert_eq!(names, with_instance);
        for f in FmiFunction::ALL {
            assert_ne!(f.mask(), 0, "{} has no mask", f.name());
        }
    }

    #[test]
    fn state_bits_round_trip() {
        for s in FmiState::ALL {
            assert_eq!(FmiState::from_bits(s as u16), Some(s));
        }
        assert_eq!(FmiState::from_bits(3), None);
    }
}

//! FMI 2.0 co-simulation: the C ABI (`ffi`), the state machine, the instance, the variable
//! table and model description generated from it, and the model adapters. One cdylib serves
//! every FMU; `resources/dwt-fmu.json` and the GUID say which.

pub mod aero_fmu;
pub mod controller_fmu;
pub mod ffi;
pub mod guid;
pub mod instance;
pub mod loop_fmu;
pub mod model;
pub mod model_description;
pub mod registry;
pub mod resources;
pub mod rig_fmu;
pub mod state;
pub mod state_bytes;
pub mod types;
pub mod units;
pub mod uri;
pub mod variables;

pub use model_description::{to_xml, FmuInterface};
pub use resources::FmuResources;

/// Every fmi2 function an FMI 2.0 co-simulation FMU must export (25 common + 9 CS).
pub const FMI2_FUNCTIONS: &[&str] = &[
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

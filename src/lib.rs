pub mod aero;
pub mod case;
pub mod exciters;
pub mod fmi;
pub mod fmu_package;
pub mod pipeline;
pub mod rig;
pub mod structure;

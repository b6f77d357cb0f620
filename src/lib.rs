pub mod case;
pub mod exciters;
pub mod pipeline;
pub mod rig;
pub mod structure;

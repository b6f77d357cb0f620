pub mod exciters;
pub mod rig;
pub mod structure;

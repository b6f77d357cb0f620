//! Every integration test in one binary: each file of this folder is a module (named as the file was
//! when it was its own test binary, tests/<name>.rs). One binary links the library once instead of 30
//! times and runs all the tests in one thread pool, so the long tests overlap the short ones. Two tests
//! keep their own binary because they change the process: tests/fmi_instance_limit.rs fills the FMI
//! registry, tests/fmu_realtime_alloc.rs installs a counting global allocator.
//!
//! Run one file's tests with `cargo test --release --test it -- loop_corpus::`.

mod common;
#[path = "common/family.rs"]
mod family;

mod aero_cli;
mod aero_dlm;
mod aero_rfa;
mod aero_theodorsen;
mod case_file_reference;
mod cli;
mod cli_ux;
mod control_cli;
mod control_studies;
mod controlled_methods_agree;
mod demo_cases;
mod demo_cli;
mod dwt_frequency;
mod dwt_linear_loop;
mod dwt_loop_cli;
mod flutter_branches;
mod flutter_cli;
mod flutter_goland;
mod flutter_typical_section;
mod fmi_abi;
mod fmu_growth_window;
mod identify;
mod issue14_aero_free;
mod issue14_beam_spline;
mod issue14_conditions;
mod issue14_orthotropic;
mod issue14_thickness;
mod loop_corpus;
mod loop_cross_check;
mod model_description_sync;
mod model_description_units;
mod placement_branch;
mod readme_numbers;
mod skin_candidates;
mod table2_monte_carlo;

//! Structural finite-element model: flat shells (MITC4 quadrilateral, MITC3 triangle), 3-D
//! Euler-Bernoulli beams, lumped masses, scalar springs and single-point constraints, assembled
//! sparse, and a modal analysis that gives the `ModalModel` every later stage consumes.
//!
//! Pipeline inside this stage (plain data in, plain data out):
//! ```text
//! FeModel (mesh.rs) ─► DofMap (constraints.rs) ─► K, M sparse (assemble.rs)
//!                  ─► eigen: K φ = ω² M φ, shift-invert (dense.rs small, lanczos.rs large)
//!                  ─► FeModes (modal.rs) ─► ModalModel, Matrix Market export
//! ```
//! Axes and units: global x streamwise (aft), y spanwise, z up; SI throughout; rotations are
//! rotation-vector components (rx = ∂w/∂y, ry = −∂w/∂x for a plate in the x-y plane), so the
//! modal model's conventions (`docs/modal-model.md`) hold without a sign change.
//! Every node carries six DOFs (tx, ty, tz, rx, ry, rz) before constraints.

// `!(x > y)` on floats is deliberate: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod assemble;
pub mod case_section;
pub mod constraints;
pub mod eigen;
pub mod elements;
pub mod error;
pub mod generators;
pub mod laminate;
pub mod material;
pub mod matrix_market;
pub mod mesh;
pub mod modal;
pub mod sparse;
pub mod thickness;

pub use error::FeError;
pub use mesh::FeModel;
pub use modal::{modal_analysis, FeModes, ModalSettings};

#[cfg(test)]
mod tests;

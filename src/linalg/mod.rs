//! Dense linear-algebra guards shared by every stage.
//!
//! nalgebra's `complex_eigenvalues()`, `schur()`, `symmetric_eigen()` and `svd()` iterate without a limit,
//! and a single NaN in the input makes them spin forever. Every eigen, Schur or SVD call in the crate goes
//! through this module instead: the input is checked finite, the iteration is bounded, and both failures
//! are an [`EigenError`] naming what was being decomposed, which the CLI prints as one line and an FMU
//! turns into fmi2Error.

pub mod eigen;
pub mod nearest;
pub mod svd;

pub use eigen::{complex_eigenvalues, eigenvalues, schur, symmetric_eigen, symmetric_eigenvalues, EigenError};
pub use nearest::nearest_eigenvalue;
pub use svd::{condition_number, pseudo_inverse, singular_values};

//! Dense linear-algebra guards shared by every stage.
//!
//! nalgebra's `complex_eigenvalues()`, `schur()` and `symmetric_eigen()` iterate without a limit, and a
//! single NaN in the input makes them spin forever. Every eigen or Schur call in the crate goes through
//! [`eigen`] instead: the input is checked finite, the QR iteration is bounded, and both failures are an
//! [`EigenError`] naming what was being decomposed, which the CLI prints as one line and an FMU turns into
//! fmi2Error.

pub mod eigen;

pub use eigen::{complex_eigenvalues, eigenvalues, schur, symmetric_eigen, symmetric_eigenvalues, EigenError};

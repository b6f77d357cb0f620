//! The generalised symmetric eigenproblem K φ = ω² M φ for the lowest modes, by shift-invert:
//! with a shift σ below every wanted ω² (σ = 0, or σ < 0 when rigid-body modes are wanted),
//! K − σM is positive definite, and the eigenvalues μ = 1 / (ω² − σ) of the operator
//! A = (K − σM)⁻¹ M, which is self-adjoint in the M inner product, are largest for the lowest
//! modes and well separated. M may be singular (massless DOFs give μ = 0).
//!
//! - `dense.rs`: Cholesky K − σM = L Lᵀ and the symmetric eigenproblem of L⁻¹ M L⁻ᵀ (small models).
//! - `lanczos.rs`: block Lanczos with full M-reorthogonalisation on A, sparse Cholesky of K − σM
//!   (`factor.rs`, faer), for models of thousands of DOFs.

pub mod dense;
pub mod factor;
pub mod lanczos;

use serde::{Deserialize, Serialize};

/// Eigen solver settings. Iterative methods take a tolerance and an iteration limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EigenSettings {
    /// Shift σ (rad²/s²); must lie below the lowest eigenvalue (≤ 0 for a PSD stiffness).
    pub shift: f64,
    /// Relative residual ‖A x − μ x‖_M / μ at which a Ritz pair counts as converged.
    pub tolerance: f64,
    /// Largest number of Lanczos block steps.
    pub max_iterations: usize,
    /// Lanczos block size: the largest eigenvalue multiplicity found reliably.
    pub block_size: usize,
    /// Models with at most this many free DOFs are solved dense.
    pub dense_max_dofs: usize,
}

impl Default for EigenSettings {
    fn default() -> Self {
        EigenSettings {
            shift: 0.0,
            tolerance: 1e-10,
            max_iterations: 300,
            block_size: 3,
            dense_max_dofs: 240,
        }
    }
}

/// Lowest eigenpairs: ω² ascending and M-orthonormal vectors (column r ↔ `omega2[r]`).
#[derive(Debug, Clone)]
pub struct EigenPairs {
    pub omega2: Vec<f64>,
    pub vectors: nalgebra::DMatrix<f64>,
    /// Which solver ran and how much work it took (for reports).
    pub method: String,
    pub iterations: usize,
}

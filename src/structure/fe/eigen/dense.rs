//! Dense shift-invert eigen solve for small models: K − σM = L Lᵀ (Cholesky; fails when the
//! shifted stiffness is not positive definite), C = L⁻¹ M L⁻ᵀ, C y = μ y, φ = L⁻ᵀ y,
//! ω² = σ + 1/μ, then φ scaled to φᵀ M φ = 1.

use nalgebra::{DMatrix, SymmetricEigen};

use super::{EigenPairs, EigenSettings};
use crate::structure::fe::error::FeError;

pub fn solve(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    n_modes: usize,
    settings: &EigenSettings,
) -> Result<EigenPairs, FeError> {
    let n = k.nrows();
    let shifted = k - m * settings.shift;
    let chol = nalgebra::Cholesky::new(shifted).ok_or_else(|| FeError::Singular {
        reason: "K - shift*M is not positive definite (dense Cholesky failed)".into(),
    })?;
    let l = chol.l();
    // C = L⁻¹ M L⁻ᵀ
    let linv_m = l.solve_lower_triangular(m).ok_or_else(|| FeError::Singular {
        reason: "zero pivot in L".into(),
    })?;
    let c = l
        .solve_lower_triangular(&linv_m.transpose())
        .ok_or_else(|| FeError::Singular {
            reason: "zero pivot in L".into(),
        })?;
    let c = (&c + c.transpose()) * 0.5;
    let eig = SymmetricEigen::try_new(c, 1e-14, 10_000).ok_or(FeError::NoConvergence {
        converged: 0,
        wanted: n_modes,
        iterations: 10_000,
        what: "QR sweeps (dense)",
        tolerance: 1e-14,
    })?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let n_modes = n_modes.min(n);
    let mut omega2 = Vec::with_capacity(n_modes);
    let mut vectors = DMatrix::zeros(n, n_modes);
    for (r, &i) in order.iter().take(n_modes).enumerate() {
        let mu = eig.eigenvalues[i];
        if !(mu > 0.0) {
            return Err(FeError::Invalid {
                field: "n_modes".into(),
                value: n_modes.to_string(),
                reason: format!("the model has only {r} modes with mass"),
            });
        }
        omega2.push(settings.shift + 1.0 / mu);
        let y = eig.eigenvectors.column(i).clone_owned();
        let phi = l
            .transpose()
            .solve_upper_triangular(&y)
            .ok_or_else(|| FeError::Singular {
                reason: "zero pivot in L".into(),
            })?;
        let mass = (phi.transpose() * m * &phi)[(0, 0)];
        vectors.set_column(r, &(phi / mass.sqrt()));
    }
    Ok(EigenPairs {
        omega2,
        vectors,
        method: format!("dense Cholesky + symmetric QR ({n} DOFs)"),
        iterations: 1,
    })
}

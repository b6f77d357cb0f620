//! Bounded decompositions the control stage needs beyond `crate::linalg`: singular values (real
//! and complex) and the largest eigenvalue of a Hermitian matrix. nalgebra's `svd()` and complex
//! `symmetric_eigenvalues()` iterate without a limit (a NaN spins forever), so every call here
//! checks the input is finite and caps the sweeps, returning an [`EigenError`] otherwise.

use crate::linalg::EigenError;
use nalgebra::{Complex, ComplexField, DMatrix, DVector, SymmetricEigen, SVD};

/// Sweeps allowed per row (the same budget as `crate::linalg`).
fn limit(n: usize) -> usize {
    200 * n.max(1) + 100
}

fn check<T: ComplexField<RealField = f64>>(m: &DMatrix<T>, what: &str) -> Result<(), EigenError> {
    for c in 0..m.ncols() {
        for r in 0..m.nrows() {
            let v = m[(r, c)].clone();
            if !(v.clone().real().is_finite() && v.imaginary().is_finite()) {
                return Err(EigenError::NonFinite {
                    what: what.to_string(),
                    n: m.nrows(),
                    row: r,
                    col: c,
                    value: f64::NAN,
                });
            }
        }
    }
    Ok(())
}

/// Singular values of a real or complex matrix (unordered), bounded.
pub fn singular_values<T: ComplexField<RealField = f64>>(
    m: &DMatrix<T>,
    what: &str,
) -> Result<DVector<f64>, EigenError> {
    if m.is_empty() {
        return Ok(DVector::zeros(0));
    }
    check(m, what)?;
    let n = m.nrows().max(m.ncols());
    SVD::try_new_unordered(m.clone(), false, false, f64::EPSILON, limit(n))
        .map(|s| s.singular_values)
        .ok_or_else(|| EigenError::NoConvergence {
            what: what.to_string(),
            n,
            iterations: limit(n),
        })
}

/// Largest eigenvalue of a Hermitian matrix (lower triangle read), bounded.
pub fn hermitian_max_eigenvalue(m: &DMatrix<Complex<f64>>, what: &str) -> Result<f64, EigenError> {
    if m.is_empty() {
        return Ok(0.0);
    }
    check(m, what)?;
    let n = m.nrows();
    SymmetricEigen::try_new(m.clone(), f64::EPSILON, limit(n))
        .map(|e| e.eigenvalues.max())
        .ok_or_else(|| EigenError::NoConvergence {
            what: what.to_string(),
            n,
            iterations: limit(n),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_is_an_error_and_values_match_a_closed_form() {
        // [[3, 0], [4, 5]]: σ² are the eigenvalues of AᵀA = [[25, 20], [20, 25]] → 45, 5.
        let a = DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 4.0, 5.0]);
        let mut s: Vec<f64> = singular_values(&a, "a").unwrap().iter().copied().collect();
        s.sort_by(|x, y| x.total_cmp(y));
        assert!((s[0] - 5f64.sqrt()).abs() < 1e-12 && (s[1] - 45f64.sqrt()).abs() < 1e-12);
        let mut b = a.clone();
        b[(1, 0)] = f64::NAN;
        assert!(matches!(
            singular_values(&b, "b"),
            Err(EigenError::NonFinite { row: 1, col: 0, .. })
        ));
        let h = DMatrix::from_row_slice(
            2,
            2,
            &[
                Complex::new(2.0, 0.0),
                Complex::new(0.0, -1.0),
                Complex::new(0.0, 1.0),
                Complex::new(2.0, 0.0),
            ],
        );
        assert!((hermitian_max_eigenvalue(&h, "h").unwrap() - 3.0).abs() < 1e-12);
    }
}

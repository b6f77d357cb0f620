//! Bounded eigen and Schur decompositions with finite-input checks (see the module doc).

use nalgebra::{Complex, DMatrix, DVector, Schur, SymmetricEigen};

/// QR sweeps allowed per matrix row. LAPACK's dhseqr gives up after 30 per eigenvalue; nalgebra's
/// Francis steps converge more slowly on badly scaled matrices, so allow a generous multiple.
const SWEEPS_PER_ROW: usize = 200;

/// Why a decomposition returned no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EigenError {
    #[error("{what}: entry ({row}, {col}) of the {n} x {n} matrix is {value}; the eigenvalues of a matrix with NaN or infinite entries are undefined")]
    NonFinite {
        what: String,
        n: usize,
        row: usize,
        col: usize,
        value: f64,
    },
    #[error("{what}: the {n} x {n} eigenvalue iteration did not converge in {iterations} sweeps")]
    NoConvergence { what: String, n: usize, iterations: usize },
    #[error("{what}: the matrix is {rows} x {cols}, not square")]
    NotSquare { what: String, rows: usize, cols: usize },
}

fn check(a: &DMatrix<f64>, what: &str) -> Result<usize, EigenError> {
    if a.nrows() != a.ncols() {
        return Err(EigenError::NotSquare {
            what: what.to_string(),
            rows: a.nrows(),
            cols: a.ncols(),
        });
    }
    let n = a.nrows();
    for c in 0..n {
        for r in 0..n {
            let v = a[(r, c)];
            if !v.is_finite() {
                return Err(EigenError::NonFinite {
                    what: what.to_string(),
                    n,
                    row: r,
                    col: c,
                    value: v,
                });
            }
        }
    }
    Ok(n)
}

fn limit(n: usize) -> usize {
    SWEEPS_PER_ROW * n.max(1) + 100
}

fn no_convergence(what: &str, n: usize) -> EigenError {
    EigenError::NoConvergence {
        what: what.to_string(),
        n,
        iterations: limit(n),
    }
}

/// The real Schur form A = Q T Qᵀ, bounded. `what` names the matrix in the error ("p-k companion matrix").
pub fn schur(a: DMatrix<f64>, what: &str) -> Result<Schur<f64, nalgebra::Dyn>, EigenError> {
    let n = check(&a, what)?;
    Schur::try_new(a, f64::EPSILON, limit(n)).ok_or_else(|| no_convergence(what, n))
}

/// All eigenvalues of a real square matrix (conjugate pairs both present), bounded.
pub fn eigenvalues(a: &DMatrix<f64>, what: &str) -> Result<Vec<Complex<f64>>, EigenError> {
    if a.nrows() == 0 && a.ncols() == 0 {
        return Ok(Vec::new());
    }
    Ok(schur(a.clone(), what)?.complex_eigenvalues().iter().copied().collect())
}

/// All eigenvalues of a complex square matrix (the k method's A(k, ω)), bounded.
pub fn complex_eigenvalues(a: &DMatrix<Complex<f64>>, what: &str) -> Result<Vec<Complex<f64>>, EigenError> {
    let n = a.nrows();
    if n != a.ncols() {
        return Err(EigenError::NotSquare {
            what: what.to_string(),
            rows: n,
            cols: a.ncols(),
        });
    }
    for c in 0..n {
        for r in 0..n {
            let v = a[(r, c)];
            if !(v.re.is_finite() && v.im.is_finite()) {
                return Err(EigenError::NonFinite {
                    what: what.to_string(),
                    n,
                    row: r,
                    col: c,
                    value: if v.re.is_finite() { v.im } else { v.re },
                });
            }
        }
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let s = Schur::try_new(a.clone(), f64::EPSILON, limit(n)).ok_or_else(|| no_convergence(what, n))?;
    // a complex Schur form is triangular, so its diagonal is always available
    s.eigenvalues()
        .map(|e| e.iter().copied().collect())
        .ok_or_else(|| no_convergence(what, n))
}

/// Eigenvalues and eigenvectors of a symmetric matrix (only the lower triangle is read), bounded.
pub fn symmetric_eigen(a: DMatrix<f64>, what: &str) -> Result<SymmetricEigen<f64, nalgebra::Dyn>, EigenError> {
    let n = check(&a, what)?;
    SymmetricEigen::try_new(a, f64::EPSILON, limit(n)).ok_or_else(|| no_convergence(what, n))
}

/// Eigenvalues of a symmetric matrix, bounded.
pub fn symmetric_eigenvalues(a: &DMatrix<f64>, what: &str) -> Result<DVector<f64>, EigenError> {
    Ok(symmetric_eigen(a.clone(), what)?.eigenvalues)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_is_an_error_not_a_hang() {
        let mut a = DMatrix::<f64>::from_fn(6, 6, |i, j| {
            (i as f64 + 1.0) * 0.3 + j as f64 * 0.7 - (i * j) as f64 * 0.1
        });
        a[(2, 4)] = f64::NAN;
        match eigenvalues(&a, "test matrix") {
            Err(EigenError::NonFinite { row: 2, col: 4, .. }) => {}
            other => panic!("expected NonFinite at (2, 4), got {other:?}"),
        }
        assert!(matches!(
            symmetric_eigen(a.clone(), "s"),
            Err(EigenError::NonFinite { .. })
        ));
        a[(2, 4)] = f64::INFINITY;
        assert!(matches!(schur(a, "s"), Err(EigenError::NonFinite { .. })));
    }

    #[test]
    fn eigenvalues_of_a_companion_matrix_are_the_polynomial_roots() {
        // (s + 1)(s² + 2s + 5): roots −1, −1 ± 2i; companion of s³ + 3s² + 7s + 5.
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -5.0, -7.0, -3.0]);
        let mut ev = eigenvalues(&a, "companion").unwrap();
        ev.sort_by(|x, y| x.im.partial_cmp(&y.im).unwrap());
        assert!((ev[0] - Complex::new(-1.0, -2.0)).norm() < 1e-12);
        assert!((ev[1] - Complex::new(-1.0, 0.0)).norm() < 1e-12);
        assert!((ev[2] - Complex::new(-1.0, 2.0)).norm() < 1e-12);
    }

    #[test]
    fn symmetric_eigenvalues_of_the_second_difference_matrix() {
        // tridiag(−1, 2, −1) of size n: λ_j = 2 − 2 cos(jπ/(n+1)).
        let n = 12;
        let a = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => 2.0,
            1 => -1.0,
            _ => 0.0,
        });
        let mut ev: Vec<f64> = symmetric_eigenvalues(&a, "laplacian")
            .unwrap()
            .iter()
            .copied()
            .collect();
        ev.sort_by(|x, y| x.partial_cmp(y).unwrap());
        for (j, v) in ev.iter().enumerate() {
            let exact = 2.0 - 2.0 * (((j + 1) as f64) * std::f64::consts::PI / (n as f64 + 1.0)).cos();
            assert!((v - exact).abs() < 1e-13, "{j}: {v} vs {exact}");
        }
    }

    #[test]
    fn complex_eigenvalues_of_a_triangular_plus_similarity() {
        // S diag(1+i, 2, −3i) S⁻¹ with S = [[1, 1, 0], [0, 1, 1], [0, 0, 1]]
        let c = |re: f64, im: f64| Complex::new(re, im);
        let s = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0]).map(|v| c(v, 0.0));
        let si = s.clone().try_inverse().unwrap();
        let d = DMatrix::from_diagonal(&DVector::from_vec(vec![c(1.0, 1.0), c(2.0, 0.0), c(0.0, -3.0)]));
        let a = &s * d * si;
        let mut ev = complex_eigenvalues(&a, "c").unwrap();
        ev.sort_by(|x, y| x.im.total_cmp(&y.im));
        for (got, want) in ev.iter().zip([c(0.0, -3.0), c(2.0, 0.0), c(1.0, 1.0)]) {
            assert!((got - want).norm() < 1e-12, "{got} vs {want}");
        }
        let mut bad = a.clone();
        bad[(1, 2)] = c(0.0, f64::NAN);
        assert!(matches!(
            complex_eigenvalues(&bad, "c"),
            Err(EigenError::NonFinite { row: 1, col: 2, .. })
        ));
    }

    #[test]
    fn non_square_is_an_error() {
        let a = DMatrix::<f64>::zeros(2, 3);
        assert!(matches!(
            eigenvalues(&a, "x"),
            Err(EigenError::NotSquare { rows: 2, cols: 3, .. })
        ));
    }
}

//! Bounded singular values and the 2-norm condition number (nalgebra's `svd()` iterates without a limit).

use super::eigen::EigenError;
use nalgebra::{DMatrix, DVector, SVD};

/// The SVD of a non-empty, finite matrix with a bounded iteration.
fn bounded_svd(
    a: &DMatrix<f64>,
    vectors: bool,
    what: &str,
) -> Result<SVD<f64, nalgebra::Dyn, nalgebra::Dyn>, EigenError> {
    let iterations = 200 * a.nrows().max(a.ncols()) + 100;
    SVD::try_new(a.clone(), vectors, vectors, f64::EPSILON, iterations).ok_or_else(|| EigenError::NoConvergence {
        what: what.to_string(),
        n: a.nrows().max(a.ncols()),
        iterations,
    })
}

/// Singular values of any real matrix, largest first; input checked finite, iteration bounded.
pub fn singular_values(a: &DMatrix<f64>, what: &str) -> Result<DVector<f64>, EigenError> {
    for c in 0..a.ncols() {
        for r in 0..a.nrows() {
            let v = a[(r, c)];
            if !v.is_finite() {
                return Err(EigenError::NonFinite {
                    what: what.to_string(),
                    n: a.nrows().max(a.ncols()),
                    row: r,
                    col: c,
                    value: v,
                });
            }
        }
    }
    let n = a.nrows().min(a.ncols());
    if n == 0 {
        return Ok(DVector::zeros(0));
    }
    let svd = bounded_svd(a, false, what)?;
    let mut s: Vec<f64> = svd.singular_values.iter().copied().collect();
    s.sort_by(|x, y| y.total_cmp(x));
    Ok(DVector::from_vec(s))
}

/// σ_max / σ_min of the thin matrix (infinite when it is rank deficient).
pub fn condition_number(a: &DMatrix<f64>, what: &str) -> Result<f64, EigenError> {
    let s = singular_values(a, what)?;
    if s.is_empty() {
        return Ok(f64::INFINITY);
    }
    let max = s[0];
    let min = s[s.len() - 1];
    Ok(if min > 0.0 { max / min } else { f64::INFINITY })
}

/// Moore-Penrose pseudo-inverse A⁺ by a bounded SVD, with the 2-norm condition number of A. Singular values
/// below `rcond` times the largest count as zero (the returned condition number is then infinite).
pub fn pseudo_inverse(a: &DMatrix<f64>, rcond: f64, what: &str) -> Result<(DMatrix<f64>, f64), EigenError> {
    if a.is_empty() {
        return Ok((DMatrix::zeros(a.ncols(), a.nrows()), f64::INFINITY));
    }
    singular_values(a, what)?; // finite check
    let svd = bounded_svd(a, true, what)?;
    let (u, vt) = (
        svd.u.as_ref().expect("asked for U"),
        svd.v_t.as_ref().expect("asked for Vᵀ"),
    );
    let s = &svd.singular_values;
    let max = s.iter().copied().fold(0.0, f64::max);
    let min = s.iter().copied().fold(f64::INFINITY, f64::min);
    let mut pinv = DMatrix::zeros(a.ncols(), a.nrows());
    for (i, &si) in s.iter().enumerate() {
        if si > rcond * max {
            pinv += (vt.row(i).transpose() / si) * u.column(i).transpose();
        }
    }
    let cond = if min > rcond * max { max / min } else { f64::INFINITY };
    Ok((pinv, cond))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn singular_values_of_a_scaled_rotation() {
        // R(30°) diag(3, 0.5): singular values 3 and 0.5, condition 6
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let a = DMatrix::from_row_slice(3, 2, &[3.0 * c, -0.5 * s, 3.0 * s, 0.5 * c, 0.0, 0.0]);
        let sv = singular_values(&a, "test").unwrap();
        assert!((sv[0] - 3.0).abs() < 1e-14 && (sv[1] - 0.5).abs() < 1e-14);
        assert!((condition_number(&a, "test").unwrap() - 6.0).abs() < 1e-12);
        // A⁺A = I for a full-column-rank A, and A⁺ = (AᵀA)⁻¹Aᵀ
        let (p, cond) = pseudo_inverse(&a, 1e-12, "test").unwrap();
        assert!((&p * &a - DMatrix::<f64>::identity(2, 2)).norm() < 1e-14);
        let normal = (a.transpose() * &a).try_inverse().unwrap() * a.transpose();
        assert!((&p - normal).norm() < 1e-14);
        assert!((cond - 6.0).abs() < 1e-12);
        let mut b = a.clone();
        b[(1, 1)] = f64::NAN;
        assert!(matches!(
            singular_values(&b, "b"),
            Err(EigenError::NonFinite { row: 1, col: 1, .. })
        ));
    }
}

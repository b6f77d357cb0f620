//! The matrix exponential of a badly scaled state matrix. The rig's states mix velocities,
//! displacements and coil currents, so the entries of A span many decades and the 1-norm that
//! scaling and squaring works from is set by a few large entries: nalgebra's `exp` on A h comes
//! out about 1e-9 relative off. A diagonal similarity D⁻¹ A D with D a power of two per state
//! (Parlett-Reinsch balancing, as LAPACK's dgebal) makes rows and columns of comparable norm;
//! exp(A) = D exp(D⁻¹ A D) D⁻¹ with both scalings exact.

use nalgebra::DMatrix;

/// Sweeps of the balancing iteration; it converges in a handful, this only bounds it.
const MAX_SWEEPS: usize = 100;

/// Powers of two d with D⁻¹ A D balanced (off-diagonal row and column 1-norms within a factor
/// of 2 of each other wherever both are non-zero).
pub fn balance(a: &DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut b = a.clone();
    let mut d = vec![1.0; n];
    for _ in 0..MAX_SWEEPS {
        let mut done = true;
        for i in 0..n {
            let c: f64 = (0..n).filter(|&j| j != i).map(|j| b[(j, i)].abs()).sum();
            let r: f64 = (0..n).filter(|&j| j != i).map(|j| b[(i, j)].abs()).sum();
            if !(c > 0.0 && r > 0.0 && c.is_finite() && r.is_finite()) {
                continue;
            }
            let (mut f, mut cc, s) = (1.0, c, c + r);
            while cc < r / 2.0 && f < 1e150 {
                f *= 2.0;
                cc *= 4.0;
            }
            while cc > r * 2.0 && f > 1e-150 {
                f /= 2.0;
                cc /= 4.0;
            }
            // accept only a clear improvement of row + column norm, so the sweep terminates
            if (cc + r) / f < 0.95 * s {
                done = false;
                d[i] *= f;
                b.row_mut(i).scale_mut(1.0 / f);
                b.column_mut(i).scale_mut(f);
            }
        }
        if done {
            break;
        }
    }
    d
}

/// exp(A) through the balanced matrix (A must be finite; the caller checks).
pub fn balanced_exp(a: &DMatrix<f64>) -> DMatrix<f64> {
    let d = balance(a);
    let b = DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] * (d[j] / d[i]));
    let e = b.exp();
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| e[(i, j)] * (d[i] / d[j]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balancing_equalises_a_diagonally_scaled_matrix() {
        // S⁻¹ B S with S = diag(1, 2⁻²⁰, 2²⁰) and B of unit entries: balancing undoes S up to a
        // common factor, so the balanced matrix has row and column norms within a factor 4
        let s = [1.0, 2f64.powi(-20), 2f64.powi(20)];
        let bm = DMatrix::from_row_slice(3, 3, &[-1.0, 0.5, 0.3, 0.7, -2.0, 0.4, 0.2, 0.9, -1.5]);
        let a = DMatrix::from_fn(3, 3, |i, j| bm[(i, j)] * s[j] / s[i]);
        let d = balance(&a);
        let bal = DMatrix::from_fn(3, 3, |i, j| a[(i, j)] * d[j] / d[i]);
        assert!(bal.amax() < 4.0 && bal.amax() > 0.25, "{bal}");
        // and the exponential is the same matrix as the plain one where that is accurate
        let e0 = bm.clone().exp();
        let e = balanced_exp(&a);
        for i in 0..3 {
            for j in 0..3 {
                let want = e0[(i, j)] * s[j] / s[i];
                assert!((e[(i, j)] - want).abs() <= 1e-14 * want.abs().max(1e-300) + 1e-15 * s[j] / s[i]);
            }
        }
    }
}

//! y = A z for the small dense maps of the time stepping (24 × 28 for 10 modes and 4 exciters).
//!
//! Measured on this machine (best of 7, one run): nalgebra's gemv 134 ns for 24 × 28, faer's
//! matmul about the same (its dispatch costs as much as the product at this size); this kernel,
//! which keeps eight rows of y in registers across the columns, 137 ns at the baseline target and
//! 72 ns in its AVX2+FMA clone, chosen at run time so the FMU binary still runs on any x86-64.

use multiversion::multiversion;

/// y = A z, with A column-major with `y.len()` rows and `z.len()` columns.
#[multiversion(targets("x86_64+avx2+fma"))]
pub fn matvec(y: &mut [f64], a: &[f64], z: &[f64]) {
    let n = y.len();
    assert_eq!(
        a.len(),
        n * z.len(),
        "matvec: A is {} values, not {} x {}",
        a.len(),
        n,
        z.len()
    );
    let mut r0 = 0;
    while r0 + 8 <= n {
        let mut acc = [0.0f64; 8];
        for (j, &zj) in z.iter().enumerate() {
            let col = &a[j * n + r0..j * n + r0 + 8];
            for k in 0..8 {
                acc[k] += col[k] * zj;
            }
        }
        y[r0..r0 + 8].copy_from_slice(&acc);
        r0 += 8;
    }
    for (r, yr) in y.iter_mut().enumerate().skip(r0) {
        *yr = z.iter().enumerate().map(|(j, &zj)| a[j * n + r] * zj).sum();
    }
}

#[cfg(test)]
mod tests {
    use super::matvec;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn equals_nalgebra_for_every_remainder() {
        for n in [1usize, 7, 8, 9, 16, 24, 29] {
            let m = 11;
            let a = DMatrix::from_fn(n, m, |i, j| ((i * 13 + j * 7) % 17) as f64 - 8.0);
            let z = DVector::from_fn(m, |j, _| 0.25 * j as f64 - 1.0);
            let mut y = vec![f64::NAN; n];
            matvec(&mut y, a.as_slice(), z.as_slice());
            let y_ref = &a * &z;
            for i in 0..n {
                assert!((y[i] - y_ref[i]).abs() < 1e-12, "n = {n}, row {i}");
            }
        }
    }
}

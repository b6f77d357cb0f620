//! The eigenvalue of a real matrix nearest a complex shift, by inverse iteration.
//!
//! The p-k iterations of the coupled loop (`closed_loop::coupled_pk`) need, at each step, only the root
//! nearest the last one. A full real Schur form of its 80-state matrix costs several times one complex
//! LU of A − sI (`dwt loop paper-plate --actuation controlled --method frequency` went from 5.0 s to
//! 3.2 s when the p-k steps moved to this), and inverse iteration from a shift that close converges in a
//! few solves (the error shrinks by |λ₁ − s| / |λ₂ − s| per solve). Where it does not settle (two roots
//! about as near, a shift on a root) the caller falls back to the full decomposition, so the answer is
//! the same root either way.

use nalgebra::{Complex, DMatrix, DVector};

/// Solves allowed before giving up (the caller then decomposes the whole matrix).
const MAX_SOLVES: usize = 60;
/// Converged when two successive estimates differ by this fraction of |λ| ...
const STEP: f64 = 1e-13;
/// ... and the eigen-residual ‖A x − λ x‖ is this small against ‖A‖_F (‖x‖ = 1).
const RESIDUAL: f64 = 1e-12;

/// The eigenvalue of `a` nearest `shift`, or None when inverse iteration does not
/// settle within MAX_SOLVES solves (or the shifted matrix is singular to working precision or not finite).
pub fn nearest_eigenvalue(a: &DMatrix<f64>, shift: Complex<f64>) -> Option<Complex<f64>> {
    let n = a.nrows();
    if n == 0 || n != a.ncols() || !(shift.re.is_finite() && shift.im.is_finite()) {
        return None;
    }
    let norm_a = a.norm();
    if !norm_a.is_finite() {
        return None;
    }
    let ac: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    let mut shifted = ac.clone();
    for i in 0..n {
        shifted[(i, i)] -= shift;
    }
    let lu = shifted.lu();
    // a fixed start with every component non-zero and no structure (deterministic: same answer each run)
    let mut x = DVector::from_fn(n, |i, _| {
        let t = (i as f64 + 1.0) * 0.754_877_666_246_692_8;
        Complex::new(1.0 + (t - t.floor()), 0.5 - (1.618 * t).fract())
    });
    x /= Complex::new(x.norm(), 0.0);
    let mut last: Option<Complex<f64>> = None;
    for _ in 0..MAX_SOLVES {
        let y = lu.solve(&x)?;
        // y ≈ x / (λ − s): the estimate λ = s + xᴴx / xᴴy with ‖x‖ = 1
        let xy = x.dotc(&y);
        let ny = y.norm();
        if !(ny.is_finite() && ny > 0.0) || xy.norm() == 0.0 {
            return None;
        }
        let lambda = shift + Complex::new(1.0, 0.0) / xy;
        x = y / Complex::new(ny, 0.0);
        // settled when two estimates agree to STEP of |λ| (the error shrinks by a constant factor per
        // solve, so the step bounds it) and the eigen-residual is round-off against ‖A‖
        if let Some(prev) = last {
            if (lambda - prev).norm() <= STEP * lambda.norm().max(f64::MIN_POSITIVE) {
                let r = &ac * &x - &x * lambda;
                if r.norm() <= RESIDUAL * norm_a.max(lambda.norm()) {
                    return Some(lambda);
                }
            }
        }
        last = Some(lambda);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eigenvalues;

    /// A non-normal real matrix with known complex and real roots: S diag-blocks S⁻¹.
    fn test_matrix() -> (DMatrix<f64>, Vec<Complex<f64>>) {
        // blocks [σ ω; −ω σ] give σ ± iω; the 1x1 blocks are real roots
        let blocks = [(-0.3, 4.0), (0.05, 9.0), (-1.0, 9.4)];
        let reals = [-2.0, 0.0, 5.0];
        let n = 2 * blocks.len() + reals.len();
        let mut d = DMatrix::zeros(n, n);
        let mut roots = Vec::new();
        for (b, &(s, w)) in blocks.iter().enumerate() {
            let i = 2 * b;
            d[(i, i)] = s;
            d[(i + 1, i + 1)] = s;
            d[(i, i + 1)] = w;
            d[(i + 1, i)] = -w;
            roots.push(Complex::new(s, w));
            roots.push(Complex::new(s, -w));
        }
        for (r, &v) in reals.iter().enumerate() {
            let i = 2 * blocks.len() + r;
            d[(i, i)] = v;
            roots.push(Complex::new(v, 0.0));
        }
        let s = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                2.0
            } else {
                0.3 * ((i * 7 + j * 3) % 5) as f64 - 0.5
            }
        });
        let si = s.clone().try_inverse().unwrap();
        (&s * d * si, roots)
    }

    #[test]
    fn finds_the_root_nearest_the_shift_as_the_full_decomposition_does() {
        let (a, roots) = test_matrix();
        let all = eigenvalues(&a, "test").unwrap();
        for shift in [
            Complex::new(0.0, 4.2),
            Complex::new(0.1, 8.9),
            Complex::new(-0.9, 9.5),
            Complex::new(-1.7, 0.1),
            Complex::new(4.0, 0.0),
            Complex::new(0.2, -3.5),
        ] {
            let want = all
                .iter()
                .copied()
                .min_by(|x, y| (x - shift).norm().total_cmp(&(y - shift).norm()))
                .unwrap();
            let exact = roots
                .iter()
                .copied()
                .min_by(|x, y| (x - shift).norm().total_cmp(&(y - shift).norm()))
                .unwrap();
            let got = nearest_eigenvalue(&a, shift).expect("settles");
            assert!((got - exact).norm() < 1e-10, "{shift}: {got} against {exact}");
            assert!((got - want).norm() < 1e-10, "{shift}: {got} against Schur's {want}");
        }
    }

    #[test]
    fn a_shift_halfway_between_two_roots_or_a_nan_gives_none_not_a_guess() {
        let (a, _) = test_matrix();
        // −1 is exactly halfway between the real roots −2 and 0 (every other root is further): inverse
        // iteration keeps a mixture of both and never settles
        let halfway = Complex::new(-1.0, 0.0);
        assert!(nearest_eigenvalue(&a, halfway).is_none());
        assert!(nearest_eigenvalue(&a, Complex::new(f64::NAN, 1.0)).is_none());
        let mut bad = a.clone();
        bad[(1, 1)] = f64::INFINITY;
        assert!(nearest_eigenvalue(&bad, Complex::new(0.0, 4.0)).is_none());
    }
}

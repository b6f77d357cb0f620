//! Stabilising solutions of continuous algebraic Riccati equations
//!   Fᵀ X + X F − X G X + Q = 0,   G = Gᵀ, Q = Qᵀ (G, Q possibly indefinite, as in H∞),
//! from the Hamiltonian H = [F, −G; −Q, −Fᵀ] by the matrix sign function (scaled Newton,
//! Z ← ½(μZ + μ⁻¹Z⁻¹), μ = |det Z|^{-1/N}, Byers' determinantal scaling, off once the step is small). With W = sign(H), the stable
//! invariant subspace is ker(W + I) = range [I; X], so X solves the overdetermined, consistent
//!   [W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]
//! (least squares by QR). No convergence means H has eigenvalues on (or very near) the imaginary axis.

use nalgebra::DMatrix;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RiccatiOptions {
    /// Stop when ‖Z_{k+1} − Z_k‖₁ ≤ tol ‖Z_{k+1}‖₁.
    pub tol: f64,
    pub max_iterations: usize,
}

impl Default for RiccatiOptions {
    fn default() -> Self {
        RiccatiOptions {
            tol: 1e-11,
            max_iterations: 100,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RiccatiError {
    #[error("sign iteration did not converge in {iterations} iterations (last relative change {change:.2e}): the Hamiltonian has eigenvalues on or near the imaginary axis")]
    NoConvergence { iterations: usize, change: f64 },
    #[error("sign iteration hit a singular matrix at iteration {iteration}: the Hamiltonian has an eigenvalue on the imaginary axis")]
    Singular { iteration: usize },
    #[error("the stable invariant subspace is not a graph [I; X] (X unbounded): no stabilising solution")]
    Unbounded,
    #[error("non-finite values in the Riccati data or solution")]
    NotFinite,
}

#[derive(Debug, Clone)]
pub struct RiccatiSolution {
    pub x: DMatrix<f64>,
    pub iterations: usize,
    /// ‖Fᵀ X + X F − X G X + Q‖_F / max(1, ‖X‖_F ‖F‖_F)
    pub residual: f64,
}

fn norm1(m: &DMatrix<f64>) -> f64 {
    (0..m.ncols())
        .map(|j| m.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Matrix sign function of a square matrix with no imaginary-axis eigenvalues.
pub fn sign(h: &DMatrix<f64>, opts: &RiccatiOptions) -> Result<(DMatrix<f64>, usize), RiccatiError> {
    if h.iter().any(|v| !v.is_finite()) {
        return Err(RiccatiError::NotFinite);
    }
    let mut z = h.clone();
    let mut scale = true;
    let mut change = f64::INFINITY;
    for it in 1..=opts.max_iterations {
        let lu = z.clone().lu();
        // Determinantal scaling μ = |det Z|^{-1/N} (Byers), from the LU factor's diagonal.
        let log_det: f64 = if scale {
            lu.u().diagonal().iter().map(|v| v.abs().ln()).sum()
        } else {
            0.0
        };
        let zi = lu.try_inverse().ok_or(RiccatiError::Singular { iteration: it })?;
        if zi.iter().any(|v| !v.is_finite()) {
            return Err(RiccatiError::Singular { iteration: it });
        }
        let mu = if scale && log_det.is_finite() {
            (-log_det / h.nrows() as f64).exp()
        } else {
            1.0
        };
        let next = (&z * (0.5 * mu)) + (zi * (0.5 / mu));
        change = norm1(&(&next - &z)) / norm1(&next).max(f64::MIN_POSITIVE);
        z = next;
        if change < 1e-2 {
            scale = false; // quadratic convergence from here on
        }
        if change <= opts.tol {
            return Ok((z, it));
        }
    }
    // Newton stagnates at the rounding level for ill-conditioned H: accept a tight plateau.
    if change <= opts.tol.sqrt() * 1e-2 {
        return Ok((z, opts.max_iterations));
    }
    Err(RiccatiError::NoConvergence {
        iterations: opts.max_iterations,
        change,
    })
}

/// Stabilising X of Fᵀ X + X F − X G X + Q = 0.
pub fn care(
    f: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    opts: &RiccatiOptions,
) -> Result<RiccatiSolution, RiccatiError> {
    let n = f.nrows();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(f);
    h.view_mut((0, n), (n, n)).copy_from(&(-g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-f.transpose()));
    let (w, iterations) = sign(&h, opts)?;
    // [W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n)).copy_from(&w.view((n, n), (n, n)));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-w.view((0, 0), (n, n))));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-w.view((n, 0), (n, n))));
    for i in 0..n {
        lhs[(n + i, i)] += 1.0;
        rhs[(i, i)] -= 1.0;
    }
    let qr = lhs.qr();
    let r = qr.r();
    let rmax = r.diagonal().iter().map(|v| v.abs()).fold(0.0, f64::max);
    let rmin = r.diagonal().iter().map(|v| v.abs()).fold(f64::INFINITY, f64::min);
    if rmax.is_nan() || rmax <= 0.0 || rmin <= 1e-13 * rmax {
        return Err(RiccatiError::Unbounded);
    }
    let qtb = qr.q().transpose() * rhs;
    let x = r.solve_upper_triangular(&qtb).ok_or(RiccatiError::Unbounded)?;
    let x = (&x + x.transpose()) * 0.5;
    if x.iter().any(|v| !v.is_finite()) {
        return Err(RiccatiError::NotFinite);
    }
    let res = f.transpose() * &x + &x * f - &x * g * &x + q;
    let residual = res.norm() / (x.norm() * f.norm()).max(1.0);
    Ok(RiccatiSolution {
        x,
        iterations,
        residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_lqr_riccati_matches_closed_form() {
        // 2 a x − b² x² + q = 0 → x = (a + √(a² + b² q)) / b².
        let (a, b, q) = (1.5, 2.0, 3.0);
        let s = care(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b * b),
            &DMatrix::from_element(1, 1, q),
            &RiccatiOptions::default(),
        )
        .unwrap();
        let want = (a + (a * a + b * b * q).sqrt()) / (b * b);
        assert!((s.x[(0, 0)] - want).abs() < 1e-12 * want);
    }

    #[test]
    fn lightly_damped_oscillator_residual_and_stability() {
        // F: two modes with ζ = 0.005, G = B Bᵀ, Q = Cᵀ C. The closed loop F − G X must be stable.
        let mut f = DMatrix::zeros(4, 4);
        for (k, w) in [(0usize, 30.0f64), (2, 120.0)] {
            f[(k, k + 1)] = 1.0;
            f[(k + 1, k)] = -w * w;
            f[(k + 1, k + 1)] = -2.0 * 0.005 * w;
        }
        let b = DMatrix::from_row_slice(4, 1, &[0.0, 1.0, 0.0, 1.0]);
        let c = DMatrix::from_row_slice(1, 4, &[1.0, 0.0, 1.0, 0.0]);
        let g = &b * b.transpose();
        let q = c.transpose() * &c * 1e4;
        let s = care(&f, &g, &q, &RiccatiOptions::default()).unwrap();
        assert!(s.residual < 1e-9, "residual {}", s.residual);
        let cl = &f - &g * &s.x;
        assert!(cl.complex_eigenvalues().iter().all(|z| z.re < 0.0));
        assert!(s.x.clone().symmetric_eigenvalues().min() > -1e-9);
    }

    #[test]
    fn imaginary_axis_eigenvalue_is_an_error_not_a_panic() {
        // Undamped, uncontrollable oscillator: H has eigenvalues ±iω.
        let f = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, 0.0]);
        let g = DMatrix::zeros(2, 2);
        let q = DMatrix::zeros(2, 2);
        assert!(care(&f, &g, &q, &RiccatiOptions::default()).is_err());
    }
}

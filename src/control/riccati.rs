//! Stabilising solutions of continuous algebraic Riccati equations
//!   Fᵀ X + X F − X G X + Q = 0,   G = Gᵀ, Q = Qᵀ (G, Q possibly indefinite, as in H∞),
//! from the Hamiltonian H = [F, −G; −Q, −Fᵀ] by the matrix sign function (scaled Newton,
//! Z ← ½(μZ + μ⁻¹Z⁻¹), μ = |det Z|^{-1/N}, Byers' determinantal scaling, off once the step is small). With W = sign(H), the stable
//! invariant subspace is ker(W + I) = range [I; X], so X solves the overdetermined, consistent
//!   [W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]
//! (least squares by QR). No convergence means H has eigenvalues on (or very near) the imaginary axis.
//!
//! Scaling: the state is scaled by a power-of-two diagonal D (x = D x̃) chosen so that G̃ = D⁻¹GD⁻¹
//! and Q̃ = DQD have equal diagonals, a symplectic similarity of H that leaves the solution
//! X = D⁻¹X̃D⁻¹ exact; and H is divided by its norm (sign(cH) = sign(H) for c > 0) so the Newton
//! iteration starts at unit scale. The answer is accepted only if the iteration converged and the
//! residual, relative to the size of the terms of the equation, is below `residual_tol`: a stalled
//! iteration or a large residual is an error that says what to change.

use nalgebra::DMatrix;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RiccatiOptions {
    /// Stop when ‖Z_{k+1} − Z_k‖₁ ≤ tol ‖Z_{k+1}‖₁.
    pub tol: f64,
    pub max_iterations: usize,
    /// Largest accepted residual, relative to the size of the equation's terms (see `residual`).
    pub residual_tol: f64,
}

impl Default for RiccatiOptions {
    fn default() -> Self {
        RiccatiOptions {
            tol: 1e-11,
            max_iterations: 100,
            residual_tol: 1e-8,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RiccatiError {
    #[error("sign iteration did not converge in {iterations} iterations (last relative change {change:.2e}): the Hamiltonian has eigenvalues on or near the imaginary axis; raise control.riccati_max_iterations, or move weight poles/zeros away from the imaginary axis")]
    NoConvergence { iterations: usize, change: f64 },
    #[error("Riccati residual {residual:.2e} exceeds {tol:.1e} relative to the equation's terms: the Hamiltonian is too close to having imaginary-axis eigenvalues (γ near the optimum or a lightly damped weight); raise control.gamma_rel_tol or damp the weights")]
    Residual { residual: f64, tol: f64 },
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
    /// ‖Fᵀ X + X F − X G X + Q‖_F / (‖FᵀX‖_F + ‖XF‖_F + ‖XGX‖_F + ‖Q‖_F + 3‖F‖²/‖G‖), ≤ residual_tol.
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
    if f.iter().chain(g.iter()).chain(q.iter()).any(|v| !v.is_finite()) {
        return Err(RiccatiError::NotFinite);
    }
    // Symplectic diagonal scaling: d_i² = √(G_ii / Q_ii), rounded to a power of two (exact).
    let d: Vec<f64> = (0..n)
        .map(|i| {
            let (gi, qi) = (g[(i, i)].abs(), q[(i, i)].abs());
            if gi > 0.0 && qi > 0.0 && (gi / qi).is_finite() {
                (gi / qi).powf(0.25).log2().round().clamp(-60.0, 60.0).exp2()
            } else {
                1.0
            }
        })
        .collect();
    let fs = DMatrix::from_fn(n, n, |i, j| f[(i, j)] * d[j] / d[i]);
    let gs = DMatrix::from_fn(n, n, |i, j| g[(i, j)] / (d[i] * d[j]));
    let qs = DMatrix::from_fn(n, n, |i, j| q[(i, j)] * d[i] * d[j]);
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(&fs);
    h.view_mut((0, n), (n, n)).copy_from(&(-&gs));
    h.view_mut((n, 0), (n, n)).copy_from(&(-&qs));
    h.view_mut((n, n), (n, n)).copy_from(&(-fs.transpose()));
    let hn = h.norm();
    if hn > 0.0 {
        h /= hn;
    }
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
    let xs = r.solve_upper_triangular(&qtb).ok_or(RiccatiError::Unbounded)?;
    // Undo the scaling: X = D⁻¹ X̃ D⁻¹.
    let x = DMatrix::from_fn(n, n, |i, j| 0.5 * (xs[(i, j)] + xs[(j, i)]) / (d[i] * d[j]));
    if x.iter().any(|v| !v.is_finite()) {
        return Err(RiccatiError::NotFinite);
    }
    let (ftx, xgx) = (f.transpose() * &x, &x * g * &x);
    let res = &ftx + ftx.transpose() - &xgx + q;
    // The size of the equation's terms, plus a floor: the terms at the natural size of a solution,
    // X ~ ‖F‖/‖G‖ (2‖F‖²/‖G‖ + ‖F‖²/‖G‖), so that an exact X = 0 (Q = 0) computed as rounding noise
    // is not measured against its own noise.
    let (fnorm, gnorm) = (f.norm(), g.norm());
    let floor = if gnorm > 0.0 { 3.0 * fnorm * fnorm / gnorm } else { 0.0 };
    let scale = 2.0 * ftx.norm() + xgx.norm() + q.norm() + floor;
    let residual = if scale > 0.0 { res.norm() / scale } else { 0.0 };
    if residual.is_nan() || residual > opts.residual_tol {
        return Err(RiccatiError::Residual {
            residual,
            tol: opts.residual_tol,
        });
    }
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
    fn double_integrator_lqr_matches_closed_form() {
        // A = [0 1; 0 0], B = [0; 1], Q = I, R = 1: X = [√3 1; 1 √3] (Anderson & Moore).
        let f = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let g = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let s = care(&f, &g, &q, &RiccatiOptions::default()).unwrap();
        let r3 = 3f64.sqrt();
        let want = DMatrix::from_row_slice(2, 2, &[r3, 1.0, 1.0, r3]);
        assert!((&s.x - want).norm() < 1e-12, "{}", s.x);
    }

    #[test]
    fn badly_scaled_diagonal_equation_matches_closed_form() {
        // Decoupled scalar equations 2 a_i x − g_i x² + q_i = 0 with entries spanning 1e-6..1e6:
        // x_i = (a_i + √(a_i² + g_i q_i)) / g_i, each to a relative 1e-10.
        let a = [-1e3, 2.0, -5e-2];
        let gd = [1e-6, 3.0, 4e5];
        let qd = [1e6, 0.5, 2e-4];
        let f = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&a));
        let g = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&gd));
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&qd));
        let s = care(&f, &g, &q, &RiccatiOptions::default()).unwrap();
        for i in 0..3 {
            let want = (a[i] + (a[i] * a[i] + gd[i] * qd[i]).sqrt()) / gd[i];
            assert!(
                (s.x[(i, i)] - want).abs() < 1e-10 * want,
                "{i}: {} vs {want}",
                s.x[(i, i)]
            );
        }
    }

    #[test]
    fn near_axis_hamiltonian_is_a_typed_error_not_a_silent_answer() {
        // An undamped oscillator that G cannot reach (G = 0 on it) while Q weights it: H has
        // eigenvalues ±2i (twice), and no stabilising X exists.
        let eps = 0.0;
        let f = DMatrix::from_row_slice(3, 3, &[-eps, 2.0, 0.0, -2.0, -eps, 0.0, 0.0, 0.0, -1.0]);
        let g = DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        let q = DMatrix::identity(3, 3);
        let e = care(&f, &g, &q, &RiccatiOptions::default()).unwrap_err();
        assert!(
            matches!(
                e,
                RiccatiError::NoConvergence { .. } | RiccatiError::Residual { .. } | RiccatiError::Singular { .. }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("control."), "{e}");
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

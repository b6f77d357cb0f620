//! Block Lanczos with full reorthogonalisation for the largest eigenvalues μ of the shift-invert
//! operator A = (K − σM)⁻¹ M in the M inner product ⟨x, y⟩ = xᵀ M y.
//!
//! With V_1 an M-orthonormal start block (A applied to a seeded random block, so it lies in the
//! range of A and massless directions drop out), each step forms W = A V_j, removes its
//! components along every earlier block twice (classical Gram-Schmidt, BLAS-3), and
//! M-orthonormalises the rest, W = V_{j+1} B_j. Then A V_k = V_k T_k + V_{k+1} B_k E_kᵀ with the
//! block-tridiagonal T_k = [A_1 B_1ᵀ; B_1 A_2 B_2ᵀ; ...], A_j = V_jᵀ M A V_j. A Ritz pair
//! (θ, V_k s) of T_k s = θ s has residual ‖A x − θ x‖_M = ‖B_k s_k‖ (s_k the last block of s);
//! it is converged when that is below `tolerance` · θ. ω² = σ + 1/θ.
//!
//! The block size p sets the largest eigenvalue multiplicity that is found reliably (six
//! rigid-body modes need p ≥ 6). The orthonormalisation is SVQB (eigen-decomposition of the
//! block's M-Gram matrix); directions that vanish (an invariant subspace) are replaced by new
//! random directions, so the iteration keeps going until the wanted pairs converge or the
//! iteration limit is reached (an `Err`, never a silent wrong answer).

use crate::linalg::symmetric_eigen;
use nalgebra::DMatrix;

use super::factor::SparseCholesky;
use super::{EigenPairs, EigenSettings};
use crate::structure::fe::error::FeError;
use crate::structure::fe::sparse::CscMatrix;

/// Deterministic xorshift64* generator for start vectors.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (v >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

struct Operator<'a> {
    m: &'a CscMatrix,
    chol: &'a SparseCholesky,
}

impl Operator<'_> {
    /// Y = M X.
    fn mass(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let mut y = DMatrix::zeros(x.nrows(), x.ncols());
        self.m.mul_block(x.as_slice(), y.as_mut_slice(), x.ncols());
        y
    }

    /// Y = (K − σM)⁻¹ Z.
    fn solve(&self, mut z: DMatrix<f64>) -> DMatrix<f64> {
        let c = z.ncols();
        self.chol.solve_in_place(z.as_mut_slice(), c);
        z
    }
}

/// Basis of the Krylov space so far: V (n × cols) and MV = M V.
struct Basis {
    v: DMatrix<f64>,
    mv: DMatrix<f64>,
    cols: usize,
}

impl Basis {
    /// W ← W − V (MVᵀ W), twice; returns the coefficients of the last `p` columns (both passes).
    fn orthogonalise(&self, w: &mut DMatrix<f64>, p: usize) -> DMatrix<f64> {
        let mut last = DMatrix::zeros(p, w.ncols());
        if self.cols == 0 {
            return last;
        }
        let v = self.v.columns(0, self.cols);
        let mv = self.mv.columns(0, self.cols);
        for _ in 0..2 {
            let h = mv.tr_mul(w);
            w.gemm(-1.0, &v, &h, 1.0);
            last += h.rows(self.cols - p.min(self.cols), p.min(self.cols));
        }
        last
    }

    fn push(&mut self, q: &DMatrix<f64>, mq: &DMatrix<f64>) {
        let c = q.ncols();
        self.v.columns_mut(self.cols, c).copy_from(q);
        self.mv.columns_mut(self.cols, c).copy_from(mq);
        self.cols += c;
    }
}

/// M-orthonormalise W (already orthogonal to `basis`) by SVQB; returns (Q, MQ). Vanishing
/// directions are replaced by A·random, orthogonalised against the basis and Q.
fn svqb(
    op: &Operator,
    basis: &Basis,
    mut w: DMatrix<f64>,
    scale: f64,
    rng: &mut Rng,
) -> Result<(DMatrix<f64>, DMatrix<f64>), FeError> {
    let (n, p) = (w.nrows(), w.ncols());
    for _attempt in 0..4 {
        let mw = op.mass(&w);
        let g = w.tr_mul(&mw);
        let g = (&g + g.transpose()) * 0.5;
        let eig = symmetric_eigen(g, "Lanczos block Gram matrix Wᵀ M W").map_err(numerical)?;
        let own = eig.eigenvalues.max().max(0.0).sqrt();
        let floor = 1e-10 * scale.max(own);
        let bad: Vec<usize> = (0..p)
            .filter(|&i| !(eig.eigenvalues[i].max(0.0).sqrt() > floor))
            .collect();
        if bad.is_empty() {
            let mut d = eig.eigenvectors.clone();
            for i in 0..p {
                let s = 1.0 / eig.eigenvalues[i].sqrt();
                d.column_mut(i).scale_mut(s);
            }
            return Ok((&w * &d, &mw * &d));
        }
        // Replace the vanishing directions: keep the good ones, add fresh A·random columns.
        let mut fresh = DMatrix::from_fn(n, p, |_, _| rng.next());
        fresh = op.solve(op.mass(&fresh));
        let good: Vec<usize> = (0..p).filter(|i| !bad.contains(i)).collect();
        let mut next = DMatrix::zeros(n, p);
        for (c, &i) in good.iter().enumerate() {
            let col = &w * eig.eigenvectors.column(i);
            next.set_column(c, &col);
        }
        for (c, &_i) in bad.iter().enumerate() {
            next.set_column(good.len() + c, &fresh.column(c));
        }
        basis.orthogonalise(&mut next, p);
        w = next;
    }
    Err(FeError::Numerical {
        what: "block Lanczos".into(),
        message: "could not find new directions (the Krylov space is exhausted)".into(),
    })
}

/// Lowest `n_modes` eigenpairs of K φ = ω² M φ.
pub fn solve(k: &CscMatrix, m: &CscMatrix, n_modes: usize, settings: &EigenSettings) -> Result<EigenPairs, FeError> {
    let n = k.n;
    let p = settings.block_size.max(1).min(n);
    if n_modes == 0 || n_modes > n {
        return Err(FeError::Invalid {
            field: "n_modes".into(),
            value: n_modes.to_string(),
            reason: format!("must be in 1..={n} (the free DOFs)"),
        });
    }
    let shifted = if settings.shift == 0.0 {
        k.clone()
    } else {
        k.combine(1.0, m, -settings.shift)
    };
    let chol = SparseCholesky::new(&shifted)?;
    let op = Operator { m, chol: &chol };
    let max_cols = (p * (settings.max_iterations + 1)).min(n);
    let mut basis = Basis {
        v: DMatrix::zeros(n, max_cols),
        mv: DMatrix::zeros(n, max_cols),
        cols: 0,
    };
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let start = DMatrix::from_fn(n, p, |_, _| rng.next());
    let start = op.solve(op.mass(&start));
    let (q, mq) = svqb(&op, &basis, start, 0.0, &mut rng)?;
    basis.push(&q, &mq);
    // Blocks of T.
    let mut diag: Vec<DMatrix<f64>> = Vec::new();
    let mut off: Vec<DMatrix<f64>> = Vec::new();
    let mut scale = 0.0_f64;
    let mut converged = 0;
    for step in 1..=settings.max_iterations {
        let j0 = basis.cols - p;
        let mvj = basis.mv.columns(j0, p).clone_owned();
        let mut w = op.solve(mvj);
        let a = basis.orthogonalise(&mut w, p);
        let a = (&a + a.transpose()) * 0.5;
        scale = scale.max(a.diagonal().amax());
        diag.push(a);
        let dim = basis.cols;
        let last = step == settings.max_iterations || dim + p > max_cols;
        let (q, mq) = if dim + p > max_cols {
            (DMatrix::zeros(n, p), DMatrix::zeros(n, p))
        } else {
            svqb(&op, &basis, w.clone(), scale, &mut rng)?
        };
        let b = mq.tr_mul(&w);
        // Convergence check on T_k.
        let check = dim >= n_modes + p && (dim <= 150 || step % 3 == 0 || last);
        if check {
            let t = assemble_t(&diag, &off, p);
            let eig = symmetric_eigen(t, "Lanczos projected matrix T").map_err(numerical)?;
            let mut order: Vec<usize> = (0..dim).collect();
            order.sort_by(|&x, &y| eig.eigenvalues[y].total_cmp(&eig.eigenvalues[x]));
            converged = 0;
            for &i in order.iter().take(n_modes) {
                let theta = eig.eigenvalues[i];
                let s_last = eig.eigenvectors.view((dim - p, i), (p, 1));
                let res = (&b * s_last).norm();
                if theta > 0.0 && res <= settings.tolerance * theta {
                    converged += 1;
                } else {
                    break;
                }
            }
            if converged == n_modes {
                let mut omega2 = Vec::with_capacity(n_modes);
                let mut vectors = DMatrix::zeros(n, n_modes);
                let v = basis.v.columns(0, dim);
                for (r, &i) in order.iter().take(n_modes).enumerate() {
                    let x = v * eig.eigenvectors.column(i);
                    let mut mx = nalgebra::DVector::zeros(n);
                    m.mul_vec(x.as_slice(), mx.as_mut_slice());
                    let mass = x.dot(&mx);
                    vectors.set_column(r, &(x / mass.sqrt()));
                    omega2.push(settings.shift + 1.0 / eig.eigenvalues[i]);
                }
                return Ok(EigenPairs {
                    omega2,
                    vectors,
                    method: format!(
                        "block Lanczos (block {p}, Krylov dimension {dim}) on (K - sigma M)^-1 M, faer sparse Cholesky ({n} DOFs)"
                    ),
                    iterations: step,
                });
            }
        }
        if last {
            break;
        }
        off.push(b);
        basis.push(&q, &mq);
    }
    Err(FeError::NoConvergence {
        converged,
        wanted: n_modes,
        iterations: settings.max_iterations,
        what: "block Lanczos steps",
        tolerance: settings.tolerance,
    })
}

/// T = [A_1 B_1ᵀ; B_1 A_2 B_2ᵀ; ...] from its blocks.
fn numerical(e: crate::linalg::EigenError) -> FeError {
    FeError::Numerical {
        what: "Lanczos eigen solver".into(),
        message: e.to_string(),
    }
}

fn assemble_t(diag: &[DMatrix<f64>], off: &[DMatrix<f64>], p: usize) -> DMatrix<f64> {
    let k = diag.len();
    let mut t = DMatrix::zeros(k * p, k * p);
    for (i, a) in diag.iter().enumerate() {
        t.view_mut((i * p, i * p), (p, p)).copy_from(a);
    }
    for (i, b) in off.iter().enumerate().take(k.saturating_sub(1)) {
        t.view_mut(((i + 1) * p, i * p), (p, p)).copy_from(b);
        t.view_mut((i * p, (i + 1) * p), (p, p)).copy_from(&b.transpose());
    }
    t
}

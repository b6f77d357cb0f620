//! Sparse Cholesky factor of a symmetric positive-definite CSC matrix (faer, AMD ordering,
//! supernodal or simplicial as faer decides), applied to blocks of right-hand sides.
//!
//! Why faer: it orders with AMD before factorising (supernodal for large fronts), while
//! nalgebra-sparse's CscCholesky factorises in the given (natural) order. On the 40 x 40 plate
//! benchmark (4920 DOFs) factorisation plus 20-mode Lanczos take 0.09 s here against 0.32 s for
//! scipy's eigsh (benches/modes_vs_scipy.py); a side-by-side run of nalgebra-sparse is still to do.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{MatMut, Side};

use super::super::error::FeError;
use super::super::sparse::CscMatrix;

pub struct SparseCholesky {
    llt: Llt<usize, f64>,
    n: usize,
}

impl SparseCholesky {
    /// Factor `a` (both triangles stored; the lower one is read). Fails with `Singular` when
    /// a pivot is not positive.
    pub fn new(a: &CscMatrix) -> Result<Self, FeError> {
        let sym = SymbolicSparseColMatRef::new_checked(a.n, a.n, &a.col_ptr, None, &a.row_idx);
        let mat = SparseColMatRef::new(sym, &a.values);
        let symbolic = SymbolicLlt::try_new(sym, Side::Lower).map_err(|e| FeError::Numerical {
            what: "sparse Cholesky (symbolic)".into(),
            message: format!("{e:?}"),
        })?;
        let llt = Llt::try_new_with_symbolic(symbolic, mat, Side::Lower).map_err(|_| FeError::Singular {
            reason: "the Cholesky factor of K - shift*M has a non-positive pivot".into(),
        })?;
        Ok(SparseCholesky { llt, n: a.n })
    }

    /// X ← A⁻¹ X for a column-major block of `ncols` columns.
    pub fn solve_in_place(&self, x: &mut [f64], ncols: usize) {
        let xm = MatMut::from_column_major_slice_mut(x, self.n, ncols);
        self.llt.solve_in_place(xm);
    }
}

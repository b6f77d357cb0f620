//! Symmetric sparse matrices in compressed sparse column form (both triangles stored), the
//! shape the factorisation, the matrix-vector products and the Matrix Market export share.

/// CSC matrix; `row_idx` sorted within each column.
#[derive(Debug, Clone, PartialEq)]
pub struct CscMatrix {
    pub n: usize,
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
    pub values: Vec<f64>,
}

impl CscMatrix {
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// Position of (row, col) in `values`, if that entry is in the pattern.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (a, b) = (self.col_ptr[col], self.col_ptr[col + 1]);
        self.row_idx[a..b].binary_search(&row).ok().map(|p| a + p)
    }

    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n)
            .map(|j| self.position(j, j).map(|p| self.values[p]).unwrap_or(0.0))
            .collect()
    }

    /// y = A x.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for (j, &xj) in x.iter().enumerate().take(self.n) {
            if xj == 0.0 {
                continue;
            }
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[p]] += self.values[p] * xj;
            }
        }
    }

    /// Y = A X for a column-major block of `ncols` columns.
    pub fn mul_block(&self, x: &[f64], y: &mut [f64], ncols: usize) {
        let n = self.n;
        for c in 0..ncols {
            self.mul_vec(&x[c * n..(c + 1) * n], &mut y[c * n..(c + 1) * n]);
        }
    }

    /// The same pattern with values a·self + b·other (patterns must be equal).
    pub fn combine(&self, a: f64, other: &CscMatrix, b: f64) -> CscMatrix {
        debug_assert_eq!(self.row_idx, other.row_idx);
        CscMatrix {
            n: self.n,
            col_ptr: self.col_ptr.clone(),
            row_idx: self.row_idx.clone(),
            values: self
                .values
                .iter()
                .zip(&other.values)
                .map(|(x, y)| a * x + b * y)
                .collect(),
        }
    }

    pub fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        let mut d = nalgebra::DMatrix::zeros(self.n, self.n);
        for j in 0..self.n {
            for p in self.col_ptr[j]..self.col_ptr[j + 1] {
                d[(self.row_idx[p], j)] += self.values[p];
            }
        }
        d
    }

    /// Build from (row, col, value) triplets, summing duplicates (test and import helper).
    pub fn from_triplets(n: usize, mut t: Vec<(usize, usize, f64)>) -> CscMatrix {
        t.sort_by_key(|&(r, c, _)| (c, r));
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::with_capacity(t.len());
        let mut values: Vec<f64> = Vec::with_capacity(t.len());
        let mut last: Option<(usize, usize)> = None;
        for (r, c, v) in t {
            if last == Some((r, c)) {
                *values.last_mut().expect("a previous entry") += v;
            } else {
                row_idx.push(r);
                values.push(v);
                col_ptr[c + 1] += 1;
                last = Some((r, c));
            }
        }
        for j in 0..n {
            col_ptr[j + 1] += col_ptr[j];
        }
        CscMatrix {
            n,
            col_ptr,
            row_idx,
            values,
        }
    }
}

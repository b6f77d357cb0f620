//! The ideal force's direct path into the sensors, at one loop sample.
//!
//! An ideal force acts on the structure the instant it is applied, so the acceleration the sensors read
//! at t_k carries the force held over [t_k, t_k+1) (the structure's feed-through D: Ü = C x + D f). The
//! aero forces the computer makes from that acceleration (the added-mass term A2 (b/V)² q̂̈ of eq 21, and
//! the compensated displacement) feed it straight back: an algebraic loop, which the continuous loop
//! solves exactly. Reading the acceleration of the step before instead makes it a one-sample feedback
//! whose gain matrix G D can exceed 1 in size (2 points on a thin plate, the Goland wing at 4 points): the
//! sampled loop then grows at the Nyquist frequency at any speed. So with no delay in the path the sample
//! solves the same loop, f = f₀ + M f, with M (j × j) read by probing the force path with D's columns;
//! with a delay or a latency the force over the coming step is already known and the sensors see it.
//! Real exciters (the controlled loop) have no feed-through (their coils lag), so none of this applies.

/// Buffers of the solve (no allocation per step).
#[derive(Debug, Clone)]
pub(crate) struct Direct {
    j: usize,
    /// ∂[U; U̇; Ü]/∂f: the structure's feed-through (3j × j, column-major).
    d: Vec<f64>,
    /// M of f = f₀ + M f (j × j, row-major); `solve` overwrites it with the elimination of I − M.
    pub m: Vec<f64>,
    /// The force path's output with the force the sensors saw (j).
    pub base: Vec<f64>,
    /// The sensors as read with that force (3j).
    pub y0: Vec<f64>,
}

impl Direct {
    /// From the structure's output feed-through `d` (rows ≥ 3j; the sensors' 3j rows are kept). None when it
    /// feeds nothing through.
    pub fn new(j: usize, d: &nalgebra::DMatrix<f64>) -> Option<Direct> {
        let s = d.rows(0, 3 * j).into_owned();
        if s.iter().all(|x| *x == 0.0) {
            return None;
        }
        Some(Direct {
            j,
            d: s.as_slice().to_vec(),
            m: vec![0.0; j * j],
            base: vec![0.0; j],
            y0: vec![0.0; 3 * j],
        })
    }

    /// Column `i` of D (3j).
    pub fn column(&self, i: usize) -> &[f64] {
        let r = 3 * self.j;
        &self.d[i * r..(i + 1) * r]
    }

    /// Solve (I − M) x = b in place (b becomes x) by Gaussian elimination with partial pivoting; false when
    /// I − M is singular (an added mass that cancels the structure's at the points).
    pub fn solve(&mut self, b: &mut [f64]) -> bool {
        let j = self.j;
        let a = &mut self.m;
        for r in 0..j {
            for c in 0..j {
                a[r * j + c] = if r == c { 1.0 } else { 0.0 } - a[r * j + c];
            }
        }
        for k in 0..j {
            let p = (k..j)
                .max_by(|&x, &y| a[x * j + k].abs().total_cmp(&a[y * j + k].abs()))
                .unwrap_or(k);
            let piv = a[p * j + k];
            if piv.abs() < 1e-12 || !piv.is_finite() {
                return false;
            }
            if p != k {
                for c in 0..j {
                    a.swap(k * j + c, p * j + c);
                }
                b.swap(k, p);
            }
            for r in k + 1..j {
                let f = a[r * j + k] / piv;
                for c in k..j {
                    a[r * j + c] -= f * a[k * j + c];
                }
                b[r] -= f * b[k];
            }
        }
        for k in (0..j).rev() {
            let s: f64 = (k + 1..j).map(|c| a[k * j + c] * b[c]).sum();
            b[k] = (b[k] - s) / a[k * j + k];
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_as_nalgebra_lu() {
        let m = nalgebra::DMatrix::from_row_slice(3, 3, &[0.2, -0.7, 0.1, 0.4, -0.65, 0.3, 0.0, 0.5, 0.9]);
        let b = nalgebra::DVector::from_row_slice(&[1.0, -2.0, 0.5]);
        let want = (nalgebra::DMatrix::identity(3, 3) - &m).lu().solve(&b).unwrap();
        let mut d = Direct::new(1, &nalgebra::DMatrix::from_element(3, 1, 1.0)).unwrap();
        d.j = 3;
        d.m = m.transpose().as_slice().to_vec();
        let mut x = b.as_slice().to_vec();
        assert!(d.solve(&mut x));
        for (a, w) in x.iter().zip(want.iter()) {
            assert!((a - w).abs() < 1e-13, "{a} against {w}");
        }
    }
}

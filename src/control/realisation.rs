//! Fast stepping of a discrete controller: one fused product with the row-major [A B; C D]
//! on z = [x; e] per step, no allocation, so a 60-state, 4-channel controller steps in about a
//! microsecond. The output u_k = C x_k + D e_k and the next state use the same z.

use super::discretise::DiscreteController;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerRuntime {
    n: usize,
    m: usize,
    p: usize,
    /// (n + p) × (n + m), row-major.
    abcd: Vec<f64>,
    z: Vec<f64>,
    next: Vec<f64>,
}

impl ControllerRuntime {
    pub fn new(k: &DiscreteController) -> Self {
        let (n, m, p) = (k.ss.n_states(), k.ss.n_inputs(), k.ss.n_outputs());
        let mut abcd = vec![0.0; (n + p) * (n + m)];
        let w = n + m;
        for i in 0..n {
            for j in 0..n {
                abcd[i * w + j] = k.ss.a[(i, j)];
            }
            for j in 0..m {
                abcd[i * w + n + j] = k.ss.b[(i, j)];
            }
        }
        for i in 0..p {
            for j in 0..n {
                abcd[(n + i) * w + j] = k.ss.c[(i, j)];
            }
            for j in 0..m {
                abcd[(n + i) * w + n + j] = k.ss.d[(i, j)];
            }
        }
        ControllerRuntime {
            n,
            m,
            p,
            abcd,
            z: vec![0.0; n + m],
            next: vec![0.0; n + p],
        }
    }

    pub fn n_inputs(&self) -> usize {
        self.m
    }
    pub fn n_outputs(&self) -> usize {
        self.p
    }

    pub fn reset(&mut self) {
        self.z.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Restore a state read by `state` (same length).
    pub fn set_state(&mut self, x: &[f64]) {
        let n = self.n;
        self.z[..n].copy_from_slice(x);
    }

    /// The controller state (what an FMU snapshot keeps).
    pub fn state(&self) -> &[f64] {
        &self.z[..self.n]
    }

    /// One step: `e` the force errors in, `u` the voltages out. Lengths are the caller's contract
    /// (checked in debug builds).
    #[inline]
    pub fn step(&mut self, e: &[f64], u: &mut [f64]) {
        debug_assert_eq!(e.len(), self.m);
        debug_assert_eq!(u.len(), self.p);
        let (n, w) = (self.n, self.n + self.m);
        self.z[n..].copy_from_slice(e);
        for (row, out) in self.abcd.chunks_exact(w).zip(self.next.iter_mut()) {
            *out = row.iter().zip(&self.z).map(|(a, b)| a * b).sum();
        }
        self.z[..n].copy_from_slice(&self.next[..n]);
        u.copy_from_slice(&self.next[n..]);
    }

    /// The output u = C x + D e of the current state, without advancing (a communication point
    /// where the input may still change; `advance` commits). Same products as `step`.
    #[inline]
    pub fn output(&mut self, e: &[f64], u: &mut [f64]) {
        let (n, w) = (self.n, self.n + self.m);
        self.z[n..].copy_from_slice(e);
        for (row, out) in self.abcd[n * w..].chunks_exact(w).zip(u.iter_mut()) {
            *out = row.iter().zip(&self.z).map(|(a, b)| a * b).sum();
        }
    }

    /// x ← A x + B e (the state half of `step`).
    #[inline]
    pub fn advance(&mut self, e: &[f64]) {
        let (n, w) = (self.n, self.n + self.m);
        self.z[n..].copy_from_slice(e);
        for (row, out) in self.abcd[..n * w].chunks_exact(w).zip(self.next.iter_mut()) {
            *out = row.iter().zip(&self.z).map(|(a, b)| a * b).sum();
        }
        self.z[..n].copy_from_slice(&self.next[..n]);
    }
}

#[cfg(test)]
mod tests {
    use super::super::discretise::{DiscreteController, Method};
    use super::super::ss::StateSpace;
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn fused_step_equals_the_state_space_recursion() {
        let ss = StateSpace {
            a: DMatrix::from_row_slice(2, 2, &[0.9, 0.1, -0.2, 0.8]),
            b: DMatrix::from_row_slice(2, 1, &[1.0, 0.5]),
            c: DMatrix::from_row_slice(1, 2, &[0.3, -0.7]),
            d: DMatrix::from_row_slice(1, 1, &[0.05]),
        };
        let k = DiscreteController {
            step_s: 1e-3,
            method: Method::Tustin,
            prewarp_hz: None,
            ss: ss.clone(),
        };
        let mut rt = ControllerRuntime::new(&k);
        let mut x = DVector::zeros(2);
        for i in 0..50 {
            let e = (i as f64 * 0.3).sin();
            let want = (&ss.c * &x)[0] + ss.d[(0, 0)] * e;
            x = &ss.a * &x + &ss.b * e;
            let mut u = [0.0];
            rt.step(&[e], &mut u);
            assert!((u[0] - want).abs() < 1e-14);
        }
    }
}

//! Time stepping of the discretised rig. The input is held over a communication step, so a step
//! of n internal steps is one product with the lifted map [A_d^n | Σ A_d^i B_d], cached per n;
//! outputs are formed only when read.

use super::discrete::{lift, DiscreteStateSpace};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

const LIFT_CACHE_SIZE: usize = 8;

/// [A | B] of one map, applied to z = [x; u] in a single matrix-vector product.
#[derive(Debug, Clone)]
struct StepMap {
    n_steps: u64,
    ab: DMatrix<f64>,
}

fn step_map(n_steps: u64, a: &DMatrix<f64>, b: &DMatrix<f64>) -> StepMap {
    let (n, m) = (a.nrows(), b.ncols());
    let mut ab = DMatrix::zeros(n, n + m);
    ab.view_mut((0, 0), (n, n)).copy_from(a);
    ab.view_mut((0, n), (n, m)).copy_from(b);
    StepMap { n_steps, ab }
}

/// How y = C x is formed: rows that pick one state (coil currents, ...) are copies; the rest
/// go through one dense product over all states, which measured faster than several small
/// products over each block's nonzero columns (nalgebra's per-call cost dominates at this size).
#[derive(Debug, Clone)]
struct OutputPlan {
    dense_rows: Vec<usize>,
    c_dense: DMatrix<f64>,
    /// (output row, state index, factor)
    picks: Vec<(usize, usize, f64)>,
}

fn output_plan(c: &DMatrix<f64>) -> OutputPlan {
    let mut dense_rows = Vec::new();
    let mut picks = Vec::new();
    for r in 0..c.nrows() {
        let nz: Vec<usize> = (0..c.ncols()).filter(|&k| c[(r, k)] != 0.0).collect();
        match nz.as_slice() {
            [] => picks.push((r, 0, 0.0)),
            [k] => picks.push((r, *k, c[(r, *k)])),
            _ => dense_rows.push(r),
        }
    }
    let c_dense = DMatrix::from_fn(dense_rows.len(), c.ncols(), |i, k| c[(dense_rows[i], k)]);
    OutputPlan {
        dense_rows,
        c_dense,
        picks,
    }
}

/// The part of a simulator that changes while it runs (what an FMU state snapshot holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimState {
    pub x: Vec<f64>,
    pub u: Vec<f64>,
    pub steps_taken: u64,
}

#[derive(Debug, Clone)]
pub struct Simulator {
    step_s: f64,
    n_states: usize,
    n_inputs: usize,
    one_step: StepMap,
    lifted: Vec<StepMap>,
    plan: OutputPlan,
    y_dense: DVector<f64>,
    /// z = [x; u]: state and held input side by side for the fused product.
    z: DVector<f64>,
    scratch: DVector<f64>,
    y: DVector<f64>,
    y_valid: bool,
    steps_taken: u64,
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
}

impl Simulator {
    pub fn new(ss: DiscreteStateSpace) -> Self {
        let n = ss.ad.nrows();
        let m = ss.bd.ncols();
        Simulator {
            step_s: ss.step_s,
            n_states: n,
            n_inputs: m,
            one_step: step_map(1, &ss.ad, &ss.bd),
            lifted: Vec::new(),
            plan: output_plan(&ss.c),
            y_dense: DVector::zeros(output_plan(&ss.c).dense_rows.len()),
            z: DVector::zeros(n + m),
            scratch: DVector::zeros(n),
            y: DVector::zeros(ss.c.nrows()),
            y_valid: false,
            steps_taken: 0,
            ad: ss.ad,
            bd: ss.bd,
        }
    }

    pub fn step_s(&self) -> f64 {
        self.step_s
    }

    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    pub fn n_outputs(&self) -> usize {
        self.y.len()
    }

    pub fn steps_taken(&self) -> u64 {
        self.steps_taken
    }

    pub fn state(&self) -> &[f64] {
        &self.z.as_slice()[..self.n_states]
    }

    pub fn set_input(&mut self, i: usize, v: f64) {
        self.z[self.n_states + i] = v;
    }

    pub fn input(&self, i: usize) -> f64 {
        self.z[self.n_states + i]
    }

    /// Advance by `n_steps` internal steps with the current input held.
    pub fn advance(&mut self, n_steps: u64) {
        if n_steps == 0 {
            return;
        }
        let map = if n_steps == 1 {
            &self.one_step
        } else {
            let idx = self.lifted_index(n_steps);
            &self.lifted[idx]
        };
        super::matvec::matvec(self.scratch.as_mut_slice(), map.ab.as_slice(), self.z.as_slice());
        self.z.rows_mut(0, self.n_states).copy_from(&self.scratch);
        self.steps_taken += n_steps;
        self.y_valid = false;
    }

    fn lifted_index(&mut self, n_steps: u64) -> usize {
        if let Some(i) = self.lifted.iter().position(|l| l.n_steps == n_steps) {
            return i;
        }
        if self.lifted.len() >= LIFT_CACHE_SIZE {
            self.lifted.remove(0);
        }
        let (a, b) = lift(&self.ad, &self.bd, n_steps);
        self.lifted.push(step_map(n_steps, &a, &b));
        self.lifted.len() - 1
    }

    /// All outputs y = C x at the current time.
    pub fn outputs(&mut self) -> &DVector<f64> {
        if !self.y_valid {
            let p = &self.plan;
            let x = &self.z.as_slice()[..self.n_states];
            super::matvec::matvec(self.y_dense.as_mut_slice(), p.c_dense.as_slice(), x);
            for (i, &r) in p.dense_rows.iter().enumerate() {
                self.y[r] = self.y_dense[i];
            }
            for &(r, k, f) in &p.picks {
                self.y[r] = f * self.z[k];
            }
            self.y_valid = true;
        }
        &self.y
    }

    pub fn snapshot(&self) -> SimState {
        SimState {
            x: self.state().to_vec(),
            u: self.z.as_slice()[self.n_states..].to_vec(),
            steps_taken: self.steps_taken,
        }
    }

    /// Restore a snapshot taken from a simulator of the same sizes.
    pub fn restore(&mut self, s: &SimState) -> Result<(), String> {
        if s.x.len() != self.n_states || s.u.len() != self.n_inputs {
            return Err(format!(
                "state snapshot has {} states and {} inputs, this rig has {} and {}",
                s.x.len(),
                s.u.len(),
                self.n_states,
                self.n_inputs
            ));
        }
        if s.x.iter().chain(&s.u).any(|v| !v.is_finite()) {
            return Err("state snapshot holds non-finite values".into());
        }
        self.z.as_mut_slice()[..self.n_states].copy_from_slice(&s.x);
        self.z.as_mut_slice()[self.n_states..].copy_from_slice(&s.u);
        self.steps_taken = s.steps_taken;
        self.y_valid = false;
        Ok(())
    }

    pub fn reset(&mut self) {
        self.z.fill(0.0);
        self.steps_taken = 0;
        self.y_valid = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planned_outputs_equal_the_dense_product() {
        let c = DMatrix::from_row_slice(
            4,
            5,
            &[
                0., 1., 2., 0., 0., 0., 3., 4., 0., 0., 1., 1., 1., 1., 1., 0., 0., 0., 0., 7.,
            ],
        );
        let a = DMatrix::from_fn(5, 5, |i, j| if i == j { 0.9 } else { 0.01 * (i + 2 * j) as f64 });
        let b = DMatrix::from_fn(5, 2, |i, j| (i + j) as f64 * 0.1);
        let mut sim = Simulator::new(DiscreteStateSpace {
            step_s: 1.0,
            ad: a.clone(),
            bd: b.clone(),
            c: c.clone(),
        });
        assert_eq!(sim.plan.dense_rows, vec![0, 1, 2]);
        assert_eq!(sim.plan.picks, vec![(3, 4, 7.0)]);
        sim.set_input(0, 1.0);
        sim.set_input(1, -0.5);
        let mut x = DVector::zeros(5);
        let u = DVector::from_vec(vec![1.0, -0.5]);
        for n in [1u64, 3, 1, 7] {
            sim.advance(n);
            for _ in 0..n {
                x = &a * &x + &b * &u;
            }
            let y_ref = &c * &x;
            assert!((sim.outputs() - y_ref).abs().max() < 1e-12);
        }
    }
}

//! Time stepping of the discretised rig. The input is held over a communication step, so a step
//! of n internal steps is one product with the lifted map (A_d^n, Σ A_d^i B_d), cached per n;
//! outputs are formed only where they are read.

use super::discrete::{lift, DiscreteStateSpace};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

const LIFT_CACHE_SIZE: usize = 8;

#[derive(Debug, Clone)]
struct Lifted {
    n_steps: u64,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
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
    ss: DiscreteStateSpace,
    x: DVector<f64>,
    u: DVector<f64>,
    scratch: DVector<f64>,
    y: DVector<f64>,
    y_valid: bool,
    steps_taken: u64,
    lifted: Vec<Lifted>,
}

impl Simulator {
    pub fn new(ss: DiscreteStateSpace) -> Self {
        let n = ss.ad.nrows();
        let m = ss.bd.ncols();
        let p = ss.c.nrows();
        Simulator {
            x: DVector::zeros(n),
            u: DVector::zeros(m),
            scratch: DVector::zeros(n),
            y: DVector::zeros(p),
            y_valid: false,
            steps_taken: 0,
            lifted: Vec::new(),
            ss,
        }
    }

    pub fn step_s(&self) -> f64 {
        self.ss.step_s
    }

    pub fn n_inputs(&self) -> usize {
        self.u.len()
    }

    pub fn n_outputs(&self) -> usize {
        self.y.len()
    }

    pub fn steps_taken(&self) -> u64 {
        self.steps_taken
    }

    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    pub fn set_input(&mut self, i: usize, v: f64) {
        self.u[i] = v;
    }

    pub fn input(&self, i: usize) -> f64 {
        self.u[i]
    }

    pub fn inputs(&self) -> &DVector<f64> {
        &self.u
    }

    /// Advance by `n_steps` internal steps with the current input held.
    pub fn advance(&mut self, n_steps: u64) {
        if n_steps == 0 {
            return;
        }
        if n_steps == 1 {
            self.scratch.gemv(1.0, &self.ss.ad, &self.x, 0.0);
            self.scratch.gemv(1.0, &self.ss.bd, &self.u, 1.0);
        } else {
            let idx = self.lifted_index(n_steps);
            let l = &self.lifted[idx];
            self.scratch.gemv(1.0, &l.a, &self.x, 0.0);
            self.scratch.gemv(1.0, &l.b, &self.u, 1.0);
        }
        std::mem::swap(&mut self.x, &mut self.scratch);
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
        let (a, b) = lift(&self.ss.ad, &self.ss.bd, n_steps);
        self.lifted.push(Lifted { n_steps, a, b });
        self.lifted.len() - 1
    }

    /// All outputs y = C x at the current time.
    pub fn outputs(&mut self) -> &DVector<f64> {
        if !self.y_valid {
            self.y.gemv(1.0, &self.ss.c, &self.x, 0.0);
            self.y_valid = true;
        }
        &self.y
    }

    pub fn snapshot(&self) -> SimState {
        SimState {
            x: self.x.as_slice().to_vec(),
            u: self.u.as_slice().to_vec(),
            steps_taken: self.steps_taken,
        }
    }

    /// Restore a snapshot taken from a simulator of the same sizes.
    pub fn restore(&mut self, s: &SimState) -> Result<(), String> {
        if s.x.len() != self.x.len() || s.u.len() != self.u.len() {
            return Err(format!(
                "state snapshot has {} states and {} inputs, this rig has {} and {}",
                s.x.len(),
                s.u.len(),
                self.x.len(),
                self.u.len()
            ));
        }
        self.x.copy_from_slice(&s.x);
        self.u.copy_from_slice(&s.u);
        self.steps_taken = s.steps_taken;
        self.y_valid = false;
        Ok(())
    }

    pub fn reset(&mut self) {
        self.x.fill(0.0);
        self.u.fill(0.0);
        self.steps_taken = 0;
        self.y_valid = false;
    }
}

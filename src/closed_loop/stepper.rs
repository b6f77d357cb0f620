//! The fixed-step LTI pieces of the time-domain loop (structure or rig, force controller), stepped in real
//! modal form when it is well conditioned (O(n) dynamics) and densely otherwise.

use crate::lti::modal::{ModalForm, ModalStepper};
use crate::lti::StateSpace;
use crate::rig::matvec::matvec;
use nalgebra::DMatrix;

/// x_{k+1} = A x_k + B u_k and y_k = C x_k + D u (the caller says which u), in whichever coordinates are
/// fastest; `to_internal` maps a physical state into them.
pub struct LtiStepper {
    n: usize,
    m: usize,
    p: usize,
    dynamics: Dynamics,
    /// [C | D] over [ξ; u], column-major (p × (n + m)); C alone (p × n) without feed-through.
    cd: Vec<f64>,
    /// Physical state → internal (T⁻¹, or I), and back (T, or I).
    to_internal: DMatrix<f64>,
    to_physical: DMatrix<f64>,
    z: Vec<f64>,
    pub modal: bool,
    feeds_through: bool,
}

enum Dynamics {
    Modal(ModalStepper),
    /// [A | B] column-major over [x; u].
    Dense {
        ab: Vec<f64>,
        next: Vec<f64>,
    },
}

impl LtiStepper {
    pub fn new(ss: &StateSpace) -> LtiStepper {
        let (n, m, p) = (ss.n_states(), ss.n_inputs(), ss.n_outputs());
        let (dynamics, c, to_internal, to_physical, modal) = match ModalForm::new(ss) {
            Some(f) => {
                let ti = f.t.clone().try_inverse().unwrap_or_else(|| DMatrix::identity(n, n));
                (
                    Dynamics::Modal(ModalStepper::new(&f)),
                    f.c.clone(),
                    ti,
                    f.t.clone(),
                    true,
                )
            }
            None => {
                let mut ab = DMatrix::zeros(n, n + m);
                ab.view_mut((0, 0), (n, n)).copy_from(&ss.a);
                ab.view_mut((0, n), (n, m)).copy_from(&ss.b);
                (
                    Dynamics::Dense {
                        ab: ab.as_slice().to_vec(),
                        next: vec![0.0; n],
                    },
                    ss.c.clone(),
                    DMatrix::identity(n, n),
                    DMatrix::identity(n, n),
                    false,
                )
            }
        };
        // without feed-through the output needs only C (the rig's voltages reach no output directly)
        let feeds_through = ss.d.iter().any(|v| *v != 0.0);
        let cd = if feeds_through {
            let mut cd = DMatrix::zeros(p, n + m);
            cd.view_mut((0, 0), (p, n)).copy_from(&c);
            cd.view_mut((0, n), (p, m)).copy_from(&ss.d);
            cd
        } else {
            c.clone()
        };
        LtiStepper {
            n,
            m,
            p,
            dynamics,
            cd: cd.as_slice().to_vec(),
            to_internal,
            to_physical,
            z: vec![0.0; n + m],
            modal,
            feeds_through,
        }
    }

    pub fn n_outputs(&self) -> usize {
        self.p
    }

    pub fn n_states(&self) -> usize {
        self.n
    }

    /// Set the physical state (and zero the held input).
    pub fn reset(&mut self, x: &[f64]) {
        let xi = &self.to_internal * nalgebra::DVector::from_column_slice(x);
        self.z[..self.n].copy_from_slice(xi.as_slice());
        self.z[self.n..].iter_mut().for_each(|v| *v = 0.0);
        if let Dynamics::Modal(s) = &mut self.dynamics {
            s.set_state(xi.as_slice());
        }
    }

    /// The state in the stepper's own coordinates (modal or physical), for saving.
    pub fn internal_state(&self) -> Vec<f64> {
        self.z[..self.n].to_vec()
    }

    /// The physical state x (what the state-space model's rows mean), computed on demand.
    pub fn physical_state(&self) -> nalgebra::DVector<f64> {
        &self.to_physical * nalgebra::DVector::from_column_slice(&self.z[..self.n])
    }

    /// The state in the stepper's own coordinates, borrowed (no allocation: the FMUs' finiteness check).
    pub fn state(&self) -> &[f64] {
        &self.z[..self.n]
    }

    /// The physical state x into `out` (n), without allocating.
    pub fn physical_state_into(&self, out: &mut [f64]) {
        let mut o = nalgebra::DVectorViewMut::from_slice(out, self.n);
        let z = nalgebra::DVectorView::from_slice(&self.z[..self.n], self.n);
        o.gemv(1.0, &self.to_physical, &z, 0.0);
    }

    /// Restore a state saved by `internal_state`.
    pub fn set_internal_state(&mut self, xi: &[f64]) {
        self.z[..self.n].copy_from_slice(xi);
        if let Dynamics::Modal(s) = &mut self.dynamics {
            s.set_state(xi);
        }
    }

    /// y = C x + D u with the input `u` (not stored).
    #[inline]
    pub fn output(&mut self, u: &[f64], y: &mut [f64]) {
        if self.feeds_through {
            self.z[self.n..].copy_from_slice(u);
            matvec(y, &self.cd, &self.z);
        } else {
            matvec(y, &self.cd, &self.z[..self.n]);
        }
    }

    /// x ← A x + B u.
    #[inline]
    pub fn advance(&mut self, u: &[f64]) {
        let n = self.n;
        match &mut self.dynamics {
            Dynamics::Modal(s) => {
                s.advance(u);
                self.z[..n].copy_from_slice(s.state());
            }
            Dynamics::Dense { ab, next } => {
                self.z[n..].copy_from_slice(u);
                matvec(next, ab, &self.z);
                self.z[..n].copy_from_slice(next);
            }
        }
    }

    /// Multiply-adds of one output and one advance.
    pub fn macs_per_step(&self) -> usize {
        let dyn_macs = match &self.dynamics {
            Dynamics::Modal(_) => 2 * self.n + self.n * self.m,
            Dynamics::Dense { .. } => self.n * (self.n + self.m),
        };
        dyn_macs + self.p * (self.n + if self.feeds_through { self.m } else { 0 })
    }
}

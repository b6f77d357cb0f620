//! The real-time computer's rate: the loop steps at the case's `control.sample_time_s` (the controller and
//! the aero model run in the same frame), and where the loop as sampled at that rate is unstable already
//! at a speed the continuous loop is stable at, the faster rates a rig could run at are tried, so that a
//! refusal can name the key and a value that was checked to work.

use super::dwt_loop::LoopSetup;
use crate::closed_loop::time_domain::TimeLoop;
use crate::closed_loop::{self, sampled, LoopAero, LoopError, SignalPath};
use crate::dwt_flutter::LoopSpec;

/// How many halvings of the case's step are tried (down to 1/8 of it: 12.5 µs from 0.1 ms).
const HALVINGS: u32 = 3;

impl LoopSetup {
    /// The loop's sample time (s): the case's `control.sample_time_s`, for ideal and controlled actuation.
    pub fn loop_step_s(&self) -> f64 {
        self.control.sample_time_s
    }

    /// The time loop of `spec` at sample time `step_s` (controlled: the controller redesigned and
    /// discretised at that rate).
    fn time_loop_at(
        &self,
        spec: &LoopSpec,
        aero: &LoopAero,
        path: SignalPath,
        controlled: bool,
        step_s: f64,
    ) -> Result<(closed_loop::LinearLoop, TimeLoop), LoopError> {
        if !controlled {
            let lin = closed_loop::ideal(&self.truth, &self.candidates, spec, aero, path)?;
            let tl = TimeLoop::new(&lin, None, step_s)?;
            return Ok((lin, tl));
        }
        let control = crate::control::ControlSpec {
            sample_time_s: step_s,
            ..self.control.clone()
        };
        let (rig, d) = self.design_controller(spec, &control, self.rig_step_s.min(step_s))?;
        let lin = closed_loop::controlled(&self.truth, &self.candidates, spec, aero, path, &rig, &d.controller)?;
        let tl = TimeLoop::new(&lin, Some(&d.discrete), step_s)?;
        Ok((lin, tl))
    }

    /// The slowest of the case's step halved 1-3 times at which the loop as sampled is stable at `v_m_s`;
    /// Err(the fastest step tried) when none is (a delay that is not a whole number of the shorter
    /// samples counts as not stable).
    pub fn stable_loop_step_s(
        &self,
        spec: &LoopSpec,
        aero: &LoopAero,
        path: SignalPath,
        controlled: bool,
        v_m_s: f64,
    ) -> Result<f64, f64> {
        let steps: Vec<f64> = (1..=HALVINGS)
            .map(|n| self.loop_step_s() / f64::from(1u32 << n))
            .collect();
        steps
            .iter()
            .copied()
            .find(|&h| {
                let Ok((lin, mut tl)) = self.time_loop_at(spec, aero, path, controlled, h) else {
                    return false;
                };
                sampled::abscissa(&mut tl, v_m_s)
                    .and_then(|a| lin.grows(&a))
                    .is_ok_and(|grows| !grows)
            })
            .ok_or(steps[steps.len() - 1])
    }
}

//! The loop's flutter speed by the methods that need a dynamic model of the loop: the eigenvalues of the
//! linear loop over velocity (`--method eigen`), and the time-domain detection (`--method time`).

use super::dwt_loop::LoopSetup;
use anyhow::{anyhow, Result};
use dwt::closed_loop::{self, LoopAero, SignalPath};
use dwt::control::ControllerDesign;
use dwt::dwt_flutter::LoopSpec;

/// Velocities the eigenvalue scan visits before bisecting.
const SCAN_POINTS: usize = 80;

pub fn loop_aero(s: &LoopSetup, m: usize) -> Result<LoopAero> {
    s.loop_aero(m).map_err(|e| anyhow!("{e}"))
}

pub fn loop_controller(s: &LoopSetup, spec: &LoopSpec) -> Result<(dwt::rig::RigDesign, ControllerDesign)> {
    s.loop_controller(spec).map_err(|e| anyhow!("{e}"))
}

pub struct EigenAnswer {
    pub onset: Option<closed_loop::LoopOnset>,
    pub aero: LoopAero,
    pub n_states: usize,
    pub controller: Option<ControllerDesign>,
}

/// Eigenvalues of the linear loop over the truth's velocity range.
pub fn eigen(s: &LoopSetup, spec: &LoopSpec, controlled: bool, path: SignalPath) -> Result<EigenAnswer> {
    let aero = loop_aero(s, spec.aero_modes)?;
    let (lin, controller) = if controlled {
        let (rig, design) = loop_controller(s, spec)?;
        let lin = closed_loop::controlled(&s.truth, &s.candidates, spec, &aero, path, &rig, &design.controller)
            .map_err(|e| anyhow!("{e}"))?;
        (lin, Some(design))
    } else {
        (
            closed_loop::ideal(&s.truth, &s.candidates, spec, &aero, path).map_err(|e| anyhow!("{e}"))?,
            None,
        )
    };
    let v = &s.truth.settings.velocities_m_s;
    let (v_lo, v_hi) = (v[0], v[v.len() - 1]);
    let n_states = lin.abscissa(v_lo).map_err(|e| anyhow!("{e}"))?.n_states;
    let onset = lin.onset(v_lo, v_hi, SCAN_POINTS).map_err(|e| anyhow!("{e}"))?;
    Ok(EigenAnswer {
        onset,
        aero,
        n_states,
        controller,
    })
}

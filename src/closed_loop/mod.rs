//! The DWT loop as a dynamic system (docs/physics.md, "loop"): sensors → estimator (eq 27) → minimum-state
//! aerodynamics → force mapping (eq 28) → band limit → delay → force controller → exciters → structure.
//!
//! `linear` closes it in continuous time (eigenvalues over velocity), `time_domain` steps it at the loop
//! rate with sensor noise and an exact delay line, `detect` finds its flutter speed from time responses as
//! a test engineer would. The frequency-domain answer for ideal actuation lives in `dwt_flutter`.

pub mod aero;
pub mod aero_step;
pub mod blocks;
pub mod coupled_pk;
pub mod design;
pub mod detect;
mod direct;
pub mod frequency;
pub mod linear;
pub mod sampled;
pub mod stepper;
pub mod time_domain;

pub use aero::LoopAero;
pub use linear::{Abscissa, Actuation, LinearLoop, LoopOnset, SignalPath};

use crate::dwt_flutter::loops::{equivalence, point_shapes};
use crate::dwt_flutter::{LoopSpec, Truth};
use crate::equivalence::EquivalenceError;
use crate::exciters::ExciterParams;
use crate::placement::Candidates;
use crate::rig::{ExciterPlacement, RigDesign};
use crate::structure::modal_model::Component;

#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    #[error("{field} = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
    #[error(transparent)]
    Equivalence(#[from] EquivalenceError),
    #[error("loop aero model: {0}")]
    Aero(#[from] crate::aero::AeroError),
    #[error("loop force controller: {0}")]
    Control(String),
    #[error("closed loop: {0}")]
    Numerical(String),
    #[error(transparent)]
    Case(#[from] crate::case::CaseError),
    #[error("{0}")]
    Stage(String),
}

pub fn invalid(field: &str, value: impl ToString, reason: impl Into<String>) -> LoopError {
    LoopError::Invalid {
        field: field.to_string(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// The rig of the loop: the truth's modes with one exciter at each point (tz), the case's parameters. The
/// points' shapes come from the candidates (a surface point is no node of the structure).
pub fn loop_rig(
    truth: &Truth,
    c: &Candidates,
    spec: &LoopSpec,
    params: &[ExciterParams],
    internal_step_s: f64,
) -> Result<RigDesign, LoopError> {
    if params.is_empty() {
        return Err(invalid(
            "exciters",
            "none",
            "a controlled loop needs exciter parameters",
        ));
    }
    let phi_j = point_shapes(c, &spec.points, truth.n_modes())?;
    let exciters = spec
        .points
        .iter()
        .enumerate()
        .map(|(i, &node_id)| ExciterPlacement {
            node_id,
            component: Component::Tz,
            // one parameter set per point when the case gives as many, else the first for all
            params: *params.get(i).unwrap_or(&params[0]),
            shape: Some(phi_j.row(i).iter().copied().collect()),
        })
        .collect();
    let rig = RigDesign {
        name: format!("DWT loop at {:?}", spec.points),
        modal: truth.modal.clone(),
        exciters,
        internal_step_s,
    };
    rig.validate().map_err(|e| invalid(&e.field, e.value, e.reason))?;
    Ok(rig)
}

/// The linear loop of `spec` with ideal actuation.
pub fn ideal(
    truth: &Truth,
    c: &Candidates,
    spec: &LoopSpec,
    aero: &LoopAero,
    path: SignalPath,
) -> Result<LinearLoop, LoopError> {
    let eq = equivalence(truth, c, spec)?;
    check_aero(aero, &eq)?;
    let phi_j = point_shapes(c, &spec.points, truth.n_modes())?;
    let structure = blocks::structure(&truth.st.m, &truth.st.c, &truth.st.k, &phi_j).map_err(LoopError::Numerical)?;
    Ok(LinearLoop {
        actuation: Actuation::Ideal { structure },
        aero: aero.clone(),
        eq,
        path,
        density_kg_m3: truth.reference.density_kg_m3,
    })
}

/// The linear loop of `spec` with the exciters of `rig` under the continuous H∞ controller `k`.
pub fn controlled(
    truth: &Truth,
    c: &Candidates,
    spec: &LoopSpec,
    aero: &LoopAero,
    path: SignalPath,
    rig: &RigDesign,
    k: &crate::lti::StateSpace,
) -> Result<LinearLoop, LoopError> {
    let eq = equivalence(truth, c, spec)?;
    check_aero(aero, &eq)?;
    let rig_ss = crate::rig::RigStateSpace::from_design(rig).map_err(|e| LoopError::Control(e.to_string()))?;
    let j = eq.n_points;
    if k.n_inputs() != j || k.n_outputs() != j {
        return Err(LoopError::Control(format!(
            "the controller is {}x{}, the loop has {j} points",
            k.n_outputs(),
            k.n_inputs()
        )));
    }
    Ok(LinearLoop {
        actuation: Actuation::Controlled {
            rig: rig_ss.lti(),
            controller: k.clone(),
        },
        aero: aero.clone(),
        eq,
        path,
        density_kg_m3: truth.reference.density_kg_m3,
    })
}

fn check_aero(aero: &LoopAero, eq: &crate::equivalence::Equivalence) -> Result<(), LoopError> {
    if aero.mode_indices != eq.aero_mode_indices {
        return Err(invalid(
            "loop.modes",
            format!("{:?}", eq.aero_mode_indices.iter().map(|i| i + 1).collect::<Vec<_>>()),
            format!(
                "the loop's aero model was fitted in modes {:?}",
                aero.mode_indices.iter().map(|i| i + 1).collect::<Vec<_>>()
            ),
        ));
    }
    Ok(())
}

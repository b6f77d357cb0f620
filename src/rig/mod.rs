//! The coupled plate-exciter rig: design data, continuous state space, exact ZOH
//! discretisation, frequency responses and time stepping.

pub mod continuous;
pub mod design;
pub mod discrete;
pub mod expm;
#[cfg(test)]
mod expm_reference;
pub mod frf;
pub mod matvec;
pub mod simulator;
pub mod sweep;

#[cfg(test)]
mod tests;

pub use continuous::{OutputKind, RigStateSpace};
pub use design::{ExciterPlacement, RigDesign, RigDesignError};
pub use discrete::DiscreteStateSpace;
pub use simulator::Simulator;

/// Build the discrete simulator of a design at its internal step.
pub fn simulator_for(design: &RigDesign) -> Result<(RigStateSpace, Simulator), String> {
    let ss = RigStateSpace::from_design(design).map_err(|e| e.to_string())?;
    let d = discrete::zoh(&ss.a, &ss.b, &ss.c, design.internal_step_s).map_err(|e| e.to_string())?;
    Ok((ss, Simulator::new(d)))
}

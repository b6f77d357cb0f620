//! Linear time-invariant systems (A, B, C, D), shared by every stage that builds one: the rig, the force
//! controller and its weights, the loop's aerodynamics, the delay, and the closed DWT loop. Blocks are
//! stacked (`append`), chained (`then`), closed on themselves through a wiring matrix (`close`) or closed
//! by a controller (`lft`).

pub mod delay;
mod interconnect;
pub mod modal;
mod pluck;
mod state_space;
mod wiring;

pub use delay::pade;
pub use pluck::unit_pluck;
pub use state_space::StateSpace;
pub use wiring::Wiring;

/// Small systems with known transfer functions, for the tests of this module.
#[cfg(test)]
pub(crate) mod test_systems {
    use super::StateSpace;
    use nalgebra::DMatrix;

    /// k / (s + p).
    pub fn first_order(p: f64, k: f64) -> StateSpace {
        StateSpace::new(
            DMatrix::from_element(1, 1, -p),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, k),
            DMatrix::zeros(1, 1),
        )
        .unwrap()
    }
}

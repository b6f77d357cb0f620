//! Robust MIMO force control of the exciters (paper Sects. 2.3 and 4.3): mixed-sensitivity H∞
//! synthesis (eq 18, Fig. 3) on the voltage → force plant of the coupled rig (eqs 15, 17),
//! discretisation at the loop rate, a fast stepping realisation, and the tracking (Fig. 11) and
//! parameter-sensitivity (Fig. 12, eq 29) studies.

pub mod assumptions;
pub mod augmented_plant;
pub mod bounded;
pub mod butterworth;
pub mod design;
pub mod discretise;
pub mod hinf;
pub mod hinf_norm;
pub mod loops;
pub mod lower_bound;
pub mod realisation;
pub mod riccati;
pub mod sampled;
/// The LTI type lives in `crate::lti`; `control::ss` keeps the old path.
pub mod ss {
    pub use crate::lti::StateSpace;
}
pub mod studies;
pub mod weights;

pub use design::{ControlSpec, ControllerDesign, DesignError};
pub use hinf::{HinfError, HinfOptions, HinfSolution};
pub use ss::StateSpace;
pub use weights::{WeightKind, WeightSpec};

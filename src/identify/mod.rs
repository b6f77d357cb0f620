//! Modal identification from measured point responses, and flutter-onset prediction from subcritical test
//! points, as a flutter-test engineer runs them beside the rig (docs/identify.md).
//!
//! `era` realises a discrete state space from a free decay or from output correlations (the Eigensystem
//! Realization Algorithm; on correlations it is covariance-driven stochastic subspace identification),
//! `okid` gives the Markov parameters of a forced record whose forces are known (input-output), `record`
//! prepares the records (decimation, correlations, seeded noise), `modes` turns poles into modes
//! and tracks them between test points, `predict` extrapolates damping and flutter margins to the onset.

pub mod arma;
pub mod campaign;
pub mod era;
pub mod margin;
pub mod modes;
pub mod okid;
pub mod predict;
pub mod record;

pub use modes::Mode;

#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    #[error("{field} = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
    #[error("identification: {0}")]
    Numerical(String),
}

pub fn invalid(field: &str, value: impl ToString, reason: impl Into<String>) -> IdentifyError {
    IdentifyError::Invalid {
        field: field.to_string(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

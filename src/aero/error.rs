//! Every aero failure is a value: bad input names the field and the value.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AeroError {
    #[error("{field} = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
    #[error("the normalwash matrix D is singular at M = {mach}, k = {k} (overlapping or degenerate boxes?)")]
    SingularAic { mach: f64, k: f64 },
    #[error("{what} did not converge in {iterations} iterations (last relative change {change:.3e}, tolerance {tolerance:.1e})")]
    NoConvergence {
        what: String,
        iterations: usize,
        change: f64,
        tolerance: f64,
    },
    #[error("{what}: least-squares system is singular")]
    SingularFit { what: String },
}

pub fn invalid(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> AeroError {
    AeroError::Invalid {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

//! Errors of the FE stage. `Invalid` names the field (a case key path where the model came from
//! a case, e.g. `fe.shells[3].thickness_m`) and the offending value.

#[derive(Debug, thiserror::Error)]
pub enum FeError {
    #[error("{field} = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
    /// (K − σM) has no Cholesky factor, or the eigen solve found a zero-energy mode that was not
    /// asked for: the structure is not constrained enough.
    #[error("stiffness matrix is singular: {reason}; either the structure is not constrained enough (add [[fe.constraints]] or set fe.rigid_body_modes = true) or its elements are so much longer than thick that K is singular in round-off (check the sizes and their units: metres)")]
    Singular { reason: String },
    #[error("eigen solver did not converge: {converged} of {wanted} modes after {iterations} {what} (tolerance {tolerance:e}); raise fe.max_iterations or ask for fewer modes")]
    NoConvergence {
        converged: usize,
        wanted: usize,
        iterations: usize,
        what: &'static str,
        tolerance: f64,
    },
    #[error("{what}: {message}")]
    Numerical { what: String, message: String },
    #[error("cannot write {path}: {source}")]
    Io { path: String, source: std::io::Error },
}

pub(crate) fn invalid(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> FeError {
    FeError::Invalid {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

//! Every flutter failure is a value: bad input names the field and the value, and says what to change.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlutterError {
    #[error("{field} = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
    #[error("{what}: {reason}")]
    Numerical { what: String, reason: String },
    /// An eigen or Schur decomposition had non-finite input or did not converge.
    #[error("{0}")]
    Eigen(#[from] crate::linalg::EigenError),
}

pub fn invalid(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> FlutterError {
    FlutterError::Invalid {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// An eigen failure of `method` at velocity `v_m_s`, as one line naming both.
pub fn at_velocity(e: crate::linalg::EigenError, method: &str, v_m_s: f64) -> FlutterError {
    numerical(format!("{method} at V = {v_m_s} m/s"), e.to_string())
}

pub fn numerical(what: impl Into<String>, reason: impl Into<String>) -> FlutterError {
    FlutterError::Numerical {
        what: what.into(),
        reason: reason.into(),
    }
}

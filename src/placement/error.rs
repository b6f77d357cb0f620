//! Every placement failure names the field and the value and says what to change.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlacementError {
    #[error("{field} = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
    #[error(transparent)]
    Numerical(#[from] crate::linalg::EigenError),
}

pub fn invalid(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> PlacementError {
    PlacementError::Invalid {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

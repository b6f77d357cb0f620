//! Structure from modal data: what a modal test (or an FE modal analysis) gives.
//!
//! JSON format `dwt-modal-model/1` (documented in `docs/modal-model.md`):
//! nodes with coordinates, the DOF components the shapes hold at each node, and per mode the
//! natural frequency, modal damping ratio, modal mass and shape. Coordinates: x streamwise (aft),
//! y spanwise, z up; translations in m, rotations in rad, per unit of modal coordinate.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// Format tag every modal-model file carries, so an unrelated JSON is rejected up front.
pub const MODAL_MODEL_FORMAT: &str = "dwt-modal-model/1";

/// A nodal degree of freedom a mode shape can hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Component {
    Tx,
    Ty,
    Tz,
    Rx,
    Ry,
    Rz,
}

impl Component {
    pub fn name(self) -> &'static str {
        match self {
            Component::Tx => "tx",
            Component::Ty => "ty",
            Component::Tz => "tz",
            Component::Rx => "rx",
            Component::Ry => "ry",
            Component::Rz => "rz",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Node {
    pub id: u32,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mode {
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    /// Generalised mass φᵀMφ of this shape as given (1 for mass-normalised shapes).
    pub modal_mass_kg: f64,
    /// shape[node][component], nodes in the order of `ModalModel::nodes`.
    pub shape: Vec<Vec<f64>>,
}

/// M, C, K over the modal coordinates: M q̈ + C q̇ + K q = f (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralisedMatrices {
    pub mass: nalgebra::DMatrix<f64>,
    pub damping: nalgebra::DMatrix<f64>,
    pub stiffness: nalgebra::DMatrix<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalModel {
    pub format: String,
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub nodes: Vec<Node>,
    pub components: Vec<Component>,
    pub modes: Vec<Mode>,
}

#[derive(Debug, thiserror::Error)]
pub enum ModalModelError {
    #[error("cannot read modal model {path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("modal model {path}: {message}")]
    Json { path: String, message: String },
    #[error("modal model: {field} = {value}: {reason}")]
    Invalid {
        field: String,
        value: String,
        reason: String,
    },
}

fn invalid(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> ModalModelError {
    ModalModelError::Invalid {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

impl ModalModel {
    /// Parse and check a modal model from JSON text; `origin` names it in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Self, ModalModelError> {
        let model: ModalModel = serde_json::from_str(text).map_err(|e| ModalModelError::Json {
            path: origin.to_string(),
            message: e.to_string(),
        })?;
        model.validate()?;
        Ok(model)
    }

    pub fn from_json_file(path: &Path) -> Result<Self, ModalModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModalModelError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_json_str(&text, &path.display().to_string())
    }

    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("a modal model always serialises")
    }

    pub fn n_modes(&self) -> usize {
        self.modes.len()
    }

    /// The generalised mass, damping and stiffness of the first `n` modes (paper eq 3, diagonal
    /// for modal data): m_r, 2 ζ_r ω_r m_r, ω_r² m_r. The one place both the rig and the flutter
    /// stage take them from. Panics if `n` exceeds the number of modes (callers truncate first).
    pub fn generalised_matrices(&self, n: usize) -> GeneralisedMatrices {
        let mut g = GeneralisedMatrices {
            mass: nalgebra::DMatrix::zeros(n, n),
            damping: nalgebra::DMatrix::zeros(n, n),
            stiffness: nalgebra::DMatrix::zeros(n, n),
        };
        for (r, mode) in self.modes[..n].iter().enumerate() {
            let w = 2.0 * std::f64::consts::PI * mode.frequency_hz;
            g.mass[(r, r)] = mode.modal_mass_kg;
            g.damping[(r, r)] = 2.0 * mode.damping_ratio * w * mode.modal_mass_kg;
            g.stiffness[(r, r)] = w * w * mode.modal_mass_kg;
        }
        g
    }

    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Position of node `id` in `nodes`.
    pub fn node_index(&self, id: u32) -> Option<usize> {
        self.nodes.iter().position(|n| n.id == id)
    }

    pub fn component_index(&self, c: Component) -> Option<usize> {
        self.components.iter().position(|&k| k == c)
    }

    /// Check shapes and signs of every array; errors name the field and the value.
    pub fn validate(&self) -> Result<(), ModalModelError> {
        if self.format != MODAL_MODEL_FORMAT {
            return Err(invalid(
                "format",
                &self.format,
                format!("expected \"{MODAL_MODEL_FORMAT}\""),
            ));
        }
        if self.nodes.is_empty() {
            return Err(invalid("nodes", "[]", "at least one node is needed"));
        }
        if self.components.is_empty() {
            return Err(invalid(
                "components",
                "[]",
                "at least one component (e.g. \"tz\") is needed",
            ));
        }
        for (i, c) in self.components.iter().enumerate() {
            if self.components[..i].contains(c) {
                return Err(invalid(format!("components[{}]", i + 1), c.name(), "listed twice"));
            }
        }
        for (i, n) in self.nodes.iter().enumerate() {
            for (name, v) in [("x_m", n.x_m), ("y_m", n.y_m), ("z_m", n.z_m)] {
                if !v.is_finite() {
                    return Err(invalid(format!("nodes[{}].{name}", i + 1), v, "must be finite"));
                }
            }
            if self.nodes[..i].iter().any(|m| m.id == n.id) {
                return Err(invalid(format!("nodes[{}].id", i + 1), n.id, "node id used twice"));
            }
        }
        if self.modes.is_empty() {
            return Err(invalid("modes", "[]", "at least one mode is needed"));
        }
        let mut previous_hz = 0.0;
        for (k, m) in self.modes.iter().enumerate() {
            // 1-based, as case keys and `--set` count entries
            let f = format!("modes[{}]", k + 1);
            if !(m.frequency_hz.is_finite() && m.frequency_hz >= 0.0) {
                return Err(invalid(
                    format!("{f}.frequency_hz"),
                    m.frequency_hz,
                    "must be finite and >= 0",
                ));
            }
            if m.frequency_hz < previous_hz {
                return Err(invalid(
                    format!("{f}.frequency_hz"),
                    m.frequency_hz,
                    format!("modes must be in ascending frequency (previous {previous_hz})"),
                ));
            }
            previous_hz = m.frequency_hz;
            if !(m.damping_ratio.is_finite() && (0.0..1.0).contains(&m.damping_ratio)) {
                return Err(invalid(
                    format!("{f}.damping_ratio"),
                    m.damping_ratio,
                    "must be in [0, 1)",
                ));
            }
            if !(m.modal_mass_kg.is_finite() && m.modal_mass_kg > 0.0) {
                return Err(invalid(
                    format!("{f}.modal_mass_kg"),
                    m.modal_mass_kg,
                    "must be finite and > 0",
                ));
            }
            if m.shape.len() != self.nodes.len() {
                return Err(invalid(
                    format!("{f}.shape"),
                    format!("{} rows", m.shape.len()),
                    format!("needs one row per node ({})", self.nodes.len()),
                ));
            }
            let mut norm = 0.0;
            for (i, row) in m.shape.iter().enumerate() {
                if row.len() != self.components.len() {
                    return Err(invalid(
                        format!("{f}.shape[{}]", i + 1),
                        format!("{} values", row.len()),
                        format!("needs one value per component ({})", self.components.len()),
                    ));
                }
                for (c, v) in row.iter().enumerate() {
                    if !v.is_finite() {
                        return Err(invalid(format!("{f}.shape[{}][{}]", i + 1, c + 1), v, "must be finite"));
                    }
                    norm += v * v;
                }
            }
            if norm == 0.0 {
                return Err(invalid(
                    format!("{f}.shape"),
                    "all zeros",
                    "a mode shape cannot vanish everywhere",
                ));
            }
        }
        Ok(())
    }

    /// Keep only the first `n` modes (the modal truncation a case asks for).
    pub fn truncated(&self, n: usize) -> Result<ModalModel, ModalModelError> {
        if n == 0 || n > self.modes.len() {
            return Err(invalid(
                "structure.n_modes",
                n,
                format!("must be in 1..={}", self.modes.len()),
            ));
        }
        let mut m = self.clone();
        m.modes.truncate(n);
        Ok(m)
    }
}

//! A trapezoidal lifting surface (NASTRAN CAERO1-like): root leading edge, root and tip chords
//! (streamwise), span along the dihedral direction, leading-edge sweep, dihedral, box counts.

use super::mesh::Spacing;
use crate::aero::error::{invalid, AeroError};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    #[serde(default)]
    pub name: String,
    /// Root leading-edge point [x, y, z] (m).
    #[serde(default)]
    pub root_le_m: [f64; 3],
    /// Streamwise root chord (m).
    pub root_chord_m: f64,
    /// Streamwise tip chord (m).
    pub tip_chord_m: f64,
    /// Length from root to tip along the span direction (0, cos Γ, sin Γ) (m).
    pub span_m: f64,
    /// Leading-edge sweep angle (deg); give this or `tip_le_offset_m`, not both (default 0). The FE
    /// plate's spelling `le_sweep_deg` is accepted too, so one planform's numbers can be copied across.
    #[serde(default, alias = "le_sweep_deg")]
    pub sweep_le_deg: Option<f64>,
    /// Streamwise offset of the tip leading edge behind the root leading edge (m).
    #[serde(default)]
    pub tip_le_offset_m: Option<f64>,
    /// Dihedral angle Γ (deg), positive tip up.
    #[serde(default)]
    pub dihedral_deg: f64,
    /// Boxes along the chord and along the span.
    pub n_chord: usize,
    pub n_span: usize,
    #[serde(default)]
    pub chord_spacing: Spacing,
    #[serde(default)]
    pub span_spacing: Spacing,
    /// Node ids of the modal model that the spline of this surface uses (default: the nodes on
    /// the surface, see `aero::model::node_sets`).
    #[serde(default)]
    pub spline_nodes: Option<Vec<u32>>,
    /// A beam spline (NASTRAN SPLINE2-like) instead of the plate spline: a node line along the
    /// elastic axis whose translations and rotations move the boxes (a stick model needs no arms).
    #[serde(default)]
    pub beam_spline: Option<BeamSplineSpec>,
}

/// `beam_spline = { nodes = [...], axis_direction = [x, y, z] }` of a surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamSplineSpec {
    /// Node ids of the modal model along the axis, in order (at least 2).
    pub nodes: Vec<u32>,
    /// Elastic axis direction (projected into the surface plane).
    pub axis_direction: [f64; 3],
}

impl Surface {
    /// A flat, unswept rectangle from `root_le_m` spanning `span_m` in +y.
    pub fn rectangle(chord: f64, span: f64, n_chord: usize, n_span: usize) -> Surface {
        Surface {
            name: String::new(),
            root_le_m: [0.0; 3],
            root_chord_m: chord,
            tip_chord_m: chord,
            span_m: span,
            sweep_le_deg: None,
            tip_le_offset_m: None,
            dihedral_deg: 0.0,
            n_chord,
            n_span,
            chord_spacing: Spacing::Uniform,
            span_spacing: Spacing::Uniform,
            spline_nodes: None,
            beam_spline: None,
        }
    }

    /// Streamwise offset of the tip leading edge behind the root leading edge.
    pub fn tip_le_offset(&self) -> f64 {
        match (self.tip_le_offset_m, self.sweep_le_deg) {
            (Some(dx), _) => dx,
            (None, Some(deg)) => self.span_m * deg.to_radians().tan(),
            (None, None) => 0.0,
        }
    }

    /// Root and tip leading-edge points.
    pub fn le_points(&self) -> ([f64; 3], [f64; 3]) {
        let g = self.dihedral_deg.to_radians();
        let r = self.root_le_m;
        let t = [
            r[0] + self.tip_le_offset(),
            r[1] + self.span_m * g.cos(),
            r[2] + self.span_m * g.sin(),
        ];
        (r, t)
    }

    /// Check every field; `field` prefixes the names in errors (e.g. "surfaces[2]").
    pub fn validate(&self, field: &str) -> Result<(), AeroError> {
        if let Some(b) = &self.beam_spline {
            // the two splines are alternatives: say so rather than silently drop one
            if self.spline_nodes.is_some() {
                return Err(invalid(
                    format!("{field}.spline_nodes"),
                    format!("{:?}", self.spline_nodes.as_deref().unwrap_or(&[])),
                    "give spline_nodes (plate spline) or beam_spline, not both",
                ));
            }
            if b.nodes.len() < 2 {
                return Err(invalid(
                    format!("{field}.beam_spline.nodes"),
                    format!("{:?}", b.nodes),
                    "the beam spline needs at least 2 nodes",
                ));
            }
            let d = b.axis_direction;
            if d.iter().any(|v| !v.is_finite()) || d.iter().all(|v| *v == 0.0) {
                return Err(invalid(
                    format!("{field}.beam_spline.axis_direction"),
                    format!("{d:?}"),
                    "must be finite and nonzero",
                ));
            }
        }
        for (i, v) in self.root_le_m.iter().enumerate() {
            if !v.is_finite() {
                return Err(invalid(format!("{field}.root_le_m[{}]", i + 1), v, "must be finite"));
            }
        }
        for (name, v) in [("root_chord_m", self.root_chord_m), ("tip_chord_m", self.tip_chord_m)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(format!("{field}.{name}"), v, "must be finite and >= 0"));
            }
        }
        if self.root_chord_m == 0.0 && self.tip_chord_m == 0.0 {
            return Err(invalid(
                format!("{field}.root_chord_m"),
                0.0,
                "root and tip chord are both 0: every box would have zero area",
            ));
        }
        if !(self.span_m.is_finite() && self.span_m > 0.0) {
            return Err(invalid(
                format!("{field}.span_m"),
                self.span_m,
                "must be finite and > 0 (a zero span gives boxes of zero area)",
            ));
        }
        if self.sweep_le_deg.is_some() && self.tip_le_offset_m.is_some() {
            return Err(invalid(
                format!("{field}.sweep_le_deg"),
                self.sweep_le_deg.unwrap_or(0.0),
                "give sweep_le_deg or tip_le_offset_m, not both",
            ));
        }
        if let Some(s) = self.sweep_le_deg {
            if !(s.is_finite() && s.abs() < 85.0) {
                return Err(invalid(format!("{field}.sweep_le_deg"), s, "must be in (-85, 85)"));
            }
        }
        if let Some(dx) = self.tip_le_offset_m {
            if !dx.is_finite() {
                return Err(invalid(format!("{field}.tip_le_offset_m"), dx, "must be finite"));
            }
        }
        if !(self.dihedral_deg.is_finite() && self.dihedral_deg.abs() <= 90.0) {
            return Err(invalid(
                format!("{field}.dihedral_deg"),
                self.dihedral_deg,
                "must be in [-90, 90]",
            ));
        }
        for (name, n) in [("n_chord", self.n_chord), ("n_span", self.n_span)] {
            if n == 0 || n > 200 {
                return Err(invalid(format!("{field}.{name}"), n, "must be in 1..=200"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod spelling_tests {
    use super::Surface;

    /// `le_sweep_deg` (the FE plate's key) and `sweep_le_deg` give the same surface; both at once is an
    /// error, not one silently winning.
    #[test]
    fn both_sweep_spellings_read_the_same() {
        let base = "root_chord_m = 0.6\ntip_chord_m = 0.35\nspan_m = 1.0\nn_chord = 8\nn_span = 16\n";
        let a: Surface = toml::from_str(&format!("{base}sweep_le_deg = 20.0\n")).unwrap();
        let b: Surface = toml::from_str(&format!("{base}le_sweep_deg = 20.0\n")).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.sweep_le_deg, Some(20.0));
        assert!(toml::from_str::<Surface>(&format!("{base}sweep_le_deg = 20.0\nle_sweep_deg = 20.0\n")).is_err());
    }
}

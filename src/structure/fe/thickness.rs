//! A plate generator's thickness over its planform (issue 14): uniform, a table over chord
//! fraction ξ (0 at the leading edge, 1 at the trailing edge) × span fraction η (0 root, 1 tip),
//! bilinear between entries and given either in metres or as a thickness ratio t/c times the
//! local chord (an airfoil's thickness distribution), or one thickness per element id (CSV).
//!
//! Each element is given its area-weighted mean thickness, t_e = (1/A_e) ∫_e t dA, by Gauss
//! quadrature: a quad over its (ξ, η) patch with dA = c(η) s dξ dη (x = x_le(η) + ξ c(η)), exact
//! where t is bilinear on the element (table breakpoints on element edges); a triangle over its
//! physical area (5 × 5 collapsed Gauss; the map back to ξ is rational, so near-exact). So
//! Σ ρ t_e A_e is ∫ ρ t dA to the quadrature's accuracy.

use super::error::{invalid, FeError};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// `[fe.trapezoid_plates.thickness_table]`: `values[j][i]` at (span_fractions[j], chord_fractions[i]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThicknessTable {
    /// Increasing, from 0 to 1 (or a single value: the same at every chord fraction).
    pub chord_fractions: Vec<f64>,
    /// Increasing, from 0 to 1 (or a single value: the same section along the span).
    pub span_fractions: Vec<f64>,
    /// Thickness ratio t/c, scaled by the local chord (give this or `thickness_m`).
    #[serde(default)]
    pub thickness_to_chord: Option<Vec<Vec<f64>>>,
    /// Thickness in metres.
    #[serde(default)]
    pub thickness_m: Option<Vec<Vec<f64>>>,
}

/// The thickness a generator gives its elements.
#[derive(Debug, Clone, PartialEq)]
pub enum ThicknessField {
    Uniform(f64),
    Table {
        chord_fractions: Vec<f64>,
        span_fractions: Vec<f64>,
        values: Vec<Vec<f64>>,
        /// Values are t/c: times the local chord.
        per_chord: bool,
    },
    /// Element id → thickness (m).
    PerElement(HashMap<u32, f64>),
}

fn check_axis(key: &str, v: &[f64]) -> Result<(), FeError> {
    if v.is_empty() {
        return Err(invalid(key, "[]", "give at least one fraction"));
    }
    if let Some(x) = v.iter().find(|x| !(x.is_finite() && (0.0..=1.0).contains(*x))) {
        return Err(invalid(key, x, "fractions must be within [0, 1]"));
    }
    if v.windows(2).any(|w| !(w[1] > w[0])) {
        return Err(invalid(key, format!("{v:?}"), "must be strictly increasing"));
    }
    if v.len() > 1 && (v[0] != 0.0 || v[v.len() - 1] != 1.0) {
        return Err(invalid(
            key,
            format!("{v:?}"),
            "must start at 0 and end at 1 (the whole plate), or be a single value",
        ));
    }
    Ok(())
}

impl ThicknessTable {
    /// Check it; `key` is the table's key (`fe.trapezoid_plates[1].thickness_table`).
    pub fn field(&self, key: &str) -> Result<ThicknessField, FeError> {
        check_axis(&format!("{key}.chord_fractions"), &self.chord_fractions)?;
        check_axis(&format!("{key}.span_fractions"), &self.span_fractions)?;
        let (name, values, per_chord) = match (&self.thickness_to_chord, &self.thickness_m) {
            (Some(v), None) => ("thickness_to_chord", v, true),
            (None, Some(v)) => ("thickness_m", v, false),
            (Some(_), Some(_)) => {
                return Err(invalid(
                    format!("{key}.thickness_m"),
                    "(table)",
                    "give thickness_to_chord or thickness_m, not both",
                ))
            }
            (None, None) => {
                return Err(invalid(
                    format!("{key}.thickness_to_chord"),
                    "(none)",
                    "give the thickness ratios (thickness_to_chord) or thicknesses (thickness_m)",
                ))
            }
        };
        let (nc, ns) = (self.chord_fractions.len(), self.span_fractions.len());
        if values.len() != ns || values.iter().any(|r| r.len() != nc) {
            return Err(invalid(
                format!("{key}.{name}"),
                format!(
                    "{} rows of {:?}",
                    values.len(),
                    values.iter().map(|r| r.len()).collect::<Vec<_>>()
                ),
                format!("must be {ns} rows (one per span fraction) of {nc} values (one per chord fraction)"),
            ));
        }
        for (j, row) in values.iter().enumerate() {
            for (i, v) in row.iter().enumerate() {
                if !(v.is_finite() && *v >= 0.0) {
                    return Err(invalid(
                        format!("{key}.{name}[{}][{}]", j + 1, i + 1),
                        v,
                        "must be finite and >= 0",
                    ));
                }
            }
        }
        Ok(ThicknessField::Table {
            chord_fractions: self.chord_fractions.clone(),
            span_fractions: self.span_fractions.clone(),
            values: values.clone(),
            per_chord,
        })
    }
}

/// Piecewise-linear interpolation on an increasing axis (constant beyond its ends).
fn interval(axis: &[f64], x: f64) -> (usize, f64) {
    if axis.len() == 1 || x <= axis[0] {
        return (0, 0.0);
    }
    let last = axis.len() - 1;
    if x >= axis[last] {
        return (last - 1, 1.0);
    }
    let i = axis.partition_point(|a| *a <= x).saturating_sub(1).min(last - 1);
    (i, (x - axis[i]) / (axis[i + 1] - axis[i]))
}

fn lerp_row(axis: &[f64], row: &[f64], x: f64) -> f64 {
    if axis.len() == 1 {
        return row[0];
    }
    let (i, t) = interval(axis, x);
    row[i] * (1.0 - t) + row[i + 1] * t
}

/// 3-point Gauss-Legendre on [0, 1]: exact to degree 5.
const GAUSS: [(f64, f64); 3] = [
    (0.112_701_665_379_258_3, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

impl ThicknessField {
    /// t at (ξ, η) where the local chord is `chord_m` (tables only).
    pub fn at(&self, xi: f64, eta: f64, chord_m: f64) -> f64 {
        match self {
            ThicknessField::Uniform(t) => *t,
            ThicknessField::Table {
                chord_fractions,
                span_fractions,
                values,
                per_chord,
            } => {
                let v = if span_fractions.len() == 1 {
                    lerp_row(chord_fractions, &values[0], xi)
                } else {
                    let (j, s) = interval(span_fractions, eta);
                    (1.0 - s) * lerp_row(chord_fractions, &values[j], xi)
                        + s * lerp_row(chord_fractions, &values[j + 1], xi)
                };
                if *per_chord {
                    v * chord_m
                } else {
                    v
                }
            }
            ThicknessField::PerElement(_) => f64::NAN,
        }
    }

    /// Area-weighted mean thickness over the rectangle [ξ0, ξ1] × [η0, η1] of parameter space
    /// (a generator's quad: its straight edges are the images of the rectangle's), dA ∝ c(η).
    pub fn mean_quad(&self, xi: [f64; 2], eta: [f64; 2], chord: &dyn Fn(f64) -> f64) -> f64 {
        if let ThicknessField::Uniform(t) = self {
            return *t; // exactly, not to round-off
        }
        let (mut num, mut den) = (0.0, 0.0);
        for (u, wu) in GAUSS {
            for (v, wv) in GAUSS {
                let (x, e) = (xi[0] + u * (xi[1] - xi[0]), eta[0] + v * (eta[1] - eta[0]));
                let c = chord(e);
                num += wu * wv * c * self.at(x, e, c);
                den += wu * wv * c;
            }
        }
        num / den
    }

    /// Area-weighted mean thickness over a physical triangle (x, y corners): the bilinear map
    /// bends a parameter-space diagonal, so the triangle is integrated where it is, each point
    /// taken back to (ξ, η, c) by `to_param`. Collapsed (Duffy) Gauss, 5 × 5 points.
    pub fn mean_triangle(&self, p: [[f64; 2]; 3], to_param: &dyn Fn(f64, f64) -> (f64, f64, f64)) -> f64 {
        if let ThicknessField::Uniform(t) = self {
            return *t;
        }
        let (mut num, mut den) = (0.0, 0.0);
        for (u, wu) in GAUSS5 {
            for (v, wv) in GAUSS5 {
                // p0 + u (p1 − p0) + u v (p2 − p1): jacobian ∝ u
                let at = |d: usize| p[0][d] + u * (p[1][d] - p[0][d]) + u * v * (p[2][d] - p[1][d]);
                let (xi, eta, c) = to_param(at(0), at(1));
                num += wu * wv * u * self.at(xi, eta, c);
                den += wu * wv * u;
            }
        }
        num / den
    }
}

/// 5-point Gauss-Legendre on [0, 1]: exact to degree 9.
const GAUSS5: [(f64, f64); 5] = [
    (0.046_910_077_030_668, 0.118_463_442_528_094_5),
    (0.230_765_344_947_158_5, 0.239_314_335_249_683_2),
    (0.5, 0.284_444_444_444_444_4),
    (0.769_234_655_052_841_5, 0.239_314_335_249_683_2),
    (0.953_089_922_969_332, 0.118_463_442_528_094_5),
];

/// Read `element_id, thickness_m` rows (a header line, blank lines and `#` comments allowed).
/// `key` names the case key in errors; the file and line are named too.
pub fn read_csv(path: &Path, key: &str) -> Result<HashMap<u32, f64>, FeError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| invalid(key, format!("\"{}\"", path.display()), format!("cannot read: {e}")))?;
    let mut out = HashMap::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = line.split([',', ';']).map(str::trim).collect();
        let at = || format!("{}:{}", path.display(), n + 1);
        let id = cols.first().and_then(|c| c.parse::<u32>().ok());
        let Some(id) = id else {
            if out.is_empty() && cols[0].parse::<f64>().is_err() {
                continue; // a header
            }
            return Err(invalid(
                key,
                at(),
                format!("\"{line}\": the first column must be an element id"),
            ));
        };
        let t = cols.get(1).and_then(|c| c.parse::<f64>().ok());
        match t {
            Some(t) if t.is_finite() && t > 0.0 => {
                if out.insert(id, t).is_some() {
                    return Err(invalid(key, at(), format!("element {id} is given twice")));
                }
            }
            _ => {
                return Err(invalid(
                    key,
                    at(),
                    format!("\"{line}\": the second column must be a thickness in metres, finite and > 0"),
                ))
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_table_and_its_exact_mean() {
        let f = ThicknessTable {
            chord_fractions: vec![0.0, 0.5, 1.0],
            span_fractions: vec![0.0, 1.0],
            thickness_to_chord: Some(vec![vec![0.0, 0.1, 0.0], vec![0.0, 0.2, 0.0]]),
            thickness_m: None,
        }
        .field("t")
        .unwrap();
        // midway in chord and span: t/c = 0.15, times the chord
        assert!((f.at(0.5, 0.5, 2.0) - 0.3).abs() < 1e-15);
        assert!((f.at(0.25, 0.0, 1.0) - 0.05).abs() < 1e-15);
        // constant chord, patch [0, 0.5] × [0, 1]: t = 2ξ (0.1 + 0.1 η) c, mean = c · 0.15 · 0.5
        let m = f.mean_quad([0.0, 0.5], [0.0, 1.0], &|_| 1.0);
        assert!((m - 0.075).abs() < 1e-15, "{m}");
        // the two triangles of the patch average to the patch (equal areas; x = ξ, y = η)
        let id = |x: f64, y: f64| (x, y, 1.0);
        let a = f.mean_triangle([[0.0, 0.0], [0.5, 0.0], [0.5, 1.0]], &id);
        let b = f.mean_triangle([[0.0, 0.0], [0.5, 1.0], [0.0, 1.0]], &id);
        assert!((0.5 * (a + b) - 0.075).abs() < 1e-14, "{a} {b}");
    }

    #[test]
    fn bad_tables_name_the_key() {
        let t = |c: Vec<f64>, v: Vec<Vec<f64>>| ThicknessTable {
            chord_fractions: c,
            span_fractions: vec![0.5],
            thickness_to_chord: None,
            thickness_m: Some(v),
        };
        let e = t(vec![0.0, 0.6], vec![vec![0.01, 0.01]])
            .field("p")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("p.chord_fractions = [0.0, 0.6]"), "{e}");
        let e = t(vec![0.0, 1.0], vec![vec![0.01]]).field("p").unwrap_err().to_string();
        assert!(e.starts_with("p.thickness_m = 1 rows of [1]"), "{e}");
        let e = t(vec![0.0, 1.0], vec![vec![0.01, -1.0]])
            .field("p")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("p.thickness_m[1][2] = -1"), "{e}");
    }
}

//! Mesh generators: trapezoidal (and rectangular) plates and beam lines, producing plain nodes
//! and elements for `FeModel`.
//!
//! Trapezoid: root edge at y = y₀ from x₀ to x₀ + c_r, tip edge at y = y₀ + s from
//! x₀ + Δx_le to x₀ + Δx_le + c_t (Δx_le = s · tan Λ_le). Node (i, j), i = 0..=n_c chordwise from
//! the leading edge, j = 0..=n_s spanwise from the root, sits at chord fraction i/n_c of the
//! local chord at span fraction j/n_s and has id `first_node_id + i + (n_c + 1) j`. Quads are
//! (i, j), (i+1, j), (i+1, j+1), (i, j+1) (normal +z); triangles split each quad along
//! alternating diagonals.

use super::error::{invalid, FeError};
use super::mesh::{Beam, BeamSection, FeNode, Shell, ShellLayup};
use super::thickness::ThicknessField;

#[derive(Debug, Clone, PartialEq)]
pub struct TrapezoidMesh {
    pub origin_m: [f64; 3],
    pub root_chord_m: f64,
    pub tip_chord_m: f64,
    pub span_m: f64,
    pub tip_le_offset_m: f64,
    pub elements_chordwise: usize,
    pub elements_spanwise: usize,
    pub thickness: ThicknessField,
    pub material: usize,
    /// Orthotropic or laminated section instead of `material`.
    pub layup: Option<ShellLayup>,
    pub triangles: bool,
    pub first_node_id: u32,
    pub first_element_id: u32,
}

impl TrapezoidMesh {
    /// Nodes and shells; `key` (e.g. `fe.trapezoid_plates[1]`) names fields in errors.
    pub fn build(&self, key: &str) -> Result<(Vec<FeNode>, Vec<Shell>), FeError> {
        for (name, v) in [
            ("root_chord_m", self.root_chord_m),
            ("tip_chord_m", self.tip_chord_m),
            ("span_m", self.span_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(format!("{key}.{name}"), v, "must be finite and > 0"));
            }
        }
        if !self.tip_le_offset_m.is_finite() || self.origin_m.iter().any(|v| !v.is_finite()) {
            return Err(invalid(
                format!("{key}.le_sweep_deg"),
                self.tip_le_offset_m,
                "the leading-edge offset and origin must be finite",
            ));
        }
        if let ThicknessField::Uniform(t) = self.thickness {
            if !(t.is_finite() && t > 0.0) {
                return Err(invalid(format!("{key}.thickness_m"), t, "must be finite and > 0"));
            }
        }
        let (nc, ns) = (self.elements_chordwise, self.elements_spanwise);
        if nc == 0 {
            return Err(invalid(format!("{key}.elements_chordwise"), nc, "must be >= 1"));
        }
        if ns == 0 {
            return Err(invalid(format!("{key}.elements_spanwise"), ns, "must be >= 1"));
        }
        let id = |i: usize, j: usize| -> Result<u32, FeError> {
            let off = i + (nc + 1) * j;
            u32::try_from(off)
                .ok()
                .and_then(|o| self.first_node_id.checked_add(o))
                .ok_or_else(|| {
                    invalid(
                        format!("{key}.first_node_id"),
                        self.first_node_id,
                        "node ids overflow u32",
                    )
                })
        };
        let mut nodes = Vec::with_capacity((nc + 1) * (ns + 1));
        for j in 0..=ns {
            let eta = j as f64 / ns as f64;
            let chord = self.root_chord_m + eta * (self.tip_chord_m - self.root_chord_m);
            let x_le = eta * self.tip_le_offset_m;
            for i in 0..=nc {
                let xi = i as f64 / nc as f64;
                nodes.push(FeNode {
                    id: id(i, j)?,
                    xyz_m: [
                        self.origin_m[0] + x_le + xi * chord,
                        self.origin_m[1] + eta * self.span_m,
                        self.origin_m[2],
                    ],
                });
            }
        }
        let chord = |eta: f64| self.root_chord_m + eta * (self.tip_chord_m - self.root_chord_m);
        let mut shells = Vec::new();
        let mut eid = self.first_element_id;
        for j in 0..ns {
            for i in 0..nc {
                let q = [id(i, j)?, id(i + 1, j)?, id(i + 1, j + 1)?, id(i, j + 1)?];
                // (ξ, η) of the quad's corners, in the order of q
                let (x0, x1) = (i as f64 / nc as f64, (i + 1) as f64 / nc as f64);
                let (e0, e1) = (j as f64 / ns as f64, (j + 1) as f64 / ns as f64);
                let pq = [(x0, e0), (x1, e0), (x1, e1), (x0, e1)];
                let parts: Vec<Vec<usize>> = if !self.triangles {
                    vec![vec![0, 1, 2, 3]]
                } else if (i + j) % 2 == 0 {
                    vec![vec![0, 1, 2], vec![0, 2, 3]]
                } else {
                    vec![vec![0, 1, 3], vec![1, 2, 3]]
                };
                for part in parts {
                    let thickness_m = match &self.thickness {
                        ThicknessField::PerElement(map) => *map.get(&eid).ok_or_else(|| {
                            invalid(
                                format!("{key}.thickness_csv"),
                                format!("element {eid}"),
                                "the file gives no thickness for this element",
                            )
                        })?,
                        f if part.len() == 4 => f.mean_quad([x0, x1], [e0, e1], &chord),
                        f => {
                            let xy = |c: usize| {
                                let (xi, eta) = pq[c];
                                [eta * self.tip_le_offset_m + xi * chord(eta), eta * self.span_m]
                            };
                            let back = |x: f64, y: f64| {
                                let eta = y / self.span_m;
                                let c = chord(eta);
                                ((x - eta * self.tip_le_offset_m) / c, eta, c)
                            };
                            f.mean_triangle([xy(part[0]), xy(part[1]), xy(part[2])], &back)
                        }
                    };
                    if !(thickness_m.is_finite() && thickness_m > 0.0) {
                        return Err(invalid(
                            format!("{key}.thickness_table"),
                            format!("element {eid}: {thickness_m}"),
                            "the element's mean thickness must be > 0 (a table of zeros there?)",
                        ));
                    }
                    shells.push(Shell {
                        id: eid,
                        nodes: part.iter().map(|&c| q[c]).collect(),
                        thickness_m,
                        material: self.material,
                        layup: self.layup.clone(),
                        key: format!("{key} element {eid}"),
                    });
                    eid = eid.wrapping_add(1);
                }
            }
        }
        if let ThicknessField::PerElement(map) = &self.thickness {
            let ids: std::collections::HashSet<u32> = shells.iter().map(|s| s.id).collect();
            if let Some(extra) = map.keys().filter(|k| !ids.contains(k)).min() {
                return Err(invalid(
                    format!("{key}.thickness_csv"),
                    format!("element {extra}"),
                    format!(
                        "not an element of this plate (its ids are {}..={})",
                        self.first_element_id,
                        eid.wrapping_sub(1)
                    ),
                ));
            }
        }
        Ok((nodes, shells))
    }
}

/// A straight line of beams from node `start` to node `end` (both existing), with
/// `n_elements − 1` new interior nodes numbered from `first_node_id`.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamLine {
    pub start: (u32, [f64; 3]),
    pub end: (u32, [f64; 3]),
    pub n_elements: usize,
    pub first_node_id: u32,
    pub first_element_id: u32,
    pub section: BeamSection,
    pub orientation: [f64; 3],
}

impl BeamLine {
    pub fn build(&self, key: &str) -> Result<(Vec<FeNode>, Vec<Beam>), FeError> {
        if self.n_elements == 0 {
            return Err(invalid(format!("{key}.n_elements"), 0, "must be >= 1"));
        }
        let mut ids = vec![self.start.0];
        let mut nodes = Vec::new();
        for k in 1..self.n_elements {
            let t = k as f64 / self.n_elements as f64;
            let id = self.first_node_id.checked_add(k as u32 - 1).ok_or_else(|| {
                invalid(
                    format!("{key}.first_node_id"),
                    self.first_node_id,
                    "node ids overflow u32",
                )
            })?;
            let p: Vec<f64> = (0..3)
                .map(|d| self.start.1[d] + t * (self.end.1[d] - self.start.1[d]))
                .collect();
            nodes.push(FeNode {
                id,
                xyz_m: [p[0], p[1], p[2]],
            });
            ids.push(id);
        }
        ids.push(self.end.0);
        let beams = ids
            .windows(2)
            .enumerate()
            .map(|(k, w)| Beam {
                id: self.first_element_id.wrapping_add(k as u32),
                nodes: [w[0], w[1]],
                section: self.section.clone(),
                orientation: self.orientation,
                offsets_m: [[0.0; 3]; 2],
                key: key.to_string(),
            })
            .collect();
        Ok((nodes, beams))
    }
}

//! The FE model as plain data: nodes, materials, elements, masses, springs, constraints.
//!
//! Node ids are the user's (any u32, unique); elements refer to nodes by id. Every item carries
//! `key`, where it came from (a case key path such as `fe.shells[3]`, or a generator's key), so
//! errors found later (a zero-area element, a node that does not exist) point back at the input.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;

use super::error::{invalid, FeError};
use super::laminate::Laminate;
use super::material::Material;
use crate::structure::modal_model::Component;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeNode {
    pub id: u32,
    pub xyz_m: [f64; 3],
}

/// Flat shell: 4 nodes (MITC4, counter-clockwise seen from the side its normal points to; either
/// winding works) or 3 nodes (MITC3). Membrane (plane stress) plus Reissner-Mindlin bending.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shell {
    pub id: u32,
    pub nodes: Vec<u32>,
    pub thickness_m: f64,
    /// Index into `FeModel::materials` (unused when `layup` is given).
    pub material: usize,
    /// An orthotropic or laminated section instead of the isotropic material.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layup: Option<ShellLayup>,
    #[serde(default)]
    pub key: String,
}

/// A shell's laminate and material axis (NASTRAN MAT8 / PCOMP semantics): the reference axis is
/// `axis_direction` (global) projected on the element, turned by `angle_deg` about its normal;
/// ply angles are measured from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShellLayup {
    /// Index into `FeModel::laminates`.
    pub laminate: usize,
    pub axis_direction: [f64; 3],
    pub angle_deg: f64,
}

/// Section properties of a 3-D Euler-Bernoulli beam. Local axes: x from end a to end b, y in
/// the plane of x and the orientation vector, z = x × y. `ei_y` resists bending in the local
/// x-z plane (deflection along z), `ei_z` bending in the x-y plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamSection {
    pub ea_n: f64,
    pub ei_y_n_m2: f64,
    pub ei_z_n_m2: f64,
    pub gj_n_m2: f64,
    pub mass_per_length_kg_m: f64,
    /// Mass moment of inertia per length about the beam axis (ρ I_p); 0 leaves torsion massless.
    #[serde(default)]
    pub polar_inertia_kg_m: f64,
}

impl BeamSection {
    pub fn validate(&self, key: &str) -> Result<(), FeError> {
        for (name, v) in [
            ("ea_n", self.ea_n),
            ("ei_y_n_m2", self.ei_y_n_m2),
            ("ei_z_n_m2", self.ei_z_n_m2),
            ("gj_n_m2", self.gj_n_m2),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(format!("{key}.{name}"), v, "must be finite and > 0"));
            }
        }
        for (name, v) in [
            ("mass_per_length_kg_m", self.mass_per_length_kg_m),
            ("polar_inertia_kg_m", self.polar_inertia_kg_m),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(format!("{key}.{name}"), v, "must be finite and >= 0"));
            }
        }
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Beam {
    pub id: u32,
    pub nodes: [u32; 2],
    pub section: BeamSection,
    /// A vector in the local x-y plane (not parallel to the beam).
    pub orientation: [f64; 3],
    /// Rigid offsets from each node to its beam end (global axes).
    pub offsets_m: [[f64; 3]; 2],
    #[serde(default)]
    pub key: String,
}

/// Rigid body at a node: mass at `offset_m` from the node, inertia tensor about its own centre
/// of mass in global axes `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` (products as tensor entries, i.e.
/// I_xy = −∫xy dm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointMass {
    pub node: u32,
    pub mass_kg: f64,
    pub offset_m: [f64; 3],
    pub inertia_kg_m2: [f64; 6],
    #[serde(default)]
    pub key: String,
}

/// Scalar spring from (node, component) to ground, or to a second (node, component).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spring {
    pub node: u32,
    pub component: Component,
    pub other: Option<(u32, Component)>,
    /// N/m for translations, N m/rad for rotations.
    pub stiffness: f64,
    #[serde(default)]
    pub key: String,
}

/// Single-point constraint: these components of this node are held at zero.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Constraint {
    pub node: u32,
    pub components: Vec<Component>,
    #[serde(default)]
    pub key: String,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FeModel {
    pub name: String,
    pub nodes: Vec<FeNode>,
    pub materials: Vec<Material>,
    /// Laminates (an orthotropic material is a one-ply laminate) that shells' `layup` names.
    #[serde(default)]
    pub laminates: Vec<Laminate>,
    pub shells: Vec<Shell>,
    pub beams: Vec<Beam>,
    pub masses: Vec<PointMass>,
    pub springs: Vec<Spring>,
    pub constraints: Vec<Constraint>,
}

/// Component index 0..6 in node DOF order (tx, ty, tz, rx, ry, rz).
pub fn component_dof(c: Component) -> usize {
    match c {
        Component::Tx => 0,
        Component::Ty => 1,
        Component::Tz => 2,
        Component::Rx => 3,
        Component::Ry => 4,
        Component::Rz => 5,
    }
}

pub const ALL_COMPONENTS: [Component; 6] = [
    Component::Tx,
    Component::Ty,
    Component::Tz,
    Component::Rx,
    Component::Ry,
    Component::Rz,
];

/// Node id → position in `FeModel::nodes`.
#[derive(Debug, Clone)]
pub struct NodeIndex {
    map: HashMap<u32, usize>,
    min: u32,
    max: u32,
}

impl NodeIndex {
    pub fn get(&self, id: u32) -> Option<usize> {
        self.map.get(&id).copied()
    }

    /// Position of `id`, or an error naming `field` and the id.
    pub fn require(&self, id: u32, field: &str) -> Result<usize, FeError> {
        self.get(id).ok_or_else(|| {
            invalid(
                field,
                id,
                format!("no node has this id (node ids {}..={})", self.min, self.max),
            )
        })
    }
}

fn key_or(key: &str, default: String) -> String {
    if key.is_empty() {
        default
    } else {
        key.to_string()
    }
}

impl FeModel {
    pub fn n_dofs(&self) -> usize {
        6 * self.nodes.len()
    }

    /// Index of node ids; fails on a duplicate id or a non-finite coordinate.
    pub fn node_index(&self) -> Result<NodeIndex, FeError> {
        let mut map = HashMap::with_capacity(self.nodes.len());
        for (i, n) in self.nodes.iter().enumerate() {
            if n.xyz_m.iter().any(|v| !v.is_finite()) {
                return Err(invalid(
                    format!("node {}", n.id),
                    format!("{:?}", n.xyz_m),
                    "coordinates must be finite",
                ));
            }
            if map.insert(n.id, i).is_some() {
                return Err(invalid(format!("node {}", n.id), n.id, "node id used twice"));
            }
        }
        let min = self.nodes.iter().map(|n| n.id).min().unwrap_or(0);
        let max = self.nodes.iter().map(|n| n.id).max().unwrap_or(0);
        Ok(NodeIndex { map, min, max })
    }

    /// Checks that need no element matrices: ids exist, properties are positive, no element
    /// uses a node twice. Zero-area and warped elements are found when their matrices are built.
    pub fn validate(&self) -> Result<NodeIndex, FeError> {
        if self.nodes.is_empty() {
            return Err(invalid("fe.nodes", "[]", "the model has no nodes"));
        }
        let idx = self.node_index()?;
        for (k, m) in self.materials.iter().enumerate() {
            m.validate(&format!("fe.materials[{}]", k + 1))?;
        }
        for (k, l) in self.laminates.iter().enumerate() {
            l.validate(&format!("fe.laminates[{}]", k + 1))?;
        }
        if self.shells.is_empty() && self.beams.is_empty() && self.springs.is_empty() {
            return Err(invalid("fe", "no elements", "add shells, beams or springs"));
        }
        for s in &self.shells {
            let key = key_or(&s.key, format!("shell {}", s.id));
            if s.nodes.len() != 3 && s.nodes.len() != 4 {
                return Err(invalid(
                    format!("{key}.nodes"),
                    format!("{:?}", s.nodes),
                    "a shell has 3 or 4 nodes",
                ));
            }
            for (a, &n) in s.nodes.iter().enumerate() {
                idx.require(n, &format!("{key}.nodes"))?;
                if s.nodes[..a].contains(&n) {
                    return Err(invalid(
                        format!("{key}.nodes"),
                        format!("{:?}", s.nodes),
                        format!("node {n} appears twice (zero-area element)"),
                    ));
                }
            }
            if !(s.thickness_m.is_finite() && s.thickness_m > 0.0) {
                return Err(invalid(
                    format!("{key}.thickness_m"),
                    s.thickness_m,
                    "must be finite and > 0",
                ));
            }
            match &s.layup {
                None if s.material >= self.materials.len() => {
                    return Err(invalid(format!("{key}.material"), s.material, "no such material"));
                }
                None => {}
                Some(l) => {
                    if l.laminate >= self.laminates.len() {
                        return Err(invalid(format!("{key}.laminate"), l.laminate, "no such laminate"));
                    }
                    let d = l.axis_direction;
                    if d.iter().any(|v| !v.is_finite()) || d.iter().all(|v| *v == 0.0) || !l.angle_deg.is_finite() {
                        return Err(invalid(
                            format!("{key}.material_axis"),
                            format!("{d:?}, {} deg", l.angle_deg),
                            "the material axis needs a finite, nonzero direction and a finite angle",
                        ));
                    }
                }
            }
        }
        for b in &self.beams {
            let key = key_or(&b.key, format!("beam {}", b.id));
            for &n in &b.nodes {
                idx.require(n, &format!("{key}.nodes"))?;
            }
            b.section.validate(&key)?;
            if b.orientation.iter().any(|v| !v.is_finite()) || b.orientation.iter().all(|v| *v == 0.0) {
                return Err(invalid(
                    format!("{key}.orientation"),
                    format!("{:?}", b.orientation),
                    "must be a finite non-zero vector",
                ));
            }
            if b.offsets_m.iter().flatten().any(|v| !v.is_finite()) {
                return Err(invalid(
                    format!("{key}.offsets"),
                    format!("{:?}", b.offsets_m),
                    "must be finite",
                ));
            }
        }
        for (k, m) in self.masses.iter().enumerate() {
            let key = key_or(&m.key, format!("mass {}", k + 1));
            idx.require(m.node, &format!("{key}.node"))?;
            if !(m.mass_kg.is_finite() && m.mass_kg >= 0.0) {
                return Err(invalid(format!("{key}.mass_kg"), m.mass_kg, "must be finite and >= 0"));
            }
            if m.offset_m.iter().chain(&m.inertia_kg_m2).any(|v| !v.is_finite()) {
                return Err(invalid(
                    format!("{key}.inertia_kg_m2"),
                    format!("{:?}", m.inertia_kg_m2),
                    "offset and inertia must be finite",
                ));
            }
            let i = &m.inertia_kg_m2;
            let tensor =
                nalgebra::DMatrix::from_row_slice(3, 3, &[i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2]]);
            let eig = crate::linalg::symmetric_eigenvalues(&tensor, &format!("{key}.inertia_kg_m2")).map_err(|e| {
                invalid(
                    format!("{key}.inertia_kg_m2"),
                    format!("{:?}", m.inertia_kg_m2),
                    e.to_string(),
                )
            })?;
            if eig.iter().any(|&e| e < -1e-12 * (i[0].abs() + i[1].abs() + i[2].abs())) {
                return Err(invalid(
                    format!("{key}.inertia_kg_m2"),
                    format!("{:?}", m.inertia_kg_m2),
                    "the inertia tensor must be positive semi-definite",
                ));
            }
        }
        for (k, s) in self.springs.iter().enumerate() {
            let key = key_or(&s.key, format!("spring {}", k + 1));
            idx.require(s.node, &format!("{key}.node"))?;
            if let Some((n, c)) = s.other {
                idx.require(n, &format!("{key}.node2"))?;
                if n == s.node && c == s.component {
                    return Err(invalid(
                        format!("{key}.node2"),
                        n,
                        "a spring cannot join a DOF to itself",
                    ));
                }
            }
            if !(s.stiffness.is_finite() && s.stiffness > 0.0) {
                return Err(invalid(
                    format!("{key}.stiffness"),
                    s.stiffness,
                    "must be finite and > 0",
                ));
            }
        }
        for (k, c) in self.constraints.iter().enumerate() {
            let key = key_or(&c.key, format!("constraint {}", k + 1));
            idx.require(c.node, &format!("{key}.nodes"))?;
        }
        Ok(idx)
    }

    /// Total mass by direct sum: ρ h A of the shells (exact planform area of each element),
    /// mass per length × length of the beams, and the point masses. The assembled M must give
    /// the same through rᵀ M r for a unit rigid translation r.
    pub fn mass_kg(&self) -> Result<f64, FeError> {
        let idx = self.node_index()?;
        let p = |id: u32| -> nalgebra::Vector3<f64> {
            let n = &self.nodes[idx.get(id).unwrap_or(0)];
            nalgebra::Vector3::from(n.xyz_m)
        };
        let mut total = 0.0;
        for s in &self.shells {
            let v: Vec<_> = s.nodes.iter().map(|&n| p(n)).collect();
            let area = if v.len() == 4 {
                0.5 * (v[2] - v[0]).cross(&(v[3] - v[1])).norm()
            } else {
                0.5 * (v[1] - v[0]).cross(&(v[2] - v[0])).norm()
            };
            let areal = match &s.layup {
                None => self.materials.get(s.material).map(|m| m.density_kg_m3).unwrap_or(0.0) * s.thickness_m,
                Some(l) => self
                    .laminates
                    .get(l.laminate)
                    .map(|lam| lam.abd(s.thickness_m, 1.0).mass_moments[0])
                    .unwrap_or(0.0),
            };
            total += areal * area;
        }
        for b in &self.beams {
            let a = p(b.nodes[0]) + nalgebra::Vector3::from(b.offsets_m[0]);
            let c = p(b.nodes[1]) + nalgebra::Vector3::from(b.offsets_m[1]);
            total += b.section.mass_per_length_kg_m * (c - a).norm();
        }
        total += self.masses.iter().map(|m| m.mass_kg).sum::<f64>();
        Ok(total)
    }
}

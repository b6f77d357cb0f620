//! The `[fe]` section of a case file: mesh generators, explicit nodes and elements, masses,
//! springs, constraints and solver settings, turned into an `FeModel` and `ModalSettings`.
//! Every error names the case key path (`fe.trapezoid_plates[1].thickness_m`, 1-based).
//!
//! ```toml
//! [fe]
//! damping_ratio = 0.02
//! output_nodes = [[1, 100]]            # id ranges written to the modal model (all when absent)
//! [[fe.materials]]
//! name = "aluminium"
//! youngs_modulus_pa = 71e9
//! poisson_ratio = 0.33
//! density_kg_m3 = 2700.0
//! [[fe.trapezoid_plates]]              # or [[fe.rectangular_plates]], [[fe.nodes]] + [[fe.shells]]
//! root_chord_m = 2.54
//! tip_chord_m = 1.27
//! span_m = 2.54
//! le_sweep_deg = 14.04
//! thickness_m = 0.01
//! material = "aluminium"
//! elements_chordwise = 9
//! elements_spanwise = 9
//! [[fe.constraints]]
//! y_m = 0.0                            # every node on y = 0 (or nodes = [...], node_range = [a, b])
//! components = "123456"                # NASTRAN digits, or ["tz", "rx", ...]
//! ```

use serde::{Deserialize, Serialize};
use std::collections::HashMap;

use super::eigen::EigenSettings;
use super::error::{invalid, FeError};
use super::generators::{BeamLine, TrapezoidMesh};
use super::laminate::{Laminate, OrthotropicMaterial, Ply};
use super::material::Material;
use super::mesh::{
    Beam, BeamSection, Constraint, FeModel, FeNode, PointMass, Shell, ShellLayup, Spring, ALL_COMPONENTS,
};
use super::modal::{ModalOutput, ModalSettings};
use super::thickness::{read_csv, ThicknessField, ThicknessTable};
use crate::structure::modal_model::Component;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeSection {
    /// Modal damping ratio of every mode (`structure.damping_ratio` overrides it).
    #[serde(default = "d_damping")]
    pub damping_ratio: f64,
    /// Per-mode damping ratios (the last one repeats); replaces `damping_ratio` when given.
    #[serde(default)]
    pub damping_ratios: Vec<f64>,
    /// Accept zero-frequency (rigid-body) modes of a free or partly free structure.
    #[serde(default)]
    pub rigid_body_modes: bool,
    /// Remove DOFs that carry neither stiffness nor mass (NASTRAN's AUTOSPC).
    #[serde(default = "d_true")]
    pub auto_constrain: bool,
    /// Shift of the shift-invert solve, σ = −(2π shift_hz)² (default 0, or 1 Hz with rigid modes).
    #[serde(default)]
    pub shift_hz: Option<f64>,
    #[serde(default)]
    pub tolerance: Option<f64>,
    #[serde(default)]
    pub max_iterations: Option<usize>,
    #[serde(default)]
    pub block_size: Option<usize>,
    /// Node id ranges [first, last] written to the modal model (all nodes when empty).
    #[serde(default)]
    pub output_nodes: Vec<[u32; 2]>,
    /// Components written to the modal model (all six when empty).
    #[serde(default)]
    pub output_components: Vec<Component>,
    #[serde(default)]
    pub materials: Vec<Material>,
    /// NASTRAN MAT8-like orthotropic plate materials (names shared with `materials`).
    #[serde(default)]
    pub orthotropic_materials: Vec<OrthotropicMaterial>,
    /// Ply lists (PCOMP-like), bottom surface up.
    #[serde(default)]
    pub laminates: Vec<LaminateEntry>,
    #[serde(default)]
    pub beam_sections: Vec<NamedBeamSection>,
    #[serde(default)]
    pub trapezoid_plates: Vec<TrapezoidPlateEntry>,
    #[serde(default)]
    pub rectangular_plates: Vec<RectangularPlateEntry>,
    #[serde(default)]
    pub nodes: Vec<NodeEntry>,
    #[serde(default)]
    pub shells: Vec<ShellEntry>,
    #[serde(default)]
    pub beam_lines: Vec<BeamLineEntry>,
    #[serde(default)]
    pub beams: Vec<BeamEntry>,
    #[serde(default)]
    pub masses: Vec<MassEntry>,
    #[serde(default)]
    pub springs: Vec<SpringEntry>,
    #[serde(default)]
    pub constraints: Vec<ConstraintEntry>,
}

fn d_damping() -> f64 {
    0.02
}
fn d_true() -> bool {
    true
}
fn d_one() -> u32 {
    1
}
fn d_up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedBeamSection {
    pub name: String,
    pub ea_n: f64,
    pub ei_y_n_m2: f64,
    pub ei_z_n_m2: f64,
    pub gj_n_m2: f64,
    pub mass_per_length_kg_m: f64,
    #[serde(default)]
    pub polar_inertia_kg_m: f64,
}

/// Trapezoidal planform in the x-y plane: root chord along x at y = origin y, span along y.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrapezoidPlateEntry {
    pub root_chord_m: f64,
    pub tip_chord_m: f64,
    pub span_m: f64,
    /// Leading-edge sweep (tip leading edge at x = span · tan Λ); or give `tip_le_offset_m`. The aero
    /// surface's spelling `sweep_le_deg` is accepted too.
    #[serde(default, alias = "sweep_le_deg")]
    pub le_sweep_deg: Option<f64>,
    #[serde(default)]
    pub tip_le_offset_m: Option<f64>,
    /// Uniform thickness; or give `thickness_table` or `thickness_csv`.
    #[serde(default)]
    pub thickness_m: Option<f64>,
    /// Thickness over chord fraction × span fraction (in m, or t/c times the local chord).
    #[serde(default)]
    pub thickness_table: Option<ThicknessTable>,
    /// CSV of `element_id, thickness_m` rows (relative to the case file).
    #[serde(default)]
    pub thickness_csv: Option<String>,
    /// Isotropic or orthotropic material (or give `laminate`).
    #[serde(default)]
    pub material: Option<String>,
    #[serde(default)]
    pub laminate: Option<String>,
    /// Material reference direction (global), projected on each element (default global x).
    #[serde(default = "d_x")]
    pub material_axis: [f64; 3],
    /// The material axis turned from the projected reference direction about the normal.
    #[serde(default)]
    pub material_angle_deg: f64,
    pub elements_chordwise: usize,
    pub elements_spanwise: usize,
    #[serde(default)]
    pub origin_m: [f64; 3],
    /// Split every quad into two MITC3 triangles.
    #[serde(default)]
    pub triangles: bool,
    #[serde(default = "d_one")]
    pub first_node_id: u32,
    #[serde(default = "d_one")]
    pub first_element_id: u32,
}

/// What a plate or shell is made of: an isotropic or orthotropic `material`, or a `laminate`,
/// with the material axis (NASTRAN MAT8 / PCOMP: ply angles from it).
pub struct SectionRef<'a> {
    pub material: &'a Option<String>,
    pub laminate: &'a Option<String>,
    pub material_axis: [f64; 3],
    pub material_angle_deg: f64,
}

macro_rules! section_ref {
    ($e:expr) => {
        SectionRef {
            material: &$e.material,
            laminate: &$e.laminate,
            material_axis: $e.material_axis,
            material_angle_deg: $e.material_angle_deg,
        }
    };
}

fn d_x() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

/// `[[fe.laminates]]`: plies from the bottom surface up; `symmetric` mirrors them (PCOMP LAM=SYM).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaminateEntry {
    pub name: String,
    pub plies: Vec<PlyEntry>,
    #[serde(default)]
    pub symmetric: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlyEntry {
    /// An orthotropic material's name.
    pub material: String,
    pub thickness_m: f64,
    #[serde(default)]
    pub angle_deg: f64,
}

/// Rectangle `length_x_m` × `width_y_m` in the x-y plane from `origin_m`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectangularPlateEntry {
    pub length_x_m: f64,
    pub width_y_m: f64,
    /// Uniform thickness; or give `thickness_table` or `thickness_csv`.
    #[serde(default)]
    pub thickness_m: Option<f64>,
    /// Thickness over x fraction × y fraction (in m, or t/c times length_x_m).
    #[serde(default)]
    pub thickness_table: Option<ThicknessTable>,
    /// CSV of `element_id, thickness_m` rows (relative to the case file).
    #[serde(default)]
    pub thickness_csv: Option<String>,
    /// Isotropic or orthotropic material (or give `laminate`).
    #[serde(default)]
    pub material: Option<String>,
    #[serde(default)]
    pub laminate: Option<String>,
    /// Material reference direction (global), projected on each element (default global x).
    #[serde(default = "d_x")]
    pub material_axis: [f64; 3],
    /// The material axis turned from the projected reference direction about the normal.
    #[serde(default)]
    pub material_angle_deg: f64,
    pub elements_x: usize,
    pub elements_y: usize,
    #[serde(default)]
    pub origin_m: [f64; 3],
    #[serde(default)]
    pub triangles: bool,
    #[serde(default = "d_one")]
    pub first_node_id: u32,
    #[serde(default = "d_one")]
    pub first_element_id: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeEntry {
    pub id: u32,
    pub x_m: f64,
    pub y_m: f64,
    #[serde(default)]
    pub z_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShellEntry {
    #[serde(default)]
    pub id: Option<u32>,
    pub nodes: Vec<u32>,
    /// Optional with a laminate (its total thickness); plies scale with it otherwise.
    #[serde(default)]
    pub thickness_m: Option<f64>,
    /// Isotropic or orthotropic material (or give `laminate`).
    #[serde(default)]
    pub material: Option<String>,
    #[serde(default)]
    pub laminate: Option<String>,
    /// Material reference direction (global), projected on each element (default global x).
    #[serde(default = "d_x")]
    pub material_axis: [f64; 3],
    /// The material axis turned from the projected reference direction about the normal.
    #[serde(default)]
    pub material_angle_deg: f64,
}

/// Beams from node `start_node` to node `end_node` with `n_elements − 1` new nodes between.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamLineEntry {
    pub start_node: u32,
    pub end_node: u32,
    pub n_elements: usize,
    pub section: String,
    /// First id of the new interior nodes (they must not clash with other nodes).
    pub first_node_id: u32,
    #[serde(default = "d_one")]
    pub first_element_id: u32,
    #[serde(default = "d_up")]
    pub orientation: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamEntry {
    #[serde(default)]
    pub id: Option<u32>,
    pub nodes: [u32; 2],
    pub section: String,
    #[serde(default = "d_up")]
    pub orientation: [f64; 3],
    #[serde(default)]
    pub offset_a_m: [f64; 3],
    #[serde(default)]
    pub offset_b_m: [f64; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassEntry {
    pub node: u32,
    pub mass_kg: f64,
    #[serde(default)]
    pub offset_m: [f64; 3],
    /// [Ixx, Iyy, Izz] or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the mass centre (kg m²).
    #[serde(default)]
    pub inertia_kg_m2: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringEntry {
    pub node: u32,
    pub component: Component,
    /// N/m (translation) or N m/rad (rotation).
    pub stiffness: f64,
    #[serde(default)]
    pub node2: Option<u32>,
    #[serde(default)]
    pub component2: Option<Component>,
}

/// Components as NASTRAN digits ("123456", "16") or names (["tx", "rz"]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ComponentsSpec {
    Digits(String),
    Names(Vec<Component>),
}

/// Nodes selected by ids, an id range, and/or coordinates (all given criteria must hold).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintEntry {
    #[serde(default)]
    pub nodes: Vec<u32>,
    #[serde(default)]
    pub node_range: Option<[u32; 2]>,
    #[serde(default)]
    pub x_m: Option<f64>,
    #[serde(default)]
    pub y_m: Option<f64>,
    #[serde(default)]
    pub z_m: Option<f64>,
    pub components: ComponentsSpec,
}

impl ComponentsSpec {
    fn resolve(&self, key: &str) -> Result<Vec<Component>, FeError> {
        match self {
            ComponentsSpec::Names(v) if v.is_empty() => Err(invalid(key, "[]", "name at least one component")),
            ComponentsSpec::Names(v) => Ok(v.clone()),
            ComponentsSpec::Digits(s) => {
                let mut out = Vec::new();
                for ch in s.chars() {
                    let d = ch.to_digit(10).filter(|d| (1..=6).contains(d)).ok_or_else(|| {
                        invalid(
                            key,
                            format!("\"{s}\""),
                            "digits 1-6 (NASTRAN: 1-3 translations, 4-6 rotations) or a list like [\"tz\", \"rx\"]",
                        )
                    })?;
                    out.push(ALL_COMPONENTS[d as usize - 1]);
                }
                if out.is_empty() {
                    return Err(invalid(key, "\"\"", "name at least one component"));
                }
                Ok(out)
            }
        }
    }
}

/// What the case asks of the FE stage.
#[derive(Debug, Clone)]
pub struct FeCase {
    pub model: FeModel,
    pub settings: ModalSettings,
    pub output: ModalOutput,
    pub damping_ratios: Vec<f64>,
}

fn finite_positive(key: &str, v: f64) -> Result<(), FeError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "must be finite and > 0"))
    }
}

/// A generator's thickness from its three exclusive keys; a CSV path is relative to `base_dir`.
fn thickness_field(
    key: &str,
    uniform: Option<f64>,
    table: &Option<ThicknessTable>,
    csv: &Option<String>,
    base_dir: Option<&std::path::Path>,
) -> Result<ThicknessField, FeError> {
    match (uniform, table, csv) {
        (Some(t), None, None) => Ok(ThicknessField::Uniform(t)),
        (None, Some(tab), None) => tab.field(&format!("{key}.thickness_table")),
        (None, None, Some(path)) => {
            let p = std::path::Path::new(path);
            let full = match base_dir {
                Some(d) if p.is_relative() => d.join(p),
                _ => p.to_path_buf(),
            };
            Ok(ThicknessField::PerElement(read_csv(
                &full,
                &format!("{key}.thickness_csv"),
            )?))
        }
        (None, None, None) => Err(invalid(
            format!("{key}.thickness_m"),
            "(none)",
            "give the thickness: thickness_m, a thickness_table or a thickness_csv",
        )),
        _ => Err(invalid(
            format!("{key}.thickness_m"),
            uniform
                .map(|t| t.to_string())
                .unwrap_or_else(|| "(table or csv)".into()),
            "give one of thickness_m, thickness_table and thickness_csv",
        )),
    }
}

impl FeSection {
    /// Build the model; `n_modes` comes from `[structure]`.
    pub fn build(&self, name: &str, n_modes: usize) -> Result<FeCase, FeError> {
        self.build_in(name, n_modes, None)
    }

    /// As `build`, with files the section names (thickness CSVs) relative to `base_dir`.
    pub fn build_in(&self, name: &str, n_modes: usize, base_dir: Option<&std::path::Path>) -> Result<FeCase, FeError> {
        let mut materials: HashMap<&str, usize> = HashMap::new();
        for (k, m) in self.materials.iter().enumerate() {
            let key = format!("fe.materials[{}]", k + 1);
            m.validate(&key)?;
            if materials.insert(m.name.as_str(), k).is_some() {
                return Err(invalid(format!("{key}.name"), &m.name, "material name used twice"));
            }
        }
        // orthotropic materials, each also a one-ply laminate (its thickness the shell's)
        let mut ortho: HashMap<&str, usize> = HashMap::new();
        for (k, m) in self.orthotropic_materials.iter().enumerate() {
            let key = format!("fe.orthotropic_materials[{}]", k + 1);
            m.validate(&key)?;
            if materials.contains_key(m.name.as_str()) || ortho.insert(m.name.as_str(), k).is_some() {
                return Err(invalid(format!("{key}.name"), &m.name, "material name used twice"));
            }
        }
        let mut laminates: Vec<Laminate> = self
            .orthotropic_materials
            .iter()
            .map(|m| Laminate {
                name: m.name.clone(),
                plies: vec![Ply {
                    material: m.clone(),
                    thickness_m: 1.0,
                    angle_deg: 0.0,
                }],
            })
            .collect();
        let mut laminate_names: HashMap<&str, usize> = HashMap::new();
        for (k, l) in self.laminates.iter().enumerate() {
            let key = format!("fe.laminates[{}]", k + 1);
            let mut plies = Vec::new();
            for (i, p) in l.plies.iter().enumerate() {
                let pk = format!("{key}.plies[{}]", i + 1);
                let Some(&m) = ortho.get(p.material.as_str()) else {
                    return Err(invalid(
                        format!("{pk}.material"),
                        format!("\"{}\"", p.material),
                        "no such orthotropic material in [[fe.orthotropic_materials]]",
                    ));
                };
                plies.push(Ply {
                    material: self.orthotropic_materials[m].clone(),
                    thickness_m: p.thickness_m,
                    angle_deg: p.angle_deg,
                });
            }
            if l.symmetric {
                let mirror: Vec<Ply> = plies.iter().rev().cloned().collect();
                plies.extend(mirror);
            }
            let lam = Laminate {
                name: l.name.clone(),
                plies,
            };
            lam.validate(&key)?;
            if laminate_names.insert(l.name.as_str(), laminates.len()).is_some() {
                return Err(invalid(format!("{key}.name"), &l.name, "laminate name used twice"));
            }
            laminates.push(lam);
        }
        let material = |name: &str, key: &str| -> Result<usize, FeError> {
            materials.get(name).copied().ok_or_else(|| {
                invalid(
                    key,
                    format!("\"{name}\""),
                    format!(
                        "no such material (defined: {})",
                        self.materials
                            .iter()
                            .map(|m| m.name.as_str())
                            .chain(self.orthotropic_materials.iter().map(|m| m.name.as_str()))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
        };
        // (isotropic material index, layup, the laminate's own thickness when it has one)
        let section_of = |r: &SectionRef, key: &str| -> Result<(usize, Option<ShellLayup>, Option<f64>), FeError> {
            let layup = |laminate: usize| ShellLayup {
                laminate,
                axis_direction: r.material_axis,
                angle_deg: r.material_angle_deg,
            };
            match (r.material, r.laminate) {
                (Some(m), None) => match ortho.get(m.as_str()) {
                    Some(&k) => Ok((0, Some(layup(k)), None)),
                    None => Ok((material(m, &format!("{key}.material"))?, None, None)),
                },
                (None, Some(l)) => match laminate_names.get(l.as_str()) {
                    Some(&k) => Ok((0, Some(layup(k)), Some(laminates[k].thickness_m()))),
                    None => Err(invalid(
                        format!("{key}.laminate"),
                        format!("\"{l}\""),
                        "no such laminate in [[fe.laminates]]",
                    )),
                },
                (Some(m), Some(_)) => Err(invalid(
                    format!("{key}.laminate"),
                    format!("material \"{m}\" too"),
                    "give material or laminate, not both",
                )),
                (None, None) => Err(invalid(
                    format!("{key}.material"),
                    "(none)",
                    "give the material (isotropic or orthotropic) or a laminate",
                )),
            }
        };
        let mut sections: HashMap<&str, BeamSection> = HashMap::new();
        for (k, s) in self.beam_sections.iter().enumerate() {
            let key = format!("fe.beam_sections[{}]", k + 1);
            let sec = BeamSection {
                ea_n: s.ea_n,
                ei_y_n_m2: s.ei_y_n_m2,
                ei_z_n_m2: s.ei_z_n_m2,
                gj_n_m2: s.gj_n_m2,
                mass_per_length_kg_m: s.mass_per_length_kg_m,
                polar_inertia_kg_m: s.polar_inertia_kg_m,
            };
            sec.validate(&key)?;
            if sections.insert(s.name.as_str(), sec).is_some() {
                return Err(invalid(format!("{key}.name"), &s.name, "section name used twice"));
            }
        }
        let section = |name: &str, key: &str| -> Result<BeamSection, FeError> {
            sections.get(name).cloned().ok_or_else(|| {
                invalid(
                    key,
                    format!("\"{name}\""),
                    "no such beam section in [[fe.beam_sections]]",
                )
            })
        };

        let mut model = FeModel {
            name: name.to_string(),
            materials: self.materials.clone(),
            laminates: laminates.clone(),
            ..Default::default()
        };
        // Where each node id came from, to name both sides of a clash.
        let mut origin: HashMap<u32, String> = HashMap::new();
        fn add_nodes(
            origin: &mut HashMap<u32, String>,
            model: &mut FeModel,
            nodes: Vec<FeNode>,
            key: &str,
        ) -> Result<(), FeError> {
            for n in nodes {
                if let Some(first) = origin.get(&n.id) {
                    return Err(invalid(
                        format!("{key}.first_node_id"),
                        n.id,
                        format!("node id {} is already used by {first}", n.id),
                    ));
                }
                origin.insert(n.id, key.to_string());
                model.nodes.push(n);
            }
            Ok(())
        }
        for (k, p) in self.trapezoid_plates.iter().enumerate() {
            let key = format!("fe.trapezoid_plates[{}]", k + 1);
            let offset = match (p.le_sweep_deg, p.tip_le_offset_m) {
                (Some(_), Some(_)) => {
                    return Err(invalid(
                        format!("{key}.tip_le_offset_m"),
                        p.tip_le_offset_m.unwrap_or(0.0),
                        "give le_sweep_deg or tip_le_offset_m, not both",
                    ))
                }
                (Some(deg), None) => {
                    if !(deg.is_finite() && deg.abs() < 89.0) {
                        return Err(invalid(format!("{key}.le_sweep_deg"), deg, "must be in (-89, 89)"));
                    }
                    p.span_m * deg.to_radians().tan()
                }
                (None, Some(off)) => off,
                (None, None) => 0.0,
            };
            let (mat, layup, lam_t) = section_of(&section_ref!(p), &key)?;
            // a laminate's own thickness, unless a thickness key is given
            let own_t = lam_t.filter(|_| p.thickness_table.is_none() && p.thickness_csv.is_none());
            let mesh = TrapezoidMesh {
                origin_m: p.origin_m,
                root_chord_m: p.root_chord_m,
                tip_chord_m: p.tip_chord_m,
                span_m: p.span_m,
                tip_le_offset_m: offset,
                elements_chordwise: p.elements_chordwise,
                elements_spanwise: p.elements_spanwise,
                thickness: thickness_field(
                    &key,
                    p.thickness_m.or(own_t),
                    &p.thickness_table,
                    &p.thickness_csv,
                    base_dir,
                )?,
                material: mat,
                layup,
                triangles: p.triangles,
                first_node_id: p.first_node_id,
                first_element_id: p.first_element_id,
            };
            let (nodes, shells) = mesh.build(&key)?;
            add_nodes(&mut origin, &mut model, nodes, &key)?;
            model.shells.extend(shells);
        }
        for (k, p) in self.rectangular_plates.iter().enumerate() {
            let key = format!("fe.rectangular_plates[{}]", k + 1);
            finite_positive(&format!("{key}.length_x_m"), p.length_x_m)?;
            finite_positive(&format!("{key}.width_y_m"), p.width_y_m)?;
            let (mat, layup, lam_t) = section_of(&section_ref!(p), &key)?;
            let own_t = lam_t.filter(|_| p.thickness_table.is_none() && p.thickness_csv.is_none());
            let mesh = TrapezoidMesh {
                origin_m: p.origin_m,
                root_chord_m: p.length_x_m,
                tip_chord_m: p.length_x_m,
                span_m: p.width_y_m,
                tip_le_offset_m: 0.0,
                elements_chordwise: p.elements_x,
                elements_spanwise: p.elements_y,
                thickness: thickness_field(
                    &key,
                    p.thickness_m.or(own_t),
                    &p.thickness_table,
                    &p.thickness_csv,
                    base_dir,
                )?,
                material: mat,
                layup,
                triangles: p.triangles,
                first_node_id: p.first_node_id,
                first_element_id: p.first_element_id,
            };
            let (nodes, shells) = mesh.build(&key).map_err(|e| {
                rename(
                    e,
                    &[
                        ("elements_chordwise", "elements_x"),
                        ("elements_spanwise", "elements_y"),
                    ],
                )
            })?;
            add_nodes(&mut origin, &mut model, nodes, &key)?;
            model.shells.extend(shells);
        }
        for (k, n) in self.nodes.iter().enumerate() {
            let key = format!("fe.nodes[{}]", k + 1);
            if ![n.x_m, n.y_m, n.z_m].iter().all(|v| v.is_finite()) {
                return Err(invalid(
                    format!("{key}.x_m"),
                    format!("[{}, {}, {}]", n.x_m, n.y_m, n.z_m),
                    "coordinates must be finite",
                ));
            }
            if let Some(first) = origin.get(&n.id) {
                return Err(invalid(
                    format!("{key}.id"),
                    n.id,
                    format!("node id already used by {first}"),
                ));
            }
            origin.insert(n.id, key.clone());
            model.nodes.push(FeNode {
                id: n.id,
                xyz_m: [n.x_m, n.y_m, n.z_m],
            });
        }
        let next_element_id = |model: &FeModel| {
            model
                .shells
                .iter()
                .map(|s| s.id)
                .chain(model.beams.iter().map(|b| b.id))
                .max()
                .unwrap_or(0)
                + 1
        };
        for (k, s) in self.shells.iter().enumerate() {
            let key = format!("fe.shells[{}]", k + 1);
            let (mat, layup, lam_t) = section_of(&section_ref!(s), &key)?;
            let thickness_m = s
                .thickness_m
                .or(lam_t)
                .ok_or_else(|| invalid(format!("{key}.thickness_m"), "(none)", "give the shell's thickness"))?;
            finite_positive(&format!("{key}.thickness_m"), thickness_m)?;
            let id = s.id.unwrap_or_else(|| next_element_id(&model));
            model.shells.push(Shell {
                id,
                nodes: s.nodes.clone(),
                thickness_m,
                material: mat,
                layup,
                key,
            });
        }
        let position = |model: &FeModel, id: u32, key: &str| -> Result<[f64; 3], FeError> {
            model.nodes.iter().find(|n| n.id == id).map(|n| n.xyz_m).ok_or_else(|| {
                invalid(
                    key,
                    id,
                    "no node has this id (beam lines join existing nodes; define them first)",
                )
            })
        };
        for (k, l) in self.beam_lines.iter().enumerate() {
            let key = format!("fe.beam_lines[{}]", k + 1);
            let line = BeamLine {
                start: (
                    l.start_node,
                    position(&model, l.start_node, &format!("{key}.start_node"))?,
                ),
                end: (l.end_node, position(&model, l.end_node, &format!("{key}.end_node"))?),
                n_elements: l.n_elements,
                first_node_id: l.first_node_id,
                first_element_id: l.first_element_id,
                section: section(&l.section, &format!("{key}.section"))?,
                orientation: l.orientation,
            };
            let (nodes, beams) = line.build(&key)?;
            add_nodes(&mut origin, &mut model, nodes, &key)?;
            model.beams.extend(beams);
        }
        for (k, b) in self.beams.iter().enumerate() {
            let key = format!("fe.beams[{}]", k + 1);
            let id = b.id.unwrap_or_else(|| next_element_id(&model));
            model.beams.push(Beam {
                id,
                nodes: b.nodes,
                section: section(&b.section, &format!("{key}.section"))?,
                orientation: b.orientation,
                offsets_m: [b.offset_a_m, b.offset_b_m],
                key,
            });
        }
        for (k, m) in self.masses.iter().enumerate() {
            let key = format!("fe.masses[{}]", k + 1);
            let i = &m.inertia_kg_m2;
            let inertia = match i.len() {
                0 => [0.0; 6],
                3 => [i[0], i[1], i[2], 0.0, 0.0, 0.0],
                6 => [i[0], i[1], i[2], i[3], i[4], i[5]],
                _ => {
                    return Err(invalid(
                        format!("{key}.inertia_kg_m2"),
                        format!("{i:?}"),
                        "give [Ixx, Iyy, Izz] or [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]",
                    ))
                }
            };
            model.masses.push(PointMass {
                node: m.node,
                mass_kg: m.mass_kg,
                offset_m: m.offset_m,
                inertia_kg_m2: inertia,
                key,
            });
        }
        for (k, s) in self.springs.iter().enumerate() {
            let key = format!("fe.springs[{}]", k + 1);
            let other = match (s.node2, s.component2) {
                (Some(n), c) => Some((n, c.unwrap_or(s.component))),
                (None, Some(c)) => return Err(invalid(format!("{key}.component2"), c.name(), "needs node2")),
                (None, None) => None,
            };
            model.springs.push(Spring {
                node: s.node,
                component: s.component,
                other,
                stiffness: s.stiffness,
                key,
            });
        }
        // Constraints: select nodes, then expand.
        let extent = model
            .nodes
            .iter()
            .flat_map(|n| n.xyz_m.iter().map(|v| v.abs()))
            .fold(1.0, f64::max);
        let tol = 1e-9 * extent;
        for (k, c) in self.constraints.iter().enumerate() {
            let key = format!("fe.constraints[{}]", k + 1);
            let components = c.components.resolve(&format!("{key}.components"))?;
            for &id in &c.nodes {
                if !model.nodes.iter().any(|n| n.id == id) {
                    return Err(invalid(format!("{key}.nodes"), id, "no node has this id"));
                }
            }
            let selects_by_list = !c.nodes.is_empty();
            let has_filter = c.node_range.is_some() || c.x_m.is_some() || c.y_m.is_some() || c.z_m.is_some();
            if !selects_by_list && !has_filter {
                return Err(invalid(
                    format!("{key}.nodes"),
                    "[]",
                    "select nodes with nodes = [...], node_range = [a, b] or x_m / y_m / z_m",
                ));
            }
            let mut selected = Vec::new();
            for n in &model.nodes {
                let in_list = !selects_by_list || c.nodes.contains(&n.id);
                let in_range = c.node_range.is_none_or(|[a, b]| n.id >= a && n.id <= b);
                let at = |want: Option<f64>, d: usize| want.is_none_or(|v| (n.xyz_m[d] - v).abs() <= tol);
                if in_list && in_range && at(c.x_m, 0) && at(c.y_m, 1) && at(c.z_m, 2) {
                    selected.push(n.id);
                }
            }
            if selected.is_empty() {
                return Err(invalid(key, "no nodes", "the selection matches no node"));
            }
            for id in selected {
                model.constraints.push(Constraint {
                    node: id,
                    components: components.clone(),
                    key: key.clone(),
                });
            }
        }
        // Output selection.
        let mut output_nodes = Vec::new();
        for (k, [a, b]) in self.output_nodes.iter().enumerate() {
            let before = output_nodes.len();
            output_nodes.extend(model.nodes.iter().map(|n| n.id).filter(|id| id >= a && id <= b));
            if output_nodes.len() == before {
                return Err(invalid(
                    format!("fe.output_nodes[{}]", k + 1),
                    format!("[{a}, {b}]"),
                    "no node in this range",
                ));
            }
        }
        // Settings.
        let mut eigen = EigenSettings::default();
        if let Some(f) = self.shift_hz {
            if !(f.is_finite() && f >= 0.0) {
                return Err(invalid(
                    "fe.shift_hz",
                    f,
                    "must be finite and >= 0 (the shift is -(2 pi f)^2)",
                ));
            }
            eigen.shift = -(2.0 * std::f64::consts::PI * f).powi(2);
        }
        if let Some(t) = self.tolerance {
            if !(t.is_finite() && t > 0.0 && t < 1e-2) {
                return Err(invalid("fe.tolerance", t, "must be in (0, 1e-2)"));
            }
            eigen.tolerance = t;
        }
        if let Some(i) = self.max_iterations {
            if i == 0 {
                return Err(invalid("fe.max_iterations", i, "must be >= 1"));
            }
            eigen.max_iterations = i;
        }
        if let Some(b) = self.block_size {
            if !(1..=64).contains(&b) {
                return Err(invalid("fe.block_size", b, "must be in 1..=64"));
            }
            eigen.block_size = b;
        }
        let damping_ratios = if self.damping_ratios.is_empty() {
            vec![self.damping_ratio]
        } else {
            self.damping_ratios.clone()
        };
        for (k, z) in damping_ratios.iter().enumerate() {
            if !(z.is_finite() && (0.0..1.0).contains(z)) {
                let key = if self.damping_ratios.is_empty() {
                    "fe.damping_ratio".to_string()
                } else {
                    format!("fe.damping_ratios[{}]", k + 1)
                };
                return Err(invalid(key, z, "must be in [0, 1)"));
            }
        }
        Ok(FeCase {
            model,
            settings: ModalSettings {
                n_modes,
                rigid_body_modes: self.rigid_body_modes,
                auto_constrain: self.auto_constrain,
                eigen,
            },
            output: ModalOutput {
                nodes: output_nodes,
                components: self.output_components.clone(),
            },
            damping_ratios,
        })
    }
}

/// Rename generator field names to the case's for the rectangle entry.
fn rename(e: FeError, pairs: &[(&str, &str)]) -> FeError {
    match e {
        FeError::Invalid { field, value, reason } => {
            let mut f = field;
            for (a, b) in pairs {
                f = f.replace(a, b);
            }
            FeError::Invalid {
                field: f,
                value,
                reason,
            }
        }
        other => other,
    }
}

#[cfg(test)]
mod spelling_tests {
    use super::TrapezoidPlateEntry;

    /// `sweep_le_deg` (the aero surface's key) and `le_sweep_deg` give the same plate.
    #[test]
    fn both_sweep_spellings_read_the_same() {
        let base =
            "root_chord_m = 0.6\ntip_chord_m = 0.35\nspan_m = 1.0\nelements_chordwise = 8\nelements_spanwise = 12\n";
        let a: TrapezoidPlateEntry = toml::from_str(&format!("{base}le_sweep_deg = 20.0\n")).unwrap();
        let b: TrapezoidPlateEntry = toml::from_str(&format!("{base}sweep_le_deg = 20.0\n")).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.le_sweep_deg, Some(20.0));
    }
}

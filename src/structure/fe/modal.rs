//! Modal analysis of an FE model: assemble, solve K φ = ω² M φ for the lowest modes, and hand
//! the result on as the `ModalModel` the rig, the FMUs and the later stages consume.
//!
//! Shapes are mass-normalised (φᵀ M φ = 1 kg, so `modal_mass_kg` = 1). Per mode the report also
//! gives the effective masses Γ_d² with Γ_d = φᵀ M r_d for the unit rigid translation r_d
//! (their sums over all modes tend to the total mass) and the generalised mass the shape would
//! have if scaled to a peak translation of 1 m.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::assemble::{assemble, Assembled};
use super::eigen::{dense, lanczos, EigenSettings};
use super::error::{invalid, FeError};
use super::mesh::{component_dof, FeModel};
use crate::structure::modal_model::{Component, ModalModel, Mode, Node, MODAL_MODEL_FORMAT};

/// What to solve for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModalSettings {
    pub n_modes: usize,
    /// Accept zero-frequency modes (a free or partly free structure); shifts below zero.
    pub rigid_body_modes: bool,
    /// Remove DOFs that carry neither stiffness nor mass (e.g. shell drilling rotations).
    pub auto_constrain: bool,
    pub eigen: EigenSettings,
}

impl Default for ModalSettings {
    fn default() -> Self {
        ModalSettings {
            n_modes: 12,
            rigid_body_modes: false,
            auto_constrain: true,
            eigen: EigenSettings::default(),
        }
    }
}

/// Modes over the full DOF list (6 per node, constrained DOFs zero).
#[derive(Debug, Clone)]
pub struct FeModes {
    pub frequencies_hz: Vec<f64>,
    pub omega2: Vec<f64>,
    /// 6·n_nodes × n_modes, mass-normalised.
    pub shapes: DMatrix<f64>,
    /// Γ_d² per mode for d = x, y, z (kg).
    pub effective_mass_kg: Vec<[f64; 3]>,
    pub assembled: Assembled,
    pub method: String,
    pub iterations: usize,
}

/// Assemble and solve.
pub fn modal_analysis(model: &FeModel, settings: &ModalSettings) -> Result<FeModes, FeError> {
    let asm = assemble(model, settings.auto_constrain)?;
    let n = asm.dof_map.n_free();
    if n == 0 {
        return Err(invalid("fe.constraints", "every DOF", "no DOF is left free"));
    }
    if settings.n_modes == 0 || settings.n_modes > n {
        return Err(invalid(
            "structure.n_modes",
            settings.n_modes,
            format!("must be in 1..={n} (the model's free DOFs)"),
        ));
    }
    let mut eigen = settings.eigen;
    if settings.rigid_body_modes {
        if eigen.shift == 0.0 {
            eigen.shift = -(2.0 * std::f64::consts::PI).powi(2); // −(2π · 1 Hz)²
        }
        eigen.block_size = eigen.block_size.max(6);
    }
    if eigen.shift > 0.0 {
        return Err(invalid("fe.shift_hz", eigen.shift, "the shift must be <= 0"));
    }
    if !(eigen.tolerance.is_finite() && eigen.tolerance > 0.0 && eigen.tolerance < 1e-2) {
        return Err(invalid("fe.tolerance", eigen.tolerance, "must be in (0, 1e-2)"));
    }
    if eigen.max_iterations == 0 {
        return Err(invalid("fe.max_iterations", 0, "must be >= 1"));
    }
    let pairs = if n <= eigen.dense_max_dofs {
        dense::solve(&asm.k.to_dense(), &asm.m.to_dense(), settings.n_modes, &eigen)?
    } else {
        lanczos::solve(&asm.k, &asm.m, settings.n_modes, &eigen)?
    };
    // Zero-energy modes: ω² at roundoff level against the stiffest translational DOF's
    // K_ii / M_ii (a mechanism's computed ω² is roundoff, ~1e-16 of that or less; the lowest real
    // mode of a very thin (h/L = 1e-4), finely and unevenly meshed plate is ~1e-12 of it). Rotational DOFs stay out of the scale:
    // a thin shell's rotary inertia ρh³/12 makes their ratio meaningless.
    let kd = asm.k.diagonal();
    let md = asm.m.diagonal();
    let mut top = 0.0_f64;
    for (e, &(_, c)) in asm.dof_map.dofs.iter().enumerate() {
        if component_dof(c) < 3 && md[e] > 0.0 {
            top = top.max(kd[e] / md[e]);
        }
    }
    let zero = 1e-14 * top;
    let mut omega2 = pairs.omega2.clone();
    for (r, w2) in omega2.iter_mut().enumerate() {
        if *w2 < zero {
            if !settings.rigid_body_modes {
                return Err(FeError::Singular {
                    reason: format!(
                        "mode {} has omega^2 = {:.3e} rad^2/s^2, a zero-energy (rigid-body or mechanism) mode, or a structure so large or soft that its first mode is at round-off (check dimensions and units); {} DOFs constrained",
                        r + 1,
                        w2,
                        asm.dof_map.n_constrained()
                    ),
                });
            }
            *w2 = 0.0;
        }
    }
    // Expand to the full DOF list and compute effective masses.
    let n_full = model.n_dofs();
    let n_modes = omega2.len();
    let mut shapes = DMatrix::zeros(n_full, n_modes);
    let mut effective_mass_kg = Vec::with_capacity(n_modes);
    let mut mr = vec![vec![0.0; n]; 3];
    for (d, v) in mr.iter_mut().enumerate() {
        let r: Vec<f64> = asm
            .dof_map
            .dofs
            .iter()
            .map(|&(_, c)| if component_dof(c) == d { 1.0 } else { 0.0 })
            .collect();
        asm.m.mul_vec(&r, v);
    }
    for r in 0..n_modes {
        let col = pairs.vectors.column(r);
        for (e, &(node, c)) in asm.dof_map.dofs.iter().enumerate() {
            shapes[(6 * node + component_dof(c), r)] = col[e];
        }
        let mut em = [0.0; 3];
        for d in 0..3 {
            let g: f64 = col.iter().zip(&mr[d]).map(|(a, b)| a * b).sum();
            em[d] = g * g;
        }
        effective_mass_kg.push(em);
    }
    Ok(FeModes {
        frequencies_hz: omega2
            .iter()
            .map(|w2| w2.sqrt() / (2.0 * std::f64::consts::PI))
            .collect(),
        omega2,
        shapes,
        effective_mass_kg,
        assembled: asm,
        method: pairs.method,
        iterations: pairs.iterations,
    })
}

/// Which nodes and components go into the modal model.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModalOutput {
    /// Node ids to write (all nodes when empty), in model order.
    pub nodes: Vec<u32>,
    pub components: Vec<Component>,
}

impl FeModes {
    /// Generalised mass of mode r scaled to a peak translation of 1 m: 1 / max|t|².
    pub fn unit_peak_modal_mass_kg(&self, r: usize) -> f64 {
        let peak = (0..self.shapes.nrows())
            .filter(|k| k % 6 < 3)
            .map(|k| self.shapes[(k, r)].abs())
            .fold(0.0, f64::max);
        1.0 / (peak * peak)
    }

    /// The `dwt-modal-model/1` data of these modes with one damping ratio per mode.
    pub fn modal_model(
        &self,
        model: &FeModel,
        name: &str,
        description: &str,
        damping_ratios: &[f64],
        output: &ModalOutput,
    ) -> Result<ModalModel, FeError> {
        let components = if output.components.is_empty() {
            super::mesh::ALL_COMPONENTS.to_vec()
        } else {
            output.components.clone()
        };
        let positions: Vec<usize> = if output.nodes.is_empty() {
            (0..model.nodes.len()).collect()
        } else {
            let idx = model.node_index()?;
            let mut v = Vec::with_capacity(output.nodes.len());
            for &id in &output.nodes {
                v.push(idx.require(id, "fe.output_nodes")?);
            }
            v
        };
        let clean = |x: f64| if x == 0.0 { 0.0 } else { x };
        let nodes = positions
            .iter()
            .map(|&p| {
                let n = &model.nodes[p];
                Node {
                    id: n.id,
                    x_m: clean(n.xyz_m[0]),
                    y_m: clean(n.xyz_m[1]),
                    z_m: clean(n.xyz_m[2]),
                }
            })
            .collect();
        let modes = (0..self.omega2.len())
            .map(|r| Mode {
                frequency_hz: self.frequencies_hz[r],
                damping_ratio: damping_ratios.get(r).or(damping_ratios.last()).copied().unwrap_or(0.0),
                modal_mass_kg: 1.0,
                shape: positions
                    .iter()
                    .map(|&p| {
                        components
                            .iter()
                            .map(|&c| clean(self.shapes[(6 * p + component_dof(c), r)]))
                            .collect()
                    })
                    .collect(),
            })
            .collect();
        let mm = ModalModel {
            format: MODAL_MODEL_FORMAT.to_string(),
            name: name.to_string(),
            description: description.to_string(),
            nodes,
            components,
            modes,
        };
        mm.validate().map_err(|e| invalid("fe", "modal model", e.to_string()))?;
        Ok(mm)
    }
}

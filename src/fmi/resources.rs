//! What `fmu-build` writes into `resources/` and `fmi2Instantiate` reads back: which FMU this is
//! and its designed data. One file, `resources/dwt-fmu.json`.

use super::aero_fmu::AeroFmuDesign;
use super::guid::guid_for;
use super::loop_fmu::LoopFmuDesign;
use super::model::FmuModel;
use super::model_description::FmuInterface;
use crate::control::discretise::DiscreteController;
use crate::rig::RigDesign;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const RESOURCE_FILE: &str = "dwt-fmu.json";
pub const RESOURCE_FORMAT: &str = "dwt-fmu/1";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind")]
pub enum FmuPayload {
    DwtRig {
        rig: RigDesign,
        /// Start released from this pluck (largest point displacement, m; 0 = at rest).
        #[serde(default)]
        pluck_m: f64,
    },
    DwtLoop(Box<LoopFmuDesign>),
    DwtAero(Box<AeroFmuDesign>),
    DwtController {
        controller: DiscreteController,
    },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuResources {
    pub format: String,
    pub fmu: FmuPayload,
}

impl FmuResources {
    pub fn rig(design: RigDesign) -> Self {
        Self::new(FmuPayload::DwtRig {
            rig: design,
            pluck_m: 0.0,
        })
    }

    pub fn new(fmu: FmuPayload) -> Self {
        FmuResources {
            format: RESOURCE_FORMAT.into(),
            fmu,
        }
    }

    pub fn model_identifier(&self) -> &'static str {
        match self.fmu {
            FmuPayload::DwtRig { .. } => "DwtRig",
            FmuPayload::DwtLoop(_) => "DwtLoop",
            FmuPayload::DwtAero(_) => "DwtAero",
            FmuPayload::DwtController { .. } => "DwtController",
        }
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("resources always serialise")
    }

    pub fn from_json(text: &str, origin: &str) -> Result<Self, String> {
        let r: FmuResources = serde_json::from_str(text).map_err(|e| format!("{origin}: {e}"))?;
        if r.format != RESOURCE_FORMAT {
            return Err(format!(
                "{origin}: format = \"{}\", expected \"{RESOURCE_FORMAT}\"",
                r.format
            ));
        }
        Ok(r)
    }

    pub fn load_dir(dir: &Path) -> Result<Self, String> {
        if !dir.is_dir() {
            return Err(format!("resource directory {} does not exist", dir.display()));
        }
        let path = dir.join(RESOURCE_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        Self::from_json(&text, &path.display().to_string())
    }

    /// Build the model this FMU steps.
    pub fn instantiate_model(&self) -> Result<Box<dyn FmuModel>, String> {
        match &self.fmu {
            FmuPayload::DwtRig { rig, pluck_m } => Ok(Box::new(super::rig_fmu::RigFmu::new(rig.clone(), *pluck_m)?)),
            FmuPayload::DwtLoop(d) => Ok(Box::new(super::loop_fmu::LoopFmu::new((**d).clone())?)),
            FmuPayload::DwtAero(d) => Ok(Box::new(super::aero_fmu::AeroFmu::new((**d).clone())?)),
            FmuPayload::DwtController { controller } => {
                Ok(Box::new(super::controller_fmu::ControllerFmu::new(controller.clone())?))
            }
        }
    }

    /// The interface (variables, GUID, defaults) the model description states.
    pub fn interface(&self) -> Result<FmuInterface, String> {
        Ok(self.interface_of(self.instantiate_model()?.as_ref()))
    }

    /// The interface of a model already built from these resources (so instantiate builds it once).
    pub fn interface_of(&self, model: &dyn FmuModel) -> FmuInterface {
        let variables = model.variables().clone();
        let variables_json = serde_json::to_string(&variables).expect("variables serialise");
        let id = self.model_identifier();
        let guid = guid_for(
            id,
            &variables_json,
            &serde_json::to_string(self).expect("resources serialise"),
        );
        // 1 ms output interval by default, a whole multiple of the internal step
        let ms = |step_s: f64| (1e-3 / step_s).round().max(1.0) * step_s;
        let (description, step) = match &self.fmu {
            FmuPayload::DwtRig { rig, .. } => (
                format!(
                    "DWT rig '{}': {} modes of '{}' coupled with {} electromagnetic exciters (amplifier voltages in, point motions and exciter forces out)",
                    rig.name,
                    rig.n_modes(),
                    rig.modal.name,
                    rig.n_exciters()
                ),
                ms(rig.internal_step_s),
            ),
            FmuPayload::DwtLoop(d) => (
                format!(
                    "DWT loop '{}': {} truth modes, {} points {:?}, aero model in {} modes, {} actuation at {} s; flow velocity in, point motions, forces and damping estimate out",
                    d.design.name,
                    d.design.linear.eq.n_truth_modes,
                    d.design.points.len(),
                    d.design.points,
                    d.design.linear.eq.n_aero_modes,
                    if d.design.controller.is_some() { "H-infinity controlled exciter" } else { "ideal force" },
                    d.design.step_s
                ),
                ms(d.design.step_s),
            ),
            FmuPayload::DwtAero(d) => (
                format!(
                    "DWT aero '{}': point motions at {:?} and flow velocity in, force references out (estimator eq 27, minimum-state aero in {} modes, force mapping eq 28)",
                    d.name, d.points, d.eq.n_aero_modes
                ),
                d.step_s,
            ),
            FmuPayload::DwtController { controller } => (
                format!(
                    "DWT force controller: discrete H-infinity controller ({} states, {} channels) at {} s; force references and measured forces in, amplifier voltages out",
                    controller.ss.n_states(),
                    controller.ss.n_inputs(),
                    controller.step_s
                ),
                ms(controller.step_s),
            ),
        };
        FmuInterface {
            model_identifier: id.to_string(),
            description,
            guid,
            dependencies: model.output_dependencies(),
            capabilities: model.capabilities(),
            variables,
            default_step_s: step,
            // the loop's start values show a decay within 2 s (0.9 x the flutter speed)
            default_stop_s: if matches!(self.fmu, FmuPayload::DwtLoop(_)) {
                2.0
            } else {
                1.0
            },
        }
    }
}

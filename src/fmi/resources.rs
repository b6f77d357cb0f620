//! What `fmu-build` writes into `resources/` and `fmi2Instantiate` reads back: which FMU this is
//! and its designed data. One file, `resources/dwt-fmu.json`.

use super::guid::guid_for;
use super::model::FmuModel;
use super::model_description::FmuInterface;
use crate::rig::RigDesign;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const RESOURCE_FILE: &str = "dwt-fmu.json";
pub const RESOURCE_FORMAT: &str = "dwt-fmu/1";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind")]
pub enum FmuPayload {
    DwtRig { rig: RigDesign },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuResources {
    pub format: String,
    pub fmu: FmuPayload,
}

impl FmuResources {
    pub fn rig(design: RigDesign) -> Self {
        FmuResources {
            format: RESOURCE_FORMAT.into(),
            fmu: FmuPayload::DwtRig { rig: design },
        }
    }

    pub fn model_identifier(&self) -> &'static str {
        match self.fmu {
            FmuPayload::DwtRig { .. } => "DwtRig",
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
            FmuPayload::DwtRig { rig } => Ok(Box::new(super::rig_fmu::RigFmu::new(rig.clone())?)),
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
        let (description, step) = match &self.fmu {
            FmuPayload::DwtRig { rig } => (
                format!(
                    "DWT rig '{}': {} modes of '{}' coupled with {} electromagnetic exciters (amplifier voltages in, point motions and exciter forces out)",
                    rig.name,
                    rig.n_modes(),
                    rig.modal.name,
                    rig.n_exciters()
                ),
                // 1 ms output interval by default, a whole multiple of the internal step.
                (1e-3 / rig.internal_step_s).round().max(1.0) * rig.internal_step_s,
            ),
        };
        FmuInterface {
            model_identifier: id.to_string(),
            description,
            guid,
            variables,
            default_step_s: step,
            default_stop_s: 1.0,
        }
    }
}

//! Isotropic linear-elastic material.

use serde::{Deserialize, Serialize};

use super::error::{invalid, FeError};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub name: String,
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub density_kg_m3: f64,
}

impl Material {
    /// Aluminium as the shipped cases use it (E 71 GPa, ν 0.33, ρ 2700 kg/m³).
    pub fn aluminium() -> Self {
        Material {
            name: "aluminium".into(),
            youngs_modulus_pa: 71e9,
            poisson_ratio: 0.33,
            density_kg_m3: 2700.0,
        }
    }

    /// G = E / (2 (1 + ν)).
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// `key` is where the material was given (e.g. `fe.materials[1]`).
    pub fn validate(&self, key: &str) -> Result<(), FeError> {
        if !(self.youngs_modulus_pa.is_finite() && self.youngs_modulus_pa > 0.0) {
            return Err(invalid(
                format!("{key}.youngs_modulus_pa"),
                self.youngs_modulus_pa,
                "must be finite and > 0",
            ));
        }
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(invalid(format!("{key}.poisson_ratio"), nu, "must be in (-1, 0.5)"));
        }
        if !(self.density_kg_m3.is_finite() && self.density_kg_m3 >= 0.0) {
            return Err(invalid(
                format!("{key}.density_kg_m3"),
                self.density_kg_m3,
                "must be finite and >= 0",
            ));
        }
        Ok(())
    }
}

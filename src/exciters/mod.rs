//! Electromagnetic exciter model (paper Sect. 2.1, eqs 4-7, Table 1).
//!
//! Coil/rod:  m ẍ' + c ẋ' + k x' = f' + K_f I          (eq 4, 5)
//! Circuit:   R I + L İ + K_f ẋ' = G_V V                (eq 6, 7; back-EMF constant K_v = K_f)

use serde::{Deserialize, Serialize};

/// Parameters of one exciter and its power amplifier, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExciterParams {
    /// Moving coil plus rigid excitation rod, m.
    pub mass_kg: f64,
    /// Suspension damping, c.
    pub damping_n_s_m: f64,
    /// Suspension stiffness, k.
    pub stiffness_n_m: f64,
    /// Electromagnetic force constant K_f = B l n (also the back-EMF constant).
    pub force_constant_n_a: f64,
    /// Coil resistance R.
    pub resistance_ohm: f64,
    /// Coil self-inductance L.
    pub inductance_h: f64,
    /// Voltage gain of the power amplifier G_V (coil volts per input volt).
    pub amplifier_gain: f64,
}

impl Default for ExciterParams {
    /// Table 1 of the paper; G_V = 1 V/V (the paper gives none), which makes the blocked-coil
    /// DC force K_f G_V / R = 14.0 N per amplifier volt.
    fn default() -> Self {
        ExciterParams {
            mass_kg: 0.66,
            damping_n_s_m: 20.30,
            stiffness_n_m: 6077.6,
            force_constant_n_a: 7.30,
            resistance_ohm: 0.52,
            inductance_h: 5.86e-4,
            amplifier_gain: 1.0,
        }
    }
}

/// One named exciter parameter: its field name and whether zero is allowed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExciterParam {
    Mass,
    Damping,
    Stiffness,
    ForceConstant,
    Resistance,
    Inductance,
    AmplifierGain,
}

impl ExciterParam {
    pub const ALL: [ExciterParam; 7] = [
        ExciterParam::Mass,
        ExciterParam::Damping,
        ExciterParam::Stiffness,
        ExciterParam::ForceConstant,
        ExciterParam::Resistance,
        ExciterParam::Inductance,
        ExciterParam::AmplifierGain,
    ];

    pub fn field_name(self) -> &'static str {
        match self {
            ExciterParam::Mass => "mass_kg",
            ExciterParam::Damping => "damping_n_s_m",
            ExciterParam::Stiffness => "stiffness_n_m",
            ExciterParam::ForceConstant => "force_constant_n_a",
            ExciterParam::Resistance => "resistance_ohm",
            ExciterParam::Inductance => "inductance_h",
            ExciterParam::AmplifierGain => "amplifier_gain",
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            ExciterParam::Mass => "kg",
            ExciterParam::Damping => "N.s/m",
            ExciterParam::Stiffness => "N/m",
            ExciterParam::ForceConstant => "N/A",
            ExciterParam::Resistance => "Ohm",
            ExciterParam::Inductance => "H",
            ExciterParam::AmplifierGain => "1",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            ExciterParam::Mass => "moving coil and rod mass m",
            ExciterParam::Damping => "suspension damping c",
            ExciterParam::Stiffness => "suspension stiffness k",
            ExciterParam::ForceConstant => "force constant K_f (= back-EMF constant)",
            ExciterParam::Resistance => "coil resistance R",
            ExciterParam::Inductance => "coil inductance L",
            ExciterParam::AmplifierGain => "power amplifier voltage gain G_V",
        }
    }

    /// Damping and stiffness may be zero (a free coil); the rest must be strictly positive,
    /// because L and R divide and a zero mass, K_f or G_V makes the exciter a different device.
    pub fn zero_allowed(self) -> bool {
        matches!(self, ExciterParam::Damping | ExciterParam::Stiffness)
    }

    pub fn get(self, p: &ExciterParams) -> f64 {
        match self {
            ExciterParam::Mass => p.mass_kg,
            ExciterParam::Damping => p.damping_n_s_m,
            ExciterParam::Stiffness => p.stiffness_n_m,
            ExciterParam::ForceConstant => p.force_constant_n_a,
            ExciterParam::Resistance => p.resistance_ohm,
            ExciterParam::Inductance => p.inductance_h,
            ExciterParam::AmplifierGain => p.amplifier_gain,
        }
    }

    pub fn set(self, p: &mut ExciterParams, v: f64) {
        match self {
            ExciterParam::Mass => p.mass_kg = v,
            ExciterParam::Damping => p.damping_n_s_m = v,
            ExciterParam::Stiffness => p.stiffness_n_m = v,
            ExciterParam::ForceConstant => p.force_constant_n_a = v,
            ExciterParam::Resistance => p.resistance_ohm = v,
            ExciterParam::Inductance => p.inductance_h = v,
            ExciterParam::AmplifierGain => p.amplifier_gain = v,
        }
    }

    /// Check one value; the message names what is wrong and the rule.
    pub fn check(self, v: f64) -> Result<(), String> {
        if !v.is_finite() {
            return Err(format!("{} = {v} must be finite", self.field_name()));
        }
        if self.zero_allowed() {
            if v < 0.0 {
                return Err(format!("{} = {v} must be >= 0", self.field_name()));
            }
        } else if v <= 0.0 {
            return Err(format!("{} = {v} must be > 0", self.field_name()));
        }
        Ok(())
    }
}

impl ExciterParams {
    /// Every parameter in range, or the first one that is not.
    pub fn validate(&self) -> Result<(), String> {
        for p in ExciterParam::ALL {
            p.check(p.get(self))?;
        }
        Ok(())
    }

    /// Natural frequency of the exciter alone (coil on its suspension), √(k/m), rad/s.
    pub fn suspension_omega_rad_s(&self) -> f64 {
        (self.stiffness_n_m / self.mass_kg).sqrt()
    }

    /// Force per amplifier volt with the rod blocked, at DC: K_f G_V / R, N/V.
    pub fn blocked_dc_force_per_volt(&self) -> f64 {
        self.force_constant_n_a * self.amplifier_gain / self.resistance_ohm
    }
}

#[cfg(test)]
#[allow(clippy::field_reassign_with_default)] // tests change one parameter of the defaults
mod tests {
    use super::*;

    #[test]
    fn table1_defaults_are_valid() {
        ExciterParams::default().validate().unwrap();
        let p = ExciterParams::default();
        // √(6077.6 / 0.66) = 95.96 rad/s = 15.27 Hz.
        assert!((p.suspension_omega_rad_s() - (6077.6f64 / 0.66).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn rejects_zero_inductance_and_negative_resistance() {
        let mut p = ExciterParams::default();
        p.inductance_h = 0.0;
        assert!(p.validate().unwrap_err().contains("inductance_h = 0"));
        let mut p = ExciterParams::default();
        p.resistance_ohm = -0.5;
        assert!(p.validate().unwrap_err().contains("resistance_ohm = -0.5"));
        let mut p = ExciterParams::default();
        p.damping_n_s_m = 0.0;
        assert!(p.validate().is_ok());
    }
}

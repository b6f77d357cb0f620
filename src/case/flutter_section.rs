//! The `[flutter]` section of a case: flight density (fixed, ISA matched point, or one per Mach
//! number as wind-tunnel test points come), the velocity sweep, the Mach numbers and the methods.
//!
//! ```toml
//! [flutter]
//! velocity_range_m_s = [50.0, 300.0]
//! [[flutter.conditions]]        # one per Mach number; `mach` defaults to these Mach numbers
//! mach = 0.5
//! density_kg_m3 = 1.1
//! [[flutter.conditions]]
//! mach = 0.8
//! altitude_m = 4000.0           # or the ISA density at a (geopotential) altitude, troposphere
//! ```

use crate::flutter::atmosphere::{isa_density_kg_m3, MATCHED_MAX_ALTITUDE_M};
use crate::flutter::{DensitySpec, MachDensity, Method};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AtmosphereKind {
    /// One density for the whole sweep (`density_kg_m3`).
    #[default]
    Fixed,
    /// ISA matched point: each velocity at the altitude where V = M a(h) (troposphere).
    Matched,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlutterSection {
    #[serde(default)]
    pub atmosphere: AtmosphereKind,
    /// Flight density (kg/m³) of a fixed-density sweep.
    #[serde(default)]
    pub density_kg_m3: Option<f64>,
    /// [start, end] of the velocity sweep (m/s).
    pub velocity_range_m_s: [f64; 2],
    #[serde(default = "d_n_velocities")]
    pub n_velocities: usize,
    /// Subset of aero.mach (default: all of them).
    #[serde(default)]
    pub mach: Option<Vec<f64>>,
    /// Any of "pk", "k", "state_space"; the first gives the headline flutter speed.
    #[serde(default = "d_methods")]
    pub methods: Vec<Method>,
    /// Points of the k method's reduced-frequency grid.
    #[serde(default = "d_k_points")]
    pub k_points: usize,
    /// Test density per Mach number; a Mach number without one takes `density_kg_m3`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub conditions: Vec<TestCondition>,
}

/// One Mach number's test density: given, or the ISA density at an altitude.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestCondition {
    pub mach: f64,
    #[serde(default)]
    pub density_kg_m3: Option<f64>,
    #[serde(default)]
    pub altitude_m: Option<f64>,
}

impl TestCondition {
    /// The density (after `validate`).
    pub fn density_kg_m3(&self) -> f64 {
        match (self.density_kg_m3, self.altitude_m) {
            (Some(rho), _) => rho,
            (None, Some(h)) => isa_density_kg_m3(h),
            (None, None) => f64::NAN,
        }
    }
}

fn d_n_velocities() -> usize {
    200
}

fn d_methods() -> Vec<Method> {
    vec![Method::Pk, Method::K, Method::StateSpace]
}

fn d_k_points() -> usize {
    300
}

/// Check a case's `[flutter]` against its `[aero]` section, every error at the key it names
/// (`crate::pipeline::flutter_settings` builds the solver settings from the checked values).
pub fn validate(lc: &super::LoadedCase) -> Result<(), super::CaseError> {
    let f = section(lc)?;
    let aero = lc.aero_section()?;
    validate_conditions(lc, f, aero)?;
    match (f.atmosphere, f.density_kg_m3) {
        (AtmosphereKind::Fixed, Some(rho)) => {
            if !(rho.is_finite() && rho > 0.0) {
                return Err(lc.invalid("flutter.density_kg_m3", rho, "must be finite and > 0"));
            }
        }
        (AtmosphereKind::Fixed, None) => {
            // with conditions, every analysed Mach number must have one
            if let Some((i, m)) = f
                .mach_list(aero)
                .iter()
                .enumerate()
                .find(|(_, m)| f.condition(**m).is_none())
            {
                let (key, value) = if f.conditions.is_empty() {
                    ("flutter.density_kg_m3".to_string(), "(none)".to_string())
                } else {
                    (format!("flutter.mach[{}]", i + 1), super::num(*m))
                };
                return Err(lc.invalid(
                    &key,
                    value,
                    "give the flight density (density_kg_m3, or a [[flutter.conditions]] entry for this Mach \
                     number), or atmosphere = \"matched\" for the ISA matched point",
                ));
            }
        }
        (AtmosphereKind::Matched, None) => {}
        (AtmosphereKind::Matched, Some(rho)) => return Err(lc.invalid(
            "flutter.density_kg_m3",
            rho,
            "a matched-point sweep takes its density from the ISA; remove density_kg_m3 or use atmosphere = \"fixed\"",
        )),
    }
    let [v0, v1] = f.velocity_range_m_s;
    if !(v0.is_finite() && v0 > 0.0) {
        return Err(lc.invalid(
            "flutter.velocity_range_m_s",
            format!("[{v0}, {v1}]"),
            "start must be finite and > 0",
        ));
    }
    if !(v1.is_finite() && v1 > v0) {
        return Err(lc.invalid(
            "flutter.velocity_range_m_s",
            format!("[{v0}, {v1}]"),
            "the range is empty: end must be above start",
        ));
    }
    if f.n_velocities < 2 {
        return Err(lc.invalid("flutter.n_velocities", f.n_velocities, "must be >= 2"));
    }
    if f.k_points < 2 {
        return Err(lc.invalid("flutter.k_points", f.k_points, "must be >= 2"));
    }
    if f.methods.is_empty() {
        return Err(lc.invalid(
            "flutter.methods",
            "[]",
            "name at least one of \"pk\", \"k\", \"state_space\"",
        ));
    }
    let mach = f.mach_list(aero);
    for (i, m) in mach.iter().enumerate() {
        if !aero.mach.iter().any(|a| (a - m).abs() < 1e-12) {
            return Err(lc.invalid(
                &format!("flutter.mach[{}]", i + 1),
                m,
                format!("not among aero.mach {:?}: add it there", aero.mach),
            ));
        }
    }
    if mach.is_empty() {
        return Err(lc.invalid("flutter.mach", "[]", "name at least one Mach number of aero.mach"));
    }
    Ok(())
}

/// Every `[[flutter.conditions]]` entry: a Mach number of `[aero]` once, and one density.
fn validate_conditions(
    lc: &super::LoadedCase,
    f: &FlutterSection,
    aero: &super::AeroSection,
) -> Result<(), super::CaseError> {
    if f.conditions.is_empty() {
        return Ok(());
    }
    if f.atmosphere == AtmosphereKind::Matched {
        return Err(lc.invalid(
            "flutter.atmosphere",
            "matched",
            "flutter.conditions give each Mach number its own density; remove atmosphere = \"matched\" or the conditions",
        ));
    }
    for (i, c) in f.conditions.iter().enumerate() {
        let key = |k: &str| format!("flutter.conditions[{}].{k}", i + 1);
        if !aero.mach.iter().any(|a| (a - c.mach).abs() < 1e-12) {
            return Err(lc.invalid(
                &key("mach"),
                c.mach,
                format!("not among aero.mach {:?}: add it there", aero.mach),
            ));
        }
        if f.conditions[..i].iter().any(|o| (o.mach - c.mach).abs() < 1e-12) {
            return Err(lc.invalid(&key("mach"), c.mach, "given twice: one condition per Mach number"));
        }
        match (c.density_kg_m3, c.altitude_m) {
            (Some(rho), None) => {
                if !(rho.is_finite() && rho > 0.0) {
                    return Err(lc.invalid(&key("density_kg_m3"), rho, "must be finite and > 0"));
                }
            }
            (None, Some(h)) => {
                if !(h.is_finite() && (0.0..=MATCHED_MAX_ALTITUDE_M).contains(&h)) {
                    return Err(lc.invalid(
                        &key("altitude_m"),
                        h,
                        format!("must be within the ISA troposphere, 0 to {MATCHED_MAX_ALTITUDE_M} m"),
                    ));
                }
            }
            (Some(rho), Some(_)) => {
                return Err(lc.invalid(&key("density_kg_m3"), rho, "give density_kg_m3 or altitude_m, not both"))
            }
            (None, None) => {
                return Err(lc.invalid(
                    &key("density_kg_m3"),
                    "(none)",
                    "give the test density (density_kg_m3) or an altitude (altitude_m)",
                ))
            }
        }
    }
    Ok(())
}

/// The case's `[flutter]` section, or an error saying it has none.
pub fn section(lc: &super::LoadedCase) -> Result<&FlutterSection, super::CaseError> {
    lc.case.flutter.as_ref().ok_or_else(|| {
        lc.invalid(
            "flutter",
            "(none)",
            "this case has no [flutter] section (density_kg_m3, velocity_range_m_s)",
        )
    })
}

impl FlutterSection {
    /// `mach`, else the Mach numbers of `conditions`, else every Mach number of `[aero]`.
    pub fn mach_list(&self, aero: &super::AeroSection) -> Vec<f64> {
        match &self.mach {
            Some(m) => m.clone(),
            None if !self.conditions.is_empty() => self.conditions.iter().map(|c| c.mach).collect(),
            None => aero.mach.clone(),
        }
    }

    /// The condition given for a Mach number, if any.
    pub fn condition(&self, mach: f64) -> Option<&TestCondition> {
        self.conditions.iter().find(|c| (c.mach - mach).abs() < 1e-12)
    }

    /// The density rule for the Mach numbers of `mach_list` (after `validate`).
    pub fn density(&self, aero: &super::AeroSection) -> DensitySpec {
        match (self.atmosphere, self.density_kg_m3) {
            (AtmosphereKind::Fixed, _) if !self.conditions.is_empty() => DensitySpec::PerMach(
                self.mach_list(aero)
                    .into_iter()
                    .map(|mach| MachDensity {
                        mach,
                        density_kg_m3: self
                            .condition(mach)
                            .map(|c| c.density_kg_m3())
                            .or(self.density_kg_m3)
                            .unwrap_or(f64::NAN),
                    })
                    .collect(),
            ),
            (AtmosphereKind::Fixed, Some(rho)) => DensitySpec::Fixed(rho),
            _ => DensitySpec::Matched,
        }
    }

    /// `n_velocities` evenly spaced speeds over `velocity_range_m_s`.
    pub fn velocities_m_s(&self) -> Vec<f64> {
        let [v0, v1] = self.velocity_range_m_s;
        let n = self.n_velocities.max(2);
        (0..n).map(|i| v0 + (v1 - v0) * i as f64 / (n - 1) as f64).collect()
    }
}

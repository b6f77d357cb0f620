//! The `[flutter]` section of a case: flight density (fixed or ISA matched point), the velocity
//! sweep, the Mach numbers and the methods.

use crate::flutter::{DensitySpec, Method};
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
    match (f.atmosphere, f.density_kg_m3) {
        (AtmosphereKind::Fixed, Some(rho)) => {
            if !(rho.is_finite() && rho > 0.0) {
                return Err(lc.invalid("flutter.density_kg_m3", rho, "must be finite and > 0"));
            }
        }
        (AtmosphereKind::Fixed, None) => {
            return Err(lc.invalid(
                "flutter.density_kg_m3",
                "(none)",
                "give the flight density, or atmosphere = \"matched\" for the ISA matched point",
            ))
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
    /// `mach`, else every Mach number of `[aero]`.
    pub fn mach_list(&self, aero: &super::AeroSection) -> Vec<f64> {
        self.mach.clone().unwrap_or_else(|| aero.mach.clone())
    }

    /// The density rule (after `validate`).
    pub fn density(&self) -> DensitySpec {
        match (self.atmosphere, self.density_kg_m3) {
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

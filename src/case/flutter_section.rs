//! The `[flutter]` section of a case: flight density (fixed or ISA matched point), the velocity
//! sweep, the Mach numbers and the methods.

use crate::flutter::{DensitySpec, FlutterSettings, Method};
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

/// The solver settings of a case's `[flutter]`, every error at the key it names.
pub fn settings(lc: &super::LoadedCase) -> Result<FlutterSettings, super::CaseError> {
    let Some(f) = &lc.case.flutter else {
        return Err(lc.invalid(
            "flutter",
            "(none)",
            "this case has no [flutter] section (density_kg_m3, velocity_range_m_s)",
        ));
    };
    let aero = crate::pipeline::aero_section(lc)?;
    let density = match (f.atmosphere, f.density_kg_m3) {
        (AtmosphereKind::Fixed, Some(rho)) => {
            if !(rho.is_finite() && rho > 0.0) {
                return Err(lc.invalid("flutter.density_kg_m3", rho, "must be finite and > 0"));
            }
            DensitySpec::Fixed(rho)
        }
        (AtmosphereKind::Fixed, None) => {
            return Err(lc.invalid(
                "flutter.density_kg_m3",
                "(none)",
                "give the flight density, or atmosphere = \"matched\" for the ISA matched point",
            ))
        }
        (AtmosphereKind::Matched, None) => DensitySpec::Matched,
        (AtmosphereKind::Matched, Some(rho)) => return Err(lc.invalid(
            "flutter.density_kg_m3",
            rho,
            "a matched-point sweep takes its density from the ISA; remove density_kg_m3 or use atmosphere = \"fixed\"",
        )),
    };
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
    let mach = f.mach.clone().unwrap_or_else(|| aero.mach.clone());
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
    let n = f.n_velocities;
    Ok(FlutterSettings {
        density,
        velocities_m_s: (0..n).map(|i| v0 + (v1 - v0) * i as f64 / (n - 1) as f64).collect(),
        mach,
        methods: f.methods.clone(),
        k_points: f.k_points,
        delay_s: 0.0,
    })
}

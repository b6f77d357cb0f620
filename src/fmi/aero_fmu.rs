//! DwtAero: the loop's aerodynamic path alone. Inputs the point displacements, velocities and
//! accelerations and the flow velocity; outputs the force references f_ref = P f̄(q̂, V) through the
//! estimator (eq 27), the minimum-state aero and the force mapping (eq 28).
//!
//! It runs as the DWT's real-time computer does, with a one-step computational latency: doStep computes
//! f_ref and q̂ from the inputs set before it and the lag states at the start of the step, advances the
//! lags exactly over the step with the inputs held (any step size), and publishes f_ref and q̂ at its
//! end. So no output depends directly on an input, and a master that reads outputs only after doStep
//! (FMI 2.0 §4.2.4) runs it as DwtLoop does. The outputs are 0 until the first step ends, and the first
//! step after initialization computes from zero inputs (the computer is armed at the release, as in
//! `closed_loop::time_domain`), so masters that pass the outputs at the start time and masters that
//! start every connection at 0 give the same run.

use super::model::{first_non_finite, fmi_error, role_at, FmiError, FmuModel, NonFinite, Phase};
use super::state_bytes::{StateReader, StateWriter};
use super::variables::{Causality, Variability, Variable, VariableTable, POINT_MOTIONS};
use crate::closed_loop::aero_step::AeroStep;
use crate::closed_loop::LoopAero;
use crate::equivalence::Equivalence;
use serde::{Deserialize, Serialize};

/// What DwtAero's resources hold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroFmuDesign {
    pub name: String,
    pub points: Vec<u32>,
    pub aero: LoopAero,
    pub eq: Equivalence,
    pub density_kg_m3: f64,
    pub start_velocity_m_s: f64,
    /// The loop step the family runs at (the default communication step).
    pub step_s: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    Velocity,
    Density,
    /// [U; U̇; Ü] position (kind × j + point).
    Sensor(usize),
    ForceRef(usize),
    Estimate(usize),
}

pub struct AeroFmu {
    design: AeroFmuDesign,
    table: VariableTable,
    roles: Vec<Role>,
    step: AeroStep,
    v: f64,
    y: Vec<f64>,
    /// What the last step published: force references (j) and the estimate q̂ (m).
    f_pub: Vec<f64>,
    qh_pub: Vec<f64>,
    /// A step has been taken since initialization (the first one computes from zero inputs).
    armed: bool,
    zeros: Vec<f64>,
}

fn variables(d: &AeroFmuDesign) -> (VariableTable, Vec<Role>) {
    let (j, m) = (d.eq.n_points, d.eq.n_aero_modes);
    let mut t = VariableTable::default();
    let mut roles = Vec::new();
    t.push_var(
        Variable::real_input(
            "flow_velocity",
            "m/s",
            "flow velocity V of the simulated airstream, > 0 (a master may ramp it)",
            d.start_velocity_m_s,
        )
        .positive(),
    );
    roles.push(Role::Velocity);
    t.push(
        "density",
        Causality::Parameter,
        Variability::Tunable,
        "kg/m3",
        "air density of the simulated airstream, >= 0 (tunable: may change between steps)",
        Some(d.density_kg_m3),
        Some(0.0),
    );
    roles.push(Role::Density);
    for (kind, (name, unit, what)) in POINT_MOTIONS.iter().enumerate() {
        for (i, node) in d.points.iter().enumerate() {
            t.push(
                format!("{name}[{}]", i + 1),
                Causality::Input,
                Variability::Continuous,
                unit,
                format!("measured {what} at point {} (node {node}, z)", i + 1),
                Some(0.0),
                None,
            );
            roles.push(Role::Sensor(kind * j + i));
        }
    }
    for (i, node) in d.points.iter().enumerate() {
        t.push(
            format!("force_reference[{}]", i + 1),
            Causality::Output,
            Variability::Continuous,
            "N",
            format!("aerodynamic force reference at point {} (node {node}, eq 28)", i + 1),
            None,
            None,
        );
        roles.push(Role::ForceRef(i));
    }
    for r in 0..m {
        t.push(
            format!("modal_estimate[{}]", r + 1),
            Causality::Output,
            Variability::Continuous,
            "",
            format!(
                "estimated generalised coordinate of aero mode {} (truth mode {}, eq 27)",
                r + 1,
                d.eq.aero_mode_indices.get(r).map_or(r + 1, |k| k + 1)
            ),
            None,
            None,
        );
        roles.push(Role::Estimate(r));
    }
    (t, roles)
}

impl AeroFmu {
    pub fn new(design: AeroFmuDesign) -> Result<Self, String> {
        if design.points.len() != design.eq.n_points {
            return Err(format!(
                "{} points named but the equivalence has {}",
                design.points.len(),
                design.eq.n_points
            ));
        }
        if !(design.start_velocity_m_s.is_finite() && design.start_velocity_m_s > 0.0) {
            return Err(format!(
                "start velocity {} m/s must be finite and > 0",
                design.start_velocity_m_s
            ));
        }
        let (table, roles) = variables(&design);
        let step = AeroStep::new(&design.aero, &design.eq, design.density_kg_m3);
        let (j, m) = (design.eq.n_points, design.eq.n_aero_modes);
        Ok(AeroFmu {
            v: design.start_velocity_m_s,
            y: vec![0.0; 3 * j],
            f_pub: vec![0.0; j],
            qh_pub: vec![0.0; m],
            armed: false,
            zeros: vec![0.0; 3 * j],
            design,
            table,
            roles,
            step,
        })
    }

    fn role(&self, vr: u32) -> Result<Role, FmiError> {
        role_at(&self.roles, vr, "DwtAero")
    }
}

impl FmuModel for AeroFmu {
    fn variables(&self) -> &VariableTable {
        &self.table
    }

    fn get_value(&mut self, vr: u32) -> Result<f64, FmiError> {
        Ok(match self.role(vr)? {
            Role::Velocity => self.v,
            Role::Density => self.step.density_kg_m3,
            Role::Sensor(k) => self.y[k],
            Role::ForceRef(i) => self.f_pub[i],
            Role::Estimate(r) => self.qh_pub[r],
        })
    }

    fn set_value(&mut self, vr: u32, value: f64, _phase: Phase) -> Result<(), FmiError> {
        match self.role(vr)? {
            // > 0 by the table (the shared layer refuses the rest)
            Role::Velocity => self.v = value,
            Role::Density => self.step.density_kg_m3 = value,
            Role::Sensor(k) => self.y[k] = value,
            Role::ForceRef(_) | Role::Estimate(_) => {
                return Err(fmi_error(format!(
                    "value reference {vr} is an output and cannot be set"
                )))
            }
        }
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        Ok(())
    }

    fn do_step(&mut self, step_s: f64) -> Result<(), FmiError> {
        let y = if self.armed { &self.y } else { &self.zeros };
        self.step.forces(y, self.v);
        self.step.advance(self.v, step_s);
        self.f_pub.copy_from_slice(&self.step.fref);
        self.qh_pub.copy_from_slice(&self.step.qh);
        self.armed = true;
        Ok(())
    }

    fn non_finite_state(&self) -> Option<NonFinite> {
        first_non_finite("aero lag state", &self.step.xa)
    }

    fn reset(&mut self) -> Result<(), FmiError> {
        self.step.reset();
        self.step.density_kg_m3 = self.design.density_kg_m3;
        self.v = self.design.start_velocity_m_s;
        self.y.iter_mut().for_each(|v| *v = 0.0);
        self.f_pub.iter_mut().for_each(|v| *v = 0.0);
        self.qh_pub.iter_mut().for_each(|v| *v = 0.0);
        self.armed = false;
        Ok(())
    }

    /// None: the outputs are what the last step published (the one-step latency).
    fn output_dependencies(&self) -> Vec<Vec<u32>> {
        vec![vec![]; self.design.eq.n_points + self.design.eq.n_aero_modes]
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.f64(self.step.density_kg_m3);
        w.f64(self.v);
        w.f64s(&self.y);
        w.f64s(&self.step.xa);
        w.f64s(&self.f_pub);
        w.f64s(&self.qh_pub);
        w.u32(self.armed as u32);
    }

    fn check_state(&self, r: &mut StateReader) -> Result<(), FmiError> {
        self.parse(r).map(|_| ())
    }

    fn load_state(&mut self, r: &mut StateReader) -> Result<(), FmiError> {
        let p = self.parse(r)?;
        self.step.density_kg_m3 = p.rho;
        self.v = p.v;
        self.y = p.y;
        self.step.xa = p.xa;
        self.f_pub = p.f_pub;
        self.qh_pub = p.qh_pub;
        self.armed = p.armed;
        Ok(())
    }
}

/// What a DwtAero FMU state holds.
struct Saved {
    rho: f64,
    v: f64,
    y: Vec<f64>,
    xa: Vec<f64>,
    f_pub: Vec<f64>,
    qh_pub: Vec<f64>,
    armed: bool,
}

impl AeroFmu {
    fn parse(&self, r: &mut StateReader) -> Result<Saved, FmiError> {
        let rho = r.f64("density")?;
        let v = r.f64("flow_velocity")?;
        let y = r.f64s(self.y.len(), "sensor inputs")?;
        let xa = r.f64s(self.step.n_lags(), "lag states")?;
        let f_pub = r.f64s(self.f_pub.len(), "published force references")?;
        let qh_pub = r.f64s(self.qh_pub.len(), "published estimate")?;
        let armed = match r.u32("armed")? {
            0 => false,
            1 => true,
            k => return Err(fmi_error(format!("FMU state: armed flag {k}"))),
        };
        r.finish()?;
        if !(rho.is_finite() && rho >= 0.0 && v.is_finite() && v > 0.0) {
            return Err(fmi_error(format!(
                "FMU state holds density = {rho}, flow_velocity = {v} (need >= 0 and > 0)"
            )));
        }
        if y.iter().chain(&xa).chain(&f_pub).chain(&qh_pub).any(|x| !x.is_finite()) {
            return Err(fmi_error("FMU state holds non-finite inputs, lag states or outputs"));
        }
        Ok(Saved {
            rho,
            v,
            y,
            xa,
            f_pub,
            qh_pub,
            armed,
        })
    }
}

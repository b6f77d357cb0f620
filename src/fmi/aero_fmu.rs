//! DwtAero: the loop's aerodynamic path alone. Inputs the point displacements, velocities and
//! accelerations and the flow velocity; outputs the force references f_ref = P f̄(q̂, V) through the
//! estimator (eq 27), the minimum-state aero and the force mapping (eq 28). The references depend
//! directly on every input (feed-through); the lag states advance exactly over any communication step
//! with the inputs held, so any step size is accepted.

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
    stale: bool,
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
        Ok(AeroFmu {
            v: design.start_velocity_m_s,
            y: vec![0.0; 3 * design.eq.n_points],
            design,
            table,
            roles,
            step,
            stale: true,
        })
    }

    fn role(&self, vr: u32) -> Result<Role, FmiError> {
        role_at(&self.roles, vr, "DwtAero")
    }

    fn refresh(&mut self) {
        if self.stale {
            self.step.forces(&self.y, self.v);
            self.stale = false;
        }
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
            Role::ForceRef(i) => {
                self.refresh();
                self.step.fref[i]
            }
            Role::Estimate(r) => {
                self.refresh();
                self.step.qh[r]
            }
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
        self.stale = true;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        Ok(())
    }

    fn do_step(&mut self, step_s: f64) -> Result<(), FmiError> {
        self.refresh();
        self.step.advance(self.v, step_s);
        self.stale = true;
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
        self.stale = true;
        Ok(())
    }

    /// f_ref depends on V and on each sensor that reaches it; q̂ on the displacements only (eq 27).
    fn output_dependencies(&self) -> Vec<Vec<u32>> {
        let j = self.design.eq.n_points;
        let sensor_vr = |k: usize| k as u32 + 3; // 1 = flow_velocity, 2 = density, then 3j sensors
        let through = self.step.feeds_through();
        let est = &self.design.eq.estimator;
        let mut out = Vec::new();
        for _ in 0..j {
            let mut deps = vec![1];
            deps.extend((0..3 * j).filter(|k| through[*k]).map(sensor_vr));
            out.push(deps);
        }
        for r in 0..self.design.eq.n_aero_modes {
            out.push((0..j).filter(|p| est[(r, *p)] != 0.0).map(sensor_vr).collect());
        }
        out
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.f64(self.step.density_kg_m3);
        w.f64(self.v);
        w.f64s(&self.y);
        w.f64s(&self.step.xa);
    }

    fn check_state(&self, r: &mut StateReader) -> Result<(), FmiError> {
        self.parse(r).map(|_| ())
    }

    fn load_state(&mut self, r: &mut StateReader) -> Result<(), FmiError> {
        let (rho, v, y, xa) = self.parse(r)?;
        self.step.density_kg_m3 = rho;
        self.v = v;
        self.y = y;
        self.step.xa = xa;
        self.stale = true;
        Ok(())
    }
}

impl AeroFmu {
    #[allow(clippy::type_complexity)]
    fn parse(&self, r: &mut StateReader) -> Result<(f64, f64, Vec<f64>, Vec<f64>), FmiError> {
        let rho = r.f64("density")?;
        let v = r.f64("flow_velocity")?;
        let y = r.f64s(self.y.len(), "sensor inputs")?;
        let xa = r.f64s(self.step.n_lags(), "lag states")?;
        r.finish()?;
        if !(rho.is_finite() && rho >= 0.0 && v.is_finite() && v > 0.0) {
            return Err(fmi_error(format!(
                "FMU state holds density = {rho}, flow_velocity = {v} (need >= 0 and > 0)"
            )));
        }
        if y.iter().chain(&xa).any(|x| !x.is_finite()) {
            return Err(fmi_error("FMU state holds non-finite inputs or lag states"));
        }
        Ok((rho, v, y, xa))
    }
}

//! DwtRig: the coupled plate-exciter rig behind the FMI interface. Inputs are amplifier
//! voltages, outputs point motions, exciter forces and coil currents; the internal step and
//! every exciter parameter are fixed parameters that may be set before initialization ends.

use super::model::{first_non_finite, fmi_error, role_at, FmiError, FmuModel, NonFinite, Phase};
use super::state_bytes::{StateReader, StateWriter};
use super::variables::{Causality, Variability, VariableTable, POSITIVE_MIN};
use crate::exciters::ExciterParam;
use crate::rig::{discrete::whole_steps, simulator::SimState, OutputKind, RigDesign, Simulator};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    InternalStep,
    Pluck,
    Input(usize),
    Output(usize),
    Param(usize, ExciterParam),
}

fn output_name(kind: OutputKind) -> (&'static str, &'static str, &'static str) {
    match kind {
        OutputKind::PointDisplacement => (
            "point_displacement",
            "m",
            "displacement of the structure at exciter point",
        ),
        OutputKind::PointVelocity => ("point_velocity", "m/s", "velocity of the structure at exciter point"),
        OutputKind::PointAcceleration => (
            "point_acceleration",
            "m/s2",
            "acceleration of the structure at exciter point",
        ),
        OutputKind::ExciterForce => (
            "exciter_force",
            "N",
            "force exciter applies to the structure (force transducer) at point",
        ),
        OutputKind::CoilCurrent => ("coil_current", "A", "coil current of exciter"),
    }
}

/// The variable table of a rig design and the role of each value reference.
fn rig_variables(design: &RigDesign, pluck_m: f64) -> (VariableTable, Vec<Role>) {
    let j = design.n_exciters();
    let mut t = VariableTable::default();
    let mut roles = Vec::new();
    t.push(
        "internal_step_s",
        Causality::Parameter,
        Variability::Fixed,
        "s",
        "fixed internal step of the exact zero-order-hold discretisation, > 0; communication steps must be whole multiples of it",
        Some(design.internal_step_s),
        // The XML's min is inclusive and 0 is refused: the smallest normal double, "> 0" in effect.
        Some(POSITIVE_MIN),
    );
    roles.push(Role::InternalStep);
    t.push(
        "pluck_displacement_m",
        Causality::Parameter,
        Variability::Fixed,
        "m",
        "start released from the static deflection under equal amplifier voltages, scaled to this largest point displacement (0: at rest; the DWT loop's disturbance)",
        Some(pluck_m),
        Some(0.0),
    );
    roles.push(Role::Pluck);
    for i in 0..j {
        t.push(
            format!("amplifier_voltage[{}]", i + 1),
            Causality::Input,
            Variability::Continuous,
            "V",
            format!(
                "input voltage of power amplifier {} (held over a communication step)",
                i + 1
            ),
            Some(0.0),
            None,
        );
        roles.push(Role::Input(i));
    }
    for kind in OutputKind::ALL {
        let (name, unit, what) = output_name(kind);
        for i in 0..j {
            let e = &design.exciters[i];
            t.push(
                format!("{name}[{}]", i + 1),
                Causality::Output,
                Variability::Continuous,
                unit,
                format!("{what} {} (node {}, {})", i + 1, e.node_id, e.component.name()),
                None,
                None,
            );
            roles.push(Role::Output(kind.block() * j + i));
        }
    }
    for (i, e) in design.exciters.iter().enumerate() {
        for p in ExciterParam::ALL {
            // `min` is inclusive in the XML: declared 0 only where 0 is accepted; the strictly
            // positive ones declare POSITIVE_MIN and say "> 0" in their description.
            let (rule, min) = if p.zero_allowed() {
                (">= 0", Some(0.0))
            } else {
                ("> 0", Some(POSITIVE_MIN))
            };
            t.push(
                format!("exciter[{}].{}", i + 1, p.field_name()),
                Causality::Parameter,
                Variability::Fixed,
                p.unit(),
                format!("exciter {}: {}, {rule}", i + 1, p.description()),
                Some(p.get(&e.params)),
                min,
            );
            roles.push(Role::Param(i, p));
        }
    }
    (t, roles)
}

/// An FMU state of the rig, decoded: the settable parameters and the simulator's running part.
struct RigState {
    internal_step_s: f64,
    pluck_m: f64,
    /// ExciterParam::ALL of each exciter in turn.
    params: Vec<f64>,
    sim: SimState,
}

pub struct RigFmu {
    nominal: RigDesign,
    current: RigDesign,
    nominal_pluck_m: f64,
    pluck_m: f64,
    /// The unit pluck in the simulator's (physical) state, when pluck_m > 0.
    unit_pluck: Vec<f64>,
    table: VariableTable,
    roles: Vec<Role>,
    sim: Simulator,
    /// Parameters changed since the simulator was built.
    dirty: bool,
}

impl RigFmu {
    pub fn new(design: RigDesign, pluck_m: f64) -> Result<Self, String> {
        if !(pluck_m.is_finite() && pluck_m >= 0.0) {
            return Err(format!("pluck_m = {pluck_m}: must be finite and >= 0"));
        }
        let (table, roles) = rig_variables(&design, pluck_m);
        let (ss, sim) = crate::rig::simulator_for(&design)?;
        Ok(RigFmu {
            unit_pluck: crate::lti::unit_pluck(&ss.lti(), design.n_exciters())?,
            current: design.clone(),
            nominal: design,
            nominal_pluck_m: pluck_m,
            pluck_m,
            table,
            roles,
            sim,
            dirty: false,
        })
    }

    fn role(&self, vr: u32) -> Result<Role, FmiError> {
        role_at(&self.roles, vr, "DwtRig")
    }

    /// Name of a known value reference (for messages only).
    fn name(&self, vr: u32) -> &str {
        self.table.get(vr).map(|v| v.name.as_str()).unwrap_or("?")
    }

    fn rebuild(&mut self) -> Result<(), FmiError> {
        let (ss, mut sim) = crate::rig::simulator_for(&self.current).map_err(fmi_error)?;
        self.unit_pluck = crate::lti::unit_pluck(&ss.lti(), self.current.n_exciters()).map_err(fmi_error)?;
        for i in 0..sim.n_inputs() {
            sim.set_input(i, self.sim.input(i));
        }
        self.sim = sim;
        self.dirty = false;
        Ok(())
    }
}

impl FmuModel for RigFmu {
    fn variables(&self) -> &VariableTable {
        &self.table
    }

    #[inline]
    fn get_value(&mut self, vr: u32) -> Result<f64, FmiError> {
        Ok(match self.role(vr)? {
            Role::InternalStep => self.current.internal_step_s,
            Role::Pluck => self.pluck_m,
            Role::Input(i) => self.sim.input(i),
            Role::Output(row) => {
                if self.dirty {
                    self.rebuild()?;
                }
                self.sim.outputs()[row]
            }
            Role::Param(i, p) => p.get(&self.current.exciters[i].params),
        })
    }

    /// One dynamic call per fmi2GetReal; the per-value lookups below inline.
    fn get_values(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        for (vr, v) in vrs.iter().zip(values.iter_mut()) {
            *v = self.get_value(*vr)?;
        }
        Ok(())
    }

    fn set_value(&mut self, vr: u32, value: f64, phase: Phase) -> Result<(), FmiError> {
        match self.role(vr)? {
            Role::Output(_) => Err(fmi_error(format!("{} is an output and cannot be set", self.name(vr)))),
            Role::Input(i) => {
                if !value.is_finite() {
                    return Err(fmi_error(format!("{} = {value}: inputs must be finite", self.name(vr))));
                }
                self.sim.set_input(i, value);
                Ok(())
            }
            Role::InternalStep | Role::Pluck | Role::Param(..) if phase == Phase::Running => Err(fmi_error(format!(
                "{} is a fixed parameter: set it before fmi2ExitInitializationMode (tried {value})",
                self.name(vr)
            ))),
            Role::InternalStep => {
                if !(value.is_finite() && value > 0.0) {
                    return Err(fmi_error(format!(
                        "{} = {value}: must be finite and > 0",
                        self.name(vr)
                    )));
                }
                self.current.internal_step_s = value;
                self.dirty = true;
                Ok(())
            }
            Role::Pluck => {
                self.pluck_m = value;
                Ok(())
            }
            Role::Param(i, p) => {
                p.check(value)
                    .map_err(|msg| fmi_error(format!("exciter[{}].{msg}", i + 1)))?;
                p.set(&mut self.current.exciters[i].params, value);
                self.dirty = true;
                Ok(())
            }
        }
    }

    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        if self.dirty {
            self.rebuild()?;
        }
        if self.pluck_m > 0.0 && self.sim.steps_taken() == 0 {
            let mut s = self.sim.snapshot();
            s.x = self.unit_pluck.iter().map(|p| self.pluck_m * p).collect();
            self.sim.restore(&s).map_err(fmi_error)?;
        }
        Ok(())
    }

    fn do_step(&mut self, step_s: f64) -> Result<(), FmiError> {
        let dt = self.current.internal_step_s;
        let n = whole_steps(step_s, dt).ok_or_else(|| {
            fmi_error(format!(
                "communication step {step_s} s is not a whole multiple of internal_step_s = {dt} s; use n * {dt} s or set internal_step_s to divide it"
            ))
        })?;
        self.sim.advance(n);
        Ok(())
    }

    fn non_finite_state(&self) -> Option<NonFinite> {
        first_non_finite("rig state", self.sim.state())
    }

    fn reset(&mut self) -> Result<(), FmiError> {
        self.current = self.nominal.clone();
        self.pluck_m = self.nominal_pluck_m;
        self.sim.reset();
        self.rebuild()
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.f64(self.current.internal_step_s);
        w.f64(self.pluck_m);
        w.u32((self.current.exciters.len() * ExciterParam::ALL.len()) as u32);
        for e in &self.current.exciters {
            for p in ExciterParam::ALL {
                w.f64(p.get(&e.params));
            }
        }
        w.f64s(self.sim.state());
        w.u32(self.sim.n_inputs() as u32);
        for i in 0..self.sim.n_inputs() {
            w.f64(self.sim.input(i));
        }
        w.u64(self.sim.steps_taken());
    }

    fn check_state(&self, r: &mut StateReader) -> Result<(), FmiError> {
        self.parse_state(r).map(|_| ())
    }

    fn load_state(&mut self, r: &mut StateReader) -> Result<(), FmiError> {
        let s = self.parse_state(r)?;
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        let unchanged = same(s.internal_step_s, self.current.internal_step_s)
            && self
                .current
                .exciters
                .iter()
                .flat_map(|e| ExciterParam::ALL.map(|p| p.get(&e.params)))
                .zip(&s.params)
                .all(|(a, b)| same(a, *b));
        // Rebuild the discretised matrices only when the parameters differ (milliseconds);
        // otherwise restoring is copying a few hundred numbers.
        if !unchanged || self.dirty {
            let mut design = self.current.clone();
            design.internal_step_s = s.internal_step_s;
            for (e, values) in design.exciters.iter_mut().zip(s.params.chunks(ExciterParam::ALL.len())) {
                for (p, v) in ExciterParam::ALL.into_iter().zip(values) {
                    p.set(&mut e.params, *v);
                }
            }
            let (_, sim) = crate::rig::simulator_for(&design).map_err(fmi_error)?;
            self.current = design;
            self.sim = sim;
            self.dirty = false;
        }
        self.pluck_m = s.pluck_m;
        self.sim.restore(&s.sim).map_err(fmi_error)
    }
}

impl RigFmu {
    /// Decode and check a state payload against this rig's sizes and parameter rules.
    fn parse_state(&self, r: &mut StateReader) -> Result<RigState, FmiError> {
        let internal_step_s = r.f64("internal_step_s")?;
        if !(internal_step_s.is_finite() && internal_step_s > 0.0) {
            return Err(fmi_error(format!(
                "FMU state holds internal_step_s = {internal_step_s}, which must be finite and > 0"
            )));
        }
        let pluck_m = r.f64("pluck_displacement_m")?;
        if !(pluck_m.is_finite() && pluck_m >= 0.0) {
            return Err(fmi_error(format!(
                "FMU state holds pluck_displacement_m = {pluck_m}, which must be finite and >= 0"
            )));
        }
        let n_params = self.current.exciters.len() * ExciterParam::ALL.len();
        let params = r.f64s(n_params, "exciter parameters")?;
        for (k, v) in params.iter().enumerate() {
            let p = ExciterParam::ALL[k % ExciterParam::ALL.len()];
            p.check(*v).map_err(|msg| {
                fmi_error(format!(
                    "FMU state holds exciter[{}].{msg}",
                    k / ExciterParam::ALL.len() + 1
                ))
            })?;
        }
        let x = r.f64s(self.sim.state().len(), "rig states")?;
        let u = r.f64s(self.sim.n_inputs(), "inputs")?;
        let steps_taken = r.u64("steps taken")?;
        r.finish()?;
        if x.iter().chain(&u).any(|v| !v.is_finite()) {
            return Err(fmi_error("FMU state holds non-finite states or inputs"));
        }
        Ok(RigState {
            internal_step_s,
            pluck_m,
            params,
            sim: SimState { x, u, steps_taken },
        })
    }
}

//! DwtController: the discrete H∞ force controller alone (eq 18, discretised at its own sample time).
//! Inputs the force references and the measured exciter forces, outputs the amplifier voltages
//! u = C x + D (f_ref − f). Communication steps are whole multiples of the sample time; the error is
//! held over a step.
//!
//! It runs as the DWT's real-time computer does, with a one-sample computational latency: doStep
//! computes u at each controller sample of the step from the error set before it and publishes, at the
//! end of the step, the u of its last sample. So the voltages do not depend directly on the inputs
//! (D ≠ 0 acts one step later), and the controller was designed for that loop (the sampled rig with the
//! one-sample delay, `control::design`). The voltages are 0 until the first step ends, and the first
//! step after initialization computes from a zero error (armed at the release, as DwtAero).

use super::model::{first_non_finite, fmi_error, role_at, FmiError, FmuModel, NonFinite, Phase};
use super::state_bytes::{StateReader, StateWriter};
use super::variables::{Causality, Variability, VariableTable};
use crate::closed_loop::stepper::LtiStepper;
use crate::control::discretise::DiscreteController;
use crate::rig::discrete::whole_steps;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    ForceRef(usize),
    Measured(usize),
    Voltage(usize),
}

pub struct ControllerFmu {
    design: DiscreteController,
    table: VariableTable,
    roles: Vec<Role>,
    stepper: LtiStepper,
    f_ref: Vec<f64>,
    f_meas: Vec<f64>,
    e: Vec<f64>,
    u: Vec<f64>,
    /// The voltages the last step published.
    u_pub: Vec<f64>,
    /// A step has been taken since initialization (the first one computes from a zero error).
    armed: bool,
}

fn variables(j: usize) -> (VariableTable, Vec<Role>) {
    let mut t = VariableTable::default();
    let mut roles = Vec::new();
    for i in 0..j {
        t.push(
            format!("force_reference[{}]", i + 1),
            Causality::Input,
            Variability::Continuous,
            "N",
            format!("force reference of exciter {} (held over a communication step)", i + 1),
            Some(0.0),
            None,
        );
        roles.push(Role::ForceRef(i));
    }
    for i in 0..j {
        t.push(
            format!("exciter_force[{}]", i + 1),
            Causality::Input,
            Variability::Continuous,
            "N",
            format!("measured force of exciter {} (force transducer)", i + 1),
            Some(0.0),
            None,
        );
        roles.push(Role::Measured(i));
    }
    for i in 0..j {
        t.push(
            format!("amplifier_voltage[{}]", i + 1),
            Causality::Output,
            Variability::Continuous,
            "V",
            format!("voltage command to power amplifier {}", i + 1),
            None,
            None,
        );
        roles.push(Role::Voltage(i));
    }
    (t, roles)
}

impl ControllerFmu {
    pub fn new(design: DiscreteController) -> Result<Self, String> {
        let j = design.ss.n_inputs();
        if design.ss.n_outputs() != j || j == 0 {
            return Err(format!(
                "the force controller must be square with at least one channel, it is {}x{}",
                design.ss.n_outputs(),
                j
            ));
        }
        if !(design.step_s.is_finite() && design.step_s > 0.0) {
            return Err(format!(
                "controller sample time {} s must be finite and > 0",
                design.step_s
            ));
        }
        let (table, roles) = variables(j);
        Ok(ControllerFmu {
            stepper: LtiStepper::new(&design.ss),
            design,
            table,
            roles,
            f_ref: vec![0.0; j],
            f_meas: vec![0.0; j],
            e: vec![0.0; j],
            u: vec![0.0; j],
            u_pub: vec![0.0; j],
            armed: false,
        })
    }

    pub fn sample_time_s(&self) -> f64 {
        self.design.step_s
    }

    fn role(&self, vr: u32) -> Result<Role, FmiError> {
        role_at(&self.roles, vr, "DwtController")
    }
}

impl FmuModel for ControllerFmu {
    fn variables(&self) -> &VariableTable {
        &self.table
    }

    fn get_value(&mut self, vr: u32) -> Result<f64, FmiError> {
        Ok(match self.role(vr)? {
            Role::ForceRef(i) => self.f_ref[i],
            Role::Measured(i) => self.f_meas[i],
            Role::Voltage(i) => self.u_pub[i],
        })
    }

    fn set_value(&mut self, vr: u32, value: f64, _phase: Phase) -> Result<(), FmiError> {
        match self.role(vr)? {
            Role::ForceRef(i) => self.f_ref[i] = value,
            Role::Measured(i) => self.f_meas[i] = value,
            Role::Voltage(i) => {
                return Err(fmi_error(format!(
                    "amplifier_voltage[{}] is an output and cannot be set",
                    i + 1
                )))
            }
        }
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        Ok(())
    }

    fn do_step(&mut self, step_s: f64) -> Result<(), FmiError> {
        let dt = self.design.step_s;
        let n = whole_steps(step_s, dt).ok_or_else(|| {
            fmi_error(format!(
                "communication step {step_s} s is not a whole multiple of the controller's sample time {dt} s"
            ))
        })?;
        for ((e, r), f) in self.e.iter_mut().zip(&self.f_ref).zip(&self.f_meas) {
            *e = if self.armed { r - f } else { 0.0 };
        }
        for _ in 0..n {
            self.stepper.output(&self.e, &mut self.u);
            self.stepper.advance(&self.e);
        }
        self.u_pub.copy_from_slice(&self.u);
        self.armed = true;
        Ok(())
    }

    fn non_finite_state(&self) -> Option<NonFinite> {
        first_non_finite("controller state", self.stepper.state())
    }

    fn reset(&mut self) -> Result<(), FmiError> {
        let zero = vec![0.0; self.stepper.n_states()];
        self.stepper.reset(&zero);
        self.f_ref.iter_mut().for_each(|v| *v = 0.0);
        self.f_meas.iter_mut().for_each(|v| *v = 0.0);
        self.u_pub.iter_mut().for_each(|v| *v = 0.0);
        self.armed = false;
        Ok(())
    }

    /// None: the voltages are what the last step published (the one-sample latency).
    fn output_dependencies(&self) -> Vec<Vec<u32>> {
        vec![vec![]; self.f_ref.len()]
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.f64s(&self.stepper.internal_state());
        w.f64s(&self.f_ref);
        w.f64s(&self.f_meas);
        w.f64s(&self.u_pub);
        w.u32(self.armed as u32);
    }

    fn check_state(&self, r: &mut StateReader) -> Result<(), FmiError> {
        self.parse(r).map(|_| ())
    }

    fn load_state(&mut self, r: &mut StateReader) -> Result<(), FmiError> {
        let (x, f_ref, f_meas, u_pub, armed) = self.parse(r)?;
        self.stepper.set_internal_state(&x);
        self.f_ref = f_ref;
        self.f_meas = f_meas;
        self.u_pub = u_pub;
        self.armed = armed;
        Ok(())
    }
}

impl ControllerFmu {
    #[allow(clippy::type_complexity)]
    fn parse(&self, r: &mut StateReader) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, bool), FmiError> {
        let j = self.f_ref.len();
        let x = r.f64s(self.stepper.n_states(), "controller states")?;
        let f_ref = r.f64s(j, "force references")?;
        let f_meas = r.f64s(j, "measured forces")?;
        let u_pub = r.f64s(j, "published voltages")?;
        let armed = match r.u32("armed")? {
            0 => false,
            1 => true,
            k => return Err(fmi_error(format!("FMU state: armed flag {k}"))),
        };
        r.finish()?;
        if x.iter()
            .chain(&f_ref)
            .chain(&f_meas)
            .chain(&u_pub)
            .any(|v| !v.is_finite())
        {
            return Err(fmi_error(
                "FMU state holds non-finite controller states, inputs or outputs",
            ));
        }
        Ok((x, f_ref, f_meas, u_pub, armed))
    }
}

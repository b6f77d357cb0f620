//! DwtLoop: the whole DWT loop of `closed_loop::time_domain` behind the FMI interface. The structure
//! (or rig with its H∞ controller) starts released from the pluck at t = 0; flow velocity is a continuous
//! input (a master may ramp it), density a tunable parameter; delay, noise, seed, band limit, delay
//! compensation and a scale on each exciter parameter (the rig changes, the controller designed for the
//! nominal rig stays) are fixed parameters, applied when initialization ends.
//!
//! Outputs at a communication point t are the loop's sample at t: the true point motions, the force
//! references (after the band limit, before the delay), the forces on the structure, the drive, the coil
//! currents, the truth's modal coordinates, the estimate q̂ and a running damping estimate. The force
//! references depend directly on flow_velocity (the aero forces at t use V(t)).

use super::model::{fmi_error, FmiError, FmuModel, Phase};
use super::state_bytes::{StateReader, StateWriter};
use super::variables::{Causality, Variability, Variable, VariableTable};
use crate::closed_loop::design::LoopDesign;
use crate::closed_loop::time_domain::{LoopState, TimeLoop, TimeSettings, Velocity};
use crate::closed_loop::Actuation;
use crate::equivalence::noise::perturbed_shapes;
use crate::equivalence::Equivalence;
use crate::exciters::ExciterParam;
use crate::rig::discrete::whole_steps;
use crate::rig::{RigDesign, RigStateSpace};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// What DwtLoop's resources hold: the designed loop and, for a controlled loop, the rig it was designed
/// on (rebuilt with the exciter-parameter scales).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopFmuDesign {
    pub design: LoopDesign,
    pub rig: Option<RigDesign>,
    pub start_velocity_m_s: f64,
    /// The reference (truth) flutter speed, for the description.
    pub reference_flutter_speed_m_s: f64,
}

/// Parameters in table order after flow_velocity (value references 2..).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Param {
    Density,
    Delay,
    NoiseLevel,
    NoiseModel,
    Seed,
    Disturbance,
    Compensation,
    BandLimit,
    DampingWindow,
    Scale(ExciterParam),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    Velocity,
    Param(usize, Param),
    /// [U; U̇; Ü] true motion (kind × j + point)
    Motion(usize),
    ForceRef(usize),
    Force(usize),
    Voltage(usize),
    Current(usize),
    Modal(usize),
    Estimate(usize),
    GrowthRate,
    Damping,
}

fn scale_name(p: ExciterParam) -> &'static str {
    match p {
        ExciterParam::Mass => "mass",
        ExciterParam::Damping => "damping",
        ExciterParam::Stiffness => "stiffness",
        ExciterParam::ForceConstant => "force_constant",
        ExciterParam::Resistance => "resistance",
        ExciterParam::Inductance => "inductance",
        ExciterParam::AmplifierGain => "amplifier_gain",
    }
}

fn real_param(name: &str, variability: Variability, unit: &'static str, what: &str, start: f64, min: f64) -> Variable {
    Variable::real_parameter(name, variability, unit, what, start, min)
}

fn variables(d: &LoopFmuDesign) -> (VariableTable, Vec<Role>) {
    let lin = &d.design.linear;
    let (j, m, n) = (lin.eq.n_points, lin.eq.n_aero_modes, lin.eq.n_truth_modes);
    let controlled = d.design.controller.is_some();
    let step = d.design.step_s;
    let mut t = VariableTable::default();
    let mut roles = Vec::new();
    t.push(
        "flow_velocity",
        Causality::Input,
        Variability::Continuous,
        "m/s",
        format!(
            "flow velocity V of the simulated airstream, > 0 (start 0.9 x the reference flutter speed {:.2} m/s)",
            d.reference_flutter_speed_m_s
        ),
        Some(d.start_velocity_m_s),
        None,
    );
    roles.push(Role::Velocity);
    let mut params: Vec<(Variable, Param)> = vec![
        (
            real_param("density", Variability::Tunable, "kg/m3", "air density, >= 0 (tunable)", lin.density_kg_m3, 0.0),
            Param::Density,
        ),
        (
            real_param(
                "delay_s",
                Variability::Fixed,
                "s",
                &format!("pure delay between measurement and applied force, a whole number of loop steps of {step} s"),
                lin.path.delay_s,
                0.0,
            ),
            Param::Delay,
        ),
        (
            real_param(
                "noise_level",
                Variability::Fixed,
                "1",
                "noise level epsilon: sensor noise sd = epsilon x the sensor's noise-free RMS over noise_reference (a clean run of 1 s at the start velocity); shape error Phi_hat = Phi (1 + epsilon N)",
                0.0,
                0.0,
            ),
            Param::NoiseLevel,
        ),
    ];
    params.push((
        Variable::integer_parameter(
            "noise_model",
            "which noise noise_level sets: 1 sensor, 2 mode shape, 3 both",
            1,
            1,
            3,
        ),
        Param::NoiseModel,
    ));
    params.push((
        Variable::integer_parameter("seed", "seed of the noise draws", 1, 0, i32::MAX),
        Param::Seed,
    ));
    params.push((
        real_param(
            "disturbance_m",
            Variability::Fixed,
            "m",
            "the pluck: largest point displacement of the static deflection under equal forces the loop is released from at t = 0",
            1e-3,
            0.0,
        ),
        Param::Disturbance,
    ));
    params.push((
        Variable::boolean_parameter(
            "delay_compensation",
            "extrapolate the measured motion by delay_s (Taylor, from U, U', U'') to compensate the delay",
            false,
        ),
        Param::Compensation,
    ));
    params.push((
        real_param(
            "band_limit_hz",
            Variability::Fixed,
            "Hz",
            "second-order Butterworth low-pass on the force references (0: off)",
            lin.path.band_limit_hz.unwrap_or(0.0),
            0.0,
        ),
        Param::BandLimit,
    ));
    params.push((
        real_param(
            "damping_window_s",
            Variability::Fixed,
            "s",
            "window of the running growth-rate and damping estimate (> 0)",
            0.1,
            0.0,
        ),
        Param::DampingWindow,
    ));
    if controlled && d.rig.is_some() {
        for p in ExciterParam::ALL {
            params.push((
                real_param(
                    &format!("exciter_scale.{}", scale_name(p)),
                    Variability::Fixed,
                    "1",
                    &format!(
                        "scale on every exciter's {} (the rig changes, the controller stays designed for the nominal rig), > 0",
                        p.description()
                    ),
                    1.0,
                    0.0,
                ),
                Param::Scale(p),
            ));
        }
    }
    for (k, (v, p)) in params.into_iter().enumerate() {
        t.push_var(v);
        roles.push(Role::Param(k, p));
    }
    let pts = &d.design.points;
    let mut out = |t: &mut VariableTable, name: String, unit: &'static str, what: String, role: Role| {
        t.push(name, Causality::Output, Variability::Continuous, unit, what, None, None);
        roles.push(role);
    };
    for (kind, (name, unit, what)) in [
        ("point_displacement", "m", "displacement"),
        ("point_velocity", "m/s", "velocity"),
        ("point_acceleration", "m/s2", "acceleration"),
    ]
    .into_iter()
    .enumerate()
    {
        for (i, node) in pts.iter().enumerate() {
            out(
                &mut t,
                format!("{name}[{}]", i + 1),
                unit,
                format!("true {what} at point {} (node {node}, z)", i + 1),
                Role::Motion(kind * j + i),
            );
        }
    }
    for (i, node) in pts.iter().enumerate() {
        out(
            &mut t,
            format!("force_reference[{}]", i + 1),
            "N",
            format!(
                "force reference at point {} (node {node}; eq 28, after the band limit, before the delay)",
                i + 1
            ),
            Role::ForceRef(i),
        );
    }
    for (i, node) in pts.iter().enumerate() {
        out(
            &mut t,
            format!("exciter_force[{}]", i + 1),
            "N",
            format!("force applied to the structure at point {} (node {node})", i + 1),
            Role::Force(i),
        );
    }
    if controlled {
        for i in 0..j {
            out(
                &mut t,
                format!("amplifier_voltage[{}]", i + 1),
                "V",
                format!("controller voltage to power amplifier {}", i + 1),
                Role::Voltage(i),
            );
        }
        for i in 0..j {
            out(
                &mut t,
                format!("coil_current[{}]", i + 1),
                "A",
                format!("coil current of exciter {}", i + 1),
                Role::Current(i),
            );
        }
    }
    for r in 0..n {
        out(
            &mut t,
            format!("modal_coordinate[{}]", r + 1),
            "",
            format!(
                "generalised coordinate of truth mode {} (mass-normalised shapes)",
                r + 1
            ),
            Role::Modal(r),
        );
    }
    for r in 0..m {
        out(
            &mut t,
            format!("modal_estimate[{}]", r + 1),
            "",
            format!(
                "estimated generalised coordinate of aero mode {} (truth mode {}, eq 27)",
                r + 1,
                lin.eq.aero_mode_indices.get(r).map_or(r + 1, |k| k + 1)
            ),
            Role::Estimate(r),
        );
    }
    out(
        &mut t,
        "growth_rate".into(),
        "1/s",
        "running growth rate of the point displacements: log-RMS slope over the last two damping windows (0 until two windows have passed)".into(),
        Role::GrowthRate,
    );
    out(
        &mut t,
        "damping_ratio_estimate".into(),
        "1",
        "running damping ratio -growth_rate / (2 pi f), f from the zero crossings of point 1 in the last window (0 until known)".into(),
        Role::Damping,
    );
    (t, roles)
}

/// The running growth-rate and damping estimate over windows of whole samples: the log-RMS slope of all
/// point displacements between the last two windows, and the frequency from the zero crossings of the
/// point that moved most in the last window.
#[derive(Debug, Clone, PartialEq, Default)]
struct Monitor {
    window: u64,
    count: u64,
    /// Per point: sum of squares, zero crossings and last sign in this window.
    sum_sq: Vec<f64>,
    crossings: Vec<f64>,
    last_sign: Vec<f64>,
    prev_rms: f64,
    growth_1_s: f64,
    damping: f64,
}

impl Monitor {
    fn new(window: u64, j: usize) -> Monitor {
        Monitor {
            window: window.max(1),
            sum_sq: vec![0.0; j],
            crossings: vec![0.0; j],
            last_sign: vec![0.0; j],
            ..Monitor::default()
        }
    }

    fn add(&mut self, u: &[f64], step_s: f64) {
        for (p, x) in u.iter().enumerate() {
            self.sum_sq[p] += x * x;
            let s = x.signum();
            if self.last_sign[p] != 0.0 && *x != 0.0 && s != self.last_sign[p] {
                self.crossings[p] += 1.0;
            }
            if *x != 0.0 {
                self.last_sign[p] = s;
            }
        }
        self.count += 1;
        if self.count == self.window {
            let window_s = self.window as f64 * step_s;
            let rms = (self.sum_sq.iter().sum::<f64>() / self.window as f64).sqrt();
            let top = (0..u.len())
                .max_by(|a, b| self.sum_sq[*a].total_cmp(&self.sum_sq[*b]))
                .unwrap_or(0);
            if self.prev_rms > 0.0 && rms > 0.0 {
                self.growth_1_s = (rms / self.prev_rms).ln() / window_s;
                let f = self.crossings[top] / (2.0 * window_s);
                self.damping = if f > 0.0 {
                    -self.growth_1_s / (2.0 * std::f64::consts::PI * f)
                } else {
                    0.0
                };
            }
            self.prev_rms = rms;
            self.count = 0;
            self.sum_sq.iter_mut().for_each(|v| *v = 0.0);
            self.crossings.iter_mut().for_each(|v| *v = 0.0);
        }
    }

    fn to_vec(&self) -> Vec<f64> {
        let mut v = vec![
            self.window as f64,
            self.count as f64,
            self.prev_rms,
            self.growth_1_s,
            self.damping,
        ];
        v.extend(&self.sum_sq);
        v.extend(&self.crossings);
        v.extend(&self.last_sign);
        v
    }

    fn len(j: usize) -> usize {
        5 + 3 * j
    }

    fn from_slice(v: &[f64], j: usize) -> Monitor {
        Monitor {
            window: v[0] as u64,
            count: v[1] as u64,
            prev_rms: v[2],
            growth_1_s: v[3],
            damping: v[4],
            sum_sq: v[5..5 + j].to_vec(),
            crossings: v[5 + j..5 + 2 * j].to_vec(),
            last_sign: v[5 + 2 * j..5 + 3 * j].to_vec(),
        }
    }
}

/// Length of the clean run whose sensor RMS scales the sensor noise (s).
const NOISE_REFERENCE_S: f64 = 1.0;

/// The loop as built from the parameters.
struct Built {
    tl: TimeLoop,
    noise_sd: Option<Vec<f64>>,
    /// Rows of the coil currents over the plant's physical state (controlled).
    current_rows: Option<DMatrix<f64>>,
    /// Where q sits in the plant's physical state: [q; q̇] (structure) or [q̇; q; I] (rig).
    q_offset: usize,
    /// The parameter values it was built with.
    params: Vec<f64>,
    monitor: Monitor,
    prepared: bool,
    /// The plant's physical state at this sample, computed when an output needs it.
    state: Option<nalgebra::DVector<f64>>,
}

pub struct LoopFmu {
    design: LoopFmuDesign,
    table: VariableTable,
    roles: Vec<Role>,
    v: f64,
    params: Vec<f64>,
    param_kinds: Vec<Param>,
    built: Option<Built>,
}

impl Built {
    fn plant_state(&mut self) -> &nalgebra::DVector<f64> {
        let tl = &self.tl;
        self.state.get_or_insert_with(|| tl.plant_state())
    }
}

impl LoopFmu {
    pub fn new(design: LoopFmuDesign) -> Result<Self, String> {
        if !(design.start_velocity_m_s.is_finite() && design.start_velocity_m_s > 0.0) {
            return Err(format!(
                "start velocity {} m/s must be finite and > 0",
                design.start_velocity_m_s
            ));
        }
        let (table, roles) = variables(&design);
        let mut params = Vec::new();
        let mut param_kinds = Vec::new();
        for (v, r) in table.variables.iter().zip(&roles) {
            if let Role::Param(_, p) = r {
                params.push(v.start.unwrap_or(0.0));
                param_kinds.push(*p);
            }
        }
        let mut fmu = LoopFmu {
            v: design.start_velocity_m_s,
            design,
            table,
            roles,
            params,
            param_kinds,
            built: None,
        };
        // build once now, so a design that cannot step is refused at instantiation
        fmu.ensure_built()?;
        Ok(fmu)
    }

    fn role(&self, vr: u32) -> Result<Role, FmiError> {
        (vr as usize)
            .checked_sub(1)
            .and_then(|i| self.roles.get(i))
            .copied()
            .ok_or_else(|| fmi_error(format!("unknown value reference {vr}")))
    }

    fn param(&self, p: Param) -> f64 {
        let k = self
            .param_kinds
            .iter()
            .position(|q| *q == p)
            .expect("declared parameter");
        self.params[k]
    }

    /// The time loop for the current parameters (rebuilt only when a fixed parameter changed).
    fn ensure_built(&mut self) -> Result<(), String> {
        let fixed_same = |b: &Built| {
            b.params
                .iter()
                .zip(&self.params)
                .zip(&self.param_kinds)
                .all(|((a, c), k)| *k == Param::Density || a.to_bits() == c.to_bits())
        };
        let density = self.param(Param::Density);
        if let Some(b) = self.built.as_mut() {
            if fixed_same(b) {
                b.tl.set_density(density);
                return Ok(());
            }
        }
        let built = self.build()?;
        self.built = Some(built);
        Ok(())
    }

    fn build(&self) -> Result<Built, String> {
        let d = &self.design.design;
        let mut lin = d.linear.clone();
        let step = d.step_s;
        let delay_s = self.param(Param::Delay);
        lin.path.delay_s = delay_s;
        lin.path.compensation_s = if self.param(Param::Compensation) != 0.0 {
            delay_s
        } else {
            0.0
        };
        let fc = self.param(Param::BandLimit);
        lin.path.band_limit_hz = (fc > 0.0).then_some(fc);
        lin.density_kg_m3 = self.param(Param::Density);
        let level = self.param(Param::NoiseLevel);
        let model = self.param(Param::NoiseModel) as i64;
        let seed = self.param(Param::Seed) as u64;
        if level > 0.0 && model & 2 != 0 {
            let eq = &lin.eq;
            let hat = perturbed_shapes(&eq.phi_j.select_columns(&eq.aero_mode_indices), level, seed);
            let mut noisy = Equivalence::new(&eq.phi_j, &hat).map_err(|e| format!("noise_level = {level}: {e}"))?;
            noisy.aero_mode_indices = eq.aero_mode_indices.clone();
            lin.eq = noisy;
        }
        let scales: Vec<(ExciterParam, f64)> = self
            .param_kinds
            .iter()
            .zip(&self.params)
            .filter_map(|(k, v)| match k {
                Param::Scale(p) => Some((*p, *v)),
                _ => None,
            })
            .collect();
        if let (Some(rig), Actuation::Controlled { controller, .. }) = (&self.design.rig, &lin.actuation) {
            if scales.iter().any(|(_, s)| *s != 1.0) {
                let mut r = rig.clone();
                for e in r.exciters.iter_mut() {
                    for (p, s) in &scales {
                        let v = p.get(&e.params) * s;
                        p.check(v)
                            .map_err(|m| format!("exciter_scale.{} = {s}: {m}", scale_name(*p)))?;
                        p.set(&mut e.params, v);
                    }
                }
                let ss = RigStateSpace::from_design(&r).map_err(|e| e.to_string())?;
                lin.actuation = Actuation::Controlled {
                    rig: ss.lti(),
                    controller: controller.clone(),
                };
            }
        }
        let window_s = self.param(Param::DampingWindow);
        let window = (window_s / step).round();
        if window.is_nan() || window < 1.0 {
            return Err(format!(
                "damping_window_s = {window_s}: must be at least one loop step ({step} s)"
            ));
        }
        let mut tl = TimeLoop::new(&lin, d.controller.as_ref(), step).map_err(|e| e.to_string())?;
        let settings = TimeSettings {
            step_s: step,
            sensor_noise: 0.0,
            seed,
            disturbance_m: self.param(Param::Disturbance),
        };
        let noise_sd = if level > 0.0 && model & 1 != 0 {
            let n = (NOISE_REFERENCE_S / step).round() as usize;
            let clean = tl.run(Velocity::Constant(self.v), n, &settings);
            Some(clean.sensor_rms.iter().map(|r| level * r).collect())
        } else {
            None
        };
        tl.start(&settings);
        let j = lin.eq.n_points;
        let (current_rows, q_offset) = match &lin.actuation {
            Actuation::Ideal { .. } => (None, 0),
            // rig states [q̇; q; I] (rig::continuous), outputs [U; U̇; Ü; f; I]
            Actuation::Controlled { rig, .. } => (Some(rig.c.rows(4 * j, j).into_owned()), lin.eq.n_truth_modes),
        };
        Ok(Built {
            tl,
            noise_sd,
            current_rows,
            q_offset,
            params: self.params.clone(),
            monitor: Monitor::new(window as u64, j),
            prepared: false,
            state: None,
        })
    }

    fn built(&mut self) -> Result<&mut Built, FmiError> {
        self.ensure_built().map_err(fmi_error)?;
        Ok(self.built.as_mut().expect("built"))
    }

    fn prepared(&mut self) -> Result<&mut Built, FmiError> {
        let v = self.v;
        let b = self.built()?;
        if !b.prepared {
            b.tl.prepare(v, b.noise_sd.as_deref());
            b.prepared = true;
        }
        Ok(b)
    }
}

impl FmuModel for LoopFmu {
    fn variables(&self) -> &VariableTable {
        &self.table
    }

    fn get_value(&mut self, vr: u32) -> Result<f64, FmiError> {
        let role = self.role(vr)?;
        if let Role::Velocity = role {
            return Ok(self.v);
        }
        if let Role::Param(k, _) = role {
            return Ok(self.params[k]);
        }
        let b = self.prepared()?;
        Ok(match role {
            Role::GrowthRate => b.monitor.growth_1_s,
            Role::Damping => b.monitor.damping,
            Role::Modal(r) => {
                let k = b.q_offset + r;
                b.plant_state()[k]
            }
            Role::Current(i) => match b.current_rows.clone() {
                Some(c) => (c.row(i) * b.plant_state())[0],
                None => 0.0,
            },
            Role::Motion(k) => b.tl.last().sensors_clean[k],
            Role::ForceRef(i) => b.tl.last().force_ref_n[i],
            Role::Force(i) => b.tl.last().force_n[i],
            Role::Voltage(i) => b.tl.last().drive[i],
            Role::Estimate(r) => b.tl.last().modal_estimate[r],
            Role::Velocity | Role::Param(..) => {
                return Err(fmi_error("internal: an input or parameter read as an output"))
            }
        })
    }

    fn set_value(&mut self, vr: u32, value: f64, _phase: Phase) -> Result<(), FmiError> {
        match self.role(vr)? {
            Role::Velocity => {
                if value <= 0.0 {
                    return Err(fmi_error(format!(
                        "flow_velocity = {value}: must be > 0 (the reduced frequency k = ω b / V)"
                    )));
                }
                self.v = value;
                if let Some(b) = self.built.as_mut() {
                    b.prepared = false;
                }
                Ok(())
            }
            Role::Param(k, p) => {
                if p == Param::DampingWindow && value <= 0.0 {
                    return Err(fmi_error(format!("damping_window_s = {value}: must be > 0")));
                }
                if matches!(p, Param::Scale(_)) && value <= 0.0 {
                    return Err(fmi_error(format!(
                        "{} = {value}: a scale must be > 0",
                        self.table.variables[vr as usize - 1].name
                    )));
                }
                self.params[k] = value;
                if p == Param::Density {
                    if let Some(b) = self.built.as_mut() {
                        b.tl.set_density(value);
                        b.prepared = false;
                    }
                }
                Ok(())
            }
            _ => Err(fmi_error(format!(
                "value reference {vr} is an output and cannot be set"
            ))),
        }
    }

    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        self.ensure_built().map_err(fmi_error)
    }

    fn do_step(&mut self, step_s: f64) -> Result<(), FmiError> {
        let dt = self.design.design.step_s;
        let n = whole_steps(step_s, dt).ok_or_else(|| {
            fmi_error(format!(
                "communication step {step_s} s is not a whole multiple of the loop step {dt} s"
            ))
        })?;
        let v = self.v;
        let b = self.built()?;
        let j = b.tl.n_points();
        for _ in 0..n {
            if !b.prepared {
                b.tl.prepare(v, b.noise_sd.as_deref());
            }
            b.tl.commit();
            b.state = None;
            // the monitor follows the true displacement at the new sample
            b.tl.prepare(v, b.noise_sd.as_deref());
            b.prepared = true;
            b.monitor.add(&b.tl.last().sensors_clean[..j], dt);
        }
        Ok(())
    }

    fn reset(&mut self) -> Result<(), FmiError> {
        let fresh = LoopFmu::new(self.design.clone()).map_err(fmi_error)?;
        *self = fresh;
        Ok(())
    }

    /// The force references and, through them, the drive depend on V at the same sample.
    fn output_dependencies(&self) -> Vec<Vec<u32>> {
        let delay_free = self.design.design.linear.path.delay_s == 0.0;
        let controlled = self.design.design.controller.is_some();
        self.table
            .outputs()
            .map(|v| {
                let role = self.roles[v.value_reference as usize - 1];
                let on_v = match role {
                    Role::ForceRef(_) => true,
                    // without delay the drive sees this sample's reference (ideal: it is the force)
                    Role::Voltage(_) => delay_free,
                    Role::Force(_) => delay_free && !controlled,
                    _ => false,
                };
                if on_v {
                    vec![1]
                } else {
                    vec![]
                }
            })
            .collect()
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.f64(self.v);
        w.f64s(&self.params);
        match &self.built {
            None => w.u32(0),
            Some(b) => {
                w.u32(1);
                let s = b.tl.save();
                write_loop_state(w, &s);
                w.f64s(&b.monitor.to_vec());
            }
        }
    }

    fn check_state(&self, r: &mut StateReader) -> Result<(), FmiError> {
        self.parse(r).map(|_| ())
    }

    fn load_state(&mut self, r: &mut StateReader) -> Result<(), FmiError> {
        let (v, params, loop_state) = self.parse(r)?;
        let old = (self.v, self.params.clone());
        self.v = v;
        self.params = params;
        let result = (|| -> Result<(), FmiError> {
            self.ensure_built().map_err(fmi_error)?;
            let b = self.built.as_mut().expect("built");
            if let Some((st, mon)) = &loop_state {
                b.tl.restore(st).map_err(|e| fmi_error(e.to_string()))?;
                b.monitor = mon.clone();
            }
            b.prepared = false;
            b.state = None;
            Ok(())
        })();
        if result.is_err() {
            self.v = old.0;
            self.params = old.1;
        }
        result
    }
}

fn write_loop_state(w: &mut StateWriter, s: &LoopState) {
    w.u64(s.sample);
    for v in [&s.plant, &s.controller, &s.lags, &s.ring, &s.u_prev] {
        w.u32(v.len() as u32);
        w.f64s(v);
    }
    w.u32(s.band.len() as u32);
    for b in &s.band {
        w.u32(b.len() as u32);
        w.f64s(b);
    }
    w.u64(s.head as u64);
    for chunk in s.rng_seed.chunks(8) {
        w.u64(u64::from_le_bytes(chunk.try_into().expect("8 bytes")));
    }
    w.u64(s.rng_word_pos as u64);
    w.u64((s.rng_word_pos >> 64) as u64);
    match &s.pending_noise {
        None => w.u32(0),
        Some(n) => {
            w.u32(n.len() as u32);
            w.f64s(n);
        }
    }
}

/// Vectors in a loop state are at most this long (a corrupt length is refused before allocating).
const MAX_STATE_LEN: usize = 1 << 20;

fn read_vec(r: &mut StateReader, what: &str) -> Result<Vec<f64>, FmiError> {
    let n = r.u32(what)? as usize;
    if n > MAX_STATE_LEN {
        return Err(fmi_error(format!("FMU state: {what} claims {n} values")));
    }
    r.f64s(n, what)
}

fn read_loop_state(r: &mut StateReader) -> Result<LoopState, FmiError> {
    let sample = r.u64("sample")?;
    let plant = read_vec(r, "plant states")?;
    let controller = read_vec(r, "controller states")?;
    let lags = read_vec(r, "lag states")?;
    let ring = read_vec(r, "delay line")?;
    let u_prev = read_vec(r, "held input")?;
    let nb = r.u32("band filters")? as usize;
    if nb > 1024 {
        return Err(fmi_error(format!("FMU state: {nb} band filters")));
    }
    let band = (0..nb)
        .map(|_| read_vec(r, "band filter"))
        .collect::<Result<Vec<_>, _>>()?;
    let head = r.u64("delay head")? as usize;
    let mut rng_seed = [0u8; 32];
    for k in 0..4 {
        rng_seed[8 * k..8 * k + 8].copy_from_slice(&r.u64("noise seed")?.to_le_bytes());
    }
    let lo = r.u64("noise position")? as u128;
    let hi = r.u64("noise position")? as u128;
    let np = r.u32("pending noise")? as usize;
    let pending_noise = if np == 0 {
        None
    } else {
        if np > MAX_STATE_LEN {
            return Err(fmi_error("FMU state: pending noise too long"));
        }
        Some(r.f64s(np, "pending noise")?)
    };
    let all = plant.iter().chain(&controller).chain(&lags).chain(&ring).chain(&u_prev);
    if all.chain(band.iter().flatten()).any(|v| !v.is_finite()) {
        return Err(fmi_error("FMU state holds non-finite loop states"));
    }
    Ok(LoopState {
        sample,
        plant,
        controller,
        band,
        lags,
        ring,
        head,
        u_prev,
        rng_seed,
        rng_word_pos: lo | (hi << 64),
        pending_noise,
    })
}

impl LoopFmu {
    #[allow(clippy::type_complexity)]
    fn parse(&self, r: &mut StateReader) -> Result<(f64, Vec<f64>, Option<(LoopState, Monitor)>), FmiError> {
        let v = r.f64("flow_velocity")?;
        let params = r.f64s(self.params.len(), "parameters")?;
        let has = r.u32("loop present")?;
        let loop_state = match has {
            0 => None,
            1 => {
                let st = read_loop_state(r)?;
                let j = self.design.design.points.len();
                let mon = r.f64s(Monitor::len(j), "damping monitor")?;
                if mon[0] < 1.0 || mon[1] >= mon[0] {
                    return Err(fmi_error("FMU state holds an invalid damping window"));
                }
                Some((st, Monitor::from_slice(&mon, j)))
            }
            k => return Err(fmi_error(format!("FMU state: loop flag {k}"))),
        };
        r.finish()?;
        if !(v.is_finite() && v > 0.0) {
            return Err(fmi_error(format!("FMU state holds flow_velocity = {v}")));
        }
        if params.iter().any(|p| !p.is_finite()) {
            return Err(fmi_error("FMU state holds a non-finite parameter"));
        }
        Ok((v, params, loop_state))
    }
}

//! DwtLoop: the whole DWT loop of `closed_loop::time_domain` behind the FMI interface. The structure
//! (or rig with its H∞ controller) starts released from the pluck at t = 0; flow velocity is a continuous
//! input (a master may ramp it), density a tunable parameter; delay, noise, seed, band limit, delay
//! compensation and a scale on each exciter parameter (the rig changes, the controller designed for the
//! nominal rig stays) are fixed parameters, applied when initialization ends.
//!
//! Outputs at a communication point t are the loop's sample at t: the true point motions, the force
//! references (after the band limit, before the delay), the forces on the structure, the drive, the coil
//! currents, the truth's modal coordinates, the estimate q̂ and a running damping estimate. By default
//! the loop's computer publishes one loop step after it samples (`computational_latency`, as DwtAero
//! and DwtController), so no output depends directly on an input; without the latency the force
//! references depend directly on flow_velocity (the aero forces at t use V(t)).

mod monitor;
mod state_codec;
mod variables;

pub use variables::{damping_window_for, LoopFmuDesign, DAMPING_WINDOW_PERIODS};

use super::model::{fmi_error, role_at, FmiError, FmuModel, NonFinite, Phase};
use super::state_bytes::{StateReader, StateWriter};
use super::variables::VariableTable;
use crate::closed_loop::time_domain::{LoopState, TimeLoop, TimeSettings, Velocity};
use crate::closed_loop::Actuation;
use crate::equivalence::noise::perturbed_shapes_at;
use crate::equivalence::Equivalence;
use crate::exciters::ExciterParam;
use crate::limits::{Estimate, MemoryLimit};
use crate::rig::discrete::whole_steps;
use crate::rig::RigStateSpace;
use monitor::Monitor;
use nalgebra::DMatrix;
use state_codec::{read_loop_state, write_loop_state};
use variables::{scale_name, variables, Param, Role};
pub use variables::{MAX_DAMPING_WINDOW_S, MAX_DELAY_S};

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
    /// The plant's physical state at this sample, computed when an output needs it (`state_fresh`).
    state: Vec<f64>,
    state_fresh: bool,
}

pub struct LoopFmu {
    design: LoopFmuDesign,
    table: VariableTable,
    roles: Vec<Role>,
    v: f64,
    params: Vec<f64>,
    param_kinds: Vec<Param>,
    /// Where density sits in `params`.
    density_at: usize,
    /// A fixed parameter was set since the loop was built (checked against the built values then).
    fixed_changed: bool,
    built: Option<Built>,
}

impl Built {
    /// Into the buffer made at build: reading an output allocates nothing.
    fn plant_state(&mut self) -> &[f64] {
        if !self.state_fresh {
            self.tl.plant_state_into(&mut self.state);
            self.state_fresh = true;
        }
        &self.state
    }
}

/// What the delay line of `delay_samples` samples at `j` points holds, for the memory check before
/// it is allocated: the line itself and its copy in every FMU state.
fn delay_line_estimate(delay_s: f64, delay_samples: f64, j: usize) -> Estimate {
    let slots = delay_samples + 1.0;
    Estimate {
        what: format!("delay_s = {delay_s} s: the delay line would hold"),
        bytes: 2.0 * slots * j as f64 * 8.0,
        detail: format!("{slots:.1e} samples x {j} points x 8 B, and as much in each FMU state"),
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
        let density_at = param_kinds
            .iter()
            .position(|p| *p == Param::Density)
            .ok_or("the loop's variable table has no density")?;
        let mut fmu = LoopFmu {
            v: design.start_velocity_m_s,
            design,
            table,
            roles,
            params,
            param_kinds,
            density_at,
            fixed_changed: false,
            built: None,
        };
        // build once now, so a design that cannot step is refused at instantiation
        fmu.ensure_built()?;
        Ok(fmu)
    }

    fn role(&self, vr: u32) -> Result<Role, FmiError> {
        role_at(&self.roles, vr, "DwtLoop")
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
        // the common case, every output read of every step: nothing fixed changed since the build
        if self.built.is_some() && !self.fixed_changed {
            return Ok(());
        }
        self.fixed_changed = false;
        let fixed_same = |b: &Built| {
            b.params
                .iter()
                .zip(&self.params)
                .zip(&self.param_kinds)
                .all(|((a, c), k)| *k == Param::Density || a.to_bits() == c.to_bits())
        };
        let density = self.params[self.density_at];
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
        // Checked here, before the delay line is allocated (the table's max bounds it already; the
        // budget also covers a design with a very short loop step).
        let samples = (delay_s / step).round();
        if (delay_s / step - samples).abs() > 1e-6 * samples.max(1.0) {
            return Err(format!(
                "delay_s = {delay_s}: must be a whole number of loop steps of {step} s (e.g. {} s)",
                samples * step
            ));
        }
        delay_line_estimate(delay_s, samples, d.points.len()).check(&MemoryLimit::from_env())?;
        lin.path.delay_s = delay_s;
        lin.path.compensation_s = if self.param(Param::Compensation) != 0.0 {
            delay_s
        } else {
            0.0
        };
        lin.path.latency_s = if self.param(Param::Latency) != 0.0 { step } else { 0.0 };
        let fc = self.param(Param::BandLimit);
        lin.path.band_limit_hz = (fc > 0.0).then_some(fc);
        lin.density_kg_m3 = self.param(Param::Density);
        let level = self.param(Param::NoiseLevel);
        let model = self.param(Param::NoiseModel) as i64;
        let seed = self.param(Param::Seed) as u64;
        if level > 0.0 && model & 2 != 0 {
            let eq = &lin.eq;
            let columns = eq.phi_j.select_columns(&eq.aero_mode_indices);
            let hat = perturbed_shapes_at(&columns, &self.design.design.points, level, seed);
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
        let n_states = tl.n_plant_states();
        Ok(Built {
            tl,
            noise_sd,
            current_rows,
            q_offset,
            params: self.params.clone(),
            monitor: Monitor::new(window as u64, j),
            prepared: false,
            state: vec![0.0; n_states],
            state_fresh: false,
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
            Role::Current(i) => {
                b.plant_state();
                match &b.current_rows {
                    Some(c) => c.row(i).iter().zip(&b.state).map(|(a, b)| a * b).sum(),
                    None => 0.0,
                }
            }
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
            // > 0 by the table (the shared layer refuses the rest)
            Role::Velocity => {
                self.v = value;
                if let Some(b) = self.built.as_mut() {
                    b.prepared = false;
                }
                Ok(())
            }
            Role::Param(k, p) => {
                self.params[k] = value;
                if p != Param::Density {
                    self.fixed_changed = true;
                }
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
            b.state_fresh = false;
            // the monitor follows the true displacement at the new sample
            b.tl.prepare(v, b.noise_sd.as_deref());
            b.prepared = true;
            b.monitor.add(&b.tl.last().sensors_clean[..j], dt);
        }
        Ok(())
    }

    /// The loop's states, then the damping monitor's sums (they overflow first when the loop grows).
    fn non_finite_state(&self) -> Option<NonFinite> {
        let b = self.built.as_ref()?;
        if let Some((what, index, value)) = b.tl.first_non_finite() {
            return Some(NonFinite {
                what,
                index: Some(index),
                value,
            });
        }
        b.monitor.first_non_finite()
    }

    fn reset(&mut self) -> Result<(), FmiError> {
        let fresh = LoopFmu::new(self.design.clone()).map_err(fmi_error)?;
        *self = fresh;
        Ok(())
    }

    /// With the computational latency (the default) nothing depends directly on V: every output at t
    /// comes from samples before t. Without it the force references and, through them, the drive depend
    /// on V at the same sample.
    fn output_dependencies(&self) -> Vec<Vec<u32>> {
        let path = &self.design.design.linear.path;
        if path.latency_s != 0.0 {
            return self.table.outputs().map(|_| vec![]).collect();
        }
        let delay_free = path.delay_s == 0.0;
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
        self.fixed_changed = true;
        let result = (|| -> Result<(), FmiError> {
            self.ensure_built().map_err(fmi_error)?;
            let b = self.built.as_mut().expect("built");
            if let Some((st, mon)) = &loop_state {
                b.tl.restore(st).map_err(|e| fmi_error(e.to_string()))?;
                b.monitor = mon.clone();
            }
            b.prepared = false;
            b.state_fresh = false;
            Ok(())
        })();
        if result.is_err() {
            self.v = old.0;
            self.params = old.1;
        }
        result
    }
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
                if mon.iter().any(|v| !v.is_finite()) || mon[0] < 1.0 || mon[1] >= mon[0] {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_delay_line_is_checked_against_the_memory_limit_before_it_is_allocated() {
        let limit = MemoryLimit::from_sources(Some("512"), None);
        // the declared max, 1 s at 10 kHz and 4 points: 10 001 samples x 4 x 8 B, twice = 640 kB
        let ok = delay_line_estimate(1.0, 1e4, 4);
        assert_eq!(ok.bytes, 2.0 * 10_001.0 * 4.0 * 8.0);
        assert!(ok.check(&limit).is_ok());
        // the 1e6 s: 1e10 samples, 640 GB
        let e = delay_line_estimate(1e6, 1e10, 4).check(&limit).unwrap_err();
        assert!(
            e.starts_with("delay_s = 1000000 s: the delay line would hold 6.4e11 bytes (1.0e10 samples x 4 points")
                && e.contains("over the 0.5 GiB limit (DWT_MEMORY_LIMIT_MB)"),
            "{e}"
        );
        // 1e300 s does not wrap to a small number: the estimate stays huge (or infinite) and is refused
        assert!(delay_line_estimate(1e300, 1e304, 4).check(&limit).is_err());
        assert!(delay_line_estimate(1e300, f64::INFINITY, 4).check(&limit).is_err());
    }
}

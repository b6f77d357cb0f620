//! The DWT loop stepped at a fixed rate (default 10 kHz), as the real-time computer runs it:
//!
//!   sample the sensors at t_k (displacement, velocity, acceleration at the points, with seeded white noise)
//!   → delay compensation → estimator q̂ = Φ̂_j⁺ U (eq 27) → minimum-state aero at the current V → f_ref (eq 28)
//!   → band limit → delay line (a shift register of whole samples) → ideal: f = f_ref, or the discrete H∞
//!   controller on e = f_ref − f_measured → held over [t_k, t_k+1) by the ZOH structure or rig.
//!
//! The structure (or rig) is discretised exactly (ZOH); the aero lags exactly for the held q̂̇ at the
//! current V (V may change every step: a ramp). Real exciters (the rig) feed nothing through to the
//! sensors, which see the state at t_k. An ideal force does (Ü = C x + D f): the acceleration at t_k carries
//! the force held over [t_k, t_k+1), solved with it when the path has no delay (module `direct`), the
//! delayed force known already otherwise.
//!
//! Timing (`SignalPath::latency_s`): with zero latency the sample at t_k drives the plant over
//! [t_k, t_k+1) (the computer is infinitely fast). With a one-sample latency the computer publishes at
//! t_k+1 what it computed from the samples at t_k: the force references one sample late, and the
//! controller's voltages one sample after the error they come from, as DwtAero and DwtController do in
//! any master that reads outputs only after doStep. The computer is armed at the release: its first
//! frame, [t_0, t_1), computes from zero inputs (so a master that never passes the outputs at t_0, as
//! fmpy's SSP runner, and one that does, give the same run), and it acts on the samples from t_1 on.

use super::aero_step::AeroStep;
use super::direct::Direct;
use super::linear::{Actuation, LinearLoop};
use super::stepper::LtiStepper;
use super::LoopError;
use crate::control::discretise::{discretise, DiscreteController, Method};
use crate::control::realisation::ControllerRuntime;
use crate::rig::matvec::matvec;
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Settings of a time-domain run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeSettings {
    /// Loop sample time (s).
    pub step_s: f64,
    /// Sensor noise ε: white, standard deviation ε × the RMS of that sensor's noise-free signal over the run.
    pub sensor_noise: f64,
    pub seed: u64,
    /// The disturbance: the loop starts from rest in the static deflection under equal forces at every point
    /// (a pluck), scaled to this largest point displacement (m), and is released at t = 0.
    pub disturbance_m: f64,
}

impl Default for TimeSettings {
    fn default() -> Self {
        TimeSettings {
            step_s: 1e-4,
            sensor_noise: 0.0,
            seed: 1,
            disturbance_m: 1e-3,
        }
    }
}

/// Flow velocity over a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Velocity {
    Constant(f64),
    /// V(t) = start + rate t (m/s, m/s²).
    Ramp {
        start_m_s: f64,
        rate_m_s2: f64,
    },
}

impl Velocity {
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            Velocity::Constant(v) => v,
            Velocity::Ramp { start_m_s, rate_m_s2 } => start_m_s + rate_m_s2 * t,
        }
    }
}

/// What a run records at every sample.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Record {
    pub step_s: f64,
    pub n_points: usize,
    /// Point displacements as measured (with the sensor noise), sample-major (n_samples × j).
    pub displacement_m: Vec<f64>,
    /// Force references and applied forces at the points (n_samples × j).
    pub force_ref_n: Vec<f64>,
    pub force_n: Vec<f64>,
    /// RMS of each noise-free sensor signal over the run ([U; U̇; Ü], 3j).
    pub sensor_rms: Vec<f64>,
}

impl Record {
    pub fn n_samples(&self) -> usize {
        self.displacement_m.len() / self.n_points.max(1)
    }
}

/// The loop laid out for stepping.
pub struct TimeLoop {
    j: usize,
    step_s: f64,
    /// Structure or rig, discretised (ZOH): outputs [U; U̇; Ü] (3j), and for a controlled loop the measured
    /// force (j) after them. The sensors see the input held over the previous step.
    plant: LtiStepper,
    controlled: bool,
    controller: Option<LtiStepper>,
    /// Delay compensation (extrapolation) on the sensors, None when off.
    comp: Option<Vec<f64>>,
    band: Option<Vec<ControllerRuntime>>,
    delay_samples: usize,
    /// One-sample computational latency (see the module docs).
    latency: bool,
    /// Estimator, minimum-state aero and force mapping, with the lag states.
    aero: AeroStep,
    /// The ideal force's feed-through into the sensors (None for real exciters: their coils lag).
    direct: Option<Direct>,
    /// The released static deflection at unit disturbance (physical state, largest point displacement 1).
    pluck: Vec<f64>,
    w: Work,
}

impl TimeLoop {
    /// From a linear loop; `controller` is the discrete force controller of a controlled loop (its step must
    /// be the loop's).
    pub fn new(lin: &LinearLoop, controller: Option<&DiscreteController>, step_s: f64) -> Result<TimeLoop, LoopError> {
        if !(step_s.is_finite() && step_s > 0.0) {
            return Err(super::invalid("loop.step_s", step_s, "must be finite and > 0"));
        }
        let j = lin.eq.n_points;
        let path = lin.path;
        let d = path.delay_s / step_s;
        let delay_samples = d.round();
        if (d - delay_samples).abs() > 1e-6 * d.max(1.0) {
            return Err(super::invalid(
                "loop.delay_ms",
                path.delay_s * 1e3,
                format!(
                    "the time-domain loop delays by whole samples of {} ms: use a multiple of it (e.g. {} ms)",
                    step_s * 1e3,
                    delay_samples * step_s * 1e3
                ),
            ));
        }
        // plant outputs: sensors (3j), then the measured force (j) when controlled
        let (a, b, c, dm, ctl) = match &lin.actuation {
            Actuation::Ideal { structure } => (
                structure.a.clone(),
                structure.b.clone(),
                structure.c.clone(),
                structure.d.clone(),
                None,
            ),
            Actuation::Controlled { rig, .. } => {
                let k = controller.ok_or_else(|| {
                    super::invalid(
                        "actuation",
                        "controlled",
                        "the time-domain loop needs the discrete controller",
                    )
                })?;
                if (k.step_s - step_s).abs() > 1e-12 * step_s {
                    return Err(super::invalid(
                        "control.sample_time_s",
                        k.step_s,
                        format!("the controller must run at the loop's step {step_s} s"),
                    ));
                }
                (
                    rig.a.clone(),
                    rig.b.clone(),
                    rig.c.rows(0, 4 * j).into_owned(),
                    DMatrix::zeros(4 * j, j),
                    Some(LtiStepper::new(&k.ss)),
                )
            }
        };
        // released from the static deflection under equal held inputs (the rig FMU starts from the same)
        let pluck = crate::lti::unit_pluck(
            &crate::lti::StateSpace {
                a: a.clone(),
                b: b.clone(),
                c: c.clone(),
                d: dm.clone(),
            },
            j,
        )
        .map_err(|e| LoopError::Numerical(format!("the loop's disturbance: {e}")))?;
        let direct = if ctl.is_none() { Direct::new(j, &dm) } else { None };
        let zd = crate::rig::discrete::zoh(&a, &b, &c, step_s).map_err(|e| LoopError::Numerical(e.to_string()))?;
        let plant = LtiStepper::new(&crate::lti::StateSpace {
            a: zd.ad,
            b: zd.bd,
            c,
            d: dm,
        });
        let band = match path.band_limit_hz {
            Some(fc) => {
                let one = super::blocks::band_limit(fc, 1).map_err(LoopError::Numerical)?;
                let dk = discretise(&one, step_s, Method::Tustin, Some(fc))
                    .map_err(|e| LoopError::Numerical(e.to_string()))?;
                Some((0..j).map(|_| ControllerRuntime::new(&dk)).collect())
            }
            None => None,
        };
        let l = path.latency_s / step_s;
        let latency = l != 0.0;
        if latency && (l - 1.0).abs() > 1e-9 {
            return Err(super::invalid(
                "loop.latency_s",
                path.latency_s,
                format!("the time-domain loop models a latency of 0 or one step ({step_s} s)"),
            ));
        }
        let aero = AeroStep::new(&lin.aero, &lin.eq, lin.density_kg_m3);
        let line = delay_samples as usize + latency as usize;
        let work = Work::new(j, line, plant.n_outputs(), aero.n_modes(), 1);
        Ok(TimeLoop {
            j,
            step_s,
            plant,
            controlled: ctl.is_some(),
            controller: ctl,
            comp: (path.compensation_s != 0.0)
                .then(|| super::blocks::extrapolation(path.compensation_s, j).as_slice().to_vec()),
            band,
            delay_samples: delay_samples as usize,
            latency,
            aero,
            w: work,
            pluck,
            direct,
        })
    }

    pub fn step_s(&self) -> f64 {
        self.step_s
    }

    /// Whether the computer publishes one sample late (the FMU family's timing).
    pub fn has_latency(&self) -> bool {
        self.latency
    }

    /// Length of the shift register: the delay and the latency, in samples.
    fn line(&self) -> usize {
        self.delay_samples + self.latency as usize
    }

    pub fn n_points(&self) -> usize {
        self.j
    }

    pub fn n_aero_modes(&self) -> usize {
        self.aero.n_modes()
    }

    /// Samples taken since the start.
    pub fn sample(&self) -> u64 {
        self.w.sample
    }

    /// Forces (N, one per point) added to the force references from the next sample on, until changed: the
    /// exciters' random forcing of a flutter test (src/identify/campaign.rs). Zero after `start`.
    pub fn set_excitation(&mut self, force_n: &[f64]) {
        self.w.excitation.copy_from_slice(&force_n[..self.j]);
    }

    /// Change the air density between samples (a tunable parameter of the loop FMU).
    pub fn set_density(&mut self, density_kg_m3: f64) {
        self.aero.density_kg_m3 = density_kg_m3;
    }

    /// The plant's physical state now: [q; q̇] of the structure, or the rig's [q̇; q; I].
    pub fn plant_state(&self) -> nalgebra::DVector<f64> {
        self.plant.physical_state()
    }

    /// The plant's physical state into `out` (its length is the plant's state count), without allocating.
    pub fn plant_state_into(&self, out: &mut [f64]) {
        self.plant.physical_state_into(out)
    }

    pub fn n_plant_states(&self) -> usize {
        self.plant.n_states()
    }

    /// The first state that is not finite, as (which, index, value): plant, controller, band-limit
    /// filters, aero lags, delay line. For the FMU's check after each step; no allocation.
    pub fn first_non_finite(&self) -> Option<(&'static str, usize, f64)> {
        let first = |what: &'static str, xs: &[f64]| xs.iter().position(|x| !x.is_finite()).map(|i| (what, i, xs[i]));
        first("plant state", self.plant.state())
            .or_else(|| {
                self.controller
                    .as_ref()
                    .and_then(|c| first("controller state", c.state()))
            })
            .or_else(|| {
                self.band
                    .iter()
                    .flatten()
                    .find_map(|b| first("band-limit filter state", b.state()))
            })
            .or_else(|| first("aero lag state", &self.aero.xa))
            .or_else(|| first("delay line", &self.w.ring))
    }

    /// Whether the plant and the controller step in modal form (what the benchmark reports).
    pub fn modal(&self) -> (bool, Option<bool>) {
        (self.plant.modal, self.controller.as_ref().map(|c| c.modal))
    }

    /// Flops of one step (2 × multiply-adds), for the benchmark's report.
    pub fn flops_per_step(&self) -> usize {
        let j = self.j;
        let mut macs = self.plant.macs_per_step() + 9 * j * j;
        macs += self.aero.macs();
        if let Some(c) = &self.controller {
            macs += c.macs_per_step();
        }
        2 * macs
    }

    /// Run `n_samples` steps from the disturbance at `velocity`. With sensor noise the run is made twice: once
    /// noise-free for each sensor's RMS, then with the noise.
    pub fn run(&mut self, velocity: Velocity, n_samples: usize, settings: &TimeSettings) -> Record {
        let clean = self.run_once(velocity, n_samples, settings, None);
        if settings.sensor_noise <= 0.0 {
            return clean;
        }
        let sd: Vec<f64> = clean.sensor_rms.iter().map(|r| settings.sensor_noise * r).collect();
        let mut noisy = self.run_once(velocity, n_samples, settings, Some(&sd));
        noisy.sensor_rms = clean.sensor_rms;
        noisy
    }

    fn run_once(
        &mut self,
        velocity: Velocity,
        n_samples: usize,
        settings: &TimeSettings,
        noise_sd: Option<&[f64]>,
    ) -> Record {
        let j = self.j;
        self.start(settings);
        let mut sq = vec![0.0; 3 * j];
        let mut rec = Record {
            step_s: self.step_s,
            n_points: j,
            displacement_m: Vec::with_capacity(n_samples * j),
            force_ref_n: Vec::with_capacity(n_samples * j),
            force_n: Vec::with_capacity(n_samples * j),
            sensor_rms: vec![],
        };
        for k in 0..n_samples {
            let v = velocity.at(k as f64 * self.step_s);
            self.step(v, noise_sd);
            let w = &self.w;
            for (s, yi) in sq.iter_mut().zip(&w.y_clean) {
                *s += yi * yi;
            }
            rec.displacement_m.extend_from_slice(&w.y[..j]);
            rec.force_ref_n.extend_from_slice(&w.f_pub);
            rec.force_n.extend_from_slice(&w.f_applied);
        }
        rec.sensor_rms = sq.iter().map(|s| (s / n_samples.max(1) as f64).sqrt()).collect();
        rec
    }

    /// Put the loop at rest in the pluck of `settings` (zero controller, filters, lags and delay line) with
    /// the noise stream seeded: the start of a run, and of a stepped one (`step`).
    pub fn start(&mut self, settings: &TimeSettings) {
        let x0: Vec<f64> = self.pluck.iter().map(|p| settings.disturbance_m * p).collect();
        self.plant.reset(&x0);
        if let Some(c) = self.controller.as_mut() {
            let zero = vec![0.0; c.n_states()];
            c.reset(&zero);
        }
        if let Some(b) = self.band.as_mut() {
            b.iter_mut().for_each(|r| r.reset());
        }
        self.aero.reset();
        self.w = Work::new(
            self.j,
            self.line(),
            self.plant.n_outputs(),
            self.aero.n_modes(),
            settings.seed,
        );
    }

    /// One loop sample at flow velocity `v` (the sensors at t_k, the force held over [t_k, t_k+1)); with
    /// `noise_sd` the sensors get white noise of those standard deviations ([U; U̇; Ü], 3j).
    pub fn step(&mut self, v: f64, noise_sd: Option<&[f64]>) {
        self.prepare(v, noise_sd);
        self.commit();
    }

    /// The first half of a sample: everything at t_k (sensors, estimate, aero forces, delayed reference,
    /// drive) from the state at t_k, with nothing committed. Calling it again at the same sample (a master
    /// that changes V after reading the outputs) gives the answer for the new V; the sample's noise is drawn
    /// once.
    pub fn prepare(&mut self, v: f64, noise_sd: Option<&[f64]>) {
        let j = self.j;
        let line = self.line();
        // the computer's inputs: zero in its first frame when it publishes late (armed at the release)
        let idle = self.latency && self.w.sample == 0;
        let w = &mut self.w;
        w.v = v;
        // the force the sensors see: with an ideal force behind a delay or a latency, the one held over the
        // coming step (already known); otherwise the last step's (solved below for the ideal force)
        if self.direct.is_some() && line > 0 {
            let slot = (w.head + 1) % (line + 1);
            w.u_sense.copy_from_slice(&w.ring[slot * j..(slot + 1) * j]);
        } else {
            w.u_sense.copy_from_slice(&w.u_prev);
        }
        // sensors at t_k (and the measured force)
        self.plant.output(&w.u_sense, &mut w.y);
        w.y_clean.copy_from_slice(&w.y[..3 * j]);
        if let Some(sd) = noise_sd {
            if w.noise_for != Some(w.sample) {
                for (nz, _) in w.noise.iter_mut().zip(sd) {
                    *nz = StandardNormal.sample(&mut w.rng);
                }
                w.noise_for = Some(w.sample);
            }
            for ((yi, s), nz) in w.y.iter_mut().zip(sd).zip(&w.noise) {
                *yi += s * nz;
            }
        }
        self.force_path(v, idle);
        if line == 0 {
            self.solve_direct(v);
        }
        let w = &mut self.w;
        // shift register: what was written `ago` samples before this one (0: this sample's reference)
        let ago = |w: &Work, m: usize| -> std::ops::Range<usize> {
            let slot = (w.head + line + 1 - m) % (line + 1);
            slot * j..(slot + 1) * j
        };
        // what the computer publishes now (the latency) and what reaches the force path (and the delay)
        if self.latency {
            let r = ago(w, 1);
            w.f_pub.copy_from_slice(&w.ring[r]);
        } else {
            w.f_pub.copy_from_slice(&w.fb);
        }
        let delayed: &[f64] = if line == 0 { &w.fb } else { &w.ring[ago(w, line)] };
        if self.controlled {
            let measured = &w.y[3 * j..4 * j];
            for ((e, r), f) in w.e.iter_mut().zip(delayed).zip(measured) {
                *e = if idle { 0.0 } else { r - f };
            }
            let ctl = self.controller.as_mut().expect("controlled loop has a controller");
            if self.latency {
                // the voltage computed now goes out at t_k+1; the one computed at t_k−1 drives this step
                ctl.output(&w.e, &mut w.u_next);
                w.u.copy_from_slice(&w.u_latched);
            } else {
                ctl.output(&w.e, &mut w.u);
            }
            w.f_applied.copy_from_slice(measured);
        } else {
            w.u.copy_from_slice(delayed);
            w.f_applied.copy_from_slice(&w.u);
        }
    }

    /// Estimator (eq 27), aero forces from the lag states at t_k, force mapping (eq 28) and band limit, from
    /// the sensors now (`w.y`) into `w.fb`; no state changes.
    fn force_path(&mut self, v: f64, idle: bool) {
        let j = self.j;
        let w = &mut self.w;
        match &self.comp {
            _ if idle => w.yc.iter_mut().for_each(|x| *x = 0.0),
            Some(c) => matvec(&mut w.yc, c, &w.y[..3 * j]),
            None => w.yc.copy_from_slice(&w.y[..3 * j]),
        }
        self.aero.forces(&w.yc, v);
        let fref = &self.aero.fref;
        if let Some(b) = self.band.as_mut() {
            for ((filter, fr), out) in b.iter_mut().zip(fref).zip(w.fb.iter_mut()) {
                let mut o = [0.0];
                filter.output(&[*fr], &mut o);
                *out = o[0];
            }
        } else {
            w.fb.copy_from_slice(fref);
        }
        // the test's random forcing, added to the references (`set_excitation`)
        for (f, x) in w.fb.iter_mut().zip(&w.excitation) {
            *f += x;
        }
    }

    /// The ideal force with no delay: solve the sample's algebraic loop f = f₀ + M f through the sensors'
    /// feed-through (module `direct`), then read the sensors and the force path with the solved force.
    fn solve_direct(&mut self, v: f64) {
        let Some(mut d) = self.direct.take() else {
            return;
        };
        let j = self.j;
        d.y0.copy_from_slice(&self.w.y[..3 * j]);
        d.base.copy_from_slice(&self.w.fb);
        for i in 0..j {
            for (k, yk) in self.w.y[..3 * j].iter_mut().enumerate() {
                *yk = d.y0[k] + d.column(i)[k];
            }
            self.force_path(v, false);
            for r in 0..j {
                d.m[r * j + i] = self.w.fb[r] - d.base[r];
            }
        }
        let w = &mut self.w;
        for r in 0..j {
            let mu: f64 = (0..j).map(|c| d.m[r * j + c] * w.u_sense[c]).sum();
            w.u_star[r] = d.base[r] - mu;
        }
        // a singular I − M leaves the sample as read (with the step before's force)
        let solved = d.solve(&mut w.u_star);
        for k in 0..3 * j {
            let dy: f64 = if solved {
                (0..j).map(|i| d.column(i)[k] * (w.u_star[i] - w.u_sense[i])).sum()
            } else {
                0.0
            };
            w.y[k] = d.y0[k] + dy;
            w.y_clean[k] += dy;
        }
        self.direct = Some(d);
        self.force_path(v, false);
    }

    /// The second half: the lags, the filters, the delay line and the controller take their step, and the
    /// plant is held at the drive over [t_k, t_k+1).
    pub fn commit(&mut self) {
        let j = self.j;
        let w = &mut self.w;
        // lags over the step, exact for the held E q̂̇
        self.aero.advance(w.v, self.step_s);
        if let Some(b) = self.band.as_mut() {
            for (filter, fr) in b.iter_mut().zip(&self.aero.fref) {
                filter.advance(&[*fr]);
            }
        }
        let slots = self.delay_samples + self.latency as usize + 1;
        let head = w.head;
        w.ring[head * j..(head + 1) * j].copy_from_slice(&w.fb);
        w.head = (head + 1) % slots;
        if let Some(ctl) = self.controller.as_mut() {
            ctl.advance(&w.e);
        }
        self.plant.advance(&w.u);
        w.u_prev.copy_from_slice(&w.u);
        if self.latency {
            w.u_latched.copy_from_slice(&w.u_next);
            w.qh_pub.copy_from_slice(&self.aero.qh);
        }
        w.sample += 1;
    }

    /// The last sample: point displacements as measured (j), the clean sensors [U; U̇; Ü] (3j), the force
    /// references the computer publishes (after the band limit, before the delay: with latency, those of
    /// the sample before), the forces on the structure (j) and the loop's drive (forces or amplifier
    /// voltages, j).
    pub fn last(&self) -> SampleView<'_> {
        let j = self.j;
        SampleView {
            displacement_m: &self.w.y[..j],
            sensors: &self.w.y[..3 * j],
            sensors_clean: &self.w.y_clean,
            modal_estimate: if self.latency { &self.w.qh_pub } else { &self.aero.qh },
            force_ref_n: &self.w.f_pub,
            force_n: &self.w.f_applied,
            drive: &self.w.u,
        }
    }

    /// What changes while running, as plain data (what an FMU state holds; the design stays out).
    pub fn save(&self) -> LoopState {
        LoopState {
            sample: self.w.sample,
            plant: self.plant.internal_state(),
            controller: self.controller.as_ref().map(|c| c.internal_state()).unwrap_or_default(),
            band: self
                .band
                .as_ref()
                .map(|b| b.iter().map(|r| r.state().to_vec()).collect())
                .unwrap_or_default(),
            lags: self.aero.xa.clone(),
            ring: self.w.ring.clone(),
            head: self.w.head,
            u_prev: self.w.u_prev.clone(),
            latched: if self.latency {
                [self.w.u_latched.as_slice(), &self.w.qh_pub].concat()
            } else {
                vec![]
            },
            rng_seed: self.w.rng.get_seed(),
            rng_word_pos: self.w.rng.get_word_pos(),
            pending_noise: (self.w.noise_for == Some(self.w.sample)).then(|| self.w.noise.clone()),
        }
    }

    /// Continue from a saved state; a state of another loop (wrong sizes) is refused and nothing changes.
    pub fn restore(&mut self, st: &LoopState) -> Result<(), LoopError> {
        let band_ok = match &self.band {
            Some(b) => st.band.len() == b.len() && b.iter().zip(&st.band).all(|(r, x)| r.state().len() == x.len()),
            None => st.band.is_empty(),
        };
        let ctl_n = self.controller.as_ref().map_or(0, |c| c.n_states());
        if st.plant.len() != self.plant.n_states()
            || st.controller.len() != ctl_n
            || !band_ok
            || st.lags.len() != self.aero.n_lags()
            || st.ring.len() != self.w.ring.len()
            || st.head > self.line()
            || st.u_prev.len() != self.j
            || st.latched.len() != if self.latency { self.j + self.aero.n_modes() } else { 0 }
            || st.pending_noise.as_ref().is_some_and(|n| n.len() != 3 * self.j)
        {
            return Err(super::invalid(
                "loop state",
                "sizes",
                "the state was saved from another loop",
            ));
        }
        self.plant.set_internal_state(&st.plant);
        if let Some(c) = self.controller.as_mut() {
            c.set_internal_state(&st.controller);
        }
        if let Some(b) = self.band.as_mut() {
            for (r, x) in b.iter_mut().zip(&st.band) {
                r.set_state(x);
            }
        }
        self.w.sample = st.sample;
        self.aero.xa.copy_from_slice(&st.lags);
        self.w.ring.copy_from_slice(&st.ring);
        self.w.head = st.head;
        self.w.u_prev.copy_from_slice(&st.u_prev);
        if self.latency {
            let (u, q) = st.latched.split_at(self.j);
            self.w.u_latched.copy_from_slice(u);
            self.w.qh_pub.copy_from_slice(q);
        }
        self.w.rng = ChaCha8Rng::from_seed(st.rng_seed);
        self.w.rng.set_word_pos(st.rng_word_pos);
        match &st.pending_noise {
            Some(n) => {
                self.w.noise.copy_from_slice(n);
                self.w.noise_for = Some(st.sample);
            }
            None => self.w.noise_for = None,
        }
        Ok(())
    }
}

/// The last sample of a stepped loop (borrowed from it).
pub struct SampleView<'a> {
    pub displacement_m: &'a [f64],
    /// [U; U̇; Ü] as measured (with the noise).
    pub sensors: &'a [f64],
    pub sensors_clean: &'a [f64],
    /// q̂ of the estimator (eq 27), m.
    pub modal_estimate: &'a [f64],
    pub force_ref_n: &'a [f64],
    pub force_n: &'a [f64],
    pub drive: &'a [f64],
}

/// What changes while the loop runs: internal states of the plant, the controller and the band-limit
/// filters, the aero lags, the delay line, the held input and the position in the noise stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopState {
    pub sample: u64,
    pub plant: Vec<f64>,
    pub controller: Vec<f64>,
    pub band: Vec<Vec<f64>>,
    pub lags: Vec<f64>,
    pub ring: Vec<f64>,
    pub head: usize,
    pub u_prev: Vec<f64>,
    /// With latency: the voltages computed at the last sample (j, they drive the next step) and the
    /// estimate q̂ published with them (m); empty without.
    #[serde(default)]
    pub latched: Vec<f64>,
    pub rng_seed: [u8; 32],
    pub rng_word_pos: u128,
    /// The noise already drawn for the current sample (a state saved between prepare and commit).
    #[serde(default)]
    pub pending_noise: Option<Vec<f64>>,
}

/// Working storage of a run (no allocation per step).
#[derive(Debug, Clone)]
struct Work {
    sample: u64,
    y: Vec<f64>,
    y_clean: Vec<f64>,
    yc: Vec<f64>,
    /// Flow velocity of the prepared sample.
    v: f64,
    fb: Vec<f64>,
    ring: Vec<f64>,
    head: usize,
    e: Vec<f64>,
    u: Vec<f64>,
    u_prev: Vec<f64>,
    /// The force the sensors see at this sample, and the solved force of the ideal loop without delay.
    u_sense: Vec<f64>,
    u_star: Vec<f64>,
    /// With latency: the voltages computed at this sample (published at the next), the ones computed at
    /// the last sample (the drive now), and the estimate published now.
    u_next: Vec<f64>,
    u_latched: Vec<f64>,
    qh_pub: Vec<f64>,
    /// The force references the computer publishes at this sample.
    f_pub: Vec<f64>,
    f_applied: Vec<f64>,
    /// The noise of sample `noise_for` (drawn once per sample).
    noise: Vec<f64>,
    noise_for: Option<u64>,
    rng: ChaCha8Rng,
    /// Forces added to the references (`set_excitation`).
    excitation: Vec<f64>,
}

impl Work {
    fn new(j: usize, line: usize, n_plant_outputs: usize, m: usize, seed: u64) -> Work {
        Work {
            sample: 0,
            y: vec![0.0; n_plant_outputs],
            y_clean: vec![0.0; 3 * j],
            yc: vec![0.0; 3 * j],
            v: f64::NAN,
            fb: vec![0.0; j],
            ring: vec![0.0; j * (line + 1)],
            head: 0,
            e: vec![0.0; j],
            u: vec![0.0; j],
            u_prev: vec![0.0; j],
            u_sense: vec![0.0; j],
            u_star: vec![0.0; j],
            u_next: vec![0.0; j],
            u_latched: vec![0.0; j],
            qh_pub: vec![0.0; m],
            f_pub: vec![0.0; j],
            f_applied: vec![0.0; j],
            noise: vec![0.0; 3 * j],
            noise_for: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            excitation: vec![0.0; j],
        }
    }
}

//! The designed force controller as plain data: what `dwt controller` writes and what the DWT
//! loop FMU will load from `resources/`. Built from a rig design and a control spec in one call.

use super::augmented_plant::{self, AugmentedPlant};
use super::discretise::{self, DiscreteController, Method};
use super::hinf::{self, GammaStep, HinfError, HinfOptions};
use super::ss::StateSpace;
use super::weights::{self, WeightError, WeightSpec};
use crate::rig::{OutputKind, RigDesign, RigStateSpace};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Weights of one channel (exciter); `None` takes the spec's default.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ChannelWeights {
    pub w_p: Option<WeightSpec>,
    pub w_u: Option<WeightSpec>,
    pub w_g: Option<WeightSpec>,
}

/// Everything the synthesis needs besides the rig.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlSpec {
    pub w_p: WeightSpec,
    pub w_u: WeightSpec,
    pub w_g: WeightSpec,
    /// Per-channel overrides, indexed by exciter (may be shorter than the exciter list).
    pub channels: Vec<ChannelWeights>,
    pub options: HinfOptions,
    pub sample_time_s: f64,
    pub method: Method,
    /// Tustin prewarping frequency; None = the geometric centre of channel 1's W_P band.
    pub prewarp_hz: Option<f64>,
    /// The sampled loop's weighted norm must be within this (relative) of the continuous one.
    pub sampled_norm_tol: f64,
    /// Whole samples between the controller reading its error and its voltage reaching the amplifier:
    /// 0 (it computes and writes within the sample) or 1 (a real-time computer that writes at the end
    /// of the frame what it read at its start: the FMU family's timing). The sampled-loop checks below
    /// close the loop through that delay, so the accepted controller is the one for the loop that runs.
    #[serde(default)]
    pub latency_samples: usize,
}

impl Default for ControlSpec {
    fn default() -> Self {
        ControlSpec {
            w_p: WeightSpec::paper_performance(),
            w_u: WeightSpec::paper_control(),
            w_g: WeightSpec::paper_force(),
            channels: vec![],
            options: HinfOptions::default(),
            sample_time_s: 1e-4,
            method: Method::Tustin,
            prewarp_hz: None,
            sampled_norm_tol: 0.05,
            latency_samples: 0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// `key` is relative to the control section, e.g. "w_p.den" or "channels[2].w_u.gain".
    #[error("{key} = {value}: {reason}")]
    Weight { key: String, value: String, reason: String },
    #[error("rig: {0}")]
    Rig(String),
    #[error(transparent)]
    Hinf(#[from] HinfError),
    #[error("discretisation: {0}")]
    Discretise(#[from] discretise::DiscretiseError),
    #[error("{0}")]
    Eigen(#[from] crate::linalg::EigenError),
    #[error("the sampled loop is unstable with control.discretisation = \"{method}\" at control.sample_time_s = {step_s} s (spectral radius {radius:.8} ≥ 1, also after backing γ off to {gamma:.6}); use discretisation = \"tustin\" or a shorter sample_time_s")]
    UnstableSampledLoop {
        method: &'static str,
        step_s: f64,
        radius: f64,
        gamma: f64,
    },
    #[error("the sampled loop's weighted norm {sampled:.6} exceeds the continuous {continuous:.6} by more than control.sampled_norm_tol = {tol} (also after backing γ off to {gamma:.6}); use a shorter control.sample_time_s or raise sampled_norm_tol")]
    SampledLoop {
        sampled: f64,
        continuous: f64,
        tol: f64,
        gamma: f64,
    },
    #[error("sampled loop: {0}")]
    Sampled(String),
    #[error("lower bound: {0}")]
    LowerBound(crate::linalg::EigenError),
}

/// The weights of every channel, realised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelSystems {
    pub w_p: Vec<StateSpace>,
    pub w_u: Vec<StateSpace>,
    pub w_g: Vec<StateSpace>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ControllerDesign {
    pub name: String,
    pub n_exciters: usize,
    /// γ of the returned controller (its continuous closed loop is certified below it).
    pub gamma: f64,
    /// Provable lower bound on ‖T_zw‖∞ for any controller (`lower_bound`), and where it peaks.
    pub gamma_lower_bound: f64,
    pub gamma_lower_bound_hz: f64,
    /// Largest γ the iteration rejected (not a proof of infeasibility).
    pub gamma_rejected: f64,
    /// γ and achieved norm of the γ-iteration's optimum, before any back-off for the sampled loop.
    pub optimal_gamma: f64,
    pub optimal_hinf_norm: f64,
    /// Achieved ‖[W_P S; W_U K S; W_G T]‖∞ of the continuous closed loop (Hamiltonian-certified).
    pub hinf_norm: f64,
    pub peak_hz: f64,
    /// The same weighted norm of the sampled loop (ZOH rig, discrete controller), and its peak.
    pub sampled_hinf_norm: f64,
    pub sampled_peak_hz: f64,
    pub order: usize,
    pub plant_states: usize,
    pub augmented_states: usize,
    pub closed_loop_abscissa: f64,
    /// Spectral radius of the sampled loop (discrete controller on the ZOH rig); < 1 is stable.
    pub discrete_loop_spectral_radius: f64,
    /// The controller latency (whole samples) the sampled-loop checks closed the loop through.
    #[serde(default)]
    pub latency_samples: usize,
    pub gamma_steps: Vec<GammaStep>,
    /// Whole design (bound, γ-iteration, back-off, discretisation, sampled-loop check).
    pub synthesis_time_s: f64,
    /// The γ-iteration alone (Riccati tests, controllers and their certification), from the
    /// augmented plant: the work SLICOT's SB10AD does (benches/hinf_vs_python_control.py).
    pub gamma_iteration_time_s: f64,
    /// G: amplifier voltages → exciter forces (rows of eq 17).
    pub plant: StateSpace,
    pub weights: ChannelSystems,
    /// u = K e, continuous.
    pub controller: StateSpace,
    pub discrete: DiscreteController,
}

/// G of the rig: voltages → forces.
pub fn force_plant(rig: &RigDesign) -> Result<StateSpace, DesignError> {
    let ss = RigStateSpace::from_design(rig).map_err(|e| DesignError::Rig(e.to_string()))?;
    Ok(force_plant_of(&ss))
}

pub fn force_plant_of(ss: &RigStateSpace) -> StateSpace {
    let j = ss.n_exciters;
    let r0 = ss.output_row(OutputKind::ExciterForce, 0);
    StateSpace {
        a: ss.a.clone(),
        b: ss.b.clone(),
        c: ss.c.rows(r0, j).clone_owned(),
        d: DMatrix::zeros(j, j),
    }
}

fn realise(spec: &WeightSpec, key: String) -> Result<StateSpace, DesignError> {
    spec.realise().map_err(|e: WeightError| DesignError::Weight {
        key: format!("{key}.{}", e.field),
        value: e.value,
        reason: e.reason,
    })
}

impl ControlSpec {
    pub fn channel_systems(&self, n: usize) -> Result<ChannelSystems, DesignError> {
        let mut out = ChannelSystems {
            w_p: vec![],
            w_u: vec![],
            w_g: vec![],
        };
        for i in 0..n {
            let ch = self.channels.get(i).cloned().unwrap_or_default();
            let pick = |o: &Option<WeightSpec>, d: &WeightSpec, name: &str| match o {
                Some(s) => (s.clone(), format!("channels[{}].{name}", i + 1)),
                None => (d.clone(), name.to_string()),
            };
            let (s, k) = pick(&ch.w_p, &self.w_p, "w_p");
            out.w_p.push(realise(&s, k)?);
            let (s, k) = pick(&ch.w_u, &self.w_u, "w_u");
            out.w_u.push(realise(&s, k)?);
            let (s, k) = pick(&ch.w_g, &self.w_g, "w_g");
            out.w_g.push(realise(&s, k)?);
        }
        Ok(out)
    }

    /// Prewarp frequency: the spec's, else the W_P band centre of channel 1 (if a band-pass).
    pub fn effective_prewarp_hz(&self) -> Option<f64> {
        self.prewarp_hz.or_else(|| {
            let s = self
                .channels
                .first()
                .and_then(|c| c.w_p.clone())
                .unwrap_or_else(|| self.w_p.clone());
            match s.kind {
                super::weights::WeightKind::ButterworthBandpass => {
                    let [lo, hi] = s.effective_band_hz();
                    Some((lo * hi).sqrt())
                }
                _ => None,
            }
        })
    }
}

pub fn augmented(g: &StateSpace, w: &ChannelSystems) -> Result<AugmentedPlant, DesignError> {
    augmented_plant::build(
        g,
        &weights::diagonal(&w.w_p),
        &weights::diagonal(&w.w_u),
        &weights::diagonal(&w.w_g),
    )
    .map_err(DesignError::Rig)
}

/// Spectral radius of the sampled loop: ZOH rig at the controller step, closed by u = K_d (−f), with
/// the voltage reaching the rig `latency` samples after the controller computed it (0 or 1).
pub fn discrete_loop_radius(g: &StateSpace, k: &DiscreteController, latency: usize) -> Result<f64, DesignError> {
    if latency > 1 {
        return Err(DesignError::Sampled(format!(
            "control latency of {latency} samples: only 0 or 1 is modelled"
        )));
    }
    let gd = crate::rig::discrete::zoh(&g.a, &g.b, &g.c, k.step_s).map_err(|e| DesignError::Rig(e.to_string()))?;
    let (n, nk, j) = (gd.ad.nrows(), k.ss.n_states(), k.ss.n_outputs());
    let nl = latency * j;
    // e = −C x (reference zero), u = C_K ξ + D_K e; with latency the rig is held at w, and w ← u.
    let mut a = DMatrix::zeros(n + nk + nl, n + nk + nl);
    a.view_mut((n, 0), (nk, n)).copy_from(&(-(&k.ss.b * &gd.c)));
    a.view_mut((n, n), (nk, nk)).copy_from(&k.ss.a);
    if latency == 0 {
        a.view_mut((0, 0), (n, n))
            .copy_from(&(&gd.ad - &gd.bd * &k.ss.d * &gd.c));
        a.view_mut((0, n), (n, nk)).copy_from(&(&gd.bd * &k.ss.c));
    } else {
        a.view_mut((0, 0), (n, n)).copy_from(&gd.ad);
        a.view_mut((0, n + nk), (n, j)).copy_from(&gd.bd);
        a.view_mut((n + nk, 0), (j, n)).copy_from(&(-(&k.ss.d * &gd.c)));
        a.view_mut((n + nk, n), (j, nk)).copy_from(&k.ss.c);
    }
    Ok(crate::linalg::eigenvalues(&a, "sampled closed loop")?
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max))
}

/// Back-off factors γ/γ_opt tried when the sampled loop misses the continuous norm.
const BACKOFF: [f64; 7] = [1.005, 1.01, 1.02, 1.04, 1.08, 1.16, 1.32];

/// Synthesis, discretisation and the sampled-loop check for one rig.
///
/// The γ-iteration's optimum is near-optimal to 0.1 %, and such a central controller has modes
/// at or beyond the Nyquist frequency and a loop gain near 1 up to kHz: Tustin maps those modes
/// near z = −1 and the ZOH rig adds half a step of delay, so the sampled loop can be much worse
/// than the continuous one (0.298 against 0.101 on the 2-exciter paper plate). Backing γ off by
/// a few per cent moves those modes back below Nyquist at almost no continuous cost, so the
/// design steps γ up (BACKOFF) until the sampled loop's weighted norm is within
/// `sampled_norm_tol` of the continuous one; every step is certified like the optimum.
///
/// With `spec.latency_samples = 1` (the FMU family: the controller writes at the end of a frame what
/// it read at its start) both checks close the sampled loop through that one-sample delay, so γ is
/// backed off until the loop that actually runs is stable and tracks within the tolerance. We chose
/// this over synthesising on the rig with a Padé delay because the delay is exactly z⁻¹ in the sampled
/// loop (no approximation), the synthesis and its certificate stay those of the rig alone, and the
/// back-off already exists for the same reason (the sampled loop's extra phase at high frequency).
pub fn design(rig: &RigDesign, spec: &ControlSpec) -> Result<ControllerDesign, DesignError> {
    let t0 = std::time::Instant::now();
    let g = force_plant(rig)?;
    let w = spec.channel_systems(rig.n_exciters())?;
    let aug = augmented(&g, &w)?;
    let bound = super::lower_bound::mixed_sensitivity(&g, &w).map_err(DesignError::LowerBound)?;
    let t1 = std::time::Instant::now();
    let optimum = hinf::synthesise(&aug.p, aug.n_w, aug.n_z, &spec.options)?;
    let gamma_iteration_time_s = t1.elapsed().as_secs_f64();
    let prewarp = match spec.method {
        Method::Tustin => spec.effective_prewarp_hz(),
        Method::Zoh => None,
    };
    let mut sol = optimum.clone();
    let mut steps = optimum.steps.clone();
    let mut backoff = BACKOFF.iter();
    let (discrete, radius, sampled) = loop {
        let discrete = discretise::discretise(&sol.controller, spec.sample_time_s, spec.method, prewarp)?;
        let radius = discrete_loop_radius(&g, &discrete, spec.latency_samples)?;
        let sampled = if radius < 1.0 {
            Some(super::sampled::weighted_norm(&g, &w, &discrete, spec.latency_samples).map_err(DesignError::Sampled)?)
        } else {
            None
        };
        if let Some(sn) = sampled {
            if sn.norm <= sol.achieved_norm * (1.0 + spec.sampled_norm_tol) {
                break (discrete, radius, sn);
            }
        }
        let next = backoff.by_ref().find_map(|f| {
            let gamma = optimum.gamma * f;
            hinf::certified_at_gamma(&aug.p, aug.n_w, aug.n_z, gamma, &spec.options).ok()
        });
        match (next, sampled) {
            (Some(s), _) => {
                steps.extend(s.steps.iter().cloned());
                sol = s;
            }
            (None, None) => {
                return Err(DesignError::UnstableSampledLoop {
                    method: match spec.method {
                        Method::Tustin => "tustin",
                        Method::Zoh => "zoh",
                    },
                    step_s: spec.sample_time_s,
                    radius,
                    gamma: sol.gamma,
                })
            }
            (None, Some(sn)) => {
                return Err(DesignError::SampledLoop {
                    sampled: sn.norm,
                    continuous: sol.achieved_norm,
                    tol: spec.sampled_norm_tol,
                    gamma: sol.gamma,
                })
            }
        }
    };
    let synthesis_time_s = t0.elapsed().as_secs_f64();
    let tau = 2.0 * std::f64::consts::PI;
    Ok(ControllerDesign {
        name: rig.name.clone(),
        n_exciters: rig.n_exciters(),
        gamma: sol.gamma,
        gamma_lower_bound: bound.value,
        gamma_lower_bound_hz: bound.freq_hz,
        gamma_rejected: optimum.gamma_rejected,
        optimal_gamma: optimum.gamma,
        optimal_hinf_norm: optimum.achieved_norm,
        hinf_norm: sol.achieved_norm,
        peak_hz: sol.peak_rad_s / tau,
        sampled_hinf_norm: sampled.norm,
        sampled_peak_hz: sampled.omega_rad_s / tau,
        order: sol.controller.n_states(),
        plant_states: g.n_states(),
        augmented_states: aug.p.n_states(),
        closed_loop_abscissa: sol.closed_loop_abscissa,
        discrete_loop_spectral_radius: radius,
        latency_samples: spec.latency_samples,
        gamma_steps: steps,
        synthesis_time_s,
        gamma_iteration_time_s,
        plant: g,
        weights: w,
        controller: sol.controller,
        discrete,
    })
}

/// Options that are only for the synthesis (γ search) — used by `hinf::synthesise` callers.
pub fn default_options() -> HinfOptions {
    HinfOptions::default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_design(case: &str, sets: &[&str], n_exc: usize) {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let lc = crate::case::load(case, &sets).unwrap();
        let rig = crate::pipeline::rig_design(&lc).unwrap();
        let d = design(&rig, &crate::pipeline::control_spec(&lc).unwrap()).unwrap();
        assert_eq!(d.n_exciters, n_exc);
        assert!(d.closed_loop_abscissa < 0.0);
        assert!(d.discrete_loop_spectral_radius < 1.0);
        // No controller beats the bound; the accepted γ is never below it (before the Hamiltonian
        // certification the 2-exciter plate accepted γ = 0.100922 < 0.101233), and the optimum is
        // within 0.1 % of it.
        let b = d.gamma_lower_bound;
        assert!(
            b <= d.optimal_hinf_norm && b <= d.optimal_gamma && b <= d.gamma,
            "{case}: bound {b}, γ {} optimum γ {} norm {}",
            d.gamma,
            d.optimal_gamma,
            d.optimal_hinf_norm
        );
        assert!(
            d.optimal_hinf_norm <= 1.001 * b,
            "{case}: optimum {} vs bound {b}",
            d.optimal_hinf_norm
        );
        // Every accepted γ is met by its controller.
        assert!(d.optimal_hinf_norm <= d.optimal_gamma * (1.0 + 1e-6));
        assert!(d.hinf_norm <= d.gamma * (1.0 + 1e-6));
        // The loop that runs (sampled) is within 5 % of the continuous design, which costs at
        // most a few per cent over the optimum.
        assert!(
            d.sampled_hinf_norm <= 1.05 * d.hinf_norm && d.sampled_hinf_norm >= 0.95 * d.hinf_norm,
            "{case}: sampled {} vs continuous {}",
            d.sampled_hinf_norm,
            d.hinf_norm
        );
        assert!(d.hinf_norm <= 1.05 * b, "{case}: {} vs {b}", d.hinf_norm);
    }

    #[test]
    fn one_sample_latency_moves_the_sampled_poles_where_the_characteristic_polynomial_puts_them() {
        // G = 1/s sampled by ZOH: x+ = x + h w; K = k (no states). Zero latency: x+ = (1 − hk) x.
        // One sample: [x; w]+ = [[1, h], [−k, 0]] [x; w], z² − z + hk = 0, |z| = √(hk) when hk > 1/4.
        let g = StateSpace {
            a: DMatrix::zeros(1, 1),
            b: DMatrix::from_element(1, 1, 1.0),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
        };
        let (h, k) = (1e-3, 500.0);
        let kd = DiscreteController {
            step_s: h,
            method: Method::Zoh,
            prewarp_hz: None,
            ss: StateSpace {
                a: DMatrix::zeros(0, 0),
                b: DMatrix::zeros(0, 1),
                c: DMatrix::zeros(1, 0),
                d: DMatrix::from_element(1, 1, k),
            },
        };
        let r0 = discrete_loop_radius(&g, &kd, 0).unwrap();
        let r1 = discrete_loop_radius(&g, &kd, 1).unwrap();
        assert!((r0 - (1.0 - h * k)).abs() < 1e-12, "{r0}");
        assert!((r1 - (h * k).sqrt()).abs() < 1e-12, "{r1}");
        // hk = 1.2: stable without latency (|1 − hk| = 0.2), unstable with it (|z| = √1.2)
        let kd = DiscreteController {
            ss: StateSpace {
                d: DMatrix::from_element(1, 1, 1200.0),
                ..kd.ss
            },
            ..kd
        };
        assert!(discrete_loop_radius(&g, &kd, 0).unwrap() < 1.0);
        assert!((discrete_loop_radius(&g, &kd, 1).unwrap() - 1.2f64.sqrt()).abs() < 1e-12);
        assert!(
            discrete_loop_radius(&g, &kd, 2).is_err(),
            "only 0 or 1 sample is modelled"
        );
    }

    #[test]
    fn paper_plate_controller_for_the_one_sample_latency_is_stable_and_tracks_through_it() {
        let lc = crate::case::load("paper-plate", &[]).unwrap();
        let rig = crate::pipeline::rig_design(&lc).unwrap();
        let spec = ControlSpec {
            latency_samples: 1,
            ..crate::pipeline::control_spec(&lc).unwrap()
        };
        let d = design(&rig, &spec).unwrap();
        let g = force_plant(&rig).unwrap();
        // the loop that runs (with the latency) is stable and within 5 % of the continuous design
        let r1 = discrete_loop_radius(&g, &d.discrete, 1).unwrap();
        assert_eq!(r1, d.discrete_loop_spectral_radius);
        assert!(r1 < 1.0, "{r1}");
        assert!(
            d.sampled_hinf_norm <= 1.05 * d.hinf_norm,
            "{} vs {}",
            d.sampled_hinf_norm,
            d.hinf_norm
        );
        // DwtLoop's zero-latency option runs the same controller: that loop must be stable too
        let r0 = discrete_loop_radius(&g, &d.discrete, 0).unwrap();
        assert!(r0 < 1.0, "{r0}");
        let without = crate::control::sampled::weighted_norm(&g, &d.weights, &d.discrete, 0).unwrap();
        let zero = design(
            &rig,
            &ControlSpec {
                latency_samples: 0,
                ..spec.clone()
            },
        )
        .unwrap();
        eprintln!("paper-plate, designed for zero latency: γ {:.6}", zero.gamma);
        eprintln!(
            "paper-plate, one-sample latency: γ {:.6} (optimum {:.6}, bound {:.6}), continuous norm {:.6}, sampled {:.6} with the latency and {:.6} without, radius {:.6} with and {:.6} without",
            d.gamma, d.optimal_gamma, d.gamma_lower_bound, d.hinf_norm, d.sampled_hinf_norm, without.norm, r1, r0
        );
    }

    #[test]
    fn paper_plate_four_exciters_certified_near_the_bound_and_sampled_within_five_percent() {
        check_design("paper-plate", &[], 4);
    }

    #[test]
    fn experimental_plate_two_exciters_certified_near_the_bound_and_sampled_within_five_percent() {
        check_design("experimental-plate", &[], 2);
    }

    #[test]
    fn paper_plate_two_exciters_certified_near_the_bound_and_sampled_within_five_percent() {
        // The 2-exciter plate of tests/python/test_control_mixsyn.py.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("two.toml");
        std::fs::write(
            &path,
            "[case]\nname = \"two-exciters\"\n\n[structure]\nmodal_model = \"paper-plate\"\nn_modes = 10\n\n\
             [[exciters]]\nnode = 92\n\n[[exciters]]\nnode = 99\n",
        )
        .unwrap();
        check_design(path.to_str().unwrap(), &[], 2);
    }
}

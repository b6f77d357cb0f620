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
    /// γ of the returned controller.
    pub gamma: f64,
    /// Largest γ found infeasible.
    pub gamma_lower: f64,
    /// Achieved ‖[W_P S; W_U K S; W_G T]‖∞ from a frequency sweep of the continuous closed loop.
    pub hinf_norm: f64,
    pub peak_hz: f64,
    pub order: usize,
    pub plant_states: usize,
    pub augmented_states: usize,
    pub closed_loop_abscissa: f64,
    /// Spectral radius of the sampled loop (discrete controller on the ZOH rig); < 1 is stable.
    pub discrete_loop_spectral_radius: f64,
    pub gamma_steps: Vec<GammaStep>,
    pub synthesis_time_s: f64,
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

/// Spectral radius of the sampled loop: ZOH rig at the controller step, closed by u = K_d (−f).
pub fn discrete_loop_radius(g: &StateSpace, k: &DiscreteController) -> Result<f64, DesignError> {
    let gd = crate::rig::discrete::zoh(&g.a, &g.b, &g.c, k.step_s).map_err(|e| DesignError::Rig(e.to_string()))?;
    let (n, nk) = (gd.ad.nrows(), k.ss.n_states());
    // e = −C x (reference zero), u = C_K ξ + D_K e.
    let mut a = DMatrix::zeros(n + nk, n + nk);
    a.view_mut((0, 0), (n, n))
        .copy_from(&(&gd.ad - &gd.bd * &k.ss.d * &gd.c));
    a.view_mut((0, n), (n, nk)).copy_from(&(&gd.bd * &k.ss.c));
    a.view_mut((n, 0), (nk, n)).copy_from(&(-(&k.ss.b * &gd.c)));
    a.view_mut((n, n), (nk, nk)).copy_from(&k.ss.a);
    Ok(a.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max))
}

/// Synthesis, discretisation and the sampled-loop check for one rig.
pub fn design(rig: &RigDesign, spec: &ControlSpec) -> Result<ControllerDesign, DesignError> {
    let t0 = std::time::Instant::now();
    let g = force_plant(rig)?;
    let w = spec.channel_systems(rig.n_exciters())?;
    let aug = augmented(&g, &w)?;
    let sol = hinf::synthesise(&aug.p, aug.n_w, aug.n_z, &spec.options)?;
    let synthesis_time_s = t0.elapsed().as_secs_f64();
    let discrete = discretise::discretise(
        &sol.controller,
        spec.sample_time_s,
        spec.method,
        match spec.method {
            Method::Tustin => spec.effective_prewarp_hz(),
            Method::Zoh => None,
        },
    )?;
    let radius = discrete_loop_radius(&g, &discrete)?;
    Ok(ControllerDesign {
        name: rig.name.clone(),
        n_exciters: rig.n_exciters(),
        gamma: sol.gamma,
        gamma_lower: sol.gamma_lower,
        hinf_norm: sol.achieved_norm,
        peak_hz: sol.peak_rad_s / (2.0 * std::f64::consts::PI),
        order: sol.controller.n_states(),
        plant_states: g.n_states(),
        augmented_states: aug.p.n_states(),
        closed_loop_abscissa: sol.closed_loop_abscissa,
        discrete_loop_spectral_radius: radius,
        gamma_steps: sol.steps,
        synthesis_time_s,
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

    #[test]
    fn paper_plate_design_is_near_its_lower_bound() {
        let lc = crate::case::load("paper-plate", &[]).unwrap();
        let rig = crate::pipeline::rig_design(&lc).unwrap();
        let d = design(&rig, &ControlSpec::default()).unwrap();
        assert!(d.closed_loop_abscissa < 0.0);
        assert!(d.discrete_loop_spectral_radius < 1.0);
        // The achieved norm is within 2 % of the largest γ the Riccati tests reject.
        assert!(
            d.gamma_lower <= d.hinf_norm && d.hinf_norm <= 1.02 * d.gamma_lower,
            "{} vs {}",
            d.hinf_norm,
            d.gamma_lower
        );
        assert_eq!(d.order, 56);
    }
}

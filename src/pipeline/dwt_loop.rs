//! Glue from a case to the DWT loop: the truth (every structural mode with its GAFs on a k list that covers
//! the loop's bandwidth, and the reference flutter), the candidate points, the case's exciter and controller
//! inputs, and the choice of points.

use crate::case::loop_section::PlacementChoice;
use crate::case::LoadedCase;
use crate::closed_loop::LoopError;
use crate::dwt_flutter::Truth;
use crate::placement::{
    by_hand, efi_placement, spillover_placement, Candidates, FlutterTarget, Placement, SpilloverSettings,
};

/// What every loop command starts from: the truth (every structural mode with its GAFs, and its reference
/// flutter) and the candidate points.
pub struct LoopSetup {
    pub name: String,
    /// The case's `[loop]` section (defaults of the loop commands and the search settings).
    pub section: crate::case::loop_section::LoopSection,
    pub truth: Truth,
    pub candidates: Candidates,
    /// aero.n_modes of the case (the default ceiling of m).
    pub case_aero_modes: usize,
    /// The case's RFA settings (the loop's aero model is fitted with them).
    pub rfa: crate::aero::rfa::RfaSettings,
    /// Exciter parameters of every loop point (the case's exciter defaults) and the force controller spec.
    pub exciter: crate::exciters::ExciterParams,
    pub control: crate::control::ControlSpec,
    pub rig_step_s: f64,
    /// Largest k of the case's own list (the loop's RFA weights k above it less).
    pub case_k_max: f64,
}

/// Alternating least-squares iterations the loop's RFA may take at least.
const LOOP_FIT_ITERATIONS: usize = 30_000;

/// How far beyond the top aero mode's reduced frequency at the lowest speed the truth's k list reaches.
const K_MARGIN: f64 = 1.25;

pub fn loop_setup(lc: &LoadedCase) -> Result<LoopSetup, LoopError> {
    loop_setup_from(lc, crate::pipeline::modal_model(lc)?, None)
}

/// `loop_setup` on a modal model already at hand, with the reference flutter frequency when the flutter
/// stage already ran (`control.centre_on_flutter` then needs no second flutter run): the demo hands both over.
pub fn loop_setup_from(
    lc: &LoadedCase,
    modal: crate::structure::modal_model::ModalModel,
    flutter_frequency_hz: Option<f64>,
) -> Result<LoopSetup, LoopError> {
    let settings = crate::pipeline::flutter_settings(lc)?;
    let aero = crate::pipeline::aero_section(lc)?;
    let case_aero_modes = aero.n_modes.unwrap_or(modal.n_modes()).min(modal.n_modes());
    // the truth carries every mode of the structure, with its GAFs
    // and a k list that covers the loop's aero modes at the lowest speed (the loop's RFA is fitted over it)
    let f_top_hz = modal.modes[case_aero_modes.max(1) - 1].frequency_hz;
    let v_lo = settings.velocities_m_s.first().cloned().unwrap_or(1.0);
    let mut truth_case = lc.clone();
    if let Some(a) = truth_case.case.aero.as_mut() {
        a.n_modes = Some(modal.n_modes());
        a.reduced_frequencies =
            crate::dwt_flutter::truth::loop_k_list(&a.reduced_frequencies, f_top_hz, v_lo, a.b_ref_m(), K_MARGIN);
    }
    let gaf = crate::pipeline::gaf_set_for(&truth_case, &modal)?;
    let candidates = crate::pipeline::candidates(lc, &modal)?;
    let truth = Truth::new(modal, gaf, &settings).map_err(|e| LoopError::Stage(e.to_string()))?;
    Ok(LoopSetup {
        name: lc.case.case.name.clone(),
        section: lc.case.dwt_loop.clone(),
        truth,
        candidates,
        case_aero_modes,
        rfa: aero.rfa.clone(),
        exciter: lc.case.exciter_defaults.params(),
        control: crate::pipeline::control_spec_with(lc, flutter_frequency_hz)?,
        rig_step_s: lc.case.rig.internal_step_s,
        case_k_max: aero.reduced_frequencies.iter().cloned().fold(0.0, f64::max),
    })
}

/// The points of a loop command: by hand, EfI, or the spillover-aware search seeded from EfI.
pub fn choose_points(
    s: &LoopSetup,
    nodes: Option<&[u32]>,
    j: usize,
    m: usize,
    kind: PlacementChoice,
) -> Result<Placement, LoopError> {
    let c = &s.candidates;
    if m > s.truth.n_modes() {
        return Err(crate::closed_loop::invalid(
            "loop.modes",
            m,
            format!("the structure carries only {} modes", s.truth.n_modes()),
        ));
    }
    let p = match nodes {
        Some(n) => by_hand(c, n, m),
        None => efi_placement(c, j, m),
    }
    .map_err(|e| LoopError::Stage(e.to_string()))?;
    if nodes.is_some() || kind == PlacementChoice::Efi {
        return Ok(p);
    }
    let target = FlutterTarget {
        solver: s.truth.solver(),
        reference: s.truth.start,
        n_modes: s.truth.n_modes(),
    };
    let search = SpilloverSettings {
        noise_relative: s.section.search_noise_percent / 100.0,
        seeds: s.section.search_seeds,
        max_condition: s.section.max_condition,
        ..SpilloverSettings::default()
    };
    Ok(spillover_placement(c, &p, &target, &search)
        .map_err(|e| LoopError::Stage(e.to_string()))?
        .placement)
}

impl LoopSetup {
    /// The loop's aero model in `m` modes: the case's RFA settings with `loop.aero_lags` lags, fitted on Q_mm
    /// over the truth's (extended) k list, the case's own k range at full weight.
    pub fn loop_aero(&self, m: usize) -> Result<crate::closed_loop::LoopAero, LoopError> {
        self.loop_aero_in(&(0..m).collect::<Vec<_>>())
    }

    /// The same in the given truth modes (0-based).
    pub fn loop_aero_in(&self, modes: &[usize]) -> Result<crate::closed_loop::LoopAero, LoopError> {
        let mut rfa = self.rfa.clone();
        rfa.n_lags = self.section.aero_lags;
        rfa.lags = None;
        // more lags over a wider k range than the reference RFA: give the alternating least squares room
        rfa.max_iterations = rfa.max_iterations.max(LOOP_FIT_ITERATIONS);
        Ok(crate::closed_loop::LoopAero::fit(
            &self.truth.gaf,
            self.truth.mach,
            modes,
            &rfa,
            self.case_k_max,
        )?)
    }

    /// The loop's aero model for the points of `spec`: the ladder of `LoopAero::fit_checked`, each rung
    /// checked on the ideal loop of these points (no delay), which must be stable at the lowest speed of the
    /// range and halfway to the exact frequency-domain onset (the spilled high modes see the fit's high-k
    /// tail there). When the exact loop itself is unstable at the lowest speed no rung can pass, so the first
    /// accurate one is kept and the loop reports that instability.
    pub fn loop_aero_for(
        &self,
        spec: &crate::dwt_flutter::LoopSpec,
    ) -> Result<crate::closed_loop::LoopAero, LoopError> {
        let mut rfa = self.rfa.clone();
        rfa.n_lags = self.section.aero_lags;
        rfa.lags = None;
        rfa.max_iterations = rfa.max_iterations.max(LOOP_FIT_ITERATIONS);
        let nominal = crate::dwt_flutter::LoopSpec {
            delay_s: 0.0,
            shape_noise: 0.0,
            ..spec.clone()
        };
        let eq = crate::dwt_flutter::loops::equivalence(&self.truth, &self.candidates, &nominal)
            .map_err(|e| LoopError::Stage(e.to_string()))?;
        let v = &self.truth.settings.velocities_m_s;
        let v_lo = v.first().cloned().unwrap_or(1.0);
        let exact =
            crate::closed_loop::frequency::onset(&self.truth, &eq, &crate::closed_loop::SignalPath::delay(0.0), None)
                .map(|p| p.velocity_m_s);
        let mut speeds = vec![v_lo];
        if let Some(vf) = exact.filter(|vf| *vf > v_lo) {
            speeds.push(v_lo + 0.5 * (vf - v_lo));
        }
        let first_accurate = std::cell::RefCell::new(None);
        let check = |aero: &crate::closed_loop::LoopAero| -> Result<(), String> {
            first_accurate.borrow_mut().get_or_insert_with(|| aero.clone());
            let lin = crate::closed_loop::ideal(
                &self.truth,
                &self.candidates,
                &nominal,
                aero,
                crate::closed_loop::SignalPath::delay(0.0),
            )
            .map_err(|e| e.to_string())?;
            for &vc in &speeds {
                let a = lin.abscissa(vc)?;
                // the same round-off tolerance as the loop's own scan: a neutral undamped mode is not unstable
                if lin.grows(&a)? {
                    return Err(format!(
                        "the loop is unstable at {vc:.1} m/s (root at {:.2} Hz growing at {:.3e} 1/s)",
                        a.frequency_hz, a.growth_rate_1_s
                    ));
                }
            }
            Ok(())
        };
        match crate::closed_loop::LoopAero::fit_checked(
            &self.truth.gaf,
            self.truth.mach,
            &spec.aero_mode_indices(),
            &rfa,
            self.case_k_max,
            &check,
        ) {
            Ok((aero, attempts)) => {
                if attempts.len() > 1 {
                    eprintln!(
                        "loop aero model: {} (hold-out error {:.2} %), after {} rung(s) of the fit ladder were set aside: {}",
                        aero.choice,
                        100.0 * aero.holdout_error.unwrap_or(f64::NAN),
                        attempts.len() - 1,
                        attempts
                            .iter()
                            .filter_map(|a| a.rejected.as_ref().map(|r| format!("{} {} lags: {r}", a.form, a.n_lags)))
                            .collect::<Vec<_>>()
                            .join("; ")
                    );
                }
                Ok(aero)
            }
            // exact-loop instability at the lowest speed: no fit can remove it; the loop reports it
            Err(e) => match (first_accurate.into_inner(), exact) {
                (Some(a), None) => Ok(a),
                _ => Err(e.into()),
            },
        }
    }

    /// The rig of the loop's points (the case's exciter defaults at each) and the H∞ force controller
    /// designed for it with the case's [control] spec.
    pub fn loop_controller(
        &self,
        spec: &crate::dwt_flutter::LoopSpec,
    ) -> Result<(crate::rig::RigDesign, crate::control::ControllerDesign), LoopError> {
        self.loop_controller_with_latency(spec, 0)
    }

    /// The same, designed for a loop whose voltages reach the amplifiers `latency_samples` controller
    /// samples after the error they come from (`ControlSpec::latency_samples`).
    pub fn loop_controller_with_latency(
        &self,
        spec: &crate::dwt_flutter::LoopSpec,
        latency_samples: usize,
    ) -> Result<(crate::rig::RigDesign, crate::control::ControllerDesign), LoopError> {
        let control = crate::control::ControlSpec {
            latency_samples,
            ..self.control.clone()
        };
        self.design_controller(spec, &control, self.rig_step_s)
    }

    /// The rig of `spec` (its internal step `rig_step_s`) and the force controller `control` designs on it.
    pub(super) fn design_controller(
        &self,
        spec: &crate::dwt_flutter::LoopSpec,
        control: &crate::control::ControlSpec,
        rig_step_s: f64,
    ) -> Result<(crate::rig::RigDesign, crate::control::ControllerDesign), LoopError> {
        let rig = crate::closed_loop::loop_rig(
            &self.truth,
            &self.candidates,
            spec,
            std::slice::from_ref(&self.exciter),
            rig_step_s,
        )?;
        let design = crate::control::design::design(&rig, control).map_err(|e| LoopError::Control(e.to_string()))?;
        Ok((rig, design))
    }
}

//! The FMU family of a case (issue 12): the designed loop cut into the four FMUs a master can run,
//!
//!   DwtLoop        the whole loop (structure + exciters + H∞ controller + estimator + aero + delay)
//!   DwtRig         the exciter rig at the loop's points (amplifier voltages → point motions, forces)
//!   DwtAero        estimator + minimum-state aero + force mapping (point motions → force references)
//!   DwtController  the discrete H∞ force controller (references, measured forces → voltages)
//!
//! and what a master or a structural FMU from another tool needs beside them: the wiring, the truth
//! structure at the points, and the speeds the linear loop predicts (family.json). All design work is here;
//! the FMUs only load it.

use super::dwt_loop::{choose_points, loop_setup, LoopSetup};
use crate::case::LoadedCase;
use crate::closed_loop::design::LoopDesign;
use crate::closed_loop::linear::Scan;
use crate::closed_loop::sampled;
use crate::closed_loop::{self, LoopError, SignalPath};
use crate::dwt_flutter::loops::point_shapes;
use crate::dwt_flutter::LoopSpec;
use crate::fmi::aero_fmu::AeroFmuDesign;
use crate::fmi::loop_fmu::{damping_window_for, LoopFmuDesign};
use crate::fmi::resources::{FmuPayload, FmuResources};
use nalgebra::DMatrix;
use serde::Serialize;

pub const FAMILY_FORMAT: &str = "dwt-fmu-family/1";
pub const MODAL_POINTS_FORMAT: &str = "dwt-modal-points/1";

/// Velocities the eigenvalue scan visits before bisecting (as `dwt loop --method eigen`).
const SCAN_POINTS: usize = 80;
/// Delays of family.json's delay study (s): whole loop steps at 10 kHz.
const DELAY_STUDY_S: [f64; 4] = [0.0, 0.5e-3, 1e-3, 2e-3];
/// The family's computational latency in loop steps: DwtAero and DwtController publish at the end of
/// the step what they computed from its inputs, so any FMI 2.0 master reproduces DwtLoop (which runs
/// the same timing by default), and the controller is designed for the loop with that delay.
pub const LATENCY_SAMPLES: usize = 1;

/// One connection of the three-FMU system: (from FMU, output, to FMU, input).
pub type Connection = (String, String, String, String);

#[derive(Debug, Clone, Serialize)]
pub struct DelayPoint {
    pub delay_s: f64,
    pub controlled_loop_flutter_speed_m_s: Option<f64>,
    pub frequency_hz: Option<f64>,
}

/// family.json: what the family was designed for and what the linear loop predicts for it.
#[derive(Debug, Clone, Serialize)]
pub struct FamilyInfo {
    pub format: &'static str,
    pub case: String,
    pub points: Vec<u32>,
    /// Truth modes (1-based) of the aero model.
    pub aero_modes: Vec<usize>,
    pub n_truth_modes: usize,
    pub step_s: f64,
    pub density_kg_m3: f64,
    pub start_velocity_m_s: f64,
    pub reference_flutter_speed_m_s: f64,
    pub reference_flutter_frequency_hz: f64,
    /// The loops as the FMUs run them, sampled at `step_s` with the latency (the sampled loop's own
    /// eigenvalues, `closed_loop::sampled`); None with a warning when not found in the range.
    pub ideal_loop_flutter_speed_m_s: Option<f64>,
    pub ideal_loop_flutter_frequency_hz: Option<f64>,
    pub controlled_loop_flutter_speed_m_s: Option<f64>,
    pub controlled_loop_flutter_frequency_hz: Option<f64>,
    /// The computational latency the speeds above include (s: one loop step).
    pub latency_s: f64,
    /// The same loops (same controller) without the latency: what the latency costs. The ideal one is the
    /// continuous loop (what `dwt loop --method eigen --actuation ideal` answers); the controlled one is
    /// sampled, as DwtLoop runs with `computational_latency` off.
    pub ideal_loop_flutter_speed_zero_latency_m_s: Option<f64>,
    pub controlled_loop_flutter_speed_zero_latency_m_s: Option<f64>,
    /// Flutter speeds with a master's delay on the aero -> controller connection, on top of the latency.
    pub delay_study: Vec<DelayPoint>,
    pub connections: Vec<Connection>,
}

/// modal_points.json: the truth structure at the loop's points (M q̈ + C q̇ + K q = Φ_jᵀ f, U = Φ_j q).
#[derive(Debug, Clone, Serialize)]
pub struct ModalPoints {
    pub format: &'static str,
    pub case: String,
    pub points: Vec<u32>,
    pub n_modes: usize,
    pub mass: Vec<Vec<f64>>,
    pub damping: Vec<Vec<f64>>,
    pub stiffness: Vec<Vec<f64>>,
    pub phi_points: Vec<Vec<f64>>,
    pub step_s: f64,
}

pub struct FmuFamily {
    pub rig: FmuResources,
    pub looped: FmuResources,
    pub aero: FmuResources,
    pub controller: FmuResources,
    pub info: FamilyInfo,
    pub modal_points: ModalPoints,
}

impl FmuFamily {
    /// The four FMUs' resources, in the order they are written.
    pub fn resources(&self) -> [&FmuResources; 4] {
        [&self.rig, &self.looped, &self.aero, &self.controller]
    }
}

fn rows_of(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// The three-FMU wiring of the loop (what DwtLoop does inside, and DwtSystem.ssp states).
pub fn connections(j: usize) -> Vec<Connection> {
    let c = |a: &str, x: String, b: &str, y: String| (a.to_string(), x, b.to_string(), y);
    let mut out = Vec::new();
    for i in 1..=j {
        for s in ["point_displacement", "point_velocity", "point_acceleration"] {
            out.push(c("DwtRig", format!("{s}[{i}]"), "DwtAero", format!("{s}[{i}]")));
        }
    }
    for i in 1..=j {
        out.push(c(
            "DwtAero",
            format!("force_reference[{i}]"),
            "DwtController",
            format!("force_reference[{i}]"),
        ));
        out.push(c(
            "DwtRig",
            format!("exciter_force[{i}]"),
            "DwtController",
            format!("exciter_force[{i}]"),
        ));
        out.push(c(
            "DwtController",
            format!("amplifier_voltage[{i}]"),
            "DwtRig",
            format!("amplifier_voltage[{i}]"),
        ));
    }
    out
}

/// Design the family of a case: the loop's points, aero model and controller as `dwt loop` chooses them
/// by default ([loop] section, else EfI), with the controlled loop's H∞ controller.
pub fn fmu_family(lc: &LoadedCase) -> Result<FmuFamily, LoopError> {
    let s = loop_setup(lc)?;
    family_of(&s)
}

pub fn family_of(s: &LoopSetup) -> Result<FmuFamily, LoopError> {
    let sec = &s.section;
    let nodes = sec.nodes.clone();
    let j = nodes.as_ref().map_or(sec.points, |n| n.len());
    let m = sec.aero_mode_count(j, s.case_aero_modes);
    let placement = choose_points(s, nodes.as_deref(), j, m, sec.placement)?;
    let spec = LoopSpec {
        points: placement.node_ids(),
        aero_modes: m,
        delay_s: 0.0,
        shape_noise: 0.0,
        seed: sec.seed,
        aero_mode_list: sec.aero_mode_list.clone(),
    };
    let aero = s.loop_aero_for(&spec)?;
    let (rig, cdesign) = s.loop_controller_with_latency(&spec, LATENCY_SAMPLES)?;
    family_from(s, &spec, &aero, &rig, &cdesign)
}

/// The family of a loop whose points, aero model and controller are already designed (the demo hands its
/// own over, so nothing is designed twice; a controller designed without the family's latency is
/// designed again with it).
pub fn family_from(
    s: &LoopSetup,
    spec: &LoopSpec,
    aero: &crate::closed_loop::LoopAero,
    rig: &crate::rig::RigDesign,
    cdesign: &crate::control::ControllerDesign,
) -> Result<FmuFamily, LoopError> {
    let spec = LoopSpec {
        delay_s: 0.0,
        shape_noise: 0.0,
        ..spec.clone()
    };
    let redesigned;
    let cdesign = if cdesign.latency_samples == LATENCY_SAMPLES {
        cdesign
    } else {
        redesigned = s.loop_controller_with_latency(&spec, LATENCY_SAMPLES)?.1;
        &redesigned
    };
    let step_s = cdesign.discrete.step_s;
    let latency_s = LATENCY_SAMPLES as f64 * step_s;
    let path = SignalPath::delay(0.0).with_latency(latency_s);
    let lin = closed_loop::controlled(&s.truth, &s.candidates, &spec, aero, path, rig, &cdesign.controller)?;
    let ideal = closed_loop::ideal(&s.truth, &s.candidates, &spec, aero, path)?;
    let v = &s.truth.settings.velocities_m_s;
    let (v_lo, v_hi) = (v[0], v[v.len() - 1]);
    let onset = |l: &closed_loop::LinearLoop| l.onset(v_lo, v_hi, SCAN_POINTS).map_err(LoopError::Numerical);
    let without_latency = |l: &closed_loop::LinearLoop| {
        let mut l = l.clone();
        l.path.latency_s = 0.0;
        onset(&l)
    };
    // the FMUs run the loop as sampled, with the latency in whole samples: their onsets are the sampled
    // loop's own eigenvalues (exact for DwtLoop), not the continuous loop's Padé image of the latency,
    // which on the Goland wing puts a spurious root at 43 kHz, far above the loop's Nyquist frequency
    let sampled_onset = |l: &closed_loop::LinearLoop, k: Option<&crate::control::discretise::DiscreteController>| {
        let mut tl = crate::closed_loop::time_domain::TimeLoop::new(l, k, step_s)?;
        match sampled::scan(&mut tl, l, v_lo, v_hi, SCAN_POINTS, 1e-6).map_err(LoopError::Numerical)? {
            Scan::Onset(o) => Ok(Some(o)),
            Scan::Stable => {
                eprintln!("warning: the loop as sampled is stable from {v_lo} to {v_hi} m/s: no flutter speed");
                Ok(None)
            }
            Scan::UnstableAtStart(a) => Err(LoopError::Numerical(format!(
                "the loop as sampled every {} ms is unstable already at {v_lo:.1} m/s, the start of the velocity range (root at {:.2} Hz growing at {:.3e} 1/s): check the aero model's fit at that speed and the controller; control.sample_time_s sets the loop's rate, and `dwt loop CASE --method time` tries faster ones",
                step_s * 1e3,
                a.frequency_hz,
                a.growth_rate_1_s
            ))),
        }
    };
    // the ideal loop is a reference beside the FMUs (which run the exciters): with the latency, an ideal
    // force's added mass is fed back one sample late, which can grow at the Nyquist frequency (Goland at 4
    // points); that entry is then left empty with a warning
    let ideal_onset = sampled_onset(&ideal, None).unwrap_or_else(|e| {
        eprintln!("warning: the ideal loop with the family's latency: {e}; its entry is left empty");
        None
    });
    let controlled_onset = sampled_onset(&lin, Some(&cdesign.discrete))?;
    let ideal_zero_latency = without_latency(&ideal)?;
    let controlled_zero_latency = {
        let mut l = lin.clone();
        l.path.latency_s = 0.0;
        sampled_onset(&l, Some(&cdesign.discrete))?
    };
    let mut delay_study = Vec::new();
    for d in DELAY_STUDY_S {
        let mut l = lin.clone();
        l.path = SignalPath::delay(d).with_latency(latency_s);
        // a delay can destabilise the spilled high modes below the range (paper Fig. 14): that entry is
        // left empty with a warning instead of failing the whole family
        let o = if d == 0.0 {
            controlled_onset
        } else {
            onset(&l).unwrap_or_else(|e| {
                eprintln!(
                    "warning: delay study at {:.1} ms: {e}; its entry is left empty",
                    1e3 * d
                );
                None
            })
        };
        delay_study.push(DelayPoint {
            delay_s: d,
            controlled_loop_flutter_speed_m_s: o.map(|o| o.velocity_m_s),
            frequency_hz: o.map(|o| o.frequency_hz),
        });
    }
    let v_ref = s.truth.reference.velocity_m_s;
    let start_v = 0.9 * v_ref;
    let points = spec.points.clone();
    let design = LoopDesign::new(
        &s.name,
        points.clone(),
        lin.clone(),
        Some(cdesign.discrete.clone()),
        step_s,
    );
    // the loop's own check: it must step (delay in whole samples, controller at the loop rate)
    design.time_loop()?;
    let looped = FmuResources::new(FmuPayload::DwtLoop(Box::new(LoopFmuDesign {
        design,
        rig: Some(rig.clone()),
        start_velocity_m_s: start_v,
        reference_flutter_speed_m_s: v_ref,
        damping_window_s: damping_window_for(
            s.truth
                .modal
                .modes
                .iter()
                .map(|m| m.frequency_hz)
                .fold(f64::INFINITY, f64::min),
            step_s,
        ),
    })));
    let rig_fmu = FmuResources::new(FmuPayload::DwtRig {
        rig: crate::rig::RigDesign {
            internal_step_s: step_s,
            ..rig.clone()
        },
        pluck_m: crate::closed_loop::time_domain::TimeSettings::default().disturbance_m,
    });
    let aero_fmu = FmuResources::new(FmuPayload::DwtAero(Box::new(AeroFmuDesign {
        name: s.name.clone(),
        points: points.clone(),
        aero: aero.clone(),
        eq: lin.eq.clone(),
        density_kg_m3: lin.density_kg_m3,
        start_velocity_m_s: start_v,
        step_s,
    })));
    let controller = FmuResources::new(FmuPayload::DwtController {
        controller: cdesign.discrete.clone(),
    });
    let phi_j = point_shapes(&s.candidates, &points, s.truth.n_modes())?;
    let modal_points = ModalPoints {
        format: MODAL_POINTS_FORMAT,
        case: s.name.clone(),
        points: points.clone(),
        n_modes: s.truth.n_modes(),
        mass: rows_of(&s.truth.st.m),
        damping: rows_of(&s.truth.st.c),
        stiffness: rows_of(&s.truth.st.k),
        phi_points: rows_of(&phi_j),
        step_s,
    };
    let info = FamilyInfo {
        format: FAMILY_FORMAT,
        case: s.name.clone(),
        points: points.clone(),
        aero_modes: spec.aero_mode_indices().iter().map(|i| i + 1).collect(),
        n_truth_modes: s.truth.n_modes(),
        step_s,
        density_kg_m3: lin.density_kg_m3,
        start_velocity_m_s: start_v,
        reference_flutter_speed_m_s: v_ref,
        reference_flutter_frequency_hz: s.truth.reference.frequency_hz,
        ideal_loop_flutter_speed_m_s: ideal_onset.map(|o| o.velocity_m_s),
        ideal_loop_flutter_frequency_hz: ideal_onset.map(|o| o.frequency_hz),
        controlled_loop_flutter_speed_m_s: controlled_onset.map(|o| o.velocity_m_s),
        controlled_loop_flutter_frequency_hz: controlled_onset.map(|o| o.frequency_hz),
        latency_s,
        ideal_loop_flutter_speed_zero_latency_m_s: ideal_zero_latency.map(|o| o.velocity_m_s),
        controlled_loop_flutter_speed_zero_latency_m_s: controlled_zero_latency.map(|o| o.velocity_m_s),
        delay_study,
        connections: connections(points.len()),
    };
    Ok(FmuFamily {
        rig: rig_fmu,
        looped,
        aero: aero_fmu,
        controller,
        info,
        modal_points,
    })
}

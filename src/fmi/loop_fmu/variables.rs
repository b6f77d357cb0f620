//! DwtLoop's variable table and what each value reference means (its role), and the design it is built from.

use crate::closed_loop::design::LoopDesign;
use crate::exciters::ExciterParam;
use crate::fmi::variables::{Causality, Variability, Variable, VariableTable, POINT_MOTIONS};
use crate::rig::RigDesign;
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
    /// Default window of the running growth-rate estimate: several periods of the slowest mode the loop
    /// carries (`damping_window_for`), so that a window's RMS does not beat with that mode.
    pub damping_window_s: f64,
}

/// Periods of the slowest mode in one damping window: with fewer, a window's RMS depends on the phase at
/// which it starts and the log-RMS slope reads that beat as growth or decay (a 0.1 s window on a 3.8 Hz
/// mode read +0.79 1/s on a decaying response).
pub const DAMPING_WINDOW_PERIODS: f64 = 4.0;

/// The damping window for a loop whose slowest mode is at `lowest_frequency_hz`: DAMPING_WINDOW_PERIODS
/// periods of it, at least 0.1 s, in whole loop steps.
pub fn damping_window_for(lowest_frequency_hz: f64, step_s: f64) -> f64 {
    let w = if lowest_frequency_hz > 0.0 {
        DAMPING_WINDOW_PERIODS / lowest_frequency_hz
    } else {
        0.1
    };
    (w.max(0.1) / step_s).ceil() * step_s
}

/// Parameters in table order after flow_velocity (value references 2..).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Param {
    Density,
    Delay,
    NoiseLevel,
    NoiseModel,
    Seed,
    Disturbance,
    Compensation,
    BandLimit,
    DampingWindow,
    Latency,
    Scale(ExciterParam),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Role {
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

/// The longest delay DwtLoop accepts (s): a DWT's measured delays are milliseconds; one second at the
/// family's 10 kHz loop step is a delay line of 10^4 samples per point (320 kB at 4 points).
pub const MAX_DELAY_S: f64 = 1.0;

/// The longest damping window (s): an hour of test; the window is a count of loop steps.
pub const MAX_DAMPING_WINDOW_S: f64 = 3600.0;

/// The largest double below `x` (the XML's max is inclusive; the band limit must stay below Nyquist).
fn below(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

pub(super) fn scale_name(p: ExciterParam) -> &'static str {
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

pub(super) fn variables(d: &LoopFmuDesign) -> (VariableTable, Vec<Role>) {
    let lin = &d.design.linear;
    let (j, m, n) = (lin.eq.n_points, lin.eq.n_aero_modes, lin.eq.n_truth_modes);
    let controlled = d.design.controller.is_some();
    let step = d.design.step_s;
    let nyquist_hz = 0.5 / step;
    let mut t = VariableTable::default();
    let mut roles = Vec::new();
    t.push_var(
        Variable::real_input(
            "flow_velocity",
            "m/s",
            &format!(
                "flow velocity V of the simulated airstream, > 0 (start 0.9 x the reference flutter speed {:.2} m/s)",
                d.reference_flutter_speed_m_s
            ),
            d.start_velocity_m_s,
        )
        .positive(),
    );
    roles.push(Role::Velocity);
    let mut params: Vec<(Variable, Param)> = vec![
        (
            Variable::real_parameter("density", Variability::Tunable, "kg/m3", "air density, >= 0 (tunable)", lin.density_kg_m3, 0.0),
            Param::Density,
        ),
        (
            Variable::real_parameter(
                "delay_s",
                Variability::Fixed,
                "s",
                &format!(
                    "pure delay between measurement and applied force, a whole number of loop steps of {step} s, at most {MAX_DELAY_S} s"
                ),
                lin.path.delay_s,
                0.0,
            )
            .at_most(MAX_DELAY_S),
            Param::Delay,
        ),
        (
            Variable::real_parameter(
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
        Variable::real_parameter(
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
        Variable::real_parameter(
            "band_limit_hz",
            Variability::Fixed,
            "Hz",
            &format!("second-order Butterworth low-pass on the force references (0: off), below the loop's Nyquist frequency {nyquist_hz} Hz"),
            lin.path.band_limit_hz.unwrap_or(0.0),
            0.0,
        )
        .at_most(below(nyquist_hz)),
        Param::BandLimit,
    ));
    params.push((
        Variable::real_parameter(
            "damping_window_s",
            Variability::Fixed,
            "s",
            &format!(
                "window of the running growth-rate and damping estimate, from one loop step ({step} s) to {MAX_DAMPING_WINDOW_S} s (default: {DAMPING_WINDOW_PERIODS} periods of the loop's slowest mode)"
            ),
            d.damping_window_s,
            step,
        )
        .at_most(MAX_DAMPING_WINDOW_S),
        Param::DampingWindow,
    ));
    params.push((
        Variable::boolean_parameter(
            "computational_latency",
            &format!(
                "true: the loop's computer publishes one loop step ({step} s) after it samples (the aero force references and the controller's voltages), as DwtAero and DwtController do, so that any FMI 2.0 master reproduces this loop; false: zero latency (outputs at t depend on flow_velocity at t), which the split family can only reproduce with a master that reads outputs after setting inputs without a doStep, which FMI 2.0 does not allow"
            ),
            lin.path.latency_s != 0.0,
        ),
        Param::Latency,
    ));
    if controlled && d.rig.is_some() {
        for p in ExciterParam::ALL {
            params.push((
                Variable::real_parameter(
                    &format!("exciter_scale.{}", scale_name(p)),
                    Variability::Fixed,
                    "1",
                    &format!(
                        "scale on every exciter's {} (the rig changes, the controller stays designed for the nominal rig), > 0",
                        p.description()
                    ),
                    1.0,
                    0.0,
                )
                .positive(),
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
    for (kind, (name, unit, what)) in POINT_MOTIONS.into_iter().enumerate() {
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
        "running damping ratio -growth_rate / (2 pi f), f from the zero crossings of the point that moved most in the last window (0 until known)".into(),
        Role::Damping,
    );
    (t, roles)
}

//! Fig. 11: a sine force reference on one channel, zero on the others, 10 % measurement noise in
//! the feedback. Per run, the complex amplitude of every force at the drive frequency over whole
//! periods after settling: tracking (amplitude and phase) error on the driven channel, leakage
//! (|F_j| / A) into the others.

use super::super::discretise::DiscreteController;
use super::super::ss::StateSpace;
use super::run_loop;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingSpec {
    /// 0-based channels to drive, one run each per frequency.
    pub drive_channels: Vec<usize>,
    pub frequencies_hz: Vec<f64>,
    pub amplitude_n: f64,
    /// Standard deviation of the measurement noise relative to the amplitude.
    pub noise_level: f64,
    pub seed: u64,
    pub settle_s: f64,
    pub window_s: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingRun {
    pub drive_channel: usize,
    pub frequency_hz: f64,
    /// | |F_i| / A − 1 | on the driven channel.
    pub amplitude_error: f64,
    /// arg(F_i / R_i), degrees.
    pub phase_error_deg: f64,
    /// |F_j| / A for every channel j (the driven one holds its |F_i| / A).
    pub amplitude_ratio: Vec<f64>,
    /// Largest leakage into another channel.
    pub max_leakage: f64,
    /// RMS of (reference − true force) on the driven channel over the window, relative to A.
    pub rms_error: f64,
    pub peak_voltage_v: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingResult {
    pub runs: Vec<TrackingRun>,
    /// Per channel (as driven): worst amplitude error and worst leakage it causes.
    pub worst_amplitude_error: Vec<f64>,
    pub worst_leakage: Vec<f64>,
}

/// Complex amplitude at ω of samples x_k taken at t_k = (k0 + k) h over whole periods.
fn phasor(x: impl Iterator<Item = f64>, omega: f64, h: f64, k0: usize) -> Complex<f64> {
    let mut acc = Complex::new(0.0, 0.0);
    let mut n = 0usize;
    for (k, v) in x.enumerate() {
        let t = (k0 + k) as f64 * h;
        acc += Complex::from_polar(v, -omega * t);
        n += 1;
    }
    acc * (2.0 / n.max(1) as f64)
}

pub fn run_one(
    g: &StateSpace,
    k: &DiscreteController,
    spec: &TrackingSpec,
    channel: usize,
    freq_hz: f64,
    seed: u64,
) -> Result<TrackingRun, String> {
    let h = k.step_s;
    let p = g.n_outputs();
    let omega = 2.0 * std::f64::consts::PI * freq_hz;
    let settle = (spec.settle_s / h).round() as usize;
    let periods = (spec.window_s * freq_hz).floor().max(1.0);
    let window = (periods / freq_hz / h).round() as usize;
    let a = spec.amplitude_n;
    let run = run_loop(
        g,
        k,
        settle + window,
        |step, r| {
            r.iter_mut().for_each(|v| *v = 0.0);
            r[channel] = a * (omega * step as f64 * h).sin();
        },
        spec.noise_level * a,
        seed,
    )?;
    let ref_ph = phasor(run.reference[settle..].iter().map(|r| r[channel]), omega, h, settle);
    let ratios: Vec<Complex<f64>> = (0..p)
        .map(|j| phasor(run.force[settle..].iter().map(|f| f[j]), omega, h, settle) / ref_ph.norm())
        .collect();
    let driven = ratios[channel] * ref_ph.norm() / ref_ph;
    let rms = (run.force[settle..]
        .iter()
        .zip(&run.reference[settle..])
        .map(|(f, r)| (r[channel] - f[channel]).powi(2))
        .sum::<f64>()
        / window as f64)
        .sqrt()
        / a;
    let peak_v = run.voltage[settle..]
        .iter()
        .flat_map(|u| u.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let amplitude_ratio: Vec<f64> = ratios.iter().map(|z| z.norm()).collect();
    let max_leakage = (0..p)
        .filter(|&j| j != channel)
        .map(|j| amplitude_ratio[j])
        .fold(0.0, f64::max);
    Ok(TrackingRun {
        drive_channel: channel,
        frequency_hz: freq_hz,
        amplitude_error: (amplitude_ratio[channel] - 1.0).abs(),
        phase_error_deg: driven.arg().to_degrees(),
        amplitude_ratio,
        max_leakage,
        rms_error: rms,
        peak_voltage_v: peak_v,
    })
}

/// Every (channel, frequency) run; `progress` is called after each.
pub fn study(
    g: &StateSpace,
    k: &DiscreteController,
    spec: &TrackingSpec,
    mut progress: impl FnMut(),
) -> Result<TrackingResult, String> {
    let p = g.n_outputs();
    let channels: Vec<usize> = if spec.drive_channels.is_empty() {
        (0..p).collect()
    } else {
        spec.drive_channels.clone()
    };
    let mut runs = Vec::new();
    for (ci, &ch) in channels.iter().enumerate() {
        if ch >= p {
            return Err(format!("drive channel {} does not exist ({} channels)", ch + 1, p));
        }
        for (fi, &f) in spec.frequencies_hz.iter().enumerate() {
            let seed = spec.seed.wrapping_add((ci * 1000 + fi) as u64);
            runs.push(run_one(g, k, spec, ch, f, seed)?);
            progress();
        }
    }
    let mut worst_amplitude_error = vec![0.0; p];
    let mut worst_leakage = vec![0.0; p];
    for r in &runs {
        worst_amplitude_error[r.drive_channel] = f64::max(worst_amplitude_error[r.drive_channel], r.amplitude_error);
        worst_leakage[r.drive_channel] = f64::max(worst_leakage[r.drive_channel], r.max_leakage);
    }
    Ok(TrackingResult {
        runs,
        worst_amplitude_error,
        worst_leakage,
    })
}

//! A sine sweep on one amplifier through the discretised rig, and the frequency response
//! estimated from it (the paper's Fig. 16 check): DFT(output) / DFT(input) over the whole record,
//! exact for a linear system once the response has decayed inside the record.

use super::{OutputKind, RigDesign, RigStateSpace, Simulator};
use crate::rig::discrete::whole_steps;
use nalgebra::Complex;
use serde::Serialize;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepSpec {
    /// 0-based exciter whose amplifier is driven.
    pub drive: usize,
    pub amplitude_v: f64,
    pub start_hz: f64,
    pub end_hz: f64,
    pub duration_s: f64,
    pub tail_s: f64,
    pub communication_step_s: f64,
}

/// Sampled input and every exciter's force, one sample per communication step.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRecord {
    pub step_s: f64,
    pub voltage_v: Vec<f64>,
    /// forces_n[exciter][sample]
    pub forces_n: Vec<Vec<f64>>,
}

/// Linear chirp from `start_hz` to `end_hz` over `duration_s`, zero afterwards.
pub fn chirp(spec: &SweepSpec, t: f64) -> f64 {
    if t >= spec.duration_s {
        return 0.0;
    }
    let rate = (spec.end_hz - spec.start_hz) / spec.duration_s;
    let phase = 2.0 * std::f64::consts::PI * (spec.start_hz * t + 0.5 * rate * t * t);
    spec.amplitude_v * phase.sin()
}

/// Run the sweep; `progress(done, total)` is called every few thousand steps.
pub fn run(design: &RigDesign, spec: &SweepSpec, mut progress: impl FnMut(u64, u64)) -> Result<SweepRecord, String> {
    if spec.drive >= design.n_exciters() {
        return Err(format!(
            "drive exciter {} does not exist (the rig has {})",
            spec.drive + 1,
            design.n_exciters()
        ));
    }
    let n_per = whole_steps(spec.communication_step_s, design.internal_step_s).ok_or_else(|| {
        format!(
            "communication step {} s is not a whole multiple of the internal step {} s",
            spec.communication_step_s, design.internal_step_s
        )
    })?;
    let (ss, mut sim): (RigStateSpace, Simulator) = super::simulator_for(design)?;
    let h = spec.communication_step_s;
    let total = ((spec.duration_s + spec.tail_s) / h).round() as u64;
    let j = design.n_exciters();
    let rows: Vec<usize> = (0..j).map(|i| ss.output_row(OutputKind::ExciterForce, i)).collect();
    // Refuse a record that cannot fit before reserving it (the case check says which key).
    crate::limits::sweep_record(total as f64, j)
        .check(&crate::limits::MemoryLimit::from_env())
        .map_err(|reason| format!("sweep of {} s at {h} s steps: {reason}", spec.duration_s + spec.tail_s))?;
    let mut voltage_v = Vec::with_capacity(total as usize);
    let mut forces_n = vec![Vec::with_capacity(total as usize); j];
    for k in 0..total {
        // Sample k is the output at t_k, before the input of step k is applied.
        let y = sim.outputs();
        for (i, r) in rows.iter().enumerate() {
            forces_n[i].push(y[*r]);
        }
        let u = chirp(spec, k as f64 * h);
        voltage_v.push(u);
        sim.set_input(spec.drive, u);
        sim.advance(n_per);
        if k % 4096 == 0 {
            progress(k, total);
        }
    }
    progress(total, total);
    Ok(SweepRecord {
        step_s: h,
        voltage_v,
        forces_n,
    })
}

/// DFT of a sampled signal at one frequency (not restricted to FFT bins).
pub fn dft_at(signal: &[f64], step_s: f64, freq_hz: f64) -> Complex<f64> {
    let w = -2.0 * std::f64::consts::PI * freq_hz * step_s;
    // Rotate a phasor instead of calling sin/cos per sample; renormalise to stop drift.
    let rot = Complex::from_polar(1.0, w);
    let mut z = Complex::new(1.0, 0.0);
    let mut acc = Complex::new(0.0, 0.0);
    for (k, &x) in signal.iter().enumerate() {
        acc += z * x;
        z *= rot;
        if k % 1024 == 1023 {
            z /= z.norm();
        }
    }
    acc
}

/// Force per volt of every exciter at `freq_hz`, from a sweep record. With y_k = C x_k and
/// x_{k+1} = A_d x_k + B_d u_k this is H_d(e^{iωh}) = C (zI − A_d)⁻¹ B_d, the sampled response.
pub fn estimated_frf(rec: &SweepRecord, freq_hz: f64) -> Vec<Complex<f64>> {
    let u = dft_at(&rec.voltage_v, rec.step_s, freq_hz);
    rec.forces_n
        .iter()
        .map(|f| dft_at(f, rec.step_s, freq_hz) / u)
        .collect()
}

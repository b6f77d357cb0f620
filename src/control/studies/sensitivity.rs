//! Fig. 12: the sensitivity of the control performance to each exciter parameter. Each of m, c, k,
//! K_f, R, L is scaled by (1 ± δ) on every exciter in the plant while the controller stays the one
//! designed for the nominal rig; the control index is eq 29, J = ∫|e| dt summed over channels
//! (e = f_ref − f with the true force), for a sine reference on one channel from rest.

use super::super::design::force_plant;
use super::super::discretise::DiscreteController;
use super::run_loop;
use crate::exciters::ExciterParam;
use crate::rig::RigDesign;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensitivitySpec {
    pub perturbation: f64,
    pub drive_channel: usize,
    pub frequency_hz: f64,
    pub amplitude_n: f64,
    pub duration_s: f64,
    pub noise_level: f64,
    pub seed: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterSensitivity {
    pub parameter: String,
    pub symbol: String,
    /// J at (1 − δ) and (1 + δ), N·s.
    pub index_minus: f64,
    pub index_plus: f64,
    /// max(|J± − J₀|) / J₀.
    pub relative_change: f64,
    /// (J₊ − J₋) / (2 δ J₀): the normalised derivative at nominal.
    pub normalised_slope: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensitivityResult {
    pub nominal_index: f64,
    /// Sorted from most to least sensitive.
    pub parameters: Vec<ParameterSensitivity>,
}

/// The six parameters of Fig. 12.
pub const PARAMETERS: [(ExciterParam, &str); 6] = [
    (ExciterParam::Mass, "m"),
    (ExciterParam::Damping, "c"),
    (ExciterParam::Stiffness, "k"),
    (ExciterParam::ForceConstant, "K_f"),
    (ExciterParam::Resistance, "R"),
    (ExciterParam::Inductance, "L"),
];

/// Eq 29 for one plant.
pub fn control_index(rig: &RigDesign, k: &DiscreteController, spec: &SensitivitySpec) -> Result<f64, String> {
    let g = force_plant(rig).map_err(|e| e.to_string())?;
    let h = k.step_s;
    let n = (spec.duration_s / h).round() as usize;
    let omega = 2.0 * std::f64::consts::PI * spec.frequency_hz;
    let ch = spec.drive_channel;
    let a = spec.amplitude_n;
    let run = run_loop(
        &g,
        k,
        n,
        |step, r| {
            r.iter_mut().for_each(|v| *v = 0.0);
            r[ch] = a * (omega * step as f64 * h).sin();
        },
        spec.noise_level * a,
        spec.seed,
    )?;
    Ok(run
        .force
        .iter()
        .zip(&run.reference)
        .map(|(f, r)| f.iter().zip(r).map(|(fi, ri)| (ri - fi).abs()).sum::<f64>())
        .sum::<f64>()
        * h)
}

pub fn study(
    rig: &RigDesign,
    k: &DiscreteController,
    spec: &SensitivitySpec,
    mut progress: impl FnMut(),
) -> Result<SensitivityResult, String> {
    if spec.drive_channel >= rig.n_exciters() {
        return Err(format!("drive channel {} does not exist", spec.drive_channel + 1));
    }
    let j0 = control_index(rig, k, spec)?;
    progress();
    let mut out = Vec::new();
    for (param, symbol) in PARAMETERS {
        let mut j = [0.0; 2];
        for (i, sign) in [-1.0, 1.0].iter().enumerate() {
            let mut r = rig.clone();
            for e in &mut r.exciters {
                let v = param.get(&e.params);
                param.set(&mut e.params, v * (1.0 + sign * spec.perturbation));
            }
            j[i] = control_index(&r, k, spec)
                .map_err(|e| format!("{} {:+}%: {e}", symbol, sign * spec.perturbation * 100.0))?;
            progress();
        }
        out.push(ParameterSensitivity {
            parameter: param.field_name().to_string(),
            symbol: symbol.to_string(),
            index_minus: j[0],
            index_plus: j[1],
            relative_change: ((j[0] - j0).abs().max((j[1] - j0).abs())) / j0,
            normalised_slope: (j[1] - j[0]) / (2.0 * spec.perturbation * j0),
        });
    }
    out.sort_by(|a, b| b.relative_change.total_cmp(&a.relative_change));
    Ok(SensitivityResult {
        nominal_index: j0,
        parameters: out,
    })
}

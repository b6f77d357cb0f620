//! `dwt rig`: the coupled rig's size, poles, DC force gains and force FRFs.

use super::output::{write_csv, write_json};
use super::plot::{bode, Series};
use anyhow::{anyhow, Result};
use dwt::rig::{frf, OutputKind, RigDesign, RigStateSpace};
use serde_json::json;
use std::path::Path;

/// Frequencies for FRF tables and plots: log-spaced 1-200 Hz.
pub fn frf_grid() -> Vec<f64> {
    let n = 600;
    (0..n)
        .map(|k| 10f64.powf((k as f64 / (n - 1) as f64) * (200f64.log10())))
        .collect()
}

/// Pole list as (frequency Hz, damping ratio), oscillatory ones first by frequency.
pub fn pole_table(ss: &RigStateSpace) -> Result<Vec<(f64, f64)>> {
    Ok(ss
        .poles()?
        .into_iter()
        .map(|p| {
            let wn = p.norm();
            (
                wn / (2.0 * std::f64::consts::PI),
                if wn > 0.0 { -p.re / wn } else { 0.0 },
            )
        })
        .collect())
}

pub fn summary(design: &RigDesign, ss: &RigStateSpace) -> Result<serde_json::Value> {
    let j = design.n_exciters();
    let h0 = frf::continuous_frf(&ss.a, &ss.b, &ss.c, 0.0).ok_or_else(|| anyhow!("the rig has a pole at 0 Hz"))?;
    let dc: Vec<Vec<f64>> = (0..j)
        .map(|i| {
            (0..j)
                .map(|k| h0[(ss.output_row(OutputKind::ExciterForce, i), k)].re)
                .collect()
        })
        .collect();
    let poles: Vec<_> = pole_table(ss)?
        .into_iter()
        .map(|(f, z)| json!({"frequency_hz": f, "damping_ratio": z}))
        .collect();
    Ok(json!({
        "case": design.name,
        "modal_model": design.modal.name,
        "n_modes": design.n_modes(),
        "n_exciters": j,
        "n_states": ss.n_states(),
        "internal_step_s": design.internal_step_s,
        "structure_frequencies_hz": design.modal.modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>(),
        "coupled_poles": poles,
        "exciters": design.exciters.iter().map(|e| json!({
            "node": e.node_id,
            "component": e.component.name(),
            "suspension_frequency_hz": e.params.suspension_omega_rad_s() / (2.0 * std::f64::consts::PI),
            "blocked_dc_force_n_per_v": e.params.blocked_dc_force_per_volt(),
            "params": e.params,
        })).collect::<Vec<_>>(),
        "dc_force_gain_n_per_v": dc,
    }))
}

/// Model FRF of every force to amplifier `drive`: CSV and a Bode plot. Returns file names.
pub fn write_force_frf(
    dir: &Path,
    design: &RigDesign,
    ss: &RigStateSpace,
    drive: usize,
    simulated: &[(f64, Vec<nalgebra::Complex<f64>>)],
) -> Result<Vec<String>> {
    let j = design.n_exciters();
    let grid = frf_grid();
    let mut rows = Vec::new();
    let mut mag = vec![Vec::new(); j];
    let mut ph = vec![Vec::new(); j];
    for &f in &grid {
        let h = frf::continuous_frf(&ss.a, &ss.b, &ss.c, f).ok_or_else(|| anyhow!("singular at {f} Hz"))?;
        let mut row = vec![f];
        for i in 0..j {
            let z = h[(ss.output_row(OutputKind::ExciterForce, i), drive)];
            row.extend([z.norm(), z.arg().to_degrees()]);
            mag[i].push((f, z.norm()));
            ph[i].push((f, z.arg().to_degrees()));
        }
        rows.push(row);
    }
    let mut header = vec!["frequency_hz".to_string()];
    for i in 1..=j {
        header.push(format!("force{i}_per_v{}_abs_n_per_v", drive + 1));
        header.push(format!("force{i}_per_v{}_phase_deg", drive + 1));
    }
    write_csv(&dir.join("force_frf_model.csv"), &header, rows.into_iter())?;
    let mut mag_s: Vec<Series> = (0..j)
        .map(|i| Series {
            name: format!("f{} / V{} model", i + 1, drive + 1),
            points: mag[i].clone(),
            markers: false,
            colour: None,
        })
        .collect();
    let mut ph_s: Vec<Series> = (0..j)
        .map(|i| Series {
            name: format!("f{} / V{} model", i + 1, drive + 1),
            points: ph[i].clone(),
            markers: false,
            colour: None,
        })
        .collect();
    if !simulated.is_empty() {
        for i in 0..j {
            mag_s.push(Series {
                name: format!("f{} sweep", i + 1),
                points: simulated.iter().map(|(f, h)| (*f, h[i].norm())).collect(),
                markers: true,
                colour: Some(i),
            });
            ph_s.push(Series {
                name: format!("f{} sweep", i + 1),
                points: simulated.iter().map(|(f, h)| (*f, h[i].arg().to_degrees())).collect(),
                markers: true,
                colour: Some(i),
            });
        }
    }
    bode(
        &dir.join("force_frf.png"),
        &format!("{}: exciter forces per volt on amplifier {}", design.name, drive + 1),
        "N/V",
        &mag_s,
        &ph_s,
    )
    .map_err(|e| anyhow!("plot: {e}"))?;
    let poles = pole_table(ss)?;
    write_csv(
        &dir.join("rig_poles.csv"),
        &["frequency_hz".into(), "damping_ratio".into()],
        poles.into_iter().map(|(f, z)| vec![f, z]),
    )?;
    Ok(vec![
        "force_frf_model.csv".into(),
        "force_frf.png".into(),
        "rig_poles.csv".into(),
    ])
}

pub fn write_summary(dir: &Path, summary: &serde_json::Value) -> Result<String> {
    write_json(&dir.join("rig.json"), summary)?;
    Ok("rig.json".into())
}

pub fn print_text(summary: &serde_json::Value) {
    let s = summary;
    eprintln!(
        "rig '{}': {} modes of '{}', {} exciters, {} states, internal step {} s",
        s["case"].as_str().unwrap_or(""),
        s["n_modes"],
        s["modal_model"].as_str().unwrap_or(""),
        s["n_exciters"],
        s["n_states"],
        s["internal_step_s"]
    );
    println!("structure modes [Hz]: {}", fmt_list(&s["structure_frequencies_hz"]));
    println!("coupled rig poles:");
    println!("  {:>10}  {:>8}", "f [Hz]", "zeta");
    for p in s["coupled_poles"].as_array().into_iter().flatten() {
        println!(
            "  {:>10.3}  {:>8.4}",
            p["frequency_hz"].as_f64().unwrap_or(f64::NAN),
            p["damping_ratio"].as_f64().unwrap_or(f64::NAN)
        );
    }
    println!("DC force gain [N/V] (row: force at exciter i, column: amplifier k):");
    for row in s["dc_force_gain_n_per_v"].as_array().into_iter().flatten() {
        let r: Vec<String> = row
            .as_array()
            .into_iter()
            .flatten()
            .map(|v| format!("{:>9.4}", v.as_f64().unwrap_or(f64::NAN)))
            .collect();
        println!("  {}", r.join(" "));
    }
}

fn fmt_list(v: &serde_json::Value) -> String {
    v.as_array()
        .into_iter()
        .flatten()
        .map(|x| format!("{:.3}", x.as_f64().unwrap_or(f64::NAN)))
        .collect::<Vec<_>>()
        .join(", ")
}

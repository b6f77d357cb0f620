//! `dwt study noise CASE`: the DWT flutter speed's bias and spread over seeds for each noise model (mode-shape
//! error, sensor noise, both) at each level, from the time-domain loop (sensor noise only exists there), in
//! parallel over seeds.

use super::dwt_loop::{choose_points, setup, PlacementKind};
use super::output::{out_dir, print_json, progress_bar, write_json};
use super::CaseArgs;
use anyhow::{anyhow, Result};
use clap::Args;
use dwt::closed_loop::detect::{bisect, DetectSettings};
use dwt::closed_loop::time_domain::{TimeLoop, TimeSettings};
use dwt::closed_loop::{self, SignalPath};
use dwt::dwt_flutter::LoopSpec;
use rayon::prelude::*;
use serde_json::json;
use std::time::Instant;

#[derive(Args)]
pub struct NoiseStudyArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Points of the loop (EfI).
    #[arg(long, default_value_t = 4)]
    pub n_points: usize,
    /// Noise levels ε (percent).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', default_value = "5,10")]
    pub noise_percent: Vec<f64>,
    /// Seeds per cell.
    #[arg(long, default_value_t = 8)]
    pub seeds: u64,
}

const MODELS: [(&str, bool, bool); 3] = [("shape", true, false), ("sensor", false, true), ("both", true, true)];

pub fn run(a: &NoiseStudyArgs) -> Result<()> {
    if let Some(e) = a
        .noise_percent
        .iter()
        .find(|e| !(e.is_finite() && (0.0..100.0).contains(*e)))
    {
        return Err(anyhow!("--noise-percent {e}: must be in [0, 100)"));
    }
    if a.seeds == 0 || a.seeds > 1000 {
        return Err(anyhow!("--seeds {}: must be in 1..=1000", a.seeds));
    }
    let t0 = Instant::now();
    let lc = a.case.load()?;
    let s = setup(&lc)?;
    let j = a.n_points;
    let m = j.min(s.case_aero_modes);
    let pl = choose_points(&s, None, j, m, PlacementKind::Efi)?;
    let pb = super::output::spinner("the loop's aero model and the noise-free time-domain loop");
    let aero = super::loop_methods::loop_aero(&s, m)?;
    let v_ref = s.truth.start.velocity_m_s;
    let detect = DetectSettings::default();
    let speed = |shape: f64, sensor: f64, seed: u64| -> Result<Option<f64>> {
        let spec = LoopSpec {
            shape_noise: shape,
            seed,
            ..LoopSpec::nominal(pl.node_ids(), m)
        };
        let lin = closed_loop::ideal(&s.truth, &s.candidates, &spec, &aero, SignalPath::delay(0.0))
            .map_err(|e| anyhow!("{e}"))?;
        let mut tl = TimeLoop::new(&lin, None, s.loop_step_s()).map_err(|e| anyhow!("{e}"))?;
        let ts = TimeSettings {
            sensor_noise: sensor,
            seed,
            ..TimeSettings::default()
        };
        Ok(bisect(&mut tl, v_ref, &ts, &detect).map(|d| d.velocity_m_s))
    };
    let clean = speed(0.0, 0.0, 0)?
        .ok_or_else(|| anyhow!("the noise-free time-domain loop shows no flutter near the reference"))?;
    pb.finish_and_clear();
    let cells: Vec<(&str, f64)> = MODELS
        .iter()
        .flat_map(|(name, _, _)| a.noise_percent.iter().map(move |e| (*name, *e)))
        .collect();
    let pb = progress_bar((cells.len() as u64) * a.seeds, "noise runs");
    let mut rows = Vec::new();
    for &(name, e) in &cells {
        let (_, shape, sensor) = MODELS.iter().find(|m| m.0 == name).copied().expect("model");
        let eps = e / 100.0;
        let speeds: Vec<Option<f64>> = (1..=a.seeds)
            .into_par_iter()
            .map(|seed| {
                let r = speed(if shape { eps } else { 0.0 }, if sensor { eps } else { 0.0 }, seed);
                pb.inc(1);
                r
            })
            .collect::<Result<_>>()?;
        let ok: Vec<f64> = speeds.iter().flatten().cloned().collect();
        let n = ok.len().max(1) as f64;
        let errs: Vec<f64> = ok.iter().map(|v| 100.0 * (v / v_ref - 1.0)).collect();
        let mean = errs.iter().sum::<f64>() / n;
        let sd = (errs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        let bias = ok.iter().map(|v| 100.0 * (v / clean - 1.0)).sum::<f64>() / n;
        rows.push(json!({
            "model": name, "noise_percent": e, "seeds": a.seeds, "failures": speeds.len() - ok.len(),
            "mean_error_percent": mean, "sd_error_percent": sd,
            "mean_abs_error_percent": errs.iter().map(|x| x.abs()).sum::<f64>() / n,
            "bias_against_noise_free_percent": bias,
            "speeds_m_s": ok,
        }));
    }
    pb.finish_and_clear();
    let dir = out_dir(&a.case.out, &s.name, "study/noise")?;
    let mut csv =
        String::from("model,noise_percent,mean_error_percent,sd_error_percent,mean_abs_error_percent,bias_against_noise_free_percent,failures\n");
    for r in &rows {
        csv += &format!(
            "{},{},{:.4},{:.4},{:.4},{:.4},{}\n",
            r["model"].as_str().unwrap_or(""),
            r["noise_percent"],
            r["mean_error_percent"].as_f64().unwrap_or(f64::NAN),
            r["sd_error_percent"].as_f64().unwrap_or(f64::NAN),
            r["mean_abs_error_percent"].as_f64().unwrap_or(f64::NAN),
            r["bias_against_noise_free_percent"].as_f64().unwrap_or(f64::NAN),
            r["failures"]
        );
    }
    std::fs::write(dir.join("noise.csv"), csv)?;
    let mut md = format!(
        "# Noise models: {} ({j} EfI points {:?}, aero model in {m} modes, time-domain detection)\n\nReference {v_ref:.2} m/s; noise-free DWT {clean:.2} m/s ({:+.3} %). ε: shape error Φ̂_j = Φ_j ∘ (1 + ε N); sensor noise white with standard deviation ε × the RMS of that sensor's noise-free signal over the run. {} seeds per cell.\n\n| model | ε (%) | mean error (%) | spread (sd, %) | mean abs. error (%) | bias vs noise-free (%) |\n|---|---|---|---|---|---|\n",
        s.name,
        pl.node_ids(),
        100.0 * (clean / v_ref - 1.0),
        a.seeds
    );
    for r in &rows {
        md += &format!(
            "| {} | {} | {:+.3} | {:.3} | {:.3} | {:+.3} |\n",
            r["model"].as_str().unwrap_or(""),
            r["noise_percent"],
            r["mean_error_percent"].as_f64().unwrap_or(f64::NAN),
            r["sd_error_percent"].as_f64().unwrap_or(f64::NAN),
            r["mean_abs_error_percent"].as_f64().unwrap_or(f64::NAN),
            r["bias_against_noise_free_percent"].as_f64().unwrap_or(f64::NAN)
        );
    }
    std::fs::write(dir.join("noise.md"), &md)?;
    let elapsed = t0.elapsed().as_secs_f64();
    let out = json!({"case": s.name, "points": pl.node_ids(), "modes": m, "reference_speed_m_s": v_ref,
        "noise_free_speed_m_s": clean, "cells": rows, "elapsed_s": elapsed,
        "files": ["noise.csv", "noise.md", "noise.json"], "output_dir": dir.display().to_string()});
    write_json(&dir.join("noise.json"), &out)?;
    if a.case.json {
        print_json(&out);
    } else {
        print!("{md}");
        println!(
            "\n{elapsed:.1} s; files in {}: noise.csv, noise.md, noise.json",
            dir.display()
        );
    }
    Ok(())
}

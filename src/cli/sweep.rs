//! `dwt sweep`: design the coupled rig, sweep one amplifier 5-100 Hz through the discretised rig,
//! and compare the simulated exciter forces with the frequency response of the model it samples
//! (the paper's Fig. 16 plot; against its own sampled model this is a self-consistency check, the
//! independent check of the rig is tests/python/test_rig_frf.py).

use super::output::{out_dir, print_json, progress_bar, write_csv, write_json};
use super::rig_report;
use super::CaseArgs;
use anyhow::{anyhow, Result};
use dwt::rig::{discrete, frf, sweep, OutputKind, RigStateSpace};
use nalgebra::Complex;
use serde_json::json;

pub fn run(args: &CaseArgs) -> Result<()> {
    let lc = args.load()?;
    let design = dwt::pipeline::rig_design(&lc)?;
    let ss = RigStateSpace::from_design(&design)?;
    let dir = out_dir(&args.out, &design.name, "sweep")?;
    let summary = rig_report::summary(&design, &ss)?;
    let demo = &lc.case.demo;
    let spec = sweep::SweepSpec {
        drive: demo.drive_exciter - 1,
        amplitude_v: demo.amplitude_v,
        start_hz: demo.sweep_start_hz,
        end_hz: demo.sweep_end_hz,
        duration_s: demo.sweep_duration_s,
        tail_s: demo.tail_s,
        communication_step_s: demo.communication_step_s,
    };
    let total = ((spec.duration_s + spec.tail_s) / spec.communication_step_s).round() as u64;
    let pb = progress_bar(total, "sweep");
    let rec = sweep::run(&design, &spec, |k, _| pb.set_position(k)).map_err(|e| anyhow!(e))?;
    pb.finish_and_clear();

    // Fig. 16 self-consistency: the simulated FRF against the ZOH-sampled model it simulates, at whole hertz.
    let h = spec.communication_step_s;
    let d = discrete::zoh(&ss.a, &ss.b, &ss.c, h)?;
    let j = design.n_exciters();
    let f_lo = spec.start_hz.ceil() as u32;
    let f_hi = spec.end_hz.floor() as u32;
    let freqs: Vec<f64> = (f_lo..=f_hi).map(f64::from).collect();
    let mut simulated = Vec::new();
    let mut amp_err = vec![0.0f64; j];
    let mut phase_err = vec![0.0f64; j];
    let mut cont_amp_err = vec![0.0f64; j];
    let mut rows = Vec::new();
    for &f in &freqs {
        let hs = sweep::estimated_frf(&rec, f);
        let hd = frf::discrete_frf(&d.ad, &d.bd, &d.c, h, f).ok_or_else(|| anyhow!("singular at {f} Hz"))?;
        let hc = frf::continuous_frf(&ss.a, &ss.b, &ss.c, f).ok_or_else(|| anyhow!("singular at {f} Hz"))?;
        let mut row = vec![f];
        for i in 0..j {
            let r = ss.output_row(OutputKind::ExciterForce, i);
            let m = hd[(r, spec.drive)];
            let ratio = hs[i] / m;
            amp_err[i] = amp_err[i].max(((ratio.norm() - 1.0) * 100.0).abs());
            phase_err[i] = phase_err[i].max(ratio.arg().to_degrees().abs());
            // The continuous model, corrected for the ZOH's half-step delay.
            let c = hc[(r, spec.drive)] * Complex::from_polar(1.0, -std::f64::consts::PI * f * h);
            cont_amp_err[i] = cont_amp_err[i].max(((hs[i].norm() / c.norm() - 1.0) * 100.0).abs());
            row.extend([hs[i].norm(), hs[i].arg().to_degrees(), m.norm(), m.arg().to_degrees()]);
        }
        rows.push(row);
        simulated.push((f, hs));
    }
    let mut files = rig_report::write_force_frf(&dir, &design, &ss, spec.drive, &simulated)?;
    let mut header = vec!["frequency_hz".to_string()];
    for i in 1..=j {
        for s in [
            "sweep_abs_n_per_v",
            "sweep_phase_deg",
            "model_abs_n_per_v",
            "model_phase_deg",
        ] {
            header.push(format!("force{i}_{s}"));
        }
    }
    write_csv(&dir.join("force_frf_sweep.csv"), &header, rows.into_iter())?;
    files.push("force_frf_sweep.csv".into());

    // Time history of the forces during the sweep (decimated to ~20k rows).
    let n = rec.voltage_v.len();
    let every = (n / 20_000).max(1);
    let mut header = vec!["time_s".to_string(), format!("amplifier_voltage{}_v", spec.drive + 1)];
    header.extend((1..=j).map(|i| format!("exciter_force{i}_n")));
    write_csv(
        &dir.join("sweep_time.csv"),
        &header,
        (0..n).step_by(every).map(|k| {
            let mut r = vec![k as f64 * h, rec.voltage_v[k]];
            r.extend(rec.forces_n.iter().map(|f| f[k]));
            r
        }),
    )?;
    files.push("sweep_time.csv".into());
    // a min/max envelope per pixel column: every peak shown, no false beats from decimation
    super::sweep_plot::sweep_forces(&dir.join("sweep_forces.png"), &rec, &design, &spec)
        .map_err(|e| anyhow!("plot: {e}"))?;
    files.push("sweep_forces.png".into());

    let check = json!({
        "reference": "ZOH-sampled FRF of the coupled model, C (zI - A_d)^-1 B_d",
        "frequencies_hz": [f_lo, f_hi],
        "n_frequencies": freqs.len(),
        "max_amplitude_error_percent": amp_err,
        "max_phase_error_deg": phase_err,
        "max_amplitude_error_vs_continuous_percent": cont_amp_err,
    });
    let result = json!({
        "case": design.name,
        "rig": summary,
        "sweep": spec,
        "fig16_self_consistency": check,
        "case_warnings": lc.warnings,
        "output_dir": dir.display().to_string(),
        "files": files,
    });
    write_json(&dir.join("sweep.json"), &result)?;
    if args.json {
        print_json(&result);
    } else {
        rig_report::print_text(&result["rig"]);
        println!(
            "sweep {}-{} Hz on amplifier {} ({} s + {} s tail, step {} s)",
            spec.start_hz,
            spec.end_hz,
            spec.drive + 1,
            spec.duration_s,
            spec.tail_s,
            h
        );
        println!(
            "Fig. 16 self-consistency (simulator against the sampled model it steps), {} frequencies {}-{} Hz:",
            freqs.len(),
            f_lo,
            f_hi
        );
        println!(
            "  {:>8} {:>14} {:>14} {:>20}",
            "exciter", "max |amp| %", "max |phase| °", "vs continuous %"
        );
        for i in 0..j {
            println!(
                "  {:>8} {:>14.2e} {:>14.2e} {:>20.3}",
                i + 1,
                amp_err[i],
                phase_err[i],
                cont_amp_err[i]
            );
        }
        println!(
            "files in {}: {}",
            dir.display(),
            result["files"].as_array().map(|a| a.len()).unwrap_or(0)
        );
    }
    Ok(())
}

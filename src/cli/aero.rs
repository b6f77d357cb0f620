//! `dwt aero`: generalised aerodynamic forces of a case over its k list, their minimum-state and
//! Roger fits, and the files later stages read (gaf.json, rfa.json). The hidden
//! `dwt aero-coefficients` prints rigid pitch/plunge CL, CM and the box corners of the case's
//! mesh, so tests can hold the DLM against another code on the very same mesh.

use super::output::{out_dir, print_json, write_json};
use super::CaseArgs;
use anyhow::Result;
use clap::Args;
use dwt::aero::coefficients::rigid_coefficients;
use dwt::aero::rfa::fit_gaf_set;
use dwt::aero::AeroMesh;
use serde_json::json;
use std::time::Instant;

#[derive(Args, Clone)]
pub struct AeroCoeffArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Pitch axis x position (m); default: a quarter of the reference chord behind x = 0.
    #[arg(long, allow_negative_numbers = true)]
    pub x_ref: Option<f64>,
    /// Also print every box's corners.
    #[arg(long)]
    pub boxes: bool,
}

pub fn run(args: &CaseArgs) -> Result<()> {
    let lc = args.load()?;
    let a = dwt::pipeline::aero_section(&lc)?.clone();
    let t0 = Instant::now();
    let gaf = dwt::pipeline::gaf_set(&lc)?;
    let gaf_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let rfa = fit_gaf_set(&gaf, &a.rfa).map_err(|e| dwt::case::aero_section::case_error(&lc, e))?;
    let rfa_s = t1.elapsed().as_secs_f64();
    let dir = out_dir(&args.out, &lc.case.case.name, "aero")?;
    let gaf_path = dir.join("gaf.json");
    let rfa_path = dir.join("rfa.json");
    write_json(&gaf_path, &serde_json::to_value(&gaf)?)?;
    write_json(&rfa_path, &serde_json::to_value(&rfa)?)?;
    let mut files = vec!["gaf.json".to_string(), "rfa.json".to_string()];
    if let Some(f) = rfa.fits.first() {
        files.push(write_fit_plot(&dir, &gaf, f)?);
    }
    let b = gaf.b_ref_m;
    let k_hz: Option<Vec<f64>> = a
        .speed_m_s
        .map(|v| gaf.k.iter().map(|k| k * v / (b * 2.0 * std::f64::consts::PI)).collect());
    let fits: Vec<_> = rfa
        .fits
        .iter()
        .map(|f| {
            let r = |rep: &dwt::aero::rfa::FitReport| {
                json!({
                    "max_rel_error": rep.worst_max_rel_error,
                    "rms_rel_error": rep.worst_rms_rel_error,
                    "worst_element": rep.worst_element,
                    "iterations": rep.iterations,
                })
            };
            json!({
                "mach": f.mach,
                "lags": f.minimum_state.lags,
                "minimum_state": r(&f.minimum_state.report),
                "roger": r(&f.roger.report),
            })
        })
        .collect();
    let summary = json!({
        "case": lc.case.case.name,
        "method": gaf.method,
        "n_boxes": gaf.n_boxes,
        "b_ref_m": b,
        "mach": gaf.mach,
        "k": gaf.k,
        "k_hz_at_speed": k_hz,
        "speed_m_s": a.speed_m_s,
        "q_size": [gaf.n_modes, gaf.n_modes],
        "n_lags": a.rfa.n_lags,
        "significance": a.rfa.significance,
        "fits": fits,
        "gaf_time_s": gaf_s,
        "rfa_time_s": rfa_s,
        "output_dir": dir.display().to_string(),
        "files": files,
    });
    if args.json {
        print_json(&summary);
    } else {
        println!(
            "{}: {} with {} boxes, Q {}x{} at M {:?}, {} reduced frequencies (b = {} m) in {:.3} s",
            lc.case.case.name,
            gaf.method,
            gaf.n_boxes,
            gaf.n_modes,
            gaf.n_modes,
            gaf.mach,
            gaf.k.len(),
            b,
            gaf_s
        );
        println!("k: {:?}", gaf.k);
        for f in &rfa.fits {
            println!(
                "M {}: lags {:?}; minimum-state max {:.2} % rms {:.2} % ({} iterations); Roger max {:.2} % rms {:.2} % (significant elements, relative to max_k |Q_ij|)",
                f.mach,
                f.minimum_state.lags.iter().map(|g| (g * 1e4).round() / 1e4).collect::<Vec<_>>(),
                100.0 * f.minimum_state.report.worst_max_rel_error,
                100.0 * f.minimum_state.report.worst_rms_rel_error,
                f.minimum_state.report.iterations,
                100.0 * f.roger.report.worst_max_rel_error,
                100.0 * f.roger.report.worst_rms_rel_error,
            );
        }
        println!("files in {}: {}", dir.display(), files.join(", "));
    }
    Ok(())
}

/// Nyquist-style plot (Re, Im over k) of the GAFs of the first two modes at the first Mach
/// number, DLM points against the minimum-state fit.
fn write_fit_plot(dir: &std::path::Path, gaf: &dwt::aero::GafSet, fit: &dwt::aero::rfa::RfaAtMach) -> Result<String> {
    use super::plot::{lines, Series};
    let n = gaf.n_modes.min(2);
    let kmax = gaf.k.iter().cloned().fold(0.0, f64::max);
    let fine: Vec<f64> = (0..=200).map(|i| kmax * i as f64 / 200.0).collect();
    let mut series = Vec::new();
    let mut colour = 0;
    for i in 0..n {
        for j in 0..n {
            let pts = (0..gaf.k.len())
                .map(|m| {
                    let q = gaf.q[0][m].re[i][j];
                    (q, gaf.q[0][m].im[i][j])
                })
                .collect();
            let curve = fine
                .iter()
                .map(|&k| {
                    let q = fit.minimum_state.eval(k)[(i, j)];
                    (q.re, q.im)
                })
                .collect();
            series.push(Series {
                name: format!("Q{}{} minimum state", i + 1, j + 1),
                points: curve,
                markers: false,
                colour: Some(colour),
            });
            series.push(Series {
                name: format!("Q{}{} {}", i + 1, j + 1, gaf.method),
                points: pts,
                markers: true,
                colour: Some(colour),
            });
            colour += 1;
        }
    }
    let name = "rfa_fit.png";
    lines(
        &dir.join(name),
        &format!(
            "GAFs Q_ij(ik) of modes 1-{n} at M {}, k = 0..{kmax}: {} points, minimum-state fit",
            fit.mach, gaf.method
        ),
        "Re Q_ij [m², per unit q∞ and modal coordinate]",
        "Im Q_ij [m²]",
        &series,
        false,
        false,
    )
    .map_err(|e| anyhow::anyhow!("plot {name}: {e}"))?;
    Ok(name.to_string())
}

pub fn coefficients(args: &AeroCoeffArgs) -> Result<()> {
    let lc = args.case.load()?;
    let a = dwt::pipeline::aero_section(&lc)?;
    let err = |e| dwt::case::aero_section::case_error(&lc, e);
    let mesh = AeroMesh::new(&a.surfaces, a.symmetry).map_err(err)?;
    let b = a.b_ref_m();
    let x_ref = args.x_ref.unwrap_or(0.5 * b);
    let mut rows = Vec::new();
    for &m in &a.mach {
        for &k in &a.reduced_frequencies {
            rows.push(rigid_coefficients(&mesh, m, k, b, x_ref, a.kernel).map_err(err)?);
        }
    }
    let mut v = json!({
        "n_boxes": mesh.n_boxes(),
        "area_m2": mesh.area_m2(),
        "b_ref_m": b,
        "x_ref_m": x_ref,
        "kernel": a.kernel,
        "symmetry": a.symmetry,
        "coefficients": rows,
    });
    if args.boxes {
        v["corners"] = mesh.boxes.iter().map(|b| b.corners.to_vec()).collect::<Vec<_>>().into();
    }
    print_json(&v);
    Ok(())
}

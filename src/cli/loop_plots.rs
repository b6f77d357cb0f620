//! Plots of the time-domain loop: free decays just below and above the detected flutter speed (the paper's
//! Fig. 17), and the envelope of a velocity ramp.

use super::loop_methods::LoopOptions;
use super::output;
use super::plot::{lines, stacked, Series};
use anyhow::{anyhow, Result};
use dwt::closed_loop::detect::RampOnset;
use dwt::closed_loop::time_domain::{TimeLoop, TimeSettings, Velocity};
use std::path::Path;

/// Responses after a pluck at two speeds (default 0.98 and 1.02 × the flutter speed; the paper's Fig. 17 uses
/// 207 and 213 m/s): the displacement of point 1 over 3 s, CSV and PNG.
pub fn free_decays(
    dir: &Path,
    tl: &mut TimeLoop,
    v_f: f64,
    speeds: Option<[f64; 2]>,
    o: &LoopOptions,
) -> Result<Vec<String>> {
    let ts = TimeSettings {
        sensor_noise: o.sensor_noise,
        seed: o.seed,
        ..TimeSettings::default()
    };
    let n = (3.0 / tl.step_s()).round() as usize;
    let mut series = Vec::new();
    let mut cols = Vec::new();
    let speeds = speeds.unwrap_or([0.98 * v_f, 1.02 * v_f]);
    for (i, v) in speeds.into_iter().enumerate() {
        let f = v / v_f;
        let rec = tl.run(Velocity::Constant(v), n, &ts);
        let j = rec.n_points;
        let pts: Vec<(f64, f64)> = (0..n)
            .step_by(5)
            .map(|k| (k as f64 * rec.step_s, rec.displacement_m[k * j] * 1e3))
            .collect();
        cols.push(pts.clone());
        series.push(Series {
            name: format!("{v:.1} m/s ({:+.1} % of {v_f:.1} m/s)", 100.0 * (f - 1.0)),
            points: pts,
            markers: false,
            colour: Some(i),
        });
    }
    output::write_csv(
        &dir.join("loop_decays.csv"),
        &[
            "time_s".into(),
            format!("at_{:.1}_m_s_mm", speeds[0]),
            format!("at_{:.1}_m_s_mm", speeds[1]),
        ],
        (0..cols[0].len()).map(|i| vec![cols[0][i].0, cols[0][i].1, cols[1][i].1]),
    )?;
    let above = series.pop().expect("two runs");
    let below = series.pop().expect("two runs");
    stacked(
        &dir.join("loop_decays.png"),
        &format!(
            "Time-domain DWT loop after a pluck at {:.1} and {:.1} m/s (detected flutter {v_f:.1} m/s)",
            speeds[0], speeds[1]
        ),
        "time [s]",
        (&format!("tz at point 1 [mm], {:.1} m/s", speeds[0]), &[below]),
        (&format!("tz at point 1 [mm], {:.1} m/s", speeds[1]), &[above]),
    )
    .map_err(|e| anyhow!(e))?;
    Ok(vec!["loop_decays.csv".into(), "loop_decays.png".into()])
}

pub fn ramp(dir: &Path, r: &RampOnset) -> Result<Vec<String>> {
    let pts: Vec<(f64, f64)> = r
        .envelope
        .iter()
        .map(|p| (p.0, p.1 / std::f64::consts::LN_10))
        .collect();
    output::write_csv(
        &dir.join("loop_ramp.csv"),
        &["time_s".into(), "log10_rms_m".into()],
        pts.iter().map(|p| vec![p.0, p.1]),
    )?;
    // The envelope on a log axis in metres (the CSV keeps log10).
    let rms: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, 10f64.powf(p.1))).collect();
    lines(
        &dir.join("loop_ramp.png"),
        &format!(
            "Velocity ramp at {} m/s²: growth from {:.1} m/s (t = {:.2} s)",
            r.rate_m_s2, r.velocity_m_s, r.time_s
        ),
        "time [s]",
        "RMS displacement of the points [m]",
        &[Series {
            name: "RMS envelope".into(),
            points: rms,
            markers: false,
            colour: None,
        }],
        false,
        true,
    )
    .map_err(|e| anyhow!(e))?;
    Ok(vec!["loop_ramp.csv".into(), "loop_ramp.png".into()])
}

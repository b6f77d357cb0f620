//! `dwt identify FILE.csv...`: the campaign's identification and prediction on recorded point responses
//! (a rig's own data, or the CSV the DwtLoop FMU writes under fmpy: a "time" column and one column per
//! point), one file per test point with its speed (`--speeds`, or a flow_velocity column).

use super::output;
use super::test_campaign::{ExcitationArg, MethodArg};
use anyhow::{anyhow, Context, Result};
use clap::Args;
use dwt::identify::campaign::{from_records, predictions, CampaignSettings, Method};
use dwt::identify::record::{Excitation, PointRecord};
use serde_json::json;
use std::path::{Path, PathBuf};

/// What output-only random records get (`dwt test` identifies its random forcing input-output, from the
/// forces it applied).
const RANDOM_OUTPUT_ONLY: &str = "random excitation from records without the forces: the modes come from the output correlations (covariance-driven ERA), which is not validated and found spurious and duplicated modes on the paper plate; `dwt test --excitation random` identifies from the applied forces instead (docs/identify.md)";

#[derive(Args)]
pub struct IdentifyArgs {
    /// CSV files, one per test point, in any order.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Flow velocity of each file (m/s), in the files' order [default: each file's flow_velocity column].
    #[arg(long, value_delimiter = ',')]
    pub speeds: Option<Vec<f64>>,
    /// The point columns: every column whose name starts with this.
    #[arg(long, default_value = "point_displacement")]
    pub columns: String,
    #[arg(long, value_enum, default_value_t = ExcitationArg::Pluck)]
    pub excitation: ExcitationArg,
    #[arg(long, value_enum, default_value_t = MethodArg::Margin)]
    pub method: MethodArg,
    /// Segments each record is cut into (the bootstrap's replicates).
    #[arg(long, default_value_t = 4)]
    pub segments: usize,
    /// Sensor noise added to the records, percent of each column's RMS (0: as recorded).
    #[arg(long, default_value_t = 0.0)]
    pub noise_percent: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Air density for the dynamic pressure (kg/m³).
    #[arg(long, default_value_t = 1.225)]
    pub density: f64,
    #[arg(long)]
    pub json: bool,
    /// Where identify.json goes (default dwt-out/identify).
    #[arg(short, long)]
    pub out: Option<PathBuf>,
}

/// A CSV of the form fmpy writes: a header of (optionally quoted) names, then rows of numbers.
pub struct Table {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

pub fn read_table(path: &Path) -> Result<Table> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().ok_or_else(|| {
        anyhow!(
            "{}: the file is empty (expected a header of column names)",
            path.display()
        )
    })?;
    let names: Vec<String> = header
        .split(',')
        .map(|n| n.trim().trim_matches('"').to_string())
        .collect();
    let mut rows = Vec::new();
    for (i, l) in lines.enumerate() {
        let row: Vec<f64> = l
            .split(',')
            .enumerate()
            .map(|(c, v)| {
                let x: f64 = v.trim().parse().map_err(|_| {
                    anyhow!(
                        "{} row {} column {}: {:?} is not a number",
                        path.display(),
                        i + 1,
                        names.get(c).map_or("?", |s| s.as_str()),
                        v.trim()
                    )
                })?;
                if x.is_finite() {
                    Ok(x)
                } else {
                    Err(anyhow!(
                        "{} row {} column {}: {x} (every value must be finite)",
                        path.display(),
                        i + 1,
                        names.get(c).map_or("?", |s| s.as_str())
                    ))
                }
            })
            .collect::<Result<_>>()?;
        if row.len() != names.len() {
            return Err(anyhow!(
                "{} row {}: {} values for {} columns",
                path.display(),
                i + 1,
                row.len(),
                names.len()
            ));
        }
        rows.push(row);
    }
    if rows.len() < 2 {
        return Err(anyhow!(
            "{}: {} data rows, a record needs many",
            path.display(),
            rows.len()
        ));
    }
    Ok(Table { names, rows })
}

/// The record of a table: its point columns, the sample time from the time column (uniform), and the
/// speed from a flow_velocity column when there is one.
pub fn record_of(t: &Table, path: &Path, prefix: &str) -> Result<(PointRecord, Option<f64>)> {
    let col = |n: &str| t.names.iter().position(|c| c == n);
    let ti = col("time").ok_or_else(|| anyhow!("{}: no column \"time\" (columns: {:?})", path.display(), t.names))?;
    let points: Vec<usize> = (0..t.names.len()).filter(|&c| t.names[c].starts_with(prefix)).collect();
    if points.is_empty() {
        return Err(anyhow!(
            "{}: --columns {prefix:?} matches no column (columns: {:?})",
            path.display(),
            t.names
        ));
    }
    let dt = t.rows[1][ti] - t.rows[0][ti];
    let n = t.rows.len();
    let span = t.rows[n - 1][ti] - t.rows[0][ti];
    if dt.is_nan() || dt <= 0.0 || ((span / (n - 1) as f64) / dt - 1.0).abs() > 1e-6 {
        return Err(anyhow!(
            "{}: column time must rise by a fixed step (first step {dt} s, mean {} s)",
            path.display(),
            span / (n - 1) as f64
        ));
    }
    let data = t.rows.iter().flat_map(|r| points.iter().map(move |&c| r[c])).collect();
    let rec = PointRecord::new(dt, points.len(), data).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let speed = col("flow_velocity").map(|c| t.rows[0][c]);
    Ok((rec, speed))
}

pub fn run(a: &IdentifyArgs) -> Result<()> {
    if let Some(s) = &a.speeds {
        if s.len() != a.files.len() {
            return Err(anyhow!("--speeds: {} speeds for {} files", s.len(), a.files.len()));
        }
        if let Some(v) = s.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(anyhow!("--speeds {v}: every speed must be finite and > 0"));
        }
    }
    if a.segments < 2 {
        return Err(anyhow!(
            "--segments {}: at least 2 (the bootstrap needs scatter)",
            a.segments
        ));
    }
    if !(a.noise_percent.is_finite() && (0.0..100.0).contains(&a.noise_percent)) {
        return Err(anyhow!("--noise-percent {}: must be in [0, 100)", a.noise_percent));
    }
    if !(a.density.is_finite() && a.density > 0.0) {
        return Err(anyhow!("--density {}: must be finite and > 0", a.density));
    }
    let s = CampaignSettings {
        excitation: match a.excitation {
            ExcitationArg::Pluck => Excitation::Pluck,
            ExcitationArg::Random => Excitation::Random,
        },
        method: match a.method {
            MethodArg::Damping => Method::Damping,
            MethodArg::Margin => Method::Margin,
            MethodArg::Arma => Method::Arma,
        },
        replicates: a.segments,
        seed: a.seed,
        ..CampaignSettings::default()
    };
    if a.excitation == ExcitationArg::Random {
        // these records carry no forces: only the output-only path is open to them
        eprintln!("dwt: warning: {RANDOM_OUTPUT_ONLY}");
    }
    let mut recs = Vec::new();
    for (i, f) in a.files.iter().enumerate() {
        let (rec, col_speed) = record_of(&read_table(f)?, f, &a.columns)?;
        let v = a.speeds.as_ref().map(|s| s[i]).or(col_speed).ok_or_else(|| {
            anyhow!(
                "{}: no speed (give --speeds, one per file, or record flow_velocity)",
                f.display()
            )
        })?;
        let rec = if a.noise_percent > 0.0 {
            rec.with_noise(a.noise_percent / 100.0, a.seed + i as u64)
        } else {
            rec
        };
        recs.push((v, rec, f.display().to_string()));
    }
    recs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut points = Vec::new();
    let mut dt_id = f64::NAN;
    for (v, rec, name) in &recs {
        let factor = ((1.0 / s.identify.sample_rate_hz) / rec.step_s).round().max(1.0);
        dt_id = factor * rec.step_s;
        let seg = rec.n_samples() / a.segments;
        let parts: Vec<PointRecord> = (0..a.segments).map(|k| rec.slice(k * seg, (k + 1) * seg)).collect();
        let prev = points
            .last()
            .map(|p: &dwt::identify::campaign::TestPoint| p.modes.clone());
        let p = from_records(*v, &parts, &s, prev.as_deref(), &[]).map_err(|e| anyhow!("{name}: {e}"))?;
        points.push(p);
    }
    let c = predictions(&mut points, &s, a.density, dt_id);
    let mut out = super::test_campaign::report("identify", &c, None, f64::NAN, &[]);
    out["files"] = json!(recs.iter().map(|r| r.2.clone()).collect::<Vec<_>>());
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("dwt-out").join("identify"));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    output::write_json(&dir.join("identify.json"), &out)?;
    if a.json {
        output::print_json(&out);
    } else {
        let p = c.prediction();
        println!(
            "{} records; predicted flutter speed ({:?}) {} m/s, 95 % interval {}; files in {}: identify.json",
            recs.len(),
            c.method,
            p.and_then(|p| p.velocity_m_s)
                .map_or("none".into(), |v| format!("{v:.2}")),
            p.map_or("none".into(), |p| format!(
                "[{:.2}, {:.2}] m/s",
                p.interval_m_s.0, p.interval_m_s.1
            )),
            dir.display()
        );
    }
    Ok(())
}

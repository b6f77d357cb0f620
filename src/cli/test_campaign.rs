//! `dwt test CASE`: a flutter-test campaign on the time-domain DWT loop (controlled exciters, the case's
//! delay and sensor noise): test points at rising speed up to `--up-to` × the predicted onset, modes
//! identified at each, the onset predicted with its 95 % interval, the loop's eigenvalue answer beside it
//! (src/identify/campaign.rs, docs/identify.md).

use super::{output, CaseArgs};
use anyhow::{anyhow, Result};
use clap::{Args, ValueEnum};
use dwt::closed_loop::time_domain::TimeLoop;
use dwt::closed_loop::LoopAero;
use dwt::closed_loop::{self, SignalPath};
use dwt::control::ControllerDesign;
use dwt::dwt_flutter::LoopSpec;
use dwt::identify::campaign::{self, Campaign, CampaignSettings, Method, Rig};
use dwt::identify::record::Excitation;
use dwt::pipeline::dwt_loop::LoopSetup;
use dwt::rig::RigDesign;
use serde_json::json;

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum ExcitationArg {
    /// Free decay after a pluck (ERA on the response).
    Pluck,
    /// Band-limited random forces added to the force references (ERA on output correlations).
    Random,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Damping ratio of the critical mode against speed.
    Damping,
    /// Zimmerman-Weissenburger margin of the coupling pair against dynamic pressure.
    Margin,
    /// Discrete-time margin of the pair's AR roots against dynamic pressure.
    Arma,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum ActuationArg {
    Ideal,
    Controlled,
}

#[derive(Args)]
pub struct TestArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Test points stop below this fraction of the predicted onset, inside (0, 1).
    #[arg(long, default_value_t = 0.9)]
    pub up_to: f64,
    #[arg(long, value_enum, default_value_t = ExcitationArg::Pluck)]
    pub excitation: ExcitationArg,
    /// Record length per pluck (default 2 s), or of the whole random record (default 8 s, cut into the
    /// replicates), s.
    #[arg(long)]
    pub record_s: Option<f64>,
    /// Sensor noise, percent of each sensor's noise-free RMS.
    #[arg(long, default_value_t = 5.0)]
    pub noise_percent: f64,
    #[arg(long, value_enum, default_value_t = MethodArg::Margin)]
    pub method: MethodArg,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Most test points.
    #[arg(long, default_value_t = 8)]
    pub points: usize,
    /// Replicates per test point (plucks, or segments of the random record).
    #[arg(long, default_value_t = 4)]
    pub replicates: usize,
    #[arg(long, value_enum, default_value_t = ActuationArg::Controlled)]
    pub actuation: ActuationArg,
    /// Also write each test point's first record as CSV (time and point_displacement[i], as the DwtLoop
    /// FMU's outputs under fmpy), for `dwt identify`.
    #[arg(long)]
    pub write_records: bool,
}

/// Default record of each pluck (s).
const PLUCK_RECORD_S: f64 = 2.0;
/// Default random record of a test point (s): 4 segments of 2 s, 800 samples each at the identification's
/// 400 Hz, for an ARX model with 160 parameters per point.
const RANDOM_RECORD_S: f64 = 8.0;

/// The campaign `dwt test CASE` runs with no flags (the demo's): the clap defaults above.
pub fn default_settings() -> CampaignSettings {
    CampaignSettings {
        method: Method::Margin,
        ..CampaignSettings::default()
    }
}

pub fn settings(a: &TestArgs) -> CampaignSettings {
    CampaignSettings {
        excitation: match a.excitation {
            ExcitationArg::Pluck => Excitation::Pluck,
            ExcitationArg::Random => Excitation::Random,
        },
        record_s: a.record_s.unwrap_or(match a.excitation {
            ExcitationArg::Pluck => PLUCK_RECORD_S,
            ExcitationArg::Random => RANDOM_RECORD_S,
        }),
        sensor_noise: a.noise_percent / 100.0,
        seed: a.seed,
        up_to: a.up_to,
        method: match a.method {
            MethodArg::Damping => Method::Damping,
            MethodArg::Margin => Method::Margin,
            MethodArg::Arma => Method::Arma,
        },
        max_points: a.points,
        replicates: a.replicates,
        ..CampaignSettings::default()
    }
}

/// A campaign and what it is graded against.
pub struct CampaignRun {
    pub campaign: Campaign,
    /// The eigenvalues of the loop the campaign runs (sampled at its step, discrete controller).
    pub eigen_m_s: Option<f64>,
    /// The continuous loop's eigenvalue answer, 0.1-0.5 % from the sampled one.
    pub continuous_m_s: Option<f64>,
    /// The pre-test prediction the campaign plans its speeds from (the truth's reference flutter).
    pub pre_test_m_s: f64,
}

/// The campaign of `st` on the loop of `spec` (its aero model `aero`), with the exciters and controller
/// of `controlled`, or ideal actuation. Shared by `dwt test` and `dwt demo`.
pub fn run_campaign(
    s: &LoopSetup,
    spec: &LoopSpec,
    aero: &LoopAero,
    controlled: Option<(&RigDesign, &ControllerDesign)>,
    st: &CampaignSettings,
) -> Result<CampaignRun> {
    let path = SignalPath::delay(spec.delay_s);
    let (lin, discrete) = match controlled {
        Some((rig, d)) => (
            closed_loop::controlled(&s.truth, &s.candidates, spec, aero, path, rig, &d.controller)
                .map_err(|e| anyhow!("{e}"))?,
            Some(&d.discrete),
        ),
        None => (
            closed_loop::ideal(&s.truth, &s.candidates, spec, aero, path).map_err(|e| anyhow!("{e}"))?,
            None,
        ),
    };
    let v = &s.truth.settings.velocities_m_s;
    let continuous = lin
        .onset(v[0], v[v.len() - 1], 80)
        .map_err(|e| anyhow!("the loop's eigenvalues: {e}"))?;
    let step_s = s.loop_step_s();
    let mut time = TimeLoop::new(&lin, discrete, step_s).map_err(|e| anyhow!("{e}"))?;
    // the answer the campaign is graded against: the eigenvalues of the loop it runs (sampled at step_s,
    // discrete controller), 0.1-0.5 % from the continuous loop's
    let eigen = match closed_loop::sampled::scan(&mut time, &lin, v[0], v[v.len() - 1], 80, 1e-6)
        .map_err(|e| anyhow!("the sampled loop's eigenvalues: {e}"))?
    {
        closed_loop::linear::Scan::Onset(o) => Some(o),
        closed_loop::linear::Scan::Stable => None,
        closed_loop::linear::Scan::UnstableAtStart(a) => {
            let faster = s.stable_loop_step_s(spec, aero, path, controlled.is_some(), v[0]);
            return Err(anyhow!(
                "the loop as sampled every {} ms is unstable already at {:.1} m/s, the start of the velocity range (root at {:.2} Hz growing at {:.3e} 1/s): a campaign needs stable test points. {}",
                step_s * 1e3,
                v[0],
                a.frequency_hz,
                a.growth_rate_1_s,
                super::loop_checks::sampling_remedy(faster, v[0], None)
            ));
        }
    };
    let mut rig = Rig { time, linear: &lin };
    let pre_test = s.truth.start.velocity_m_s;
    let st = CampaignSettings {
        pre_test_frequency_hz: Some(s.truth.start.frequency_hz()),
        ..*st
    };
    let c = campaign::run(&mut rig, pre_test, &st).map_err(|e| anyhow!("{e}"))?;
    Ok(CampaignRun {
        campaign: c,
        eigen_m_s: eigen.map(|o| o.velocity_m_s),
        continuous_m_s: continuous.map(|o| o.velocity_m_s),
        pre_test_m_s: pre_test,
    })
}

pub fn run(a: &TestArgs) -> Result<()> {
    let st = settings(a);
    // bad flags before the (slow) loop setup
    st.validate().map_err(|e| anyhow!("{e}"))?;
    let lc = a.case.load()?;
    let s = super::dwt_loop::setup(&lc)?;
    let sec = &s.section;
    let j = sec.nodes.as_ref().map_or(sec.points, |n| n.len());
    let m = sec.aero_mode_count(j, s.case_aero_modes);
    let placement = dwt::pipeline::dwt_loop::choose_points(&s, sec.nodes.as_deref(), j, m, sec.placement)
        .map_err(|e| anyhow!("{e}"))?;
    let spec = LoopSpec {
        points: placement.node_ids(),
        aero_modes: m,
        delay_s: sec.delay_ms * 1e-3,
        shape_noise: 0.0,
        seed: a.seed,
        aero_mode_list: sec.aero_mode_list.clone(),
    };
    let aero = s.loop_aero_for(&spec).map_err(|e| anyhow!("{e}"))?;
    let design = match a.actuation {
        ActuationArg::Controlled => Some(s.loop_controller(&spec).map_err(|e| anyhow!("{e}"))?),
        ActuationArg::Ideal => None,
    };
    let warnings: Vec<String> = Vec::new();
    for w in &warnings {
        eprintln!("dwt: warning: {w}");
    }
    let r = run_campaign(&s, &spec, &aero, design.as_ref().map(|(rig, d)| (rig, d)), &st)?;
    let c = &r.campaign;
    let dir = output::out_dir(&a.case.out, &s.name, "test")?;
    let png = dir.join("test_campaign.png");
    super::test_campaign_plot::plot(&png, &s.name, c, r.eigen_m_s, &st).map_err(|e| anyhow!("{e}"))?;
    let mut out = report(&s.name, c, r.eigen_m_s, r.pre_test_m_s, &spec.points);
    out["continuous_loop_flutter_speed_m_s"] = json!(r.continuous_m_s);
    out["warnings"] = json!(warnings);
    let mut files = vec!["test_campaign.json".to_string(), "test_campaign.png".to_string()];
    if a.write_records {
        for (i, p) in c.points.iter().enumerate() {
            if let Some(r) = &p.first_record {
                let name = format!("test_point_{}_{:.2}_m_s.csv", i + 1, p.velocity_m_s);
                write_record(&dir.join(&name), r)?;
                files.push(name);
            }
        }
    }
    out["files"] = json!(files);
    output::write_json(&dir.join("test_campaign.json"), &out)?;
    if a.case.json {
        output::print_json(&out);
        return Ok(());
    }
    print_text(&out);
    println!("files in {}: {}", dir.display(), files.join(", "));
    Ok(())
}

/// A record in the CSV form fmpy writes for the DwtLoop FMU's outputs.
fn write_record(path: &std::path::Path, r: &dwt::identify::record::PointRecord) -> Result<()> {
    use std::fmt::Write as _;
    let mut text = String::from("\"time\"");
    for i in 0..r.n_points {
        let _ = write!(text, ",\"point_displacement[{}]\"", i + 1);
    }
    text.push('\n');
    for (k, row) in r.data.chunks(r.n_points).enumerate() {
        let _ = write!(text, "{}", k as f64 * r.step_s);
        for x in row {
            let _ = write!(text, ",{x:e}");
        }
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| anyhow!("writing {}: {e}", path.display()))
}

/// The campaign as JSON: the prediction asked for with its interval and the eigenvalue answer beside
/// it, every method's prediction, and the test points.
pub fn report(
    name: &str,
    c: &Campaign,
    eigen_m_s: Option<f64>,
    pre_test_m_s: f64,
    points: &[u32],
) -> serde_json::Value {
    let p = c.prediction();
    let pv = p.and_then(|p| p.velocity_m_s);
    let pred = |p: &Option<dwt::identify::predict::Prediction>| {
        json!({
            "predicted_flutter_speed_m_s": p.as_ref().and_then(|p| p.velocity_m_s),
            "interval_95_m_s": p.as_ref().map(|p| [p.interval_m_s.0, p.interval_m_s.1]),
            "error_percent": p.as_ref().and_then(|p| p.velocity_m_s).zip(eigen_m_s).map(|(a, b)| 100.0 * (a / b - 1.0)),
        })
    };
    json!({
        "case": name,
        "loop_points": points,
        "method": c.method,
        "excitation": c.settings.excitation,
        "noise_percent": 100.0 * c.settings.sensor_noise,
        "record_s": c.settings.record_s,
        "seed": c.settings.seed,
        "up_to": c.settings.up_to,
        "predicted_flutter_speed_m_s": pv,
        "interval_95_m_s": p.map(|p| [p.interval_m_s.0, p.interval_m_s.1]),
        "eigen_flutter_speed_m_s": eigen_m_s,
        "error_percent": pv.zip(eigen_m_s).map(|(a, b)| 100.0 * (a / b - 1.0)),
        "interval_covers_eigen": p.zip(eigen_m_s).map(|(p, e)| p.interval_m_s.0 <= e && e <= p.interval_m_s.1),
        "next_safe_speed_m_s": p.and_then(|p| dwt::identify::predict::next_safe_speed(p, 1.0 - c.settings.up_to)),
        "pre_test_flutter_speed_m_s": pre_test_m_s,
        "damping_mode": c.damping_mode + 1,
        "critical_mode": c.critical_mode + 1,
        "partner_mode": c.partner_mode.map(|k| k + 1),
        "methods": {
            "damping_speed": pred(&c.damping_speed),
            "damping_dynamic_pressure": pred(&c.damping_pressure),
            "margin": pred(&c.margin),
            "arma": pred(&c.arma),
        },
        "stopped_because": c.stopped_because,
        "test_points": c.points,
    })
}

fn print_text(out: &serde_json::Value) {
    let f = |k: &str| out[k].as_f64().map_or("none".to_string(), |v| format!("{v:.2}"));
    println!(
        "{}: {} test points, {} excitation, {} % noise, method {}",
        out["case"].as_str().unwrap_or(""),
        out["test_points"].as_array().map_or(0, |a| a.len()),
        out["excitation"].as_str().unwrap_or(""),
        out["noise_percent"],
        out["method"].as_str().unwrap_or("")
    );
    for p in out["test_points"].as_array().into_iter().flatten() {
        let modes: Vec<String> = p["modes"]
            .as_array()
            .into_iter()
            .flatten()
            .zip(p["eigen"].as_array().into_iter().flatten())
            .map(|(m, e)| {
                // a mode not identified at this point (or with no root near it) is said, not printed NaN
                let text =
                    |v: &serde_json::Value, none: &str| match (v["frequency_hz"].as_f64(), v["damping_ratio"].as_f64())
                    {
                        (Some(f), Some(z)) => format!("{f:.3} Hz ζ {z:.4}"),
                        _ => none.to_string(),
                    };
                format!("{} (eig {})", text(m, "lost"), text(e, "none near"))
            })
            .collect();
        println!(
            "  {:.2} m/s: {}",
            p["velocity_m_s"].as_f64().unwrap_or(f64::NAN),
            modes.join("; ")
        );
    }
    let iv = out["interval_95_m_s"].as_array().map_or("none".to_string(), |a| {
        format!(
            "[{:.2}, {:.2}]",
            a[0].as_f64().unwrap_or(f64::NAN),
            a[1].as_f64().unwrap_or(f64::INFINITY)
        )
    });
    println!(
        "predicted flutter speed {} m/s, 95 % interval {iv} m/s; the loop's eigenvalues (as sampled): {} m/s (error {} %)",
        f("predicted_flutter_speed_m_s"),
        f("eigen_flutter_speed_m_s"),
        f("error_percent")
    );
    println!(
        "next safe speed {} m/s; {}",
        f("next_safe_speed_m_s"),
        out["stopped_because"].as_str().unwrap_or("")
    );
}

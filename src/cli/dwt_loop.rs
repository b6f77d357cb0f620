//! `dwt loop CASE`: the DWT's flutter speed for a set of points, against the reference on the same truth
//! (paper Sects. 3-4; frequency domain, ideal actuation: Q_dwt = P Q_mm T e^{−iωτ}).

use super::loop_methods::{compute, LoopOptions, Method};
use super::{output, CaseArgs};
use anyhow::{anyhow, Result};
use clap::{Args, ValueEnum};
use dwt::dwt_flutter::LoopSpec;
use dwt::placement::{Placement, BRANCH_FREQUENCY_TOLERANCE};
use serde_json::json;

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum PlacementKind {
    /// Kammer's effective independence over the aero model's modes (the paper's Sect. 3).
    Efi,
    /// Exchanges from the EfI set minimising the DWT flutter-speed error under 10 % shape noise.
    Spillover,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum LoopMethod {
    /// p-k on Q_dwt(ik) = P Q_mm(ik) T e^{−iωτ} (exact aero; with real exciters the force loop's T(iω) too).
    Frequency,
    /// Eigenvalues of the linear loop (structure or rig + H∞ controller, minimum-state aero, Padé delay) over velocity.
    Eigen,
    /// The 10 kHz time-domain loop: growth rate after a pluck, bisection on velocity (sensor noise possible).
    Time,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum NoiseModel {
    /// Mode-shape error: Φ̂_j = Φ_j ∘ (1 + ε N), seeded (Fig. 9).
    Shape,
    /// Sensor noise: white, ε × the RMS of each sensor's noise-free signal over the run (time method).
    Sensor,
    /// Both, with the same ε and seed.
    Both,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum Actuation {
    /// The exciters apply the force references exactly.
    Ideal,
    /// Table-1 exciters at the points under an H∞ force controller designed for them (case [control]).
    Controlled,
}

#[derive(Args)]
pub struct LoopArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Skip the time method's free-decay and ramp plots (and the runs that make them).
    #[arg(long)]
    pub no_plots: bool,
    /// Number of points j (sensors = exciters) [default: loop.points, 4].
    #[arg(long)]
    pub points: Option<usize>,
    /// Points by hand: comma-separated node ids (overrides --points and --placement) [default: loop.nodes].
    #[arg(long, value_delimiter = ',')]
    pub nodes: Option<Vec<u32>>,
    /// [default: loop.placement, efi]
    #[arg(long, value_enum)]
    pub placement: Option<PlacementKind>,
    /// Modes m of the loop's aerodynamic model [default: loop.modes, else min(j, aero.n_modes)].
    #[arg(long)]
    pub modes: Option<usize>,
    /// Which truth modes (1-based, comma-separated) the aero model carries, instead of the first m
    /// [default: loop.aero_mode_list].
    #[arg(long, value_delimiter = ',')]
    pub aero_modes: Option<Vec<usize>>,
    /// Relative noise level ε in percent [default: loop.noise_percent, 0].
    #[arg(long, allow_negative_numbers = true)]
    pub noise_percent: Option<f64>,
    #[arg(long, value_enum, default_value_t = NoiseModel::Shape)]
    pub noise_model: NoiseModel,
    /// Pure delay between measurement and applied force, ms [default: loop.delay_ms, 0].
    #[arg(long, allow_negative_numbers = true)]
    pub delay_ms: Option<f64>,
    #[arg(long, value_enum, default_value_t = Actuation::Ideal)]
    pub actuation: Actuation,
    #[arg(long, value_enum, default_value_t = LoopMethod::Frequency)]
    pub method: LoopMethod,
    /// Seed of the noise draw [default: loop.seed, 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Second-order Butterworth low-pass on the force references, Hz (none by default).
    #[arg(long, allow_negative_numbers = true)]
    pub band_limit_hz: Option<f64>,
    /// Compensate the delay by extrapolating the measured motion τ ahead (U + τU̇ + τ²Ü/2).
    #[arg(long)]
    pub compensate: bool,
    /// Time method: the two speeds of the free-decay plot, m/s [default: loop.decay_speeds_m_s, else ±2 % of
    /// the detected speed].
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', num_args = 2)]
    pub decays: Option<Vec<f64>>,
    /// Time method: also ramp the velocity at this rate (m/s²) from 97 % of the detected speed.
    #[arg(long, allow_negative_numbers = true)]
    pub ramp_rate: Option<f64>,
}

pub use dwt::pipeline::dwt_loop::{loop_setup as setup_lib, LoopSetup};

/// The loop setup of a case (truth, candidates, the case's loop inputs).
pub fn setup(lc: &dwt::case::LoadedCase) -> Result<LoopSetup> {
    let pb = output::spinner("the DWT truth (modes, GAFs over the loop's k range, reference flutter)");
    let s = setup_lib(lc).map_err(|e| anyhow!("{e}"));
    pb.finish_and_clear();
    s
}

impl From<PlacementKind> for dwt::case::loop_section::PlacementChoice {
    fn from(k: PlacementKind) -> Self {
        match k {
            PlacementKind::Efi => dwt::case::loop_section::PlacementChoice::Efi,
            PlacementKind::Spillover => dwt::case::loop_section::PlacementChoice::Spillover,
        }
    }
}

/// The remark on j points beyond the structure's n modes: Φ_j (j × n) has rank at most n, so the loop
/// estimates no more than n modal coordinates and the extra points (each a sensor and an exciter) only
/// average measurement noise.
pub fn points_remark(j: usize, n_modes: usize) -> Option<String> {
    (j > n_modes).then(|| {
        format!(
            "points = {j}: more points than the {n_modes} modes of the structure model; the loop estimates at most {n_modes} modal coordinates, so {} of the {j} sensors and exciters add no modal information",
            j - n_modes
        )
    })
}

/// The loop's flutter frequency against the reference's. Beyond the tolerance the spillover-aware placement
/// admits, the rig shows a moved or another mechanism, and its speed error is not a shift of the same flutter.
pub fn branch_remark(reference_hz: f64, loop_hz: Option<f64>, spillover: bool) -> Option<String> {
    let f = loop_hz.filter(|f| *f > 0.0)?;
    let shift = f / reference_hz - 1.0;
    (shift.abs() > BRANCH_FREQUENCY_TOLERANCE).then(|| {
        format!(
            "branch: the loop flutters at {f:.3} Hz, {:+.2} % from the reference's {reference_hz:.3} Hz (more than the {} % the spillover-aware placement admits): the rig would show a moved or another mechanism than the structure's{}",
            100.0 * shift,
            100.0 * BRANCH_FREQUENCY_TOLERANCE,
            if spillover { "" } else { "; `--placement spillover` searches for points that keep the branch" }
        )
    })
}

/// The points of a loop command: by hand, EfI, or the spillover-aware search seeded from EfI.
pub fn choose_points(
    s: &LoopSetup,
    nodes: Option<&[u32]>,
    j: usize,
    m: usize,
    kind: PlacementKind,
) -> Result<Placement> {
    // the spillover-aware search runs a loop per exchange and seed: tens of seconds
    let pb = (nodes.is_none() && kind == PlacementKind::Spillover)
        .then(|| output::spinner(&format!("spillover-aware placement of {j} points")));
    let p = dwt::pipeline::dwt_loop::choose_points(s, nodes, j, m, kind.into()).map_err(|e| anyhow!("{e}"));
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    p
}

pub fn run(args: &LoopArgs) -> Result<()> {
    if let Some(e) = args
        .noise_percent
        .filter(|e| !(e.is_finite() && (0.0..100.0).contains(e)))
    {
        return Err(anyhow!("--noise-percent {e}: must be in [0, 100)"));
    }
    if let Some(d) = args.delay_ms.filter(|d| !(d.is_finite() && *d >= 0.0)) {
        return Err(anyhow!("--delay-ms {d}: must be finite and >= 0"));
    }
    if let Some(f) = args.band_limit_hz.filter(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(anyhow!("--band-limit-hz {f}: must be finite and > 0"));
    }
    if let Some(r) = args.ramp_rate.filter(|r| !(r.is_finite() && *r > 0.0)) {
        return Err(anyhow!("--ramp-rate {r}: must be finite and > 0"));
    }
    if args.points == Some(0) {
        return Err(anyhow!("--points 0: at least one point"));
    }
    let sensor = matches!(args.noise_model, NoiseModel::Sensor | NoiseModel::Both);
    if sensor && args.method != LoopMethod::Time && args.noise_percent.unwrap_or(0.0) > 0.0 {
        return Err(anyhow!(
            "--noise-model sensor/both: sensor noise lives in the time-domain loop; use --method time"
        ));
    }
    if let Some(d) = args
        .decays
        .as_ref()
        .filter(|d| d.iter().any(|v| !(v.is_finite() && *v > 0.0)))
    {
        return Err(anyhow!("--decays {d:?}: two speeds, finite and > 0"));
    }
    if args.ramp_rate.is_some() && args.method != LoopMethod::Time {
        return Err(anyhow!(
            "--ramp-rate: a velocity ramp is a time-domain run; use --method time"
        ));
    }
    let lc = args.case.load()?;
    let s = setup(&lc)?;
    // flags win over the case's [loop] section
    let sec = &s.section;
    // a --points or --placement flag wins over the case's nodes too: they ask for placed points
    let placed_by_flag = args.points.is_some() || args.placement.is_some();
    let (nodes, j) = sec.nodes_and_points(args.nodes.clone(), args.points, placed_by_flag);
    let mode_list = args.aero_modes.clone().or_else(|| sec.aero_mode_list.clone());
    let m = mode_list
        .as_ref()
        .map(|l| l.len())
        .or(args.modes)
        .or(sec.modes)
        .unwrap_or(j.min(s.case_aero_modes));
    let kind = args.placement.unwrap_or(match sec.placement {
        dwt::case::loop_section::PlacementChoice::Efi => PlacementKind::Efi,
        dwt::case::loop_section::PlacementChoice::Spillover => PlacementKind::Spillover,
    });
    let noise_percent = args.noise_percent.unwrap_or(sec.noise_percent);
    let delay_ms = args.delay_ms.unwrap_or(sec.delay_ms);
    let seed = args.seed.unwrap_or(sec.seed);
    let placement = choose_points(&s, nodes.as_deref(), j, m, kind)?;
    let shape = matches!(args.noise_model, NoiseModel::Shape | NoiseModel::Both);
    let spec = LoopSpec {
        points: placement.node_ids(),
        aero_modes: m,
        delay_s: delay_ms * 1e-3,
        shape_noise: if shape { noise_percent / 100.0 } else { 0.0 },
        seed,
        aero_mode_list: mode_list.clone(),
    };
    let method = match args.method {
        LoopMethod::Frequency => Method::Frequency,
        LoopMethod::Eigen => Method::Eigen,
        LoopMethod::Time => Method::Time,
    };
    let mut path = dwt::closed_loop::SignalPath::delay(spec.delay_s);
    path.band_limit_hz = args.band_limit_hz;
    if args.compensate {
        path.compensation_s = spec.delay_s;
    }
    let opts = LoopOptions {
        method,
        controlled: args.actuation == Actuation::Controlled,
        path,
        sensor_noise: if sensor { noise_percent / 100.0 } else { 0.0 },
        seed,
        ramp_rate_m_s2: args.ramp_rate,
    };
    let mut ans = compute(&s, &spec, &opts)?;
    ans.warnings.extend(points_remark(spec.points.len(), s.truth.n_modes()));
    // the time method measures a growth rate, not a frequency: its branch is the eigenvalues'
    let loop_hz = ans.frequency_hz.or(ans.details["eigen_frequency_hz"].as_f64());
    if ans.first == "flutter" {
        let spillover = nodes.is_none() && kind == PlacementKind::Spillover;
        ans.warnings
            .extend(branch_remark(s.truth.start.frequency_hz(), loop_hz, spillover));
    }
    let v_ref = s.truth.start.velocity_m_s;
    let speed = ans.speed_m_s;
    let method_name = ["frequency", "eigen", "time"][args.method as usize];
    let noise_name = ["shape", "sensor", "both"][args.noise_model as usize];
    let mut out = json!({
        "case": s.name,
        "method": method_name,
        "actuation": match args.actuation { Actuation::Ideal => "ideal", Actuation::Controlled => "controlled" },
        "placement": match (nodes.is_some(), kind) { (true, _) => "by_hand", (_, PlacementKind::Efi) => "efi", _ => "spillover" },
        "points": spec.points,
        "modes": m,
        "aero_modes": spec.aero_mode_indices().iter().map(|i| i + 1).collect::<Vec<_>>(),
        "truth_modes": s.truth.n_modes(),
        "delay_ms": delay_ms,
        "band_limit_hz": args.band_limit_hz,
        "compensated": args.compensate,
        "noise_percent": noise_percent,
        "noise_model": noise_name,
        "seed": seed,
        "flutter_speed_m_s": speed,
        "flutter_frequency_hz": ans.frequency_hz,
        "reference_speed_m_s": v_ref,
        "reference_frequency_hz": s.truth.start.frequency_hz(),
        "error_percent": speed.map(|v| 100.0 * (v / v_ref - 1.0)),
        "frequency_domain_speed_m_s": ans.frequency_domain_m_s,
        "first_instability": ans.first,
        "no_instability": ans.none_reason,
        "efi": placement.points.iter().map(|p| p.efi).collect::<Vec<_>>(),
        "placement_search": placement.search,
        "cross_check": ans.cross_check,
        "warnings": ans.warnings,
    });
    if let (Some(o), Some(d)) = (out.as_object_mut(), ans.details.as_object()) {
        for (k, v) in d {
            o.insert(k.clone(), v.clone());
        }
    }
    let dir = output::out_dir(&args.case.out, &s.name, "loop")?;
    let mut files = vec!["loop.json".to_string()];
    if let (Some(mut tl), Some(v), false) = (ans.time_loop, speed, args.no_plots) {
        let decays = args.decays.clone().or_else(|| sec.decay_speeds_m_s.map(|d| d.to_vec()));
        let decays = decays.map(|d| [d[0], d[1]]);
        files.extend(super::loop_plots::free_decays(&dir, &mut tl, v, decays, &opts)?);
        if let Some(r) = &ans.ramp {
            files.extend(super::loop_plots::ramp(&dir, r)?);
        }
    }
    out["files"] = json!(files);
    out["output_dir"] = json!(dir.display().to_string());
    output::write_json(&dir.join("loop.json"), &out)?;
    for w in &ans.warnings {
        eprintln!("dwt: warning: {w}");
    }
    if args.case.json {
        output::print_json(&out);
        return Ok(());
    }
    println!(
        "{}: {} points {:?} ({}), aero model in {m} of {} truth modes, cond(Φ̂_j) {:.2}",
        s.name,
        spec.points.len(),
        spec.points,
        out["placement"].as_str().unwrap_or(""),
        s.truth.n_modes(),
        out["cond_phi_hat"].as_f64().unwrap_or(f64::NAN)
    );
    if let Some(sum) = &placement.search {
        println!("spillover-aware placement: {}", super::placement::search_text(sum));
    }
    println!(
        "reference (p-k on the {}-mode truth): {:.3} m/s, {:.3} Hz",
        s.truth.n_modes(),
        v_ref,
        s.truth.start.frequency_hz()
    );
    let freq = ans.frequency_hz.map_or(String::new(), |f| format!(", {f:.3} Hz"));
    match speed {
        Some(v) => println!(
            "DWT ({method_name}, {}), delay {delay_ms} ms, {noise_percent} % {} noise (seed {seed}): {v:.3} m/s{freq}, error {:+.3} %",
            out["actuation"].as_str().unwrap_or(""),
            out["noise_model"].as_str().unwrap_or(""),
            100.0 * (v / v_ref - 1.0)
        ),
        None => {
            let v = &s.truth.settings.velocities_m_s;
            let reason = ans.none_reason.as_ref().map_or(String::new(), |r| format!(": {r}"));
            if args.method == LoopMethod::Time {
                println!("DWT (time): no instability found at the speeds tried{reason}");
            } else {
                println!(
                    "DWT ({method_name}): no instability found in the velocity range [{}, {}] m/s{reason}",
                    v[0],
                    v[v.len() - 1]
                );
            }
        }
    }
    if args.method != LoopMethod::Frequency {
        if let Some(f) = ans.frequency_domain_m_s {
            println!("the same loop in the frequency domain (exact aero): {f:.3} m/s");
        }
    }
    if let Some(ramp) = out.get("ramp") {
        match ramp.get("onset_m_s").and_then(|v| v.as_f64()) {
            Some(r) => println!(
                "velocity ramp at {} m/s²: growth starts at {r:.2} m/s (bias {:+.2} m/s against the bisection)",
                args.ramp_rate.unwrap_or(0.0),
                r - speed.unwrap_or(f64::NAN)
            ),
            None => println!(
                "velocity ramp at {} m/s²: no onset resolved inside the ramp (the envelope's minimum is at one of its ends: ramp slower)",
                args.ramp_rate.unwrap_or(0.0)
            ),
        }
    }
    match out["divergence_speed_m_s"].as_f64() {
        Some(d) => println!("loop static divergence: {d:.1} m/s"),
        None => println!("loop static divergence: none"),
    }
    println!(
        "first instability: {}; files in {}: {}",
        ans.first,
        dir.display(),
        files.join(", ")
    );
    Ok(())
}

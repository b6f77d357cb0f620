//! `dwt loop CASE`: the DWT's flutter speed for a set of points, against the reference on the same truth
//! (paper Sects. 3-4; frequency domain, ideal actuation: Q_dwt = P Q_mm T e^{−iωτ}).

use super::{output, CaseArgs};
use anyhow::{anyhow, Result};
use clap::{Args, ValueEnum};
use dwt::dwt_flutter::{loops, LoopSpec};
use dwt::placement::Placement;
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
    /// p-k on Q_dwt(ik) = P Q_mm(ik) T e^{−iωτ} (continuation from the reference, and a full p-k sweep).
    Frequency,
    /// Eigenvalues of the linear loop (structure or rig + H∞ controller, minimum-state aero, Padé delay) over velocity.
    Eigen,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum NoiseModel {
    /// Mode-shape error: Φ̂_j = Φ_j ∘ (1 + ε N), seeded (Fig. 9).
    Shape,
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
    /// Relative noise level ε in percent [default: loop.noise_percent, 0].
    #[arg(long)]
    pub noise_percent: Option<f64>,
    #[arg(long, value_enum, default_value_t = NoiseModel::Shape)]
    pub noise_model: NoiseModel,
    /// Pure delay between measurement and applied force, ms [default: loop.delay_ms, 0].
    #[arg(long)]
    pub delay_ms: Option<f64>,
    #[arg(long, value_enum, default_value_t = Actuation::Ideal)]
    pub actuation: Actuation,
    #[arg(long, value_enum, default_value_t = LoopMethod::Frequency)]
    pub method: LoopMethod,
    /// Seed of the noise draw [default: loop.seed, 1].
    #[arg(long)]
    pub seed: Option<u64>,
}

pub use dwt::pipeline::dwt_loop::{loop_setup as setup_lib, LoopSetup};

/// The loop setup of a case (truth, candidates, the case's loop inputs).
pub fn setup(lc: &dwt::case::LoadedCase) -> Result<LoopSetup> {
    setup_lib(lc).map_err(|e| anyhow!("{e}"))
}

impl From<PlacementKind> for dwt::case::loop_section::PlacementChoice {
    fn from(k: PlacementKind) -> Self {
        match k {
            PlacementKind::Efi => dwt::case::loop_section::PlacementChoice::Efi,
            PlacementKind::Spillover => dwt::case::loop_section::PlacementChoice::Spillover,
        }
    }
}

/// The points of a loop command: by hand, EfI, or the spillover-aware search seeded from EfI.
pub fn choose_points(s: &LoopSetup, nodes: Option<&[u32]>, j: usize, m: usize, kind: PlacementKind) -> Result<Placement> {
    dwt::pipeline::dwt_loop::choose_points(s, nodes, j, m, kind.into()).map_err(|e| anyhow!("{e}"))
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
    if args.points == Some(0) {
        return Err(anyhow!("--points 0: at least one point"));
    }
    let lc = args.case.load()?;
    let s = setup(&lc)?;
    // flags win over the case's [loop] section
    let sec = &s.section;
    let nodes = args.nodes.clone().or_else(|| sec.nodes.clone());
    let j = nodes.as_ref().map_or(args.points.unwrap_or(sec.points), |n| n.len());
    let m = args.modes.or(sec.modes).unwrap_or(j.min(s.case_aero_modes));
    let kind = args.placement.unwrap_or(match sec.placement {
        dwt::case::loop_section::PlacementChoice::Efi => PlacementKind::Efi,
        dwt::case::loop_section::PlacementChoice::Spillover => PlacementKind::Spillover,
    });
    let noise_percent = args.noise_percent.unwrap_or(sec.noise_percent);
    let delay_ms = args.delay_ms.unwrap_or(sec.delay_ms);
    let seed = args.seed.unwrap_or(sec.seed);
    let placement = choose_points(&s, nodes.as_deref(), j, m, kind)?;
    let spec = LoopSpec {
        points: placement.node_ids(),
        aero_modes: m,
        delay_s: delay_ms * 1e-3,
        shape_noise: noise_percent / 100.0,
        seed,
    };
    let r = loops::solve(&s.truth, &s.candidates, &spec).map_err(|e| anyhow!("{e}"))?;
    // the full p-k sweep on Q_dwt e^{−iωτ} checks the continuation and sees every branch
    let pk = {
        let eq = loops::equivalence(&s.truth, &s.candidates, &spec).map_err(|e| anyhow!("{e}"))?;
        let gaf = eq.dwt_gaf_set(&s.truth.gaf).map_err(|e| anyhow!("{e}"))?;
        Some(s.truth.pk(&gaf, spec.delay_s).map_err(|e| anyhow!("{e}"))?)
    };
    let v_ref = s.truth.start.velocity_m_s;
    // the frequency-domain answer: the p-k sweep's onset when there is one (it sees every branch), else the continuation
    let (f_speed, f_freq) = match pk.as_ref().and_then(|p| p.flutter.as_ref()) {
        Some(f) => (Some(f.velocity_m_s), Some(f.frequency_hz)),
        None => (r.flutter_speed_m_s, r.flutter_frequency_hz),
    };
    if args.actuation == Actuation::Controlled && args.method == LoopMethod::Frequency {
        return Err(anyhow!(
            "--actuation controlled: the frequency-domain loop is ideal by construction; use --method eigen"
        ));
    }
    let eigen = match args.method {
        LoopMethod::Frequency => None,
        LoopMethod::Eigen => Some(super::loop_methods::eigen(
            &s,
            &spec,
            args.actuation == Actuation::Controlled,
            dwt::closed_loop::SignalPath::delay(spec.delay_s),
        )?),
    };
    let (speed, freq, first) = match &eigen {
        Some(e) => (
            e.onset.map(|o| o.velocity_m_s),
            e.onset.map(|o| o.frequency_hz),
            e.onset.map_or("none", |o| o.kind),
        ),
        None => {
            let first = match (f_speed, r.divergence_speed_m_s) {
                (Some(v), Some(d)) if d < v => "divergence",
                (None, Some(_)) => "divergence",
                (Some(_), _) => "flutter",
                (None, None) => "none",
            };
            (f_speed, f_freq, first)
        }
    };
    let out = json!({
        "case": s.name,
        "method": match args.method { LoopMethod::Frequency => "frequency", LoopMethod::Eigen => "eigen" },
        "actuation": match args.actuation { Actuation::Ideal => "ideal", Actuation::Controlled => "controlled" },
        "frequency_domain_speed_m_s": f_speed,
        "loop_states": eigen.as_ref().map(|e| e.n_states),
        "aero_fit_worst_error": eigen.as_ref().map(|e| e.aero.worst_error()),
        "aero_fit_k_max": eigen.as_ref().map(|e| e.aero.k_max),
        "controller_order": eigen.as_ref().and_then(|e| e.controller.as_ref().map(|c| c.order)),
        "controller_gamma": eigen.as_ref().and_then(|e| e.controller.as_ref().map(|c| c.gamma)),
        "placement": match (nodes.is_some(), kind) { (true, _) => "by_hand", (_, PlacementKind::Efi) => "efi", _ => "spillover" },
        "points": spec.points,
        "modes": m,
        "truth_modes": s.truth.n_modes(),
        "cond_phi_hat": r.cond_phi_hat,
        "delay_ms": delay_ms,
        "noise_percent": noise_percent,
        "noise_model": "shape",
        "seed": seed,
        "flutter_speed_m_s": speed,
        "flutter_frequency_hz": freq,
        "reference_speed_m_s": v_ref,
        "reference_frequency_hz": s.truth.start.frequency_hz(),
        "error_percent": speed.map(|v| 100.0 * (v / v_ref - 1.0)),
        "continuation_speed_m_s": r.flutter_speed_m_s,
        "pk_speed_m_s": pk.as_ref().and_then(|p| p.flutter.as_ref().map(|f| f.velocity_m_s)),
        "pk_flutter_mode": pk.as_ref().and_then(|p| p.flutter.as_ref().map(|f| f.mode)),
        "divergence_speed_m_s": r.divergence_speed_m_s,
        "first_instability": first,
        "efi": placement.points.iter().map(|p| p.efi).collect::<Vec<_>>(),
    });
    let dir = output::out_dir(&args.case.out, &s.name)?;
    output::write_json(&dir.join("loop.json"), &out)?;
    if args.case.json {
        output::print_json(&out);
    } else {
        println!(
            "{}: {} points {:?} ({}), aero model in {m} of {} truth modes, cond(Φ̂_j) {:.2}",
            s.name,
            spec.points.len(),
            spec.points,
            out["placement"].as_str().unwrap_or(""),
            s.truth.n_modes(),
            r.cond_phi_hat
        );
        println!(
            "reference (p-k on the {}-mode truth): {:.3} m/s, {:.3} Hz",
            s.truth.n_modes(),
            v_ref,
            s.truth.start.frequency_hz()
        );
        match speed {
            Some(v) => println!(
                "DWT ({}, {}), delay {} ms, {} % shape noise (seed {}): {:.3} m/s, {:.3} Hz, error {:+.3} %",
                out["method"].as_str().unwrap_or(""),
                out["actuation"].as_str().unwrap_or(""),
                delay_ms,
                noise_percent,
                seed,
                v,
                freq.unwrap_or(f64::NAN),
                100.0 * (v / v_ref - 1.0)
            ),
            None => println!("DWT: no flutter found near the reference"),
        }
        if let Some(d) = r.divergence_speed_m_s {
            println!("loop static divergence: {d:.1} m/s");
        }
        println!("first instability: {first}; files in {}: loop.json", dir.display());
    }
    Ok(())
}

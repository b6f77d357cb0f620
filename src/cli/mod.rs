//! The `dwt` command line: argument parsing and glue; the library does the work.

pub mod aero;
pub mod controller;
pub mod demo;
mod demo_campaign;
mod demo_checks;
mod demo_plots;
pub mod dwt_loop;
pub mod flutter;
pub mod identify_csv;
pub mod loop_checks;
pub mod loop_methods;
pub mod loop_plots;
pub mod loop_study;
pub mod modes;
pub mod noise_study;
pub mod output;
pub mod placement;
pub mod plot;
mod report;
pub mod rig_report;
pub mod study;
pub mod sweep;
pub mod sweep_plot;
pub mod test_campaign;
mod test_campaign_plot;

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "dwt",
    version,
    about = "Design and run dry-wind-tunnel (DWT) ground flutter tests"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// No progress on stderr (warnings and errors still print); `demo` also prints no summary on stdout.
    #[arg(long, global = true)]
    pub quiet: bool,
}

#[derive(Subcommand)]
pub enum Command {
    /// The main job on a case (default: the built-in paper-plate), end to end: modes, aerodynamics,
    /// reference flutter, point placement, force controller, DWT flutter for 2-5 points with and
    /// without noise, delay study, the FMUs, and a report (report.md, report.html).
    Demo(demo::DemoArgs),
    /// Sweep one amplifier of the case's rig 5-100 Hz and compare the simulated exciter forces with
    /// the sampled model (a self-consistency check of the simulator, the paper's Fig. 16 plot).
    Sweep(CaseArgs),
    /// The coupled plate-exciter rig: size, poles, DC force gains, force FRFs.
    Rig(CaseArgs),
    /// Build the FMUs of a case into a directory.
    Fmu(FmuArgs),
    /// List the built-in cases.
    Cases {
        #[arg(long)]
        json: bool,
    },
    /// Read and check a case file, printing the effective case (after --set).
    Check(CaseArgs),
    /// Modal analysis of the case's structure: frequencies, masses, shapes, plots, and with
    /// --export-matrices the constrained K and M (Matrix Market).
    Modes(modes::ModesArgs),
    /// H∞ mixed-sensitivity force controller of the exciters (eq 18): γ, achieved norm, Bode plots.
    Controller(controller::ControllerArgs),
    /// Closed-loop force-control studies: tracking (Fig. 11), parameter sensitivity (Fig. 12).
    Study(study::StudyArgs),
    /// Unsteady aerodynamics of a case: GAFs over its k list, minimum-state and Roger fits.
    Aero(CaseArgs),
    /// Reference flutter solution of a case: p-k, k and state-space sweeps, V-g / V-f diagrams.
    Flutter(flutter::FlutterArgs),
    /// The DWT's flutter speed for j points against the reference (frequency domain, ideal actuation).
    Loop(dwt_loop::LoopArgs),
    /// A flutter-test campaign on the time-domain loop: identify damping at subcritical speeds, predict
    /// the onset with its interval before reaching it.
    Test(test_campaign::TestArgs),
    /// Modal identification and flutter-onset prediction from recorded point responses (CSV, one per speed).
    Identify(identify_csv::IdentifyArgs),
    /// Where the j sensors/exciters go: effective independence (paper Sect. 3) or nodes by hand.
    Place(placement::PlaceArgs),
    /// Rigid pitch/plunge CL, CM of a case's aero mesh (for cross-checks against other codes).
    #[command(hide = true)]
    AeroCoefficients(aero::AeroCoeffArgs),
}

#[derive(Args, Clone)]
pub struct CaseArgs {
    /// Case file, or the name of a built-in case.
    #[arg(default_value = dwt::case::builtin::DEFAULT_CASE)]
    pub case: String,
    /// Override a case value: section.key=value, e.g. --set exciters.2.resistance_ohm=0.6
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Print one JSON object on stdout (progress and logs stay on stderr).
    #[arg(long)]
    pub json: bool,
    /// Output directory for CSV, JSON and PNG files (default dwt-out/<case>/<command>).
    #[arg(short, long)]
    pub out: Option<PathBuf>,
}

impl CaseArgs {
    /// Load and check the case; its warnings (values outside the ranges real hardware has) go
    /// to stderr, one line each.
    pub fn load(&self) -> Result<dwt::case::LoadedCase> {
        self.load_with(&self.sets)
    }

    /// `load` with these `--set` arguments instead of the command line's.
    pub fn load_with(&self, sets: &[String]) -> Result<dwt::case::LoadedCase> {
        let lc = dwt::case::load(&self.case, sets)?;
        for w in &lc.warnings {
            eprintln!("dwt: warning: {w}");
        }
        Ok(lc)
    }
}

#[derive(Args)]
pub struct FmuArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Write only DwtRig.fmu of the case's [rig] and [[exciters]] (not the loop's family).
    #[arg(long)]
    pub rig_only: bool,
}

pub fn rig(args: &CaseArgs) -> Result<()> {
    let lc = args.load()?;
    let design = dwt::pipeline::rig_design(&lc)?;
    let ss = dwt::rig::RigStateSpace::from_design(&design)?;
    let summary = rig_report::summary(&design, &ss)?;
    let dir = output::out_dir(&args.out, &design.name, "rig")?;
    let mut files = rig_report::write_force_frf(&dir, &design, &ss, 0, &[])?;
    files.push(rig_report::write_summary(&dir, &summary)?);
    if args.json {
        let mut v = summary;
        v["case_warnings"] = lc.warnings.clone().into();
        v["output_dir"] = dir.display().to_string().into();
        v["files"] = files.into();
        output::print_json(&v);
    } else {
        rig_report::print_text(&summary);
        println!("files in {}: {}", dir.display(), files.join(", "));
    }
    Ok(())
}

pub fn fmu(args: &FmuArgs) -> Result<()> {
    let lc = args.case.load()?;
    let so = dwt::fmu_package::find_cdylib().ok_or_else(|| {
        anyhow::anyhow!(
            "libdwt.so not found beside the dwt executable; build it with `cargo build --release` (or use `cargo fmu`)"
        )
    })?;
    let dir = args
        .case
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("dwt-out").join(&lc.case.case.name).join("fmu"));
    if args.rig_only {
        let design = dwt::pipeline::rig_design(&lc)?;
        let resources = dwt::fmi::FmuResources::rig(design);
        let packaged = dwt::fmu_package::package(&resources, &so, &dir)?;
        if args.case.json {
            output::print_json(&serde_json::json!({ "fmus": [packaged] }));
        } else {
            println!(
                "{} ({} variables, GUID {})",
                packaged.fmu_path, packaged.n_variables, packaged.guid
            );
        }
        return Ok(());
    }
    let pb = output::spinner("designing the loop for its FMUs (modes, aero, controller, linear loop)");
    let family = dwt::pipeline::fmu_family::fmu_family(&lc).map_err(|e| anyhow::anyhow!("{e}"))?;
    pb.finish_and_clear();
    let packaged = dwt::fmu_package::package_family(&family, &so, &dir)?;
    if args.case.json {
        output::print_json(&serde_json::json!({ "family": packaged, "info": family.info }));
    } else {
        for p in &packaged.fmus {
            println!("{} ({} variables, GUID {})", p.fmu_path, p.n_variables, p.guid);
        }
        println!(
            "{} (DwtRig + DwtAero + DwtController wired as DwtLoop)",
            packaged.ssp_path
        );
        println!("{}, {}", packaged.family_json, packaged.modal_points_json);
        let i = &family.info;
        // a missing entry was warned about on stderr (unstable from the start of the range, or stable)
        let f = |v: Option<f64>| v.map_or("none (see the warning)".to_string(), |v| format!("{v:.2} m/s"));
        println!(
            "points {:?}, aero modes {:?}; reference flutter {:.2} m/s, loop as sampled (its eigenvalues) ideal {}, controlled {}",
            i.points,
            i.aero_modes,
            i.reference_flutter_speed_m_s,
            f(i.ideal_loop_flutter_speed_m_s),
            f(i.controlled_loop_flutter_speed_m_s)
        );
        println!(
            "computational latency {} ms (DwtAero, DwtController, DwtLoop): without it ideal {}, controlled {}",
            i.latency_s * 1e3,
            f(i.ideal_loop_flutter_speed_zero_latency_m_s),
            f(i.controlled_loop_flutter_speed_zero_latency_m_s)
        );
        println!(
            "run it: fmpy simulate {}/DwtLoop.fmu --start-values flow_velocity {:.1} --show-plot",
            dir.display(),
            i.start_velocity_m_s
        );
    }
    Ok(())
}

pub fn cases(json: bool) -> Result<()> {
    let list: Vec<_> = dwt::case::builtin::CASES
        .iter()
        .map(|b| {
            let lc = dwt::case::load(b.name, &[]);
            let desc = lc.map(|l| l.case.case.description).unwrap_or_default();
            serde_json::json!({"name": b.name, "description": desc})
        })
        .collect();
    if json {
        output::print_json(&serde_json::json!({ "cases": list }));
    } else {
        for c in list {
            println!(
                "{:<20} {}",
                c["name"].as_str().unwrap_or(""),
                c["description"].as_str().unwrap_or("")
            );
        }
    }
    Ok(())
}

/// The `[loop]` nodes must be points a loop can use (nodes of the structure that move out of plane), as
/// `dwt loop` will require: a check that passes must not be followed by a loop that refuses them.
fn check_loop_nodes(lc: &dwt::case::LoadedCase) -> Result<()> {
    let Some(nodes) = &lc.case.dwt_loop.nodes else {
        return Ok(());
    };
    let model = dwt::pipeline::modal_model(lc)?;
    if dwt::pipeline::candidate_choice(lc) == dwt::case::loop_section::CandidateChoice::Surface {
        let c = dwt::pipeline::candidates(lc, &model)?;
        if let Some((k, &id)) = nodes.iter().enumerate().find(|(_, id)| c.index_of(**id).is_none()) {
            return Err(lc.invalid(&format!("loop.nodes[{}]", k + 1), id, c.why_not(id)).into());
        }
        return Ok(());
    }
    if let Err(dwt::placement::PlacementError::Invalid { field, value, reason }) =
        dwt::placement::Candidates::out_of_plane(&model, Some(nodes))
    {
        let key = field.replacen("points", "loop.nodes", 1);
        return Err(lc.invalid(&key, value, reason).into());
    }
    Ok(())
}

pub fn check(args: &CaseArgs) -> Result<()> {
    let lc = args.load()?;
    // Only a case with exciters has a rig to check; modes, aero and flutter need none.
    let (n_modes, n_exciters) = if lc.case.exciters.is_empty() {
        (dwt::pipeline::modal_model(&lc)?.n_modes(), 0)
    } else {
        let design = dwt::pipeline::rig_design(&lc)?;
        (design.n_modes(), design.n_exciters())
    };
    check_loop_nodes(&lc)?;
    if args.json {
        output::print_json(&serde_json::json!({
            "case": lc.case,
            "origin": lc.origin(),
            "n_modes": n_modes,
            "n_exciters": n_exciters,
            "warnings": lc.warnings,
        }));
    } else {
        print!("{}", lc.effective_text);
        eprintln!("{}: ok ({n_modes} modes, {n_exciters} exciters)", lc.origin());
    }
    Ok(())
}

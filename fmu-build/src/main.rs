//! fmu-build: build the dwt cdylib, run the design steps of a case, write resources/ and zip the
//! FMUs. `cargo fmu [CASE] -o DIR`; `--write-model-description` refreshes the checked-in
//! modelDescription/ files of the default case.

use anyhow::{bail, Context, Result};
use clap::Parser;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

#[derive(Parser)]
#[command(about = "Build the dwt FMUs for a case")]
struct Args {
    /// Case file or built-in case name.
    #[arg(default_value = dwt::case::builtin::DEFAULT_CASE)]
    case: String,
    /// Output directory for the .fmu files.
    #[arg(short, long, default_value = "target/fmu")]
    out: PathBuf,
    /// Override a case value: section.key=value (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Use the already built target/release/libdwt.so instead of running cargo.
    #[arg(long)]
    no_build: bool,
    /// Also write modelDescription/ in the repository: DwtRig.xml of the rig, and <case>/<id>.xml of
    /// the family (built-in cases without --set only).
    #[arg(long)]
    write_model_description: bool,
    /// Only DwtRig.fmu of the case's [rig] and [[exciters]], not the loop's family.
    #[arg(long)]
    rig_only: bool,
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu-build sits in the workspace")
        .to_path_buf()
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
}

fn build_cdylib(root: &Path) -> Result<PathBuf> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--release", "--quiet", "-p", "dwt", "--lib"])
        .current_dir(root)
        .status()
        .context("running cargo build for the dwt cdylib")?;
    if !status.success() {
        bail!("cargo build of the dwt cdylib failed ({status})");
    }
    Ok(target_dir(root).join("release/libdwt.so"))
}

fn run(args: Args) -> Result<()> {
    let root = workspace_root();
    let so = if args.no_build {
        target_dir(&root).join("release/libdwt.so")
    } else {
        build_cdylib(&root)?
    };
    if !so.is_file() {
        bail!(
            "shared library {} not found (build it with cargo build --release --lib)",
            so.display()
        );
    }
    let lc = dwt::case::load(&args.case, &args.sets)?;
    let builtin = dwt::case::builtin::CASES.iter().any(|b| b.name == args.case) && args.sets.is_empty();
    if args.write_model_description && !builtin {
        bail!("--write-model-description is for the built-in cases without --set only");
    }
    if args.rig_only {
        let design = dwt::pipeline::rig_design(&lc)?;
        let resources = dwt::fmi::FmuResources::rig(design);
        let packaged = dwt::fmu_package::package(&resources, &so, &args.out)?;
        eprintln!(
            "wrote {} ({} variables, GUID {})",
            packaged.fmu_path, packaged.n_variables, packaged.guid
        );
        if args.write_model_description {
            if args.case != dwt::case::builtin::DEFAULT_CASE {
                bail!("modelDescription/DwtRig.xml is the default case's rig");
            }
            let path = root.join("modelDescription").join("DwtRig.xml");
            std::fs::write(&path, dwt::fmu_package::model_description_xml(&resources)?)
                .with_context(|| format!("writing {}", path.display()))?;
            eprintln!("wrote {}", path.display());
        }
        return Ok(());
    }
    let family = dwt::pipeline::fmu_family::fmu_family(&lc).map_err(|e| anyhow::anyhow!("{e}"))?;
    let packaged = dwt::fmu_package::package_family(&family, &so, &args.out)?;
    for p in &packaged.fmus {
        eprintln!("wrote {} ({} variables, GUID {})", p.fmu_path, p.n_variables, p.guid);
    }
    eprintln!(
        "wrote {}, {}, {}",
        packaged.ssp_path, packaged.family_json, packaged.modal_points_json
    );
    if args.write_model_description {
        let dir = root.join("modelDescription").join(&args.case);
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        for r in family.resources() {
            let path = dir.join(format!("{}.xml", r.model_identifier()));
            std::fs::write(&path, dwt::fmu_package::model_description_xml(r)?)
                .with_context(|| format!("writing {}", path.display()))?;
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-build: {e:#}");
            ExitCode::FAILURE
        }
    }
}

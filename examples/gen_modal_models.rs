//! Writes the shipped example modal models from the Rayleigh-Ritz cantilever plate solver
//! (`dwt::structure::ritz_plate`), standing in for a real FE model:
//!
//! - `examples/modal/paper-plate.modal.json`: the paper's trapezoidal aluminium plate;
//! - `examples/modal/experimental-plate.modal.json`: the paper's Sect. 5 test plate.
//!
//! Run: `cargo run --release --example gen_modal_models [-- OUT_DIR]` (default OUT_DIR is
//! `examples/modal` of this crate). Prints each plate's frequencies and a rough mode label.

use std::path::{Path, PathBuf};

use anyhow::Context;
use dwt::structure::modal_model::ModalModel;
use dwt::structure::ritz_plate::{RitzBasis, TrapezoidPlate};

/// Aluminium as used for both plates.
const E_ALUMINIUM_PA: f64 = 71e9;
const NU_ALUMINIUM: f64 = 0.33;
const RHO_ALUMINIUM_KG_M3: f64 = 2700.0;

/// Thickness of the paper plate (the paper gives none): puts first bending (5.31 Hz) and
/// first torsion (18.34 Hz) inside the 5-20 Hz band of the controller weights.
const PAPER_PLATE_THICKNESS_M: f64 = 0.033;

fn paper_plate() -> TrapezoidPlate {
    TrapezoidPlate {
        root_chord_m: 2.54,
        tip_chord_m: 1.27,
        span_m: 2.54,
        // Unswept mid-chord line: (2.54 - 1.27) / 2.
        tip_le_offset_m: 0.635,
        thickness_m: PAPER_PLATE_THICKNESS_M,
        youngs_modulus_pa: E_ALUMINIUM_PA,
        poisson_ratio: NU_ALUMINIUM,
        density_kg_m3: RHO_ALUMINIUM_KG_M3,
    }
}

fn experimental_plate() -> TrapezoidPlate {
    // 1.2 m x 0.7 m x 5 mm, clamped on one short (0.7 m) edge.
    TrapezoidPlate {
        root_chord_m: 0.7,
        tip_chord_m: 0.7,
        span_m: 1.2,
        tip_le_offset_m: 0.0,
        thickness_m: 0.005,
        youngs_modulus_pa: E_ALUMINIUM_PA,
        poisson_ratio: NU_ALUMINIUM,
        density_kg_m3: RHO_ALUMINIUM_KG_M3,
    }
}

/// Rough label from the tz values on the grid: number of sign changes of the tip row
/// (chordwise nodal lines) and of the mid-chord column (spanwise nodal lines).
fn label(model: &ModalModel, mode: usize, nodes_chordwise: usize, nodes_spanwise: usize) -> String {
    let tz = |i: usize, j: usize| model.modes[mode].shape[i + nodes_chordwise * j][0];
    let sign_changes = |v: &[f64]| {
        let peak = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let mut last = 0.0;
        let mut n = 0;
        for &x in v {
            if x.abs() > 0.05 * peak {
                if last * x < 0.0 {
                    n += 1;
                }
                last = x;
            }
        }
        n
    };
    let tip: Vec<f64> = (0..nodes_chordwise).map(|i| tz(i, nodes_spanwise - 1)).collect();
    let le: Vec<f64> = (1..nodes_spanwise).map(|j| tz(0, j)).collect();
    let te: Vec<f64> = (1..nodes_spanwise).map(|j| tz(nodes_chordwise - 1, j)).collect();
    let chordwise = sign_changes(&tip);
    let spanwise = sign_changes(&le).max(sign_changes(&te));
    match chordwise {
        0 => format!("bending {}", spanwise + 1),
        1 => format!("torsion {}", spanwise + 1),
        n => format!("chordwise {n}, spanwise {spanwise}"),
    }
}

struct Spec {
    file: &'static str,
    name: &'static str,
    plate: TrapezoidPlate,
    n_modes: usize,
    nodes_chordwise: usize,
    nodes_spanwise: usize,
    damping_ratio: f64,
    description: String,
}

fn main() -> anyhow::Result<()> {
    let out_dir: PathBuf = match std::env::args_os().nth(1) {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("examples").join("modal"),
    };
    std::fs::create_dir_all(&out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let basis = RitzBasis::default();

    let paper = paper_plate();
    let experimental = experimental_plate();
    let specs = [
        Spec {
            file: "paper-plate.modal.json",
            name: "paper-plate",
            plate: paper,
            n_modes: 12,
            nodes_chordwise: 10,
            nodes_spanwise: 10,
            damping_ratio: 0.02,
            description: format!(
                "The paper's trapezoidal aluminium plate (root chord 2.54 m, tip chord 1.27 m, \
                 semi-span 2.54 m, unswept mid-chord line) as a Rayleigh-Ritz cantilever \
                 approximation: the root is clamped, instead of the paper's beam support at one \
                 third of the root. Thickness {} m (the paper gives none; chosen so that first \
                 bending and first torsion fall inside the 5-20 Hz controller band), aluminium \
                 E = {} Pa, nu = {}, rho = {} kg/m^3; 10 x 10 nodes, damping ratio 0.02 on every \
                 mode. Solver: {}",
                paper.thickness_m,
                paper.youngs_modulus_pa,
                paper.poisson_ratio,
                paper.density_kg_m3,
                paper.describe(&basis)
            ),
        },
        Spec {
            file: "experimental-plate.modal.json",
            name: "experimental-plate",
            plate: experimental,
            n_modes: 10,
            nodes_chordwise: 6,
            nodes_spanwise: 9,
            damping_ratio: 0.01,
            description: format!(
                "The paper's Sect. 5 test plate, 1.2 m x 0.7 m x {} m aluminium (E = {} Pa, \
                 nu = {}, rho = {} kg/m^3), clamped on one short edge (span 1.2 m, chord 0.7 m), \
                 as a Rayleigh-Ritz cantilever approximation; 6 chordwise x 9 spanwise nodes, \
                 damping ratio 0.01 on every mode. Solver: {}",
                experimental.thickness_m,
                experimental.youngs_modulus_pa,
                experimental.poisson_ratio,
                experimental.density_kg_m3,
                experimental.describe(&basis)
            ),
        },
    ];

    for spec in specs {
        let mut model = spec
            .plate
            .modal_model_with_basis(
                spec.name,
                spec.n_modes,
                spec.nodes_chordwise,
                spec.nodes_spanwise,
                spec.damping_ratio,
                &basis,
            )
            .with_context(|| format!("solving {}", spec.name))?;
        model.description = spec.description;
        model.validate()?;
        let path = out_dir.join(spec.file);
        std::fs::write(&path, model.to_json_pretty() + "\n").with_context(|| format!("writing {}", path.display()))?;
        println!(
            "{}: {} nodes, {} modes, mass {:.2} kg -> {}",
            spec.name,
            model.n_nodes(),
            model.n_modes(),
            spec.plate.mass_kg(),
            path.display()
        );
        for (r, mode) in model.modes.iter().enumerate() {
            println!(
                "  mode {:2}: {:9.4} Hz  modal mass {:9.3} kg  {}",
                r + 1,
                mode.frequency_hz,
                mode.modal_mass_kg,
                label(&model, r, spec.nodes_chordwise, spec.nodes_spanwise)
            );
        }
    }
    Ok(())
}

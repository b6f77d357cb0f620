//! FE tests against independent references (DESIGN.md §5, Euler-Bernoulli beam theory).

use super::generators::TrapezoidMesh;
use super::material::Material;
use super::mesh::{BeamSection, Constraint, FeModel, ALL_COMPONENTS};
use super::modal::{modal_analysis, ModalSettings};

/// Square cantilever λ = ω L² √(ρh/D), ν = 0.3 (converged Ritz, DESIGN.md §5).
const SQUARE: [f64; 5] = [3.4710, 8.5064, 21.284, 27.199, 30.955];
/// L/W = 2 (L clamped edge to free edge).
const TWO_TO_ONE: [f64; 4] = [3.4393, 14.802, 21.434, 48.178];

fn steel_nu03() -> Material {
    Material {
        name: "m".into(),
        youngs_modulus_pa: 200e9,
        poisson_ratio: 0.3,
        density_kg_m3: 7800.0,
    }
}

/// Cantilever plate: root y = 0 clamped, span L along y, width W along x, thickness h.
fn cantilever(width: f64, length: f64, h: f64, nx: usize, ny: usize, triangles: bool) -> FeModel {
    let mesh = TrapezoidMesh {
        origin_m: [0.0; 3],
        root_chord_m: width,
        tip_chord_m: width,
        span_m: length,
        tip_le_offset_m: 0.0,
        elements_chordwise: nx,
        elements_spanwise: ny,
        thickness_m: h,
        material: 0,
        triangles,
        first_node_id: 1,
        first_element_id: 1,
    };
    let (nodes, shells) = mesh.build("plate").unwrap();
    let constraints = nodes
        .iter()
        .filter(|n| n.xyz_m[1] == 0.0)
        .map(|n| Constraint {
            node: n.id,
            components: ALL_COMPONENTS.to_vec(),
            key: String::new(),
        })
        .collect();
    FeModel {
        name: "cantilever".into(),
        nodes,
        materials: vec![steel_nu03()],
        shells,
        constraints,
        ..Default::default()
    }
}

/// λ of the lowest bending modes (in-plane modes of a thin plate are far higher).
fn lambdas(model: &FeModel, length: f64, h: f64, n: usize) -> Vec<f64> {
    let m = &model.materials[0];
    let d = m.youngs_modulus_pa * h.powi(3) / (12.0 * (1.0 - m.poisson_ratio.powi(2)));
    let rho_h = m.density_kg_m3 * h;
    let modes = modal_analysis(
        model,
        &ModalSettings {
            n_modes: n,
            ..Default::default()
        },
    )
    .unwrap();
    modes
        .omega2
        .iter()
        .map(|w2| w2.sqrt() * length * length * (rho_h / d).sqrt())
        .collect()
}

fn rel_errors(got: &[f64], reference: &[f64]) -> Vec<f64> {
    got.iter().zip(reference).map(|(g, r)| (g - r) / r).collect()
}

#[test]
fn square_cantilever_converges_to_ritz_values() {
    let h = 0.001;
    let mut previous: Option<Vec<f64>> = None;
    for n in [8, 16, 32] {
        let model = cantilever(1.0, 1.0, h, n, n, false);
        let lam = lambdas(&model, 1.0, h, 5);
        let err = rel_errors(&lam, &SQUARE);
        eprintln!(
            "square MITC4 {n}x{n}: lambda {lam:.4?} errors {:.3?} %",
            err.iter().map(|e| 100.0 * e).collect::<Vec<_>>()
        );
        if let Some(p) = &previous {
            let pe = rel_errors(p, &SQUARE);
            for k in 0..5 {
                assert!(
                    err[k].abs() <= pe[k].abs() + 1e-4,
                    "mode {k} does not converge: {pe:?} -> {err:?}"
                );
            }
        }
        previous = Some(lam);
    }
    let err = rel_errors(previous.as_ref().unwrap(), &SQUARE);
    assert!(err.iter().all(|e| e.abs() < 0.01), "{err:?}");
}

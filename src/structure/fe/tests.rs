//! FE tests against independent references (docs/references.md, Euler-Bernoulli beam theory).

use super::error::FeError;
use super::generators::TrapezoidMesh;
use super::material::Material;
use super::mesh::{Beam, BeamSection, Constraint, FeModel, FeNode, PointMass, Shell, ALL_COMPONENTS};
use super::modal::{modal_analysis, ModalSettings};
use crate::structure::modal_model::Component;

/// Square cantilever λ = ω L² √(ρh/D), ν = 0.3 (converged Ritz, docs/references.md).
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
        thickness: super::thickness::ThicknessField::Uniform(h),
        material: 0,
        layup: None,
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

#[test]
fn two_to_one_cantilever_converges_to_ritz_values() {
    // L = 2 (clamped edge to free edge), W = 1.
    let h = 0.001;
    let mut errs = Vec::new();
    for n in [6, 12, 24] {
        let model = cantilever(1.0, 2.0, h, n, 2 * n, false);
        let lam = lambdas(&model, 2.0, h, 4);
        let err = rel_errors(&lam, &TWO_TO_ONE);
        eprintln!(
            "2:1 MITC4 {n}x{}: lambda {lam:.4?} errors {:.3?} %",
            2 * n,
            err.iter().map(|e| 100.0 * e).collect::<Vec<_>>()
        );
        errs.push(err);
    }
    for k in 0..4 {
        assert!(
            errs[1][k].abs() < errs[0][k].abs() && errs[2][k].abs() < errs[1][k].abs(),
            "mode {k}: {errs:?}"
        );
        assert!(errs[2][k].abs() < 0.01, "mode {k}: {:?}", errs[2]);
    }
}

/// Interior nodes moved so chordwise and spanwise lines tilt by up to about 20°: trapezoids and
/// skewed quads inside the same square, boundaries unchanged.
fn distort(model: &mut FeModel, width: f64, length: f64, amount: f64) {
    use std::f64::consts::PI;
    for n in &mut model.nodes {
        let xi = n.xyz_m[0] / width;
        let eta = n.xyz_m[1] / length;
        n.xyz_m[0] = width * (xi + amount * (PI * xi).sin() * (eta - 0.5));
        n.xyz_m[1] = length * (eta + amount * (PI * eta).sin() * (xi - 0.5));
    }
}

#[test]
fn distorted_meshes_do_not_lock() {
    // Very thin (h/L = 1e-4): a shear-locking element would be far too stiff here.
    let h = 1e-4;
    for n in [16, 32] {
        let regular = lambdas(&cantilever(1.0, 1.0, h, n, n, false), 1.0, h, 5);
        let mut model = cantilever(1.0, 1.0, h, n, n, false);
        distort(&mut model, 1.0, 1.0, 0.4);
        let skewed = lambdas(&model, 1.0, h, 5);
        let vs_ref = rel_errors(&skewed, &SQUARE);
        let vs_regular = rel_errors(&skewed, &regular);
        eprintln!(
            "square h/L=1e-4 distorted MITC4 {n}x{n}: errors vs Ritz {:.3?} %, vs regular mesh {:.3?} %",
            vs_ref.iter().map(|e| 100.0 * e).collect::<Vec<_>>(),
            vs_regular.iter().map(|e| 100.0 * e).collect::<Vec<_>>()
        );
        let tol = if n == 16 { 0.03 } else { 0.01 };
        assert!(vs_ref.iter().all(|e| e.abs() < tol), "{n}: {vs_ref:?}");
    }
}

#[test]
fn sheared_interior_mesh_of_a_rectangle_matches_the_regular_mesh() {
    // A "trapezoid" with equal chords is the rectangle, node for node.
    let h = 0.002;
    let a = lambdas(&cantilever(1.0, 2.0, h, 8, 16, false), 2.0, h, 4);
    // Parallelogram mesh of the same rectangle: every element sheared 30° inside, by moving the
    // interior chordwise lines (x) linearly in y while the outline stays fixed.
    let mut m = cantilever(1.0, 2.0, h, 8, 16, false);
    for n in &mut m.nodes {
        let xi = n.xyz_m[0];
        let eta = n.xyz_m[1] / 2.0;
        if xi > 1e-12 && xi < 1.0 - 1e-12 {
            let shift = 0.5 * (30f64.to_radians().tan()) * 2.0 * eta * (1.0 - eta);
            n.xyz_m[0] = xi + shift * (1.0 - (2.0 * xi - 1.0).abs()).min(1.0) * 0.25;
        }
    }
    let b = lambdas(&m, 2.0, h, 4);
    let d = rel_errors(&b, &a);
    eprintln!(
        "2:1 regular vs sheared interior 8x16: {:.3?} %",
        d.iter().map(|e| 100.0 * e).collect::<Vec<_>>()
    );
    assert!(d.iter().all(|e| e.abs() < 0.01), "{d:?}");
}

#[test]
fn triangles_converge_to_ritz_values() {
    let h = 0.001;
    let mut errs = Vec::new();
    for n in [8, 16, 32] {
        let lam = lambdas(&cantilever(1.0, 1.0, h, n, n, true), 1.0, h, 5);
        let err = rel_errors(&lam, &SQUARE);
        eprintln!(
            "square MITC3 {n}x{n}x2: lambda {lam:.4?} errors {:.3?} %",
            err.iter().map(|e| 100.0 * e).collect::<Vec<_>>()
        );
        errs.push(err);
    }
    for k in 0..5 {
        assert!(errs[2][k].abs() < errs[0][k].abs(), "mode {k}: {errs:?}");
    }
    assert!(errs[2].iter().all(|e| e.abs() < 0.02), "{:?}", errs[2]);
}

fn beam_model(n_el: usize, length: f64, section: BeamSection, orientation: [f64; 3]) -> FeModel {
    let nodes: Vec<FeNode> = (0..=n_el)
        .map(|i| FeNode {
            id: i as u32 + 1,
            xyz_m: [length * i as f64 / n_el as f64, 0.0, 0.0],
        })
        .collect();
    let beams = (0..n_el)
        .map(|i| Beam {
            id: i as u32 + 1,
            nodes: [i as u32 + 1, i as u32 + 2],
            section: section.clone(),
            orientation,
            offsets_m: [[0.0; 3]; 2],
            key: String::new(),
        })
        .collect();
    FeModel {
        name: "beam".into(),
        nodes,
        beams,
        constraints: vec![Constraint {
            node: 1,
            components: ALL_COMPONENTS.to_vec(),
            key: String::new(),
        }],
        ..Default::default()
    }
}

#[test]
fn cantilever_beam_matches_euler_bernoulli() {
    let (ei, m, l) = (2.0e4, 3.0, 1.5);
    // Stiff in the other plane, axially and in torsion: the lowest three modes bend in x-z.
    let section = BeamSection {
        ea_n: 1e12,
        ei_y_n_m2: ei,
        ei_z_n_m2: 1e4 * ei,
        gj_n_m2: 1e10,
        mass_per_length_kg_m: m,
        polar_inertia_kg_m: 1e-3,
    };
    let model = beam_model(20, l, section, [0.0, 1.0, 0.0]);
    let modes = modal_analysis(
        &model,
        &ModalSettings {
            n_modes: 3,
            ..Default::default()
        },
    )
    .unwrap();
    for (r, beta_l) in [1.875_104_07, 4.694_091_13, 7.854_757_44].iter().enumerate() {
        let exact = beta_l * beta_l * (ei / (m * l.powi(4))).sqrt();
        let got = modes.omega2[r].sqrt();
        let beta_got = (got / (ei / (m * l.powi(4))).sqrt()).sqrt();
        let err = (beta_got - beta_l) / beta_l;
        eprintln!(
            "beam 20 elements mode {}: beta L {beta_got:.5} vs {beta_l:.5} ({:+.4} %)",
            r + 1,
            100.0 * err
        );
        assert!(((got - exact) / exact).abs() < 0.005);
        // The mode bends along z: tz dominates ty.
        let tz: f64 = (0..21).map(|i| modes.shapes[(6 * i + 2, r)].abs()).sum();
        let ty: f64 = (0..21).map(|i| modes.shapes[(6 * i + 1, r)].abs()).sum();
        assert!(tz > 1e3 * ty);
    }
}

#[test]
fn round_beam_finds_both_members_of_each_pair() {
    let section = BeamSection {
        ea_n: 1e9,
        ei_y_n_m2: 5e3,
        ei_z_n_m2: 5e3,
        gj_n_m2: 4e3,
        mass_per_length_kg_m: 2.0,
        polar_inertia_kg_m: 1e-3,
    };
    let model = beam_model(40, 2.0, section, [0.0, 0.0, 1.0]);
    let modes = modal_analysis(
        &model,
        &ModalSettings {
            n_modes: 4,
            ..Default::default()
        },
    )
    .unwrap();
    let w = |r: usize| modes.omega2[r].sqrt();
    assert!((w(0) - w(1)).abs() < 1e-8 * w(0), "{:?}", modes.frequencies_hz);
    assert!((w(2) - w(3)).abs() < 1e-8 * w(2), "{:?}", modes.frequencies_hz);
    let exact = 1.875_104_07_f64.powi(2) * (5e3 / (2.0 * 16.0_f64)).sqrt();
    assert!((w(0) - exact).abs() < 1e-3 * exact);
}

/// Plate with a stiffening beam along its root edge, a beam stub meeting the plate at one node
/// and an offset point mass with rotary inertia on a plate node, nothing constrained (the
/// drilling penalty keeps the stub and the mass from hinging about the plate normal).
fn free_structure() -> FeModel {
    let mut model = cantilever(1.0, 0.8, 0.004, 10, 8, false);
    model.constraints.clear();
    model.materials[0] = Material::aluminium();
    let root: Vec<u32> = model.nodes.iter().filter(|n| n.xyz_m[1] == 0.0).map(|n| n.id).collect();
    for (k, w) in root.windows(2).enumerate() {
        model.beams.push(Beam {
            id: 1000 + k as u32,
            nodes: [w[0], w[1]],
            section: BeamSection {
                ea_n: 1e8,
                ei_y_n_m2: 2e4,
                ei_z_n_m2: 3e4,
                gj_n_m2: 1e4,
                mass_per_length_kg_m: 1.5,
                polar_inertia_kg_m: 2e-3,
            },
            orientation: [0.0, 0.0, 1.0],
            offsets_m: [[0.0, 0.0, -0.02], [0.0, 0.0, -0.02]],
            key: String::new(),
        });
    }
    let top = model.nodes.iter().map(|n| n.id).max().unwrap();
    let mid = model.nodes.iter().find(|n| n.xyz_m == [0.5, 0.4, 0.0]).unwrap().id;
    model.nodes.push(FeNode {
        id: top + 1,
        xyz_m: [0.5, 0.4, -0.3],
    });
    model.beams.push(Beam {
        id: 2000,
        nodes: [mid, top + 1],
        section: BeamSection {
            ea_n: 1e8,
            ei_y_n_m2: 2e4,
            ei_z_n_m2: 3e4,
            gj_n_m2: 1e4,
            mass_per_length_kg_m: 1.5,
            polar_inertia_kg_m: 2e-3,
        },
        orientation: [1.0, 0.0, 0.0],
        offsets_m: [[0.0; 3]; 2],
        key: String::new(),
    });
    let tip = model.nodes.iter().find(|n| n.xyz_m == [0.5, 0.8, 0.0]).unwrap().id;
    model.masses.push(PointMass {
        node: tip,
        mass_kg: 2.0,
        offset_m: [0.1, 0.0, -0.05],
        inertia_kg_m2: [0.01, 0.02, 0.03, 0.0, 0.0, 0.0],
        key: String::new(),
    });
    model
}

#[test]
fn free_free_structure_has_six_rigid_body_modes_and_its_mass() {
    let model = free_structure();
    let settings = ModalSettings {
        n_modes: 10,
        rigid_body_modes: true,
        ..Default::default()
    };
    let modes = modal_analysis(&model, &settings).unwrap();
    eprintln!(
        "free-free frequencies {:.4?} Hz ({})",
        modes.frequencies_hz, modes.method
    );
    let first_elastic = modes.frequencies_hz[6];
    assert!(first_elastic > 1.0);
    for f in &modes.frequencies_hz[..6] {
        assert!(*f < 1e-3 * first_elastic, "{:?}", modes.frequencies_hz);
    }
    // Mass: density x volume + beam + point mass, and the assembled M carries the same.
    let plate = 2700.0 * 0.004 * 0.8;
    let beam = 1.5 * 1.3;
    let expected = plate + beam + 2.0;
    assert!((model.mass_kg().unwrap() - expected).abs() < 1e-9 * expected);
    for d in 0..3 {
        let got = modes.assembled.total_mass_kg[d];
        assert!((got - expected).abs() < 1e-9 * expected, "{d}: {got} vs {expected}");
        // All the mass moves with the rigid modes: their effective masses sum to it.
        let eff: f64 = modes.effective_mass_kg[..6].iter().map(|e| e[d]).sum();
        assert!((eff - expected).abs() < 1e-6 * expected, "{d}: {eff} vs {expected}");
    }
}

#[test]
fn lanczos_agrees_with_the_dense_solver() {
    let model = free_structure();
    let base = ModalSettings {
        n_modes: 12,
        rigid_body_modes: true,
        ..Default::default()
    };
    let mut dense = base.clone();
    dense.eigen.dense_max_dofs = 100_000;
    let mut sparse = base.clone();
    sparse.eigen.dense_max_dofs = 0;
    let a = modal_analysis(&model, &dense).unwrap();
    let b = modal_analysis(&model, &sparse).unwrap();
    assert!(a.method.contains("dense") && b.method.contains("Lanczos"));
    for r in 6..12 {
        let (x, y) = (a.frequencies_hz[r], b.frequencies_hz[r]);
        assert!((x - y).abs() < 1e-8 * x, "mode {r}: {x} vs {y}");
        // Same shape up to sign, both mass-normalised.
        let dot: f64 = a.shapes.column(r).dot(&b.shapes.column(r));
        let na = a.shapes.column(r).norm();
        assert!((dot.abs() / (na * b.shapes.column(r).norm()) - 1.0).abs() < 1e-6);
    }
}

#[test]
fn point_mass_offset_obeys_the_parallel_axis_theorem() {
    let m = super::elements::mass::matrix(
        2.0,
        nalgebra::Vector3::new(0.3, 0.4, 0.0),
        [0.1, 0.2, 0.5, 0.0, 0.0, 0.0],
    );
    // Rotation about z at the node: Izz + m (rx² + ry²).
    assert!((m[(5, 5)] - (0.5 + 2.0 * 0.25)).abs() < 1e-12);
    // Rotating about z moves the mass along (−ry, rx): coupling with tx and ty.
    assert!((m[(0, 5)] - (-2.0 * 0.4)).abs() < 1e-12 && (m[(1, 5)] - 2.0 * 0.3).abs() < 1e-12);
    assert!((&m - m.transpose()).norm() < 1e-14);
}

#[test]
fn bad_input_gets_errors_naming_field_and_value() {
    // Negative thickness.
    let mesh = TrapezoidMesh {
        origin_m: [0.0; 3],
        root_chord_m: 1.0,
        tip_chord_m: 0.5,
        span_m: 1.0,
        tip_le_offset_m: 0.2,
        elements_chordwise: 4,
        elements_spanwise: 4,
        thickness: super::thickness::ThicknessField::Uniform(-0.01),
        material: 0,
        layup: None,
        triangles: false,
        first_node_id: 1,
        first_element_id: 1,
    };
    let e = mesh.build("fe.trapezoid_plates[1]").unwrap_err().to_string();
    assert!(
        e.contains("fe.trapezoid_plates[1].thickness_m") && e.contains("-0.01"),
        "{e}"
    );

    // Zero-area element: three collinear nodes, and a quad with a repeated node.
    let mut model = cantilever(1.0, 1.0, 0.01, 2, 2, false);
    model.nodes.push(FeNode {
        id: 100,
        xyz_m: [2.0, 0.0, 0.0],
    });
    model.nodes.push(FeNode {
        id: 101,
        xyz_m: [3.0, 0.0, 0.0],
    });
    let mut bad = model.clone();
    bad.shells.push(Shell {
        layup: None,
        id: 99,
        nodes: vec![1, 100, 101],
        thickness_m: 0.01,
        material: 0,
        key: "fe.shells[1]".into(),
    });
    let e = modal_analysis(&bad, &ModalSettings::default()).unwrap_err().to_string();
    assert!(e.contains("fe.shells[1].nodes") && e.contains("zero area"), "{e}");
    let mut bad = model.clone();
    bad.shells.push(Shell {
        layup: None,
        id: 99,
        nodes: vec![1, 2, 2, 4],
        thickness_m: 0.01,
        material: 0,
        key: "fe.shells[2]".into(),
    });
    let e = modal_analysis(&bad, &ModalSettings::default()).unwrap_err().to_string();
    assert!(e.contains("fe.shells[2].nodes") && e.contains("zero-area"), "{e}");
    // A quad whose nodes go across instead of around.
    let mut bad = model.clone();
    bad.shells[0].nodes.swap(1, 2);
    bad.shells[0].key = "fe.shells[3]".into();
    let e = modal_analysis(&bad, &ModalSettings::default()).unwrap_err().to_string();
    assert!(e.contains("fe.shells[3].nodes") && e.contains("zero"), "{e}");

    // A node id that does not exist.
    let mut bad = model.clone();
    bad.shells[0].nodes[2] = 4242;
    bad.shells[0].key = "fe.shells[4]".into();
    let e = modal_analysis(&bad, &ModalSettings::default()).unwrap_err().to_string();
    assert!(
        e.contains("fe.shells[4].nodes = 4242") && e.contains("no node has this id"),
        "{e}"
    );

    // Nothing constrained and no rigid-body modes asked for.
    let mut free = cantilever(1.0, 1.0, 0.01, 4, 4, false);
    free.constraints.clear();
    let e = modal_analysis(&free, &ModalSettings::default()).unwrap_err();
    assert!(matches!(e, FeError::Singular { .. }), "{e}");
    assert!(e.to_string().contains("rigid_body_modes"), "{e}");
    // Same on the sparse path.
    let mut s = ModalSettings::default();
    s.eigen.dense_max_dofs = 0;
    let e = modal_analysis(&free, &s).unwrap_err();
    assert!(matches!(e, FeError::Singular { .. }), "{e}");

    // An iteration limit that cannot be met fails in the return type.
    let mut s = ModalSettings {
        n_modes: 10,
        ..Default::default()
    };
    s.eigen.dense_max_dofs = 0;
    s.eigen.max_iterations = 2;
    let e = modal_analysis(&cantilever(1.0, 1.0, 0.01, 8, 8, false), &s).unwrap_err();
    assert!(matches!(e, FeError::NoConvergence { .. }), "{e}");
    let _ = Component::Tz;
}

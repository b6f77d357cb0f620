//! The doublet-lattice method against PanelAero's numbers (docs/references.md): AR-4 rectangular
//! wing, c = 1, full span, 20 spanwise × 10 chordwise boxes, M 0.5, pitch about c/4.

use dwt::aero::coefficients::rigid_coefficients;
use dwt::aero::dlm::DlmKernel;
use dwt::aero::{AeroMesh, Surface, Symmetry};

fn ar4() -> AeroMesh {
    let mut s = Surface::rectangle(1.0, 4.0, 10, 20);
    s.root_le_m = [0.0, -2.0, 0.0];
    AeroMesh::new(&[s], Symmetry::None).unwrap()
}

fn close(got: [f64; 2], want: [f64; 2], rel: f64) {
    let d = ((got[0] - want[0]).powi(2) + (got[1] - want[1]).powi(2)).sqrt();
    let m = (want[0].powi(2) + want[1].powi(2)).sqrt();
    assert!(
        d <= rel * m,
        "got {got:?}, want {want:?} (relative error {:.2e})",
        d / m
    );
}

#[test]
fn steady_lift_slope_matches_panelaero() {
    let c = rigid_coefficients(&ar4(), 0.5, 0.0, 0.5, 0.25, DlmKernel::Quartic).unwrap();
    close(c.cl_pitch, [4.0444, 0.0], 2e-5);
}

#[test]
fn parabolic_dlm_matches_panelaero_reference_numbers() {
    let m = ar4();
    // CL: docs/references.md. CM about c/4 (nose up, per unit α, forces at the 1/4-chord load points):
    // PanelAero 2025.8 calc_Qjj on the same mesh, run by tests/python/test_aero_panelaero.py.
    for (k, cl, cm) in [
        (0.0, [4.0444, 0.0], [0.082242, 0.0]),
        (0.1, [3.9551, 0.3577], [0.084845, -0.172028]),
        (0.5, [3.5004, 2.5469], [0.187368, -0.867879]),
    ] {
        let c = rigid_coefficients(&m, 0.5, k, 0.5, 0.25, DlmKernel::Parabolic).unwrap();
        println!("k {k}: CL {:?} CM {:?}", c.cl_pitch, c.cm_pitch);
        close(c.cl_pitch, cl, 5e-4);
        close(c.cm_pitch, cm, 5e-4);
    }
}

#[test]
fn quartic_dlm_matches_panelaero_quartic() {
    let m = ar4();
    for (k, cl) in [(0.1, [3.941820, 0.345642]), (0.5, [3.484512, 2.541437])] {
        let c = rigid_coefficients(&m, 0.5, k, 0.5, 0.25, DlmKernel::Quartic).unwrap();
        println!("k {k}: CL {:?} CM {:?}", c.cl_pitch, c.cm_pitch);
        close(c.cl_pitch, cl, 5e-4);
    }
}

fn rect(chord: f64, span: f64, n_chord: usize, n_span: usize) -> AeroMesh {
    let mut s = Surface::rectangle(chord, span, n_chord, n_span);
    s.root_le_m = [0.0, -span / 2.0, 0.0];
    AeroMesh::new(&[s], Symmetry::None).unwrap()
}

fn cla(mesh: &AeroMesh, mach: f64, b: f64) -> f64 {
    rigid_coefficients(mesh, mach, 0.0, b, 0.5 * b, DlmKernel::Quartic)
        .unwrap()
        .cl_pitch[0]
}

/// CLα(M, AR) = CLα(0, AR β)/β: the compressible wing is the incompressible one stretched by 1/β.
#[test]
fn steady_lift_slope_obeys_prandtl_glauert() {
    for (mach, ar) in [(0.5, 4.0), (0.7, 6.0), (0.85, 3.0)] {
        let beta = (1.0f64 - mach * mach).sqrt();
        let comp = cla(&rect(1.0, ar, 10, 20), mach, 0.5);
        let inc = cla(&rect(1.0, ar * beta, 10, 20), 0.0, 0.5);
        let err = (comp * beta / inc - 1.0).abs();
        println!(
            "M {mach} AR {ar}: CLα {comp:.5}, CLα(0, AR β)/β {:.5}, error {err:.2e}",
            inc / beta
        );
        assert!(err < 1e-9, "PG scaling error {err}");
    }
}

/// CLα converges as boxes are added: halving the box size halves the change (first order, the
/// vortex lattice's rate on a wing with square tips); the Richardson estimate of the limit is
/// printed.
#[test]
fn steady_lift_slope_converges_with_boxes() {
    let c: Vec<f64> = [(5, 10), (10, 20), (20, 40)]
        .iter()
        .map(|&(nc, ns)| cla(&rect(1.0, 4.0, nc, ns), 0.5, 0.5))
        .collect();
    let (d1, d2) = (c[0] - c[1], c[1] - c[2]);
    let limit = c[2] - d2 * d2 / (d1 - d2);
    println!("CLα AR 4, M 0.5: {c:?}; differences {d1:.3e} {d2:.3e}; Richardson limit {limit:.4}");
    assert!(d1 > 0.0 && d2 > 0.0, "monotone");
    let rate = d2 / d1;
    assert!((0.4..0.6).contains(&rate), "first-order convergence, ratio {rate}");
}

/// At k → 0 the DLM tends to the steady vortex lattice, element by element.
#[test]
fn dlm_tends_to_vlm_as_k_goes_to_zero() {
    use dwt::aero::dlm::aic::normalwash_matrix;
    let mut s = Surface::rectangle(1.0, 3.0, 6, 8);
    s.sweep_le_deg = Some(30.0);
    s.tip_chord_m = 0.5;
    s.dihedral_deg = 5.0;
    let mesh = AeroMesh::new(&[s], Symmetry::Symmetric).unwrap();
    for kernel in [DlmKernel::Quartic, DlmKernel::Parabolic] {
        let d0 = normalwash_matrix(&mesh, 0.6, 0.0, 0.5, kernel).unwrap();
        let scale = d0.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let mut last = f64::INFINITY;
        for k in [1e-2, 1e-3, 1e-4] {
            let d = normalwash_matrix(&mesh, 0.6, k, 0.5, kernel).unwrap();
            let diff = (&d - &d0).iter().map(|v| v.norm()).fold(0.0, f64::max) / scale;
            println!("{kernel:?} k {k}: max |D(k) − D0| / max |D0| = {diff:.2e}");
            assert!(diff < last);
            last = diff;
        }
        assert!(last < 1e-3, "{kernel:?}: {last}");
    }
}

/// A half-span model with the symmetric image reproduces the full-span wing.
#[test]
fn half_span_symmetry_reproduces_the_full_span_mesh() {
    let full = {
        let mut s = Surface::rectangle(1.0, 4.0, 10, 20);
        s.root_le_m = [0.0, -2.0, 0.0];
        s.tip_le_offset_m = None;
        AeroMesh::new(&[s], Symmetry::None).unwrap()
    };
    let half = AeroMesh::new(&[Surface::rectangle(1.0, 2.0, 10, 10)], Symmetry::Symmetric).unwrap();
    for k in [0.0, 0.1, 0.5] {
        let a = rigid_coefficients(&full, 0.5, k, 0.5, 0.25, DlmKernel::Quartic).unwrap();
        let b = rigid_coefficients(&half, 0.5, k, 0.5, 0.25, DlmKernel::Quartic).unwrap();
        close(b.cl_pitch, a.cl_pitch, 1e-10);
        close(b.cm_pitch, a.cm_pitch, 1e-10);
        close(b.cl_plunge, a.cl_plunge, 1e-10);
    }
    // antisymmetric motion of a flat wing gives no net lift; the image lowers the local loads
    let anti = AeroMesh::new(&[Surface::rectangle(1.0, 2.0, 10, 10)], Symmetry::Antisymmetric).unwrap();
    let c = rigid_coefficients(&anti, 0.5, 0.0, 0.5, 0.25, DlmKernel::Quartic).unwrap();
    assert!(c.cl_pitch[0] > 0.0 && c.cl_pitch[0] < 4.0444 * 1.01 + 2.0);
}

#[test]
fn bad_flow_conditions_are_named() {
    let m = ar4();
    let e = rigid_coefficients(&m, 1.0, 0.1, 0.5, 0.25, DlmKernel::Quartic)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("mach = 1:") && e.contains("subsonic"), "{e}");
    let e = rigid_coefficients(&m, 0.5, -0.1, 0.5, 0.25, DlmKernel::Quartic)
        .unwrap_err()
        .to_string();
    assert!(e.contains("-0.1") && e.contains(">= 0"), "{e}");
}

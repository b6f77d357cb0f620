//! The doublet-lattice method against PanelAero's numbers (DESIGN.md §5): AR-4 rectangular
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
    for (k, cl) in [(0.1, [3.9551, 0.3577]), (0.5, [3.5004, 2.5469])] {
        let c = rigid_coefficients(&m, 0.5, k, 0.5, 0.25, DlmKernel::Parabolic).unwrap();
        println!("k {k}: CL {:?} CM {:?}", c.cl_pitch, c.cm_pitch);
        close(c.cl_pitch, cl, 5e-4);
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

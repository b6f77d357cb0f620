//! Time the AIC (normalwash matrix), its LU and the solve for the rigid pitch and plunge normalwash
//! of an 800-box wing at one (M, k), and print the pitch CL that solve gives (so the side-by-side
//! can check both codes did the same work):
//! `cargo run --release --example aic_timing -- [n_span n_chord kernel repeats]`. The side-by-side
//! with PanelAero is benches/aic_vs_panelaero.py, which runs this.

use dwt::aero::coefficients::rigid_pressures;
use dwt::aero::dlm::aic::normalwash_matrix;
use dwt::aero::dlm::{Aic, DlmKernel};
use dwt::aero::{AeroMesh, Surface, Symmetry};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let ns: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(40);
    let nc: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(20);
    let kernel = match args.get(3).map(|s| s.as_str()) {
        Some("parabolic") => DlmKernel::Parabolic,
        _ => DlmKernel::Quartic,
    };
    let repeats: usize = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(3);
    let mut s = Surface::rectangle(1.0, 4.0, nc, ns);
    s.root_le_m = [0.0, -2.0, 0.0];
    let mesh = if std::env::var_os("DWT_PAPER_PLATE").is_some() {
        let mut p = Surface::rectangle(2.54, 2.54, nc, ns);
        p.tip_chord_m = 1.27;
        p.tip_le_offset_m = Some(0.635);
        AeroMesh::new(&[p], Symmetry::Symmetric).expect("mesh")
    } else {
        AeroMesh::new(&[s], Symmetry::None).expect("mesh")
    };
    let nalgebra_lu = std::env::var_os("DWT_NALGEBRA_LU").is_some();
    let mut best = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut cl_pitch = dwt::aero::C64::new(0.0, 0.0);
    for _ in 0..repeats {
        let t0 = Instant::now();
        let mach: f64 = std::env::var("DWT_MACH")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0.5);
        let kk: f64 = std::env::var("DWT_K").ok().and_then(|s| s.parse().ok()).unwrap_or(0.1);
        let d = normalwash_matrix(&mesh, mach, kk, 0.5, kernel).expect("aic");
        let t1 = Instant::now();
        let aic = Aic::factor(&d, mach, kk).expect("lu");
        let t2 = Instant::now();
        // pitch about the quarter chord (x = 0.25 c) and plunge: two right-hand sides
        let cp = rigid_pressures(&mesh, &aic, 0.5, 0.25).expect("solve");
        let t3 = Instant::now();
        let s_m2 = mesh.area_m2();
        cl_pitch = mesh
            .boxes
            .iter()
            .enumerate()
            .map(|(i, b)| cp[(i, 0)] * (b.area_m2 * b.normal[2] / s_m2))
            .sum();
        if nalgebra_lu {
            let t = Instant::now();
            let lu = d.clone().lu();
            std::hint::black_box(&lu);
            eprintln!(
                "nalgebra LU {:.3} s (faer {:.3} s)",
                t.elapsed().as_secs_f64(),
                (t2 - t1).as_secs_f64()
            );
        }
        let a = (t1 - t0).as_secs_f64();
        let l = (t2 - t1).as_secs_f64();
        let so = (t3 - t2).as_secs_f64();
        if a + l + so < best.0 + best.1 + best.2 {
            best = (a, l, so);
        }
    }
    println!(
        "{{\"n_boxes\": {}, \"kernel\": \"{:?}\", \"aic_s\": {:.6}, \"lu_s\": {:.6}, \"solve_s\": {:.6}, \"total_s\": {:.6}, \"threads\": {}, \"cl_pitch\": [{:.10}, {:.10}]}}",
        mesh.n_boxes(),
        kernel,
        best.0,
        best.1,
        best.2,
        best.0 + best.1 + best.2,
        rayon::current_num_threads(),
        cl_pitch.re,
        cl_pitch.im
    );
}

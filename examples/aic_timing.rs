//! Time the AIC (normalwash matrix) and its LU for an 800-box wing at one (M, k):
//! `cargo run --release --example aic_timing -- [n_span n_chord kernel]`. The side-by-side with
//! PanelAero is benches/aic_vs_panelaero.py, which runs this.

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
    let mut best = (f64::INFINITY, f64::INFINITY);
    for _ in 0..repeats {
        let t0 = Instant::now();
        let mach: f64 = std::env::var("DWT_MACH")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0.5);
        let kk: f64 = std::env::var("DWT_K").ok().and_then(|s| s.parse().ok()).unwrap_or(0.1);
        let d = normalwash_matrix(&mesh, mach, kk, 0.5, kernel).expect("aic");
        let t1 = Instant::now();
        let aic = Aic::factor(&d, 0.5, 0.2).expect("lu");
        let t2 = Instant::now();
        std::hint::black_box(&aic);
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
        if a + l < best.0 + best.1 {
            best = (a, l);
        }
    }
    println!(
        "{{\"n_boxes\": {}, \"kernel\": \"{:?}\", \"aic_s\": {:.6}, \"lu_s\": {:.6}, \"total_s\": {:.6}, \"threads\": {}}}",
        mesh.n_boxes(),
        kernel,
        best.0,
        best.1,
        best.0 + best.1,
        rayon::current_num_threads()
    );
}

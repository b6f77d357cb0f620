//! Solve K φ = ω² M φ for the lowest modes from Matrix Market files written by
//! `dwt modes CASE --export-matrices DIR`, timing only the eigen solve (factorisation + block
//! Lanczos), for `benches/modes_vs_scipy.py`.
//!
//! `cargo run --release --example solve_mtx -- DIR [N_MODES] [REPEATS]` prints one JSON object.

use std::time::Instant;

use dwt::structure::fe::eigen::{lanczos, EigenSettings};
use dwt::structure::fe::matrix_market::from_matrix_market;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let dir = std::path::PathBuf::from(args.get(1).map(String::as_str).unwrap_or("."));
    let n_modes: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(20);
    let repeats: usize = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(5);
    let k = from_matrix_market(&std::fs::read_to_string(dir.join("K.mtx"))?)?;
    let m = from_matrix_market(&std::fs::read_to_string(dir.join("M.mtx"))?)?;
    let settings = EigenSettings::default();
    let mut best = f64::INFINITY;
    let mut pairs = None;
    for _ in 0..repeats.max(1) {
        let t0 = Instant::now();
        let p = lanczos::solve(&k, &m, n_modes, &settings)?;
        best = best.min(t0.elapsed().as_secs_f64());
        pairs = Some(p);
    }
    let p = pairs.expect("at least one run");
    let f: Vec<f64> = p
        .omega2
        .iter()
        .map(|w| w.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    println!(
        "{}",
        serde_json::json!({"n": k.n, "nnz": k.nnz(), "time_s": best, "frequencies_hz": f, "method": p.method, "iterations": p.iterations})
    );
    Ok(())
}

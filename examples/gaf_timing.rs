//! Time the GAF set of a case (default: the paper plate): `cargo run --release --example gaf_timing [CASE]`
//! (DWT_VERBOSE=1 also times every reduced frequency). benches/aic_vs_panelaero.py runs it.
use std::time::Instant;

fn main() {
    let case = std::env::args().nth(1).unwrap_or_else(|| "paper-plate".into());
    let lc = dwt::case::load(&case, &[]).expect("case");
    let a = dwt::pipeline::aero_section(&lc).expect("aero").clone();
    let modal = dwt::pipeline::modal_model(&lc).expect("modal");
    let n = a.n_modes.unwrap_or(modal.n_modes());
    let t = Instant::now();
    let solver =
        dwt::aero::model::dlm_solver(&a.surfaces, a.symmetry, a.kernel, a.b_ref_m(), &modal, n).expect("solver");
    let t_setup = t.elapsed().as_secs_f64();
    if std::env::var_os("DWT_VERBOSE").is_some() {
        for &k in &a.reduced_frequencies {
            let t = Instant::now();
            let aic =
                dwt::aero::dlm::aic::normalwash_matrix(&solver.mesh, a.mach[0], k, a.b_ref_m(), a.kernel).unwrap();
            let t1 = t.elapsed().as_secs_f64();
            std::hint::black_box(aic);
            let t = Instant::now();
            let _ = solver.q_at(a.mach[0], k).unwrap();
            eprintln!("k {k}: aic {t1:.4} s, q_at {:.4} s", t.elapsed().as_secs_f64());
        }
    }
    let t = Instant::now();
    let freqs: Vec<f64> = modal.modes.iter().take(n).map(|m| m.frequency_hz).collect();
    let set = solver.gaf_set(&a.mach, &a.reduced_frequencies, &freqs).expect("gaf");
    let t_gaf = t.elapsed().as_secs_f64();
    println!(
        "{{\"case\": \"{case}\", \"n_boxes\": {}, \"n_k\": {}, \"n_modes\": {}, \"setup_s\": {t_setup:.4}, \"gaf_set_s\": {t_gaf:.4}, \"total_s\": {:.4}}}",
        set.n_boxes,
        set.k.len(),
        set.n_modes,
        t_setup + t_gaf
    );
}

//! Flutter solution speed (issue targets): a 200-velocity p-k sweep of 10 modes under 50 ms, and the
//! whole `dwt flutter paper-plate` (FE modes, DLM GAFs, RFA, p-k + k + state space) under 5 s.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use dwt::flutter::{solve, FlutterInput, Method, StructuralMatrices};
use std::time::Duration;

fn pk_sweep(c: &mut Criterion) {
    let sets = vec!["aero.n_modes=10".to_string()];
    let lc = dwt::case::load("paper-plate", &sets).unwrap();
    let modal = dwt::pipeline::modal_model(&lc).unwrap();
    let gaf = dwt::pipeline::gaf_set_for(&lc, &modal).unwrap();
    let structure = StructuralMatrices::from_modal(&modal, gaf.n_modes);
    let mut settings = dwt::pipeline::flutter_settings(&lc).unwrap();
    settings.methods = vec![Method::Pk];
    assert_eq!((settings.velocities_m_s.len(), gaf.n_modes), (200, 10));
    let input = FlutterInput {
        structure: &structure,
        gaf: &gaf,
        rfa: None,
        settings: &settings,
    };
    let r = solve(&input, &|_, _, _| {}).unwrap();
    println!("p-k, 10 modes, 200 velocities: {}", r.results[0].summary());
    let mut g = c.benchmark_group("flutter");
    g.measurement_time(Duration::from_secs(10));
    g.bench_function("pk_200_velocities_10_modes", |b| {
        b.iter(|| black_box(solve(&input, &|_, _, _| {}).unwrap()))
    });
    g.finish();
}

fn whole_paper_plate(c: &mut Criterion) {
    let lc = dwt::case::load("paper-plate", &[]).unwrap();
    let mut g = c.benchmark_group("flutter");
    g.sample_size(10).measurement_time(Duration::from_secs(15));
    g.bench_function("dwt_flutter_paper_plate_whole", |b| {
        b.iter(|| black_box(dwt::pipeline::flutter(&lc, &|_, _, _| {}).unwrap().report))
    });
    g.finish();
}

criterion_group!(benches, pk_sweep, whole_paper_plate);
criterion_main!(benches);

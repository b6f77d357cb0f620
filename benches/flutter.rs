//! Flutter solution speed (issue targets): a 200-velocity p-k sweep of 10 modes under 50 ms, the whole
//! `dwt flutter paper-plate` (FE modes, DLM GAFs, RFA, p-k + k + state space) under 5 s, and the DWT loop's
//! frequency-domain flutter (4 EfI points, ideal actuation) within 2x of the reference p-k of the same truth,
//! both as a full p-k sweep of Q_dwt and as the neutral-point continuation the studies use.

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

fn dwt_loop_frequency(c: &mut Criterion) {
    use dwt::dwt_flutter::{loops, LoopSpec, Truth};
    use dwt::placement::{efi_placement, Candidates};
    let lc = dwt::case::load("paper-plate", &["aero.n_modes=10".to_string()]).unwrap();
    let modal = dwt::pipeline::modal_model(&lc).unwrap();
    let gaf = dwt::pipeline::gaf_set_for(&lc, &modal).unwrap();
    let settings = dwt::pipeline::flutter_settings(&lc).unwrap();
    let cand = Candidates::out_of_plane(&modal, None).unwrap();
    let truth = Truth::new(modal, gaf, &settings).unwrap();
    let pl = efi_placement(&cand, 4, 4).unwrap();
    let spec = LoopSpec::nominal(pl.node_ids(), 4);
    let eq = loops::equivalence(&truth, &cand, &spec).unwrap();
    let dwt_gaf = eq.dwt_gaf_set(&truth.gaf).unwrap();
    // both must find the loop's flutter, and agree: the timings compare the same answer
    let swept = truth.pk(&dwt_gaf, 0.0).unwrap().flutter.unwrap().velocity_m_s;
    let cont = loops::solve(&truth, &cand, &spec).unwrap().flutter_speed_m_s.unwrap();
    assert!((swept / cont - 1.0).abs() < 1e-6, "p-k {swept} vs continuation {cont}");
    println!(
        "DWT loop, 4 EfI points: {swept:.3} m/s (reference {:.3} m/s)",
        truth.start.velocity_m_s
    );
    let mut g = c.benchmark_group("dwt_loop_frequency");
    g.measurement_time(Duration::from_secs(10));
    g.bench_function("reference_pk_10_modes", |b| {
        b.iter(|| black_box(truth.pk(&truth.gaf, 0.0).unwrap()))
    });
    g.bench_function("dwt_pk_sweep_4_points", |b| {
        b.iter(|| {
            let g = loops::equivalence(&truth, &cand, &spec)
                .unwrap()
                .dwt_gaf_set(&truth.gaf)
                .unwrap();
            black_box(truth.pk(&g, 0.0).unwrap())
        })
    });
    g.bench_function("dwt_continuation_4_points", |b| {
        b.iter(|| black_box(loops::solve(&truth, &cand, &spec).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, pk_sweep, whole_paper_plate, dwt_loop_frequency);
criterion_main!(benches);

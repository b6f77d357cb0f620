//! The time-domain DWT loop: 10 s at 10 kHz on the paper plate (10 structural modes, 4 EfI points, the H∞
//! controller designed for them, 4-mode minimum-state aero), just below its flutter speed. The target is 200×
//! faster than real time; the bench prints the flops per step and the real-time factor, and checks the run
//! (a finite response that has decayed, as it must below flutter).

use criterion::{criterion_group, criterion_main, Criterion};
use dwt::case::loop_section::PlacementChoice;
use dwt::closed_loop::time_domain::{TimeLoop, TimeSettings, Velocity};
use dwt::closed_loop::{self, SignalPath};
use dwt::dwt_flutter::LoopSpec;
use dwt::pipeline::dwt_loop::{choose_points, loop_setup};

fn time_domain(c: &mut Criterion) {
    let s = loop_setup(&dwt::case::load("paper-plate", &[]).unwrap()).unwrap();
    let p = choose_points(&s, None, 4, 4, PlacementChoice::Efi).unwrap();
    let spec = LoopSpec::nominal(p.node_ids(), 4);
    let aero = s.loop_aero(4).unwrap();
    let (rig, design) = s.loop_controller(&spec).unwrap();
    let lin = closed_loop::controlled(
        &s.truth,
        &s.candidates,
        &spec,
        &aero,
        SignalPath::delay(0.0),
        &rig,
        &design.controller,
    )
    .unwrap();
    let mut tl = TimeLoop::new(&lin, Some(&design.discrete), 1e-4).unwrap();
    let v = 0.9 * s.truth.start.velocity_m_s;
    let n = 100_000;
    let settings = TimeSettings::default();
    // the run it times must be right: below flutter the plucked response decays
    let rec = tl.run(Velocity::Constant(v), n, &settings);
    let d = &rec.displacement_m;
    let (head, tail) = (
        d[..4000].iter().map(|x| x.abs()).fold(0.0, f64::max),
        d[d.len() - 4000..].iter().map(|x| x.abs()).fold(0.0, f64::max),
    );
    assert!(
        d.iter().all(|x| x.is_finite()) && tail < 1e-2 * head,
        "the loop must decay at 0.9 V_f: {head:e} → {tail:e}"
    );
    println!(
        "closed loop: {} plant states, controller order {}, modal stepping {:?}, {} flops per step",
        rig.modal.n_modes() * 2 + 4,
        design.order,
        tl.modal(),
        tl.flops_per_step()
    );
    let mut g = c.benchmark_group("closed_loop_time_domain");
    g.sample_size(20);
    g.bench_function("paper_plate_10s_at_10kHz_controlled", |b| {
        b.iter(|| std::hint::black_box(tl.run(Velocity::Constant(v), n, &settings).n_samples()))
    });
    g.finish();
    let t0 = std::time::Instant::now();
    let reps = 10;
    for _ in 0..reps {
        std::hint::black_box(tl.run(Velocity::Constant(v), n, &settings));
    }
    let per_run = t0.elapsed().as_secs_f64() / reps as f64;
    println!(
        "10 s of loop in {:.1} ms: {:.0}x faster than real time ({:.2} GFlop/s)",
        per_run * 1e3,
        10.0 / per_run,
        tl.flops_per_step() as f64 * n as f64 / per_run / 1e9
    );
}

criterion_group!(benches, time_domain);
criterion_main!(benches);

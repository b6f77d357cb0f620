//! The FMU family's doStep through the FMI layer's model interface (what fmi2DoStep runs after its state
//! checks): DwtLoop on the paper plate (10 truth modes, 4 points, H∞ controller, 10 kHz internal step) for
//! 1 s of simulated time in 1 ms communication steps, with every output read at each point; DwtAero and
//! DwtController one loop step at a time with their inputs set and outputs read, as a master drives them.
//! The target for DwtLoop is 200x faster than real time. The bench checks the run first: below flutter the
//! loop's plucked response decays.

use criterion::{criterion_group, criterion_main, Criterion};
use dwt::fmi::model::FmuModel;
use dwt::fmi::variables::Causality;
use std::hint::black_box;

fn model(r: &dwt::fmi::FmuResources) -> Box<dyn FmuModel> {
    let mut m = r.instantiate_model().unwrap();
    m.exit_initialization().unwrap();
    m
}

fn refs(m: &dyn FmuModel, c: Causality) -> Vec<u32> {
    m.variables()
        .variables
        .iter()
        .filter(|v| v.causality == c && v.name != "flow_velocity")
        .map(|v| v.value_reference)
        .collect()
}

fn family(c: &mut Criterion) {
    let lc = dwt::case::load("paper-plate", &[]).unwrap();
    let f = dwt::pipeline::fmu_family::fmu_family(&lc).unwrap();
    let step = f.info.step_s;
    let comm = 10.0 * step;
    let mut lp = model(&f.looped);
    let outs = refs(lp.as_ref(), Causality::Output);
    let mut y = vec![0.0; outs.len()];
    // the run it times must be right: at 0.9 x the reference speed (the start value) the pluck decays
    let u1 = lp.variables().by_name("point_displacement[1]").unwrap().value_reference;
    let mut first = 0.0f64;
    let mut last = 0.0f64;
    for k in 0..2000 {
        lp.do_step(comm).unwrap();
        let u = lp.get_value(u1).unwrap().abs();
        if k < 200 {
            first = first.max(u);
        }
        if k >= 1800 {
            last = last.max(u);
        }
    }
    assert!(
        last.is_finite() && last < 1e-2 * first,
        "DwtLoop must decay at 0.9 V_ref: {first:e} → {last:e}"
    );
    let mut g = c.benchmark_group("fmu_family");
    g.sample_size(20);
    // each sample starts from the pluck (a fresh instance, built outside the timing)
    g.bench_function("dwt_loop_1s_in_1ms_steps", |b| {
        b.iter_batched(
            || model(&f.looped),
            |mut lp| {
                for _ in 0..1000 {
                    lp.do_step(comm).unwrap();
                    lp.get_values(&outs, &mut y).unwrap();
                }
                black_box(y[0])
            },
            criterion::BatchSize::LargeInput,
        )
    });
    let mut aero = model(&f.aero);
    let a_in = refs(aero.as_ref(), Causality::Input);
    let a_out = refs(aero.as_ref(), Causality::Output);
    let mut ya = vec![0.0; a_out.len()];
    let mut k = 0u64;
    g.bench_function("dwt_aero_one_step", |b| {
        b.iter(|| {
            k += 1;
            for (i, vr) in a_in.iter().enumerate() {
                aero.set_value(*vr, 1e-4 * ((k + i as u64) % 7) as f64, dwt::fmi::model::Phase::Running)
                    .unwrap();
            }
            aero.get_values(&a_out, &mut ya).unwrap();
            aero.do_step(step).unwrap();
            black_box(ya[0])
        })
    });
    let mut ctl = model(&f.controller);
    let c_in = refs(ctl.as_ref(), Causality::Input);
    let c_out = refs(ctl.as_ref(), Causality::Output);
    let mut yc = vec![0.0; c_out.len()];
    g.bench_function("dwt_controller_one_step", |b| {
        b.iter(|| {
            k += 1;
            for (i, vr) in c_in.iter().enumerate() {
                ctl.set_value(*vr, ((k + i as u64) % 5) as f64 - 2.0, dwt::fmi::model::Phase::Running)
                    .unwrap();
            }
            ctl.get_values(&c_out, &mut yc).unwrap();
            ctl.do_step(step).unwrap();
            black_box(yc[0])
        })
    });
    g.finish();
    // the real-time factor of DwtLoop, measured the same way: best of 5 runs of 2 s from the pluck (a single
    // run on this VM varies by tens of percent; criterion's median above is the other robust figure)
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let mut lp = model(&f.looped);
        let t0 = std::time::Instant::now();
        for _ in 0..2000 {
            lp.do_step(comm).unwrap();
            lp.get_values(&outs, &mut y).unwrap();
        }
        best = best.min(t0.elapsed().as_secs_f64() / 2.0);
    }
    println!(
        "DwtLoop: 1 s of simulated time ({} loop steps, {} outputs read per 1 ms) in {:.2} ms (best of 5): {:.0}x faster than real time",
        (1.0 / step).round(),
        outs.len(),
        best * 1e3,
        1.0 / best
    );
}

criterion_group!(benches, family);
criterion_main!(benches);

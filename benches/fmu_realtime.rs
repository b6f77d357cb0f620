//! Real-time figures of the three FMUs a hardware-in-the-loop target runs (DwtAero, DwtController, DwtLoop of
//! the paper plate's family), through the C ABI as an importer calls them:
//!
//! 1. the distribution of one fmi2DoStep's wall time over 10^6 steps of h = 1e-4 s (a 10 kHz loop, steps run
//!    back to back), each step with every input set before and every output read after (outside the timing):
//!    median, p99.9 and maximum, next to the 100 µs budget of a 10 kHz tick. Exits non-zero when a p99.9
//!    breaks the budget (the maximum is printed: a preempted step on a shared VM says nothing of the code);
//! 2. no slowdown over a long run: DwtLoop at its start velocity (0.9 x the reference flutter speed) decays
//!    for 10 minutes of simulated time in 1 ms steps; the wall time per simulated second of every minute
//!    must stay within a factor 3 of the fastest minute's. The pluck is DECAY_PLUCK_M: the loop is linear,
//!    so this is the tail of a decay from the default 1 mm pluck some 10 minutes later, and its states
//!    cross the subnormal range (below 2.2e-308) in the last minutes. Without fmi2DoStep's flush to zero
//!    they would stay there, nonzero and slow; with it the displacement at 600 s is exactly 0.
//!
//! `cargo bench --bench fmu_realtime`

#[path = "../tests/it/common/family.rs"]
mod family;

use dwt::fmi::variables::Causality;
use family::{drive, realtime_three, AbiFmu};
use std::time::Instant;

const STEPS: usize = 1_000_000;
const BUDGET_S: f64 = 100e-6;
const SLOWDOWN_FACTOR: f64 = 3.0;
/// Pluck of the long decay (m): 1 mm decays to ~3e-147 m in 600 s on the paper plate (measured by this
/// bench with the default pluck), so from 1e-190 m the slowest mode leaves the normal range (2.2e-308)
/// within the 10 minutes, the faster modes long before.
const DECAY_PLUCK_M: f64 = 1e-190;
/// Wall time given to the control run without the flush (s).
const CONTROL_WALL_S: f64 = 30.0;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let k = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[k - 1]
}

/// Wall time of each of STEPS doSteps (s), inputs set before and outputs read after each.
fn step_times(fmu: &AbiFmu, step: f64) -> Vec<f64> {
    let ins = fmu.refs(Causality::Input);
    let outs = fmu.refs(Causality::Output);
    let mut u = vec![0.0; ins.len()];
    let mut y = vec![0.0; outs.len()];
    let mut times = vec![0.0; STEPS];
    for (k, dt) in times.iter_mut().enumerate() {
        for (i, x) in u.iter_mut().enumerate() {
            *x = drive(k as u64, i);
        }
        assert_eq!(fmu.set(&ins, &u), 0);
        let t0 = Instant::now();
        let status = fmu.step(k as f64 * step, step);
        *dt = t0.elapsed().as_secs_f64();
        assert_eq!(status, 0, "step {k}");
        assert_eq!(fmu.get(&outs, &mut y), 0);
    }
    assert!(y.iter().all(|v| v.is_finite()));
    times
}

/// Wall time per simulated second of each minute of a 10-minute decay of DwtLoop, in 1 ms steps.
fn minutes_of_decay(fmu: &AbiFmu) -> (Vec<f64>, f64) {
    let d1 = fmu.vr("point_displacement[1]");
    let h = 1e-3;
    let per_minute = 60_000;
    let mut minutes = Vec::new();
    let mut y = [0.0];
    let mut k = 0u64;
    for _ in 0..10 {
        let t0 = Instant::now();
        for _ in 0..per_minute {
            assert_eq!(fmu.step(k as f64 * h, h), 0, "decay step {k}");
            k += 1;
        }
        minutes.push(t0.elapsed().as_secs_f64() / 60.0);
    }
    assert_eq!(fmu.get(&[d1], &mut y), 0);
    (minutes, y[0])
}

/// The control: the same decay through the model API (what fmi2DoStep runs, without its flush to zero),
/// in chunks of 10 s of simulated time until CONTROL_WALL_S of wall time: (end of chunk s, wall time per
/// simulated second).
fn decay_without_flush(res: &dwt::fmi::FmuResources) -> Vec<(f64, f64)> {
    use dwt::fmi::model::Phase;
    let mut m = res.instantiate_model().unwrap();
    let vr = m.variables().by_name("disturbance_m").unwrap().value_reference;
    m.set_value(vr, DECAY_PLUCK_M, Phase::BeforeInitialization).unwrap();
    m.exit_initialization().unwrap();
    let (mut out, mut wall, mut t) = (Vec::new(), 0.0, 0.0);
    while wall < CONTROL_WALL_S && t < 600.0 - 1e-9 {
        let t0 = Instant::now();
        for _ in 0..10_000 {
            m.do_step(1e-3).unwrap();
        }
        let dt = t0.elapsed().as_secs_f64();
        wall += dt;
        t += 10.0;
        out.push((t, dt / 10.0));
    }
    out
}

fn main() {
    let (fmus, step) = realtime_three();
    assert!((step - 1e-4).abs() < 1e-12, "the family runs at 10 kHz");
    let mut broken = Vec::new();
    println!(
        "one fmi2DoStep of h = {step} s, {STEPS} steps each (budget {:.0} µs):",
        BUDGET_S * 1e6
    );
    for (name, res) in &fmus {
        let fmu = AbiFmu::new(res, name);
        let mut t = step_times(&fmu, step);
        t.sort_by(f64::total_cmp);
        let (median, p999, max) = (percentile(&t, 0.5), percentile(&t, 0.999), t[t.len() - 1]);
        println!(
            "  {name:<14} median {:8.3} µs   p99.9 {:8.3} µs   max {:9.1} µs   ({:.0}x under budget at p99.9)",
            median * 1e6,
            p999 * 1e6,
            max * 1e6,
            BUDGET_S / p999
        );
        if p999 > BUDGET_S {
            broken.push(format!(
                "{name}: p99.9 {:.1} µs over the {:.0} µs budget",
                p999 * 1e6,
                BUDGET_S * 1e6
            ));
        }
    }
    let looped = &fmus.iter().find(|(n, _)| *n == "DwtLoop").expect("DwtLoop").1;
    let fmu = AbiFmu::with_start(looped, "decay", &[("disturbance_m", DECAY_PLUCK_M)]);
    let (minutes, last_u) = minutes_of_decay(&fmu);
    println!(
        "DwtLoop decaying below flutter from a {DECAY_PLUCK_M:e} m pluck, 1 ms steps: wall time per simulated second in each minute (ms):"
    );
    println!(
        "  {}   (point_displacement[1] at 600 s: {last_u:e} m)",
        minutes
            .iter()
            .map(|m| format!("{:.2}", m * 1e3))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let fastest = minutes.iter().copied().fold(f64::INFINITY, f64::min);
    let slowest = minutes.iter().copied().fold(0.0, f64::max);
    println!(
        "  slowest / fastest minute = {:.2} (bound {SLOWDOWN_FACTOR}); first {:.2} ms, last {:.2} ms",
        slowest / fastest,
        minutes[0] * 1e3,
        minutes[9] * 1e3
    );
    let control = decay_without_flush(looped);
    let worst = control.iter().map(|c| c.1).fold(0.0, f64::max);
    println!(
        "  control without the flush (model API), ms per simulated second in 10 s chunks up to {} s: {}",
        control.last().map_or(0.0, |c| c.0),
        control
            .iter()
            .map(|c| format!("{:.1}", c.1 * 1e3))
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!(
        "  slowest control chunk / fastest flushed minute = {:.1}",
        worst / fastest
    );
    if slowest > SLOWDOWN_FACTOR * fastest {
        broken.push(format!(
            "DwtLoop slowed down over the decay: {:.2} x (bound {SLOWDOWN_FACTOR})",
            slowest / fastest
        ));
    }
    if !broken.is_empty() {
        for b in &broken {
            eprintln!("fmu_realtime: {b}");
        }
        std::process::exit(1);
    }
}

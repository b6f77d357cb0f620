//! Real-time figures of the three FMUs a hardware-in-the-loop target runs (DwtAero, DwtController, DwtLoop of
//! the paper plate's family), through the C ABI as an importer calls them:
//!
//! 1. the distribution of one fmi2DoStep's wall time over 10^6 steps of h = 1e-4 s (a 10 kHz loop, steps run
//!    back to back), each step with every input set before and every output read after (outside the timing):
//!    median, p99.9 and maximum, next to the 100 µs budget of a 10 kHz tick. Exits non-zero when a p99.9
//!    breaks the budget (the maximum is printed: a preempted step on a shared VM says nothing of the code);
//! 2. no slowdown over a long run: DwtLoop at its start velocity (0.9 x the reference flutter speed) decays
//!    from the pluck for 10 minutes of simulated time in 1 ms steps, into the range where the states would
//!    be subnormal without fmi2DoStep's flush-to-zero; the wall time per simulated second of every minute
//!    must stay within a factor 3 of the fastest minute's.
//!
//! `cargo bench --bench fmu_realtime`

#[path = "../tests/common/family.rs"]
mod family;

use dwt::fmi::variables::Causality;
use family::{drive, realtime_three, AbiFmu};
use std::time::Instant;

const STEPS: usize = 1_000_000;
const BUDGET_S: f64 = 100e-6;
const SLOWDOWN_FACTOR: f64 = 3.0;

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
    let fmu = AbiFmu::new(looped, "decay");
    let (minutes, last_u) = minutes_of_decay(&fmu);
    println!("DwtLoop decaying below flutter, 1 ms steps: wall time per simulated second in each minute (ms):");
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

//! doStep of DwtRig through the C ABI, as a master calls it: 10 modes, 4 exciters, 10 kHz
//! internal step. Prints the real-time factor and the flops per internal step, so the achieved
//! rate can be held against the machine's. Also fmi2GetFMUstate + fmi2SetFMUstate, which masters
//! that roll back call every step. Every status is checked (assert, not debug_assert): a call that
//! failed would otherwise look like a speed-up.

#[path = "../tests/it/common/mod.rs"]
mod common;

use common::{fmu_dir, LogSink};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use dwt::fmi::ffi::*;
use dwt::fmi::types::*;
use std::time::Instant;

struct Rig {
    c: fmi2Component,
    inputs: Vec<u32>,
    outputs: Vec<u32>,
    t: f64,
    _fd: common::FmuDir,
    _sink: Box<LogSink>,
}

fn rig() -> Rig {
    let fd = fmu_dir("paper-plate", &["structure.n_modes=10", "rig.internal_step_s=1e-4"]);
    let sink = Box::new(LogSink::default());
    let c = common::instantiate_raw(&fd, &sink, "bench", &fd.guid);
    assert!(!c.is_null(), "{}", sink.dump());
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
    }
    let vars = &fd.interface.variables;
    let inputs = (1..=4)
        .map(|i| {
            vars.by_name(&format!("amplifier_voltage[{i}]"))
                .unwrap()
                .value_reference
        })
        .collect();
    let outputs = vars.outputs().map(|v| v.value_reference).collect();
    Rig {
        c,
        inputs,
        outputs,
        t: 0.0,
        _fd: fd,
        _sink: sink,
    }
}

impl Rig {
    /// One master cycle: set the 4 voltages, step, read all 20 outputs. Returns the three
    /// statuses beside an output, so the timed loop checks them at a cost of one compare.
    fn cycle(&mut self, h: f64) -> (fmi2Status, f64) {
        let u = [0.3 * (self.t * 60.0).sin(), 0.1, -0.2, 0.05];
        let mut y = [f64::NAN; 20];
        let s = unsafe {
            fmi2SetReal(self.c, self.inputs.as_ptr(), 4, u.as_ptr())
                | fmi2DoStep(self.c, self.t, h, 1)
                | fmi2GetReal(self.c, self.outputs.as_ptr(), self.outputs.len(), y.as_mut_ptr())
        };
        self.t += h;
        (s, y[12])
    }

    /// A cycle whose statuses must all be fmi2OK (OK = 0, so their OR is 0 only if all are).
    fn checked_cycle(&mut self, h: f64) -> f64 {
        let (s, y) = self.cycle(h);
        assert_eq!(s, 0, "a call failed at t = {}", self.t);
        assert!(y.is_finite());
        y
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// Wall time per cycle over one warm second after a warm-up, as criterion measures it.
fn real_time_factor(h: f64) -> (f64, f64) {
    let mut r = rig();
    let warm = Instant::now();
    while warm.elapsed().as_secs_f64() < 0.5 {
        black_box(r.checked_cycle(h));
    }
    let n = 2_000_000usize;
    let t0 = Instant::now();
    for _ in 0..n {
        black_box(r.checked_cycle(h));
    }
    let per = t0.elapsed().as_secs_f64() / n as f64;
    (per, h / per)
}

fn bench(c: &mut Criterion) {
    let (nx, nu, ny) = (2 * 10 + 4, 4, 20);
    // State update x ← A_d x + B_d u per (lifted) step, outputs y = C x per communication step.
    let flops_state = 2 * nx * (nx + nu);
    let flops_out = 2 * ny * nx;
    let mut g = c.benchmark_group("DwtRig doStep, 10 modes, 4 exciters, 10 kHz internal step");
    for (label, h) in [
        ("h = 0.1 ms (1 internal step)", 1e-4),
        ("h = 1 ms (10 internal steps)", 1e-3),
    ] {
        let mut r = rig();
        g.bench_function(label, |b| b.iter(|| black_box(r.checked_cycle(h))));
    }
    {
        let mut r = rig();
        g.bench_function("doStep alone, h = 0.1 ms", |b| {
            b.iter(|| {
                let s = unsafe { fmi2DoStep(r.c, r.t, 1e-4, 1) };
                assert_eq!(s, 0, "fmi2DoStep failed at t = {}", r.t);
                r.t += 1e-4;
                black_box(s)
            })
        });
    }
    {
        // A rolling-back master: take the state into one reused handle, then restore it.
        let mut r = rig();
        for _ in 0..100 {
            r.checked_cycle(1e-4);
        }
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(unsafe { fmi2GetFMUstate(r.c, &mut state) }, 0);
        let mut size = 0usize;
        assert_eq!(unsafe { fmi2SerializedFMUstateSize(r.c, state, &mut size) }, 0);
        eprintln!("DwtRig FMU state: {size} bytes serialized");
        g.bench_function("fmi2GetFMUstate + fmi2SetFMUstate", |b| {
            b.iter(|| {
                let s = unsafe { fmi2GetFMUstate(r.c, &mut state) | fmi2SetFMUstate(r.c, state) };
                assert_eq!(s, 0, "get/set FMU state failed");
                black_box(s)
            })
        });
        // The restored state goes on stepping from where it was taken.
        r.checked_cycle(1e-4);
    }
    g.finish();
    for h in [1e-4, 1e-3] {
        let (per, rtf) = real_time_factor(h);
        eprintln!(
            "communication step {:>6.1e} s: {:>8.1} ns per set+doStep+get cycle, real-time factor {:>8.0}x \
             ({} flops per internal-step state update + {} per output read; {:.2} GFLOP/s achieved)",
            h,
            per * 1e9,
            rtf,
            flops_state,
            flops_out,
            (flops_state + flops_out) as f64 / per * 1e-9
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

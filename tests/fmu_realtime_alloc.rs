//! No heap allocation inside a real-time cycle: after a warm-up, N cycles of fmi2SetReal (every input),
//! fmi2DoStep (one loop step, 10 kHz) and fmi2GetReal (every output) on DwtAero, DwtController and DwtLoop
//! allocate nothing. Counted by a global allocator that counts this thread's calls while switched on.

#[path = "it/common/family.rs"]
mod family;

use dwt::fmi::variables::Causality;
use family::{drive, realtime_three, AbiFmu};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    if ON.try_with(|c| c.get()).unwrap_or(false) {
        let _ = COUNT.try_with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: every call goes to the system allocator unchanged; the counter only reads and writes
// const-initialised thread locals (no allocation of its own).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        System.alloc(l)
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        count();
        System.alloc_zeroed(l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        System.realloc(p, l, n)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l)
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> u64 {
    COUNT.with(|n| n.set(0));
    ON.with(|c| c.set(true));
    f();
    ON.with(|c| c.set(false));
    COUNT.with(|n| n.get())
}

#[test]
fn the_counter_sees_an_allocation() {
    // the instrument itself works: a Vec with capacity allocates once
    assert_eq!(
        allocations(|| drop(std::hint::black_box(Vec::<f64>::with_capacity(8)))),
        1
    );
}

#[test]
fn set_do_step_get_allocate_nothing_after_warm_up() {
    let (fmus, step) = realtime_three();
    for (name, res) in &fmus {
        let fmu = AbiFmu::new(res, name);
        let ins = fmu.refs(Causality::Input);
        let outs = fmu.refs(Causality::Output);
        let v_ref = fmu
            .interface
            .variables
            .by_name("flow_velocity")
            .map(|v| (v.value_reference, v.start.unwrap()));
        let mut u = vec![0.0; ins.len()];
        let mut y = vec![0.0; outs.len()];
        let mut cycle = |k: u64| {
            for (i, x) in u.iter_mut().enumerate() {
                *x = drive(k, i);
            }
            assert_eq!(fmu.set(&ins, &u), 0);
            if let Some((vr, v0)) = v_ref {
                assert_eq!(fmu.set(&[vr], &[v0 * (1.0 + 1e-3 * drive(k, 0))]), 0);
            }
            assert_eq!(fmu.step(k as f64 * step, step), 0, "{name} step {k}");
            assert_eq!(fmu.get(&outs, &mut y), 0);
        };
        for k in 0..1000 {
            cycle(k);
        }
        let n = allocations(|| {
            for k in 1000..11_000 {
                cycle(k);
            }
        });
        assert_eq!(n, 0, "{name}: {n} allocations in 10 000 cycles");
        assert!(y.iter().all(|v| v.is_finite()), "{name}");
    }
}

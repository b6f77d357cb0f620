//! The C ABI driven in-process, as an importer would: state machine, bad input, separate
//! instances, FMU state round trips. (The Python suite does the same through fmpy.)

mod common;

use common::{fmu_dir, LogSink};
use dwt::fmi::ffi::*;
use dwt::fmi::types::*;
use std::ptr::null_mut;

const OK: fmi2Status = 0;
const ERROR: fmi2Status = 3;

struct Inst {
    c: fmi2Component,
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

fn instantiate(fd: &common::FmuDir, sink: &LogSink, guid: &str) -> Option<Inst> {
    let c = common::instantiate_raw(fd, sink, "test", guid);
    (!c.is_null()).then_some(Inst { c })
}

fn init(i: &Inst) {
    unsafe {
        assert_eq!(fmi2SetupExperiment(i.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(i.c), OK);
        assert_eq!(fmi2ExitInitializationMode(i.c), OK);
    }
}

fn get(i: &Inst, vr: u32) -> f64 {
    let mut v = f64::NAN;
    assert_eq!(unsafe { fmi2GetReal(i.c, &vr, 1, &mut v) }, OK);
    v
}

fn set(i: &Inst, vr: u32, v: f64) -> fmi2Status {
    unsafe { fmi2SetReal(i.c, &vr, 1, &v) }
}

fn step(i: &Inst, t: f64, h: f64) -> fmi2Status {
    unsafe { fmi2DoStep(i.c, t, h, 1) }
}

#[test]
fn wrong_guid_and_missing_resources_are_refused_with_a_message() {
    let fd = fmu_dir("paper-plate", &[]);
    let sink = LogSink::default();
    assert!(instantiate(&fd, &sink, "{00000000-0000-0000-0000-000000000000}").is_none());
    assert!(sink.contains("GUID mismatch"), "{}", sink.dump());
    std::fs::remove_dir_all(fd.resources()).unwrap();
    let sink = LogSink::default();
    assert!(instantiate(&fd, &sink, &fd.guid).is_none());
    assert!(sink.contains("does not exist"), "{}", sink.dump());
}

#[test]
fn illegal_call_sequence_is_logged_and_state_kept() {
    let fd = fmu_dir("paper-plate", &[]);
    let sink = LogSink::default();
    let i = instantiate(&fd, &sink, &fd.guid).unwrap();
    assert_eq!(step(&i, 0.0, 1e-4), ERROR);
    assert!(sink.contains("Illegal call sequence"), "{}", sink.dump());
    // Still Instantiated: initialization goes on normally.
    init(&i);
    assert_eq!(step(&i, 0.0, 1e-4), OK);
}

#[test]
fn bad_steps_and_values_get_fmi2error_naming_the_problem() {
    let fd = fmu_dir("paper-plate", &[]);
    let v1 = fd.vr("amplifier_voltage[1]");
    type Call = Box<dyn Fn(&Inst) -> fmi2Status>;
    let cases: Vec<(&str, Call)> = vec![
        ("must be > 0 but was 0", Box::new(|i| step(i, 0.0, 0.0))),
        ("must be > 0 but was -0.001", Box::new(|i| step(i, 0.0, -1e-3))),
        (
            "must be the current time 0 but was 0.5",
            Box::new(|i| step(i, 0.5, 1e-4)),
        ),
        (
            "not a whole multiple of internal_step_s",
            Box::new(|i| step(i, 0.0, 1.5e-4)),
        ),
        ("amplifier_voltage[1] = NaN", Box::new(move |i| set(i, v1, f64::NAN))),
        (
            "amplifier_voltage[1] = inf",
            Box::new(move |i| set(i, v1, f64::INFINITY)),
        ),
        ("unknown value reference 9999", Box::new(|i| set(i, 9999, 1.0))),
        ("exciter_force[1] is an output", Box::new(|i| set(i, 18, 1.0))),
        ("fixed parameter", Box::new(|i| set(i, 1, 2e-4))),
    ];
    for (needle, call) in cases {
        let sink = LogSink::default();
        let i = instantiate(&fd, &sink, &fd.guid).unwrap();
        init(&i);
        assert_eq!(call(&i), ERROR, "{needle}");
        assert!(sink.contains(needle), "expected '{needle}' in:\n{}", sink.dump());
        // After an error, reset brings the instance back to a usable state.
        assert_eq!(unsafe { fmi2Reset(i.c) }, OK);
        init(&i);
        assert_eq!(step(&i, 0.0, 1e-3), OK);
    }
}

#[test]
fn out_of_range_parameters_are_refused_before_initialization() {
    let fd = fmu_dir("paper-plate", &[]);
    for (name, value, needle) in [
        (
            "exciter[1].resistance_ohm",
            -0.5,
            "exciter[1].resistance_ohm = -0.5 must be > 0",
        ),
        (
            "exciter[2].inductance_h",
            0.0,
            "exciter[2].inductance_h = 0 must be > 0",
        ),
        ("internal_step_s", 0.0, "internal_step_s = 0"),
    ] {
        let sink = LogSink::default();
        let i = instantiate(&fd, &sink, &fd.guid).unwrap();
        assert_eq!(set(&i, fd.vr(name), value), ERROR);
        assert!(sink.contains(needle), "expected '{needle}' in:\n{}", sink.dump());
    }
}

#[test]
fn two_instances_keep_separate_state() {
    let fd = fmu_dir("paper-plate", &[]);
    let (s1, s2) = (LogSink::default(), LogSink::default());
    let a = instantiate(&fd, &s1, &fd.guid).unwrap();
    let b = instantiate(&fd, &s2, &fd.guid).unwrap();
    init(&a);
    init(&b);
    let (v1, f1) = (fd.vr("amplifier_voltage[1]"), fd.vr("exciter_force[1]"));
    assert_eq!(set(&a, v1, 1.0), OK);
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(step(&a, t, 1e-3), OK);
        assert_eq!(step(&b, t, 1e-3), OK);
        t += 1e-3;
    }
    assert!(get(&a, f1).abs() > 1.0);
    assert_eq!(get(&b, f1), 0.0);
}

#[test]
fn changed_resistance_sets_the_dc_current() {
    // DC coil current is G_V V / R whatever the structure (exact at DC).
    let fd = fmu_dir("paper-plate", &[]);
    let sink = LogSink::default();
    let i = instantiate(&fd, &sink, &fd.guid).unwrap();
    assert_eq!(set(&i, fd.vr("exciter[1].resistance_ohm"), 1.04), OK);
    init(&i);
    assert_eq!(set(&i, fd.vr("amplifier_voltage[1]"), 2.0), OK);
    for k in 0..8000 {
        assert_eq!(step(&i, k as f64 * 1e-3, 1e-3), OK);
    }
    let current = get(&i, fd.vr("coil_current[1]"));
    assert!((current - 2.0 / 1.04).abs() < 1e-4, "I = {current}");
}

#[test]
fn fmu_state_round_trips_reproduce_the_trajectory() {
    let fd = fmu_dir("paper-plate", &[]);
    let sink = LogSink::default();
    let i = instantiate(&fd, &sink, &fd.guid).unwrap();
    init(&i);
    let (v1, d2) = (fd.vr("amplifier_voltage[1]"), fd.vr("point_displacement[2]"));
    assert_eq!(set(&i, v1, 0.5), OK);
    for k in 0..50 {
        assert_eq!(step(&i, k as f64 * 1e-3, 1e-3), OK);
    }
    let mut s: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(i.c, &mut s) }, OK);
    let mut size = 0usize;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(i.c, s, &mut size) }, OK);
    let mut bytes = vec![0 as libc::c_char; size];
    assert_eq!(unsafe { fmi2SerializeFMUstate(i.c, s, bytes.as_mut_ptr(), size) }, OK);
    let run = |from: f64| {
        let mut out = Vec::new();
        for k in 0..50 {
            assert_eq!(step(&i, from + k as f64 * 1e-3, 1e-3), OK);
            out.push(get(&i, d2));
        }
        out
    };
    let first = run(0.05);
    assert_eq!(unsafe { fmi2SetFMUstate(i.c, s) }, OK);
    assert_eq!(run(0.05), first);
    let mut s2: fmi2FMUstate = null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(i.c, bytes.as_ptr(), size, &mut s2) },
        OK
    );
    assert_eq!(unsafe { fmi2SetFMUstate(i.c, s2) }, OK);
    assert_eq!(run(0.05), first);
    assert_eq!(unsafe { fmi2FreeFMUstate(i.c, &mut s) }, OK);
    assert!(s.is_null());
    assert_eq!(unsafe { fmi2SetFMUstate(i.c, 1usize as fmi2FMUstate) }, ERROR);
    assert!(
        sink.contains("was not made by this instance or was freed"),
        "{}",
        sink.dump()
    );
}

#[test]
fn null_and_foreign_instances_are_refused_without_a_crash() {
    let mut junk = [0u64; 64];
    unsafe {
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 1e-3, 0), ERROR);
        assert_eq!(fmi2DoStep(junk.as_mut_ptr() as fmi2Component, 0.0, 1e-3, 0), ERROR);
        fmi2FreeInstance(null_mut());
        assert!(fmi2Instantiate(null_mut(), 1, null_mut(), null_mut(), std::ptr::null(), 0, 0).is_null());
    }
}

//! The C ABI driven in-process, as an importer would: state machine, bad input, separate
//! instances, FMU state round trips. (The Python suite does the same through fmpy.)

use crate::common;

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
fn illegal_call_sequence_is_logged_and_leaves_the_error_state() {
    // The documented policy: any fmi2Error, an illegal call included, leaves the instance in
    // Error, where setup and steps are refused until fmi2Reset.
    let fd = fmu_dir("paper-plate", &[]);
    let sink = LogSink::default();
    let i = instantiate(&fd, &sink, &fd.guid).unwrap();
    assert_eq!(step(&i, 0.0, 1e-4), ERROR);
    assert!(
        sink.contains("fmi2DoStep: Illegal call sequence (the instance is in state Instantiated)"),
        "{}",
        sink.dump()
    );
    assert_eq!(unsafe { fmi2SetupExperiment(i.c, 0, 0.0, 0.0, 0, 0.0) }, ERROR);
    assert!(
        sink.contains("fmi2SetupExperiment: Illegal call sequence (the instance is in state Error)"),
        "{}",
        sink.dump()
    );
    assert_eq!(unsafe { fmi2Reset(i.c) }, OK);
    init(&i);
    assert_eq!(step(&i, 0.0, 1e-4), OK);
}

#[test]
fn a_step_past_stop_time_is_an_error_naming_both_times() {
    let fd = fmu_dir("paper-plate", &[]);
    let sink = LogSink::default();
    let i = instantiate(&fd, &sink, &fd.guid).unwrap();
    unsafe {
        assert_eq!(fmi2SetupExperiment(i.c, 0, 0.0, 0.0, 1, 0.01), OK);
        assert_eq!(fmi2EnterInitializationMode(i.c), OK);
        assert_eq!(fmi2ExitInitializationMode(i.c), OK);
    }
    // Ten 1 ms steps end at 0.01 (to rounding: t + h accumulates 1e-3 ten times), which is legal.
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(step(&i, t, 1e-3), OK, "{}", sink.dump());
        t += 1e-3;
    }
    assert_eq!(step(&i, t, 1e-3), ERROR);
    assert!(sink.contains("ends at 0.011"), "{}", sink.dump());
    assert!(sink.contains("past stopTime = 0.01 s"), "{}", sink.dump());
    // Without a defined stop time the same steps go on.
    assert_eq!(unsafe { fmi2Reset(i.c) }, OK);
    init(&i);
    for k in 0..11 {
        assert_eq!(step(&i, k as f64 * 1e-3, 1e-3), OK);
    }
}

#[test]
fn a_freed_or_foreign_instance_is_never_touched() {
    let fd = fmu_dir("paper-plate", &[]);
    let sink = LogSink::default();
    let a = common::instantiate_raw(&fd, &sink, "a", &fd.guid);
    unsafe { fmi2FreeInstance(a) };
    let b = instantiate(&fd, &sink, &fd.guid).unwrap();
    unsafe {
        fmi2FreeInstance(a); // double free: refused, and b lives on
        assert_eq!(fmi2DoStep(a, 0.0, 1e-3, 1), ERROR);
        let mut garbage = [0xa5u8; 4096];
        assert_eq!(fmi2Reset(garbage.as_mut_ptr().add(8) as fmi2Component), ERROR);
        fmi2FreeInstance(garbage.as_mut_ptr() as fmi2Component);
    }
    init(&b);
    assert_eq!(step(&b, 0.0, 1e-3), OK);
}

#[test]
fn every_parameter_declares_its_min_and_the_min_is_accepted() {
    // A master reads the bounds from the model description: 0 where 0 is accepted, else the smallest
    // normal double ("> 0" in effect, said in the description too), which is accepted while 0 is not.
    let fd = fmu_dir("paper-plate", &[]);
    let (mut zero, mut positive) = (0, 0);
    for v in fd.interface.variables.variables.iter() {
        if v.causality != dwt::fmi::variables::Causality::Parameter {
            continue;
        }
        let min = v.min.unwrap_or_else(|| panic!("{} declares no min", v.name));
        let sink = LogSink::default();
        let i = instantiate(&fd, &sink, &fd.guid).unwrap();
        assert_eq!(
            set(&i, v.value_reference, min),
            OK,
            "{} = min {min}: {}",
            v.name,
            sink.dump()
        );
        if min == 0.0 {
            zero += 1;
        } else {
            assert_eq!(min, f64::MIN_POSITIVE, "{}", v.name);
            assert!(v.description.contains("> 0"), "{}: {}", v.name, v.description);
            assert_eq!(unsafe { fmi2Reset(i.c) }, OK);
            assert_eq!(set(&i, v.value_reference, 0.0), ERROR, "{}", v.name);
            assert!(
                sink.contains(&format!("{} = 0: must be > 0", v.name)),
                "{}",
                sink.dump()
            );
            positive += 1;
        }
    }
    // damping and stiffness of 4 exciters and the pluck; internal_step_s and 5 x 4 exciter parameters
    assert_eq!((zero, positive), (2 * 4 + 1, 1 + 5 * 4));
}

#[test]
fn bad_steps_and_values_get_fmi2error_naming_the_problem() {
    let fd = fmu_dir("paper-plate", &[]);
    let v1 = fd.vr("amplifier_voltage[1]");
    let force1 = fd.vr("exciter_force[1]");
    let step_vr = fd.vr("internal_step_s");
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
        ("exciter_force[1] is an output", Box::new(move |i| set(i, force1, 1.0))),
        ("fixed parameter", Box::new(move |i| set(i, step_vr, 2e-4))),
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
            "exciter[1].resistance_ohm = -0.5: must be > 0",
        ),
        (
            "exciter[2].inductance_h",
            0.0,
            "exciter[2].inductance_h = 0: must be > 0",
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

fn serialized(i: &Inst, s: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0usize;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(i.c, s, &mut size) }, OK);
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(i.c, s, bytes.as_mut_ptr() as *mut libc::c_char, size) },
        OK
    );
    bytes
}

fn deserialize(i: &Inst, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
    let mut s: fmi2FMUstate = null_mut();
    let st = unsafe { fmi2DeSerializeFMUstate(i.c, bytes.as_ptr() as *const libc::c_char, bytes.len(), &mut s) };
    (st, s)
}

#[test]
fn fmu_state_is_small_bit_exact_and_carries_the_parameters() {
    let fd = fmu_dir("paper-plate", &["structure.n_modes=10"]);
    let sink = LogSink::default();
    let i = instantiate(&fd, &sink, &fd.guid).unwrap();
    let r1 = fd.vr("exciter[1].resistance_ohm");
    assert_eq!(set(&i, r1, 1.04), OK);
    init(&i);
    assert_eq!(set(&i, fd.vr("amplifier_voltage[1]"), 0.7), OK);
    for k in 0..37 {
        assert_eq!(step(&i, k as f64 * 1e-4, 1e-4), OK);
    }
    let mut s: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(i.c, &mut s) }, OK);
    let bytes = serialized(&i, s);
    // 24 states, 4 inputs, 29 parameters, header: well under the 4 KB target.
    assert!(bytes.len() < 1024, "{} bytes", bytes.len());
    // Deserialize then serialize again: the same bytes.
    let (st, s2) = deserialize(&i, &bytes);
    assert_eq!(st, OK);
    assert_eq!(serialized(&i, s2), bytes);

    // Into a fresh instance with nominal parameters: R comes back with the state, outputs agree
    // bit for bit with the instance it came from.
    let sink_b = LogSink::default();
    let b = instantiate(&fd, &sink_b, &fd.guid).unwrap();
    init(&b);
    let (st, sb) = deserialize(&b, &bytes);
    assert_eq!(st, OK, "{}", sink_b.dump());
    assert_eq!(unsafe { fmi2SetFMUstate(b.c, sb) }, OK, "{}", sink_b.dump());
    assert_eq!(get(&b, r1).to_bits(), 1.04f64.to_bits());
    for name in ["point_displacement[3]", "exciter_force[1]", "coil_current[1]"] {
        assert_eq!(get(&b, fd.vr(name)).to_bits(), get(&i, fd.vr(name)).to_bits(), "{name}");
    }
    let t = 37.0 * 1e-4;
    assert_eq!(step(&b, t, 1e-3), OK);
    assert_eq!(step(&i, t, 1e-3), OK);
    assert_eq!(
        get(&b, fd.vr("point_velocity[2]")).to_bits(),
        get(&i, fd.vr("point_velocity[2]")).to_bits()
    );
}

#[test]
fn corrupt_truncated_and_foreign_states_are_refused() {
    let fd = fmu_dir("paper-plate", &[]);
    let sink = LogSink::default();
    let i = instantiate(&fd, &sink, &fd.guid).unwrap();
    init(&i);
    let mut s: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(i.c, &mut s) }, OK);
    let bytes = serialized(&i, s);
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (
            {
                let mut b = bytes.clone();
                let k = b.len() / 2;
                b[k] ^= 1;
                b
            },
            "checksum does not match",
        ),
        (bytes[..bytes.len() - 3].to_vec(), "checksum does not match"),
        (
            b"{\"format\":\"dwt-fmu-state/1\"}".to_vec(),
            "not a serialized FMU state",
        ),
    ];
    for (bad, needle) in cases {
        let (st, h) = deserialize(&i, &bad);
        assert_eq!(st, ERROR, "{needle}");
        assert!(h.is_null());
        assert!(sink.contains(needle), "expected '{needle}' in:\n{}", sink.dump());
        assert_eq!(unsafe { fmi2Reset(i.c) }, OK);
        init(&i);
    }
    // A state of another design (2 exciters) is refused by its GUID.
    let fe = fmu_dir("experimental-plate", &[]);
    let se = LogSink::default();
    let e = instantiate(&fe, &se, &fe.guid).unwrap();
    init(&e);
    let mut s_e: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(e.c, &mut s_e) }, OK);
    let (st, _) = deserialize(&i, &serialized(&e, s_e));
    assert_eq!(st, ERROR);
    assert!(sink.contains("taken from another FMU"), "{}", sink.dump());
}

#[test]
fn a_state_that_is_no_longer_finite_ends_the_step_with_an_error_naming_it() {
    // 1e308 V on an amplifier drives the rig's state past the largest double within a few steps; the
    // step where that happens must return fmi2Error, every step before fmi2OK with finite outputs.
    let fd = fmu_dir("paper-plate", &[]);
    let sink = LogSink::default();
    let i = instantiate(&fd, &sink, &fd.guid).unwrap();
    init(&i);
    assert_eq!(set(&i, fd.vr("amplifier_voltage[1]"), 1e308), OK);
    let d1 = fd.vr("point_displacement[1]");
    let c1 = fd.vr("coil_current[1]");
    let mut failed_at = None;
    for k in 0..1000 {
        let t = k as f64 * 1e-3;
        match step(&i, t, 1e-3) {
            OK => assert!(
                get(&i, d1).is_finite() && get(&i, c1).is_finite(),
                "OK with a non-finite output at step {k}"
            ),
            s => {
                assert_eq!(s, ERROR);
                failed_at = Some(t + 1e-3);
                break;
            }
        }
    }
    let t_end = failed_at.expect("the rig never diverged");
    let msgs = sink.messages.lock().unwrap().clone();
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    let (status, msg) = &msgs[0];
    assert_eq!(*status, ERROR);
    assert!(
        msg.starts_with("fmi2DoStep: the model diverged: rig state[") && msg.contains(&format!("at t = {t_end} s")),
        "{msg}"
    );
    // Error state: no more steps; a reset goes on
    assert_eq!(step(&i, t_end, 1e-3), ERROR);
    assert_eq!(unsafe { fmi2Reset(i.c) }, OK);
    init(&i);
    assert_eq!(step(&i, 0.0, 1e-3), OK);
}

/// MXCSR bits seen by the logger while it runs, and whether a subnormal survived a multiply there.
#[derive(Default)]
struct MxcsrSink {
    seen: std::sync::Mutex<Vec<(u32, bool)>>,
}

#[cfg(target_arch = "x86_64")]
fn mxcsr() -> u32 {
    let mut v: u32 = 0;
    // SAFETY: stmxcsr writes the SSE control word of this thread into `v`.
    unsafe { std::arch::asm!("stmxcsr [{}]", in(reg) &mut v, options(nostack)) };
    v
}

#[cfg(target_arch = "x86_64")]
unsafe extern "C" fn mxcsr_logger(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    _status: fmi2Status,
    _cat: fmi2String,
    _fmt: fmi2String,
    _msg: fmi2String,
) {
    let sink = &*(env as *const MxcsrSink);
    let survives = std::hint::black_box(1e-310f64) * std::hint::black_box(1.0) != 0.0;
    sink.seen.lock().unwrap().push((mxcsr(), survives));
}

#[cfg(target_arch = "x86_64")]
#[test]
fn the_logger_runs_with_the_hosts_floating_point_mode_even_inside_do_step() {
    // fmi2DoStep flushes subnormals for the step; FMI 2.0 §2.1 requires the control registers restored
    // before any callback. A doStep that logs its call (logCalls) and its error must show the host's mode.
    const FTZ_DAZ: u32 = 0x8040;
    assert_eq!(mxcsr() & FTZ_DAZ, 0, "the test thread starts without FTZ/DAZ");
    let fd = fmu_dir("paper-plate", &[]);
    let sink = MxcsrSink::default();
    let cb = common::callbacks_with(mxcsr_logger, &sink as *const MxcsrSink as *mut libc::c_void);
    let name = std::ffi::CString::new("mxcsr").unwrap();
    let guid = std::ffi::CString::new(fd.guid.clone()).unwrap();
    let uri = fd.resource_uri();
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            uri.as_ptr(),
            &cb,
            0,
            1,
        )
    };
    assert!(!c.is_null());
    let i = Inst { c };
    init(&i);
    sink.seen.lock().unwrap().clear();
    assert_eq!(step(&i, 0.0, 1e-3), OK);
    assert_eq!(
        step(&i, 1e-3, 1.5e-4),
        ERROR,
        "not a whole number of internal steps: logged as an error"
    );
    let seen = sink.seen.lock().unwrap().clone();
    assert!(seen.len() >= 3, "two call traces and an error: {seen:?}");
    for (bits, survives) in &seen {
        assert_eq!(bits & FTZ_DAZ, 0, "logger called with MXCSR {bits:#x}");
        assert!(*survives, "a subnormal was flushed inside the logger");
    }
    assert_eq!(mxcsr() & FTZ_DAZ, 0, "the host's mode is back after the call");
}

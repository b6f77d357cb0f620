//! The FMI 2.0 co-simulation C ABI: all 34 functions. The only `unsafe` of the crate lives here.
//! Every entry point is one line into `guard` (or `guard_free`/`instantiate`), which null-checks
//! the instance, runs the body under `catch_unwind`, maps errors to fmi2Status and logs them
//! through the importer's logger with the format "%s". No model state outside the instance; the
//! one process-wide table is `registry`, the set of live handles, looked up before any pointer
//! is trusted.

#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)]

use super::instance::{CallError, Instance, LogFn, INSTANCE_MAGIC};
use super::registry;
use super::state::{FmiFunction, FmiState};
use super::types::*;
use super::uri::resource_dir;
use super::variables::VarType;
use libc::{c_char, size_t};
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr::null_mut;

fn c_string_lossy(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

/// A logger closure around the importer's callback. The callback and environment are copied at
/// instantiate (the pointer to `functions` need not outlive the call).
fn make_logger(functions: &fmi2CallbackFunctions, instance_name: String) -> LogFn {
    let logger = functions.logger;
    let env = functions.component_environment;
    let name = c_string_lossy(&instance_name);
    Box::new(move |status: Status, category: &str, message: &str| {
        if let Some(f) = logger {
            let cat = c_string_lossy(category);
            let msg = c_string_lossy(message);
            // SAFETY: the importer promised a valid logger for the instance's lifetime; the
            // message goes as the argument of "%s" so a '%' in it is never interpreted.
            unsafe {
                f(
                    env,
                    name.as_ptr(),
                    status as fmi2Status,
                    cat.as_ptr(),
                    c"%s".as_ptr(),
                    msg.as_ptr(),
                )
            };
        }
    })
}

unsafe fn read_str(p: fmi2String) -> Option<String> {
    if p.is_null() {
        None
    } else {
        Some(CStr::from_ptr(p).to_string_lossy().into_owned())
    }
}

/// The instance behind a component handle. Null, freed, foreign and garbage handles are not in
/// the registry and are refused without reading memory; the magic word is a second check.
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    let address = registry::lookup(c as usize)?;
    // SAFETY: the registry holds only addresses of boxed instances not yet freed.
    let inst = &mut *(address as *mut Instance);
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
}

/// Box a new instance and hand out its registered handle; NULL, logged through the instance,
/// if the registry is full.
fn adopt(inst: Instance) -> fmi2Component {
    let mut inst = Some(inst);
    match registry::register_with(|| Box::into_raw(Box::new(inst.take().expect("boxed once"))) as usize) {
        Some(handle) => handle as fmi2Component,
        None => {
            let inst = inst.take().expect("not boxed when the registry is full");
            inst.log(
                Status::Error,
                &format!(
                    "fmi2Instantiate: {} instances are live in this process, the most it serves; free one first",
                    registry::MAX_LIVE
                ),
            );
            null_mut()
        }
    }
}

unsafe fn slice<'a, T>(p: *const T, n: size_t, what: &str) -> Result<&'a [T], CallError> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(CallError::Failed(super::model::fmi_error(format!(
            "{what} is NULL but {n} values were announced"
        ))));
    }
    Ok(std::slice::from_raw_parts(p, n))
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: size_t, what: &str) -> Result<&'a mut [T], CallError> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(CallError::Failed(super::model::fmi_error(format!(
            "{what} is NULL but {n} values were announced"
        ))));
    }
    Ok(std::slice::from_raw_parts_mut(p, n))
}

unsafe fn out<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, CallError> {
    p.as_mut()
        .ok_or_else(|| CallError::Failed(super::model::fmi_error(format!("{what} is NULL"))))
}

/// Run one FMI call on an instance: state check, body under catch_unwind, errors logged. Any
/// failure leaves the instance in Error (the policy in `state.rs`); a panic leaves it Fatal, and
/// a Fatal instance refuses everything but fmi2FreeInstance with fmi2Fatal.
fn guard(
    c: fmi2Component,
    function: FmiFunction,
    body: impl FnOnce(&mut Instance) -> Result<Status, CallError>,
) -> fmi2Status {
    // SAFETY: `instance` returns only registered, live instances.
    let Some(inst) = (unsafe { instance(c) }) else {
        return Status::Error as fmi2Status;
    };
    let name = function.name();
    let result = catch_unwind(AssertUnwindSafe(|| {
        inst.check_allowed(function)?;
        inst.log_call(name);
        body(inst)
    }));
    let msg = match result {
        Ok(Ok(status)) => return status as fmi2Status,
        Ok(Err(CallError::IllegalCall(msg))) => msg,
        Ok(Err(CallError::Failed(e))) if e.0.starts_with("fmi2") => e.0,
        Ok(Err(CallError::Failed(e))) => format!("{name}: {}", e.0),
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("unknown")
                .to_string();
            inst.mark_fatal();
            format!("{name}: internal error ({what}); the instance cannot go on, only fmi2FreeInstance is accepted")
        }
    };
    let status = if inst.state == FmiState::Fatal {
        Status::Fatal
    } else {
        inst.mark_error();
        Status::Error
    };
    // The logger is the importer's; should anything in formatting unwind, it stops here.
    let inst = AssertUnwindSafe(inst);
    let _ = catch_unwind(move || {
        let inst = inst;
        inst.0.log(status, &msg);
    });
    status as fmi2Status
}

// ---- Inquire platform and version ------------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: size_t,
    categories: *const fmi2String,
) -> fmi2Status {
    guard(c, FmiFunction::SetDebugLogging, |i| {
        let names: Vec<Option<String>> = slice(categories, n, "categories")?
            .iter()
            .map(|p| read_str(*p))
            .collect();
        i.set_debug_logging(logging_on != FMI2_FALSE, &names)
    })
}

// ---- Creation and destruction ----------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    catch_unwind(|| {
        let Some(functions) = functions.as_ref() else {
            return null_mut(); // without callbacks there is no one to tell
        };
        let name = read_str(instance_name).unwrap_or_default();
        let log = make_logger(functions, name.clone());
        let fail = |log: &LogFn, msg: &str| {
            log(Status::Error, Status::Error.label(), msg);
            null_mut()
        };
        let Some(guid) = read_str(fmu_guid) else {
            return fail(&log, "fmi2Instantiate: fmuGUID is NULL");
        };
        let Some(location) = read_str(resource_location) else {
            return fail(&log, "fmi2Instantiate: fmuResourceLocation is NULL");
        };
        let dir = match resource_dir(&location) {
            Ok(d) => d,
            Err(e) => return fail(&log, &format!("fmi2Instantiate: {e}")),
        };
        match Instance::new(
            name,
            fmu_type == FMI2_CO_SIMULATION,
            guid,
            &dir,
            log,
            logging_on != FMI2_FALSE,
        ) {
            Ok(inst) => adopt(inst),
            Err((log, msg)) => fail(&log, &msg),
        }
    })
    .unwrap_or(null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // A freed, foreign or null handle: nothing to free and no logger to tell.
    let Some(inst) = instance(c) else { return };
    if let Err(CallError::IllegalCall(msg)) = inst.check_allowed(FmiFunction::FreeInstance) {
        inst.log(Status::Error, &msg);
        return;
    }
    // Unregister first: of two racing frees of one handle only one gets the address.
    let Some(address) = registry::unregister(c as usize) else {
        return;
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        inst.magic = 0;
        // SAFETY: the address came from Box::into_raw in `adopt` and left the registry just now.
        drop(Box::from_raw(address as *mut Instance));
    }));
}

// ---- Initialization, termination, reset --------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    guard(c, FmiFunction::SetupExperiment, |i| {
        i.setup_experiment(start_time, (stop_time_defined != FMI2_FALSE).then_some(stop_time))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guard(c, FmiFunction::EnterInitializationMode, |i| i.enter_initialization())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guard(c, FmiFunction::ExitInitializationMode, |i| i.exit_initialization())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guard(c, FmiFunction::Terminate, |i| i.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guard(c, FmiFunction::Reset, |i| i.reset())
}

// ---- Getting and setting values ------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Real,
) -> fmi2Status {
    guard(c, FmiFunction::GetReal, |i| {
        i.get_values(VarType::Real, slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Integer,
) -> fmi2Status {
    guard(c, FmiFunction::GetInteger, |i| {
        let vrs = slice(vr, nvr, "vr")?;
        let out = slice_mut(value, nvr, "value")?;
        let mut buf = vec![0.0; vrs.len()];
        let status = i.get_values(VarType::Integer, vrs, &mut buf)?;
        for (o, v) in out.iter_mut().zip(&buf) {
            *o = *v as fmi2Integer;
        }
        Ok(status)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, FmiFunction::GetBoolean, |i| {
        let vrs = slice(vr, nvr, "vr")?;
        let out = slice_mut(value, nvr, "value")?;
        let mut buf = vec![0.0; vrs.len()];
        let status = i.get_values(VarType::Boolean, vrs, &mut buf)?;
        for (o, v) in out.iter_mut().zip(&buf) {
            *o = if *v != 0.0 { FMI2_TRUE } else { FMI2_FALSE };
        }
        Ok(status)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    _value: *mut fmi2String,
) -> fmi2Status {
    guard(c, FmiFunction::GetString, |i| {
        i.no_such_variables("String", slice(vr, nvr, "vr")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Real,
) -> fmi2Status {
    guard(c, FmiFunction::SetReal, |i| {
        i.set_values(VarType::Real, slice(vr, nvr, "vr")?, slice(value, nvr, "value")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Integer,
) -> fmi2Status {
    guard(c, FmiFunction::SetInteger, |i| {
        let vrs = slice(vr, nvr, "vr")?;
        let buf: Vec<f64> = slice(value, nvr, "value")?.iter().map(|v| *v as f64).collect();
        i.set_values(VarType::Integer, vrs, &buf)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Boolean,
) -> fmi2Status {
    guard(c, FmiFunction::SetBoolean, |i| {
        let vrs = slice(vr, nvr, "vr")?;
        // fmi2True is 1; any other non-zero int is read as true too (C's notion of truth)
        let buf: Vec<f64> = slice(value, nvr, "value")?
            .iter()
            .map(|v| if *v != FMI2_FALSE { 1.0 } else { 0.0 })
            .collect();
        i.set_values(VarType::Boolean, vrs, &buf)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    _value: *const fmi2String,
) -> fmi2Status {
    guard(c, FmiFunction::SetString, |i| {
        i.no_such_variables("String", slice(vr, nvr, "vr")?)
    })
}

// ---- FMU state ---------------------------------------------------------------------------
// An fmi2FMUstate is an opaque handle: the instance's slot index + 1, never a pointer.

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, FmiFunction::GetFMUstate, |i| {
        let s = out(state, "FMUstate")?;
        *s = i.get_fmu_state(*s as usize)? as fmi2FMUstate;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    guard(c, FmiFunction::SetFMUstate, |i| i.set_fmu_state(state as usize))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, FmiFunction::FreeFMUstate, |i| {
        let s = out(state, "FMUstate")?;
        let status = i.free_fmu_state(*s as usize)?;
        *s = null_mut();
        Ok(status)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut size_t,
) -> fmi2Status {
    guard(c, FmiFunction::SerializedFMUstateSize, |i| {
        *out(size, "size")? = i.serialized_size(state as usize)?;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: size_t,
) -> fmi2Status {
    guard(c, FmiFunction::SerializeFMUstate, |i| {
        i.serialize(state as usize, slice_mut(bytes as *mut u8, size, "serializedState")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: size_t,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    guard(c, FmiFunction::DeSerializeFMUstate, |i| {
        let data = slice(bytes as *const u8, size, "serializedState")?;
        let s = out(state, "FMUstate")?;
        *s = i.deserialize(data, *s as usize)? as fmi2FMUstate;
        Ok(Status::Ok)
    })
}

// ---- Derivatives (not provided) ------------------------------------------------------------

fn unsupported(what: &str) -> Result<Status, CallError> {
    Err(CallError::Failed(super::model::fmi_error(what.to_string())))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vu: *const fmi2ValueReference,
    _nu: size_t,
    _vk: *const fmi2ValueReference,
    _nk: size_t,
    _dvk: *const fmi2Real,
    _dvu: *mut fmi2Real,
) -> fmi2Status {
    guard(c, FmiFunction::GetDirectionalDerivative, |_| {
        unsupported("directional derivatives are not provided (providesDirectionalDerivative=false)")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: size_t,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    guard(c, FmiFunction::SetRealInputDerivatives, |_| {
        unsupported("inputs are held over a step, derivatives cannot be used (canInterpolateInputs=false)")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: size_t,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    guard(c, FmiFunction::GetRealOutputDerivatives, |_| {
        unsupported("output derivatives are not provided (maxOutputDerivativeOrder=0)")
    })
}

// ---- Stepping ----------------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    guard(c, FmiFunction::DoStep, |i| {
        // Only around the model's step: the guard calls the importer's logger (call trace before,
        // errors after) with the host's MXCSR back in place, as §2.1 requires of any callback.
        let _ftz = FlushDenormals::on();
        i.do_step(t, h)
    })
}

/// Subnormal numbers flushed to zero for the length of a step (MXCSR FTZ and DAZ), the host's mode put
/// back afterwards, also on unwind. A loop decaying below flutter for minutes reaches 1e-308 and would
/// otherwise step ~100 times slower in microcode; nothing physical lives below 2.2e-308. No callback of
/// the importer runs while it is on: models do not log, `guard` logs after the body returns.
struct FlushDenormals {
    #[cfg(target_arch = "x86_64")]
    saved: u32,
}

impl FlushDenormals {
    const FTZ_DAZ: u32 = 0x8040;

    fn on() -> FlushDenormals {
        #[cfg(target_arch = "x86_64")]
        {
            let mut saved: u32 = 0;
            // SAFETY: stmxcsr/ldmxcsr read and write the SSE control word of this thread only.
            unsafe {
                std::arch::asm!("stmxcsr [{}]", in(reg) &mut saved, options(nostack));
                let flushed = saved | Self::FTZ_DAZ;
                std::arch::asm!("ldmxcsr [{}]", in(reg) &flushed, options(nostack, readonly));
            }
            FlushDenormals { saved }
        }
        #[cfg(not(target_arch = "x86_64"))]
        FlushDenormals {}
    }
}

impl Drop for FlushDenormals {
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: restores the control word read in `on`.
        unsafe {
            std::arch::asm!("ldmxcsr [{}]", in(reg) &self.saved, options(nostack, readonly));
        }
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    guard(c, FmiFunction::CancelStep, |_| Ok(Status::Ok))
}

fn discard(i: &Instance, what: &str) -> Result<Status, CallError> {
    i.log(
        Status::Discard,
        &format!("{what}: steps run synchronously, there is no such status"),
    );
    Ok(Status::Discard)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, _kind: fmi2StatusKind, _value: *mut fmi2Status) -> fmi2Status {
    guard(c, FmiFunction::GetStatus, |i| discard(i, "fmi2GetStatus"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    guard(c, FmiFunction::GetRealStatus, |i| {
        if kind == FMI2_LAST_SUCCESSFUL_TIME {
            *out(value, "value")? = i.real_status_last_successful_time();
            Ok(Status::Ok)
        } else {
            discard(i, "fmi2GetRealStatus")
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    guard(c, FmiFunction::GetIntegerStatus, |i| discard(i, "fmi2GetIntegerStatus"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, FmiFunction::GetBooleanStatus, |i| {
        if kind == FMI2_TERMINATED {
            *out(value, "value")? = FMI2_FALSE;
            Ok(Status::Ok)
        } else {
            discard(i, "fmi2GetBooleanStatus")
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    guard(c, FmiFunction::GetStringStatus, |i| discard(i, "fmi2GetStringStatus"))
}

#[cfg(test)]
mod tests {
    //! The guard's panic path, driven through the real entry points. Only a test can make the
    //! body panic (a closure given to `guard` directly); nothing of it exists in a release build.
    use super::*;
    use std::sync::{Arc, Mutex};

    type Log = Arc<Mutex<Vec<(Status, String, String)>>>;

    fn live_instance() -> (fmi2Component, Log, tempfile::TempDir) {
        let lc = crate::case::load("paper-plate", &[]).unwrap();
        let res = crate::fmi::FmuResources::rig(crate::pipeline::rig_design(&lc).unwrap());
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(crate::fmi::resources::RESOURCE_FILE), res.to_json()).unwrap();
        let guid = res.interface().unwrap().guid;
        let log: Log = Arc::default();
        let sink = log.clone();
        let logger: LogFn = Box::new(move |s, cat, msg| sink.lock().unwrap().push((s, cat.into(), msg.into())));
        let inst = Instance::new("t".into(), true, guid, dir.path(), logger, false)
            .map_err(|(_, m)| m)
            .unwrap();
        let c = adopt(inst);
        assert!(!c.is_null(), "registry full");
        (c, log, dir)
    }

    #[test]
    fn after_a_panic_only_free_instance_is_accepted() {
        let (c, log, _dir) = live_instance();
        unsafe {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(fmi2EnterInitializationMode(c), 0);
            assert_eq!(fmi2ExitInitializationMode(c), 0);
        }
        let status = guard(c, FmiFunction::DoStep, |_| panic!("injected by the test"));
        assert_eq!(status, Status::Fatal as fmi2Status);
        {
            let log = log.lock().unwrap();
            let (s, cat, msg) = log.last().unwrap();
            assert_eq!(*s, Status::Fatal);
            assert_eq!(cat, "logStatusFatal");
            assert!(
                msg.contains("fmi2DoStep: internal error (injected by the test)"),
                "{msg}"
            );
        }
        // Every other call is refused with fmi2Fatal and a message, and does not reach the model:
        // the output buffer is left as it was.
        let vr = 2u32;
        let mut y = f64::NAN;
        let mut st: fmi2FMUstate = null_mut();
        let calls: Vec<(&str, fmi2Status)> = unsafe {
            vec![
                ("fmi2DoStep", fmi2DoStep(c, 0.0, 1e-4, 1)),
                ("fmi2GetReal", fmi2GetReal(c, &vr, 1, &mut y)),
                ("fmi2SetReal", fmi2SetReal(c, &vr, 1, &1.0)),
                ("fmi2Reset", fmi2Reset(c)),
                ("fmi2GetFMUstate", fmi2GetFMUstate(c, &mut st)),
                ("fmi2Terminate", fmi2Terminate(c)),
            ]
        };
        for (name, s) in calls {
            assert_eq!(s, Status::Fatal as fmi2Status, "{name}");
            let log = log.lock().unwrap();
            assert!(
                log.iter()
                    .any(|(s, _, m)| *s == Status::Fatal && m.starts_with(name) && m.contains("Illegal call sequence")),
                "{name} not logged"
            );
        }
        assert!(y.is_nan(), "fmi2GetReal wrote {y} from a Fatal instance");
        assert!(st.is_null());
        unsafe { fmi2FreeInstance(c) };
        assert_eq!(registry::lookup(c as usize), None, "freed");
        assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e-4, 1) }, Status::Error as fmi2Status);
    }

    #[test]
    fn a_stale_handle_never_frees_a_newer_instance() {
        let (a, _la, _da) = live_instance();
        unsafe { fmi2FreeInstance(a) };
        let (b, _lb, _db) = live_instance();
        unsafe {
            fmi2FreeInstance(a); // second free of the first handle
            assert_eq!(fmi2SetupExperiment(a, 0, 0.0, 0.0, 0, 0.0), Status::Error as fmi2Status);
            assert_eq!(
                fmi2SetupExperiment(b, 0, 0.0, 0.0, 0, 0.0),
                0,
                "b was freed by a's stale handle"
            );
            fmi2FreeInstance(b);
        }
    }
}

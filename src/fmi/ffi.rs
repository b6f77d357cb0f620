//! The FMI 2.0 co-simulation C ABI: all 34 functions. The only `unsafe` of the crate lives here.
//! Every entry point is one line into `guard` (or `guard_free`/`instantiate`), which null-checks
//! the instance, runs the body under `catch_unwind`, maps errors to fmi2Status and logs them
//! through the importer's logger with the format "%s". No global state: all lives in the instance.

#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)]

use super::instance::{CallError, Instance, LogFn, INSTANCE_MAGIC};
use super::types::*;
use super::uri::resource_dir;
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

/// The instance behind a component pointer: null and foreign pointers are refused.
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    if c.is_null() || !(c as usize).is_multiple_of(std::mem::align_of::<Instance>()) {
        return None;
    }
    let inst = &mut *(c as *mut Instance);
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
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

/// Run one FMI call on an instance: state check, body under catch_unwind, errors logged.
fn guard(
    c: fmi2Component,
    function: &'static str,
    body: impl FnOnce(&mut Instance) -> Result<Status, CallError>,
) -> fmi2Status {
    // SAFETY: `instance` checks null, alignment and the magic word of instances we made.
    let Some(inst) = (unsafe { instance(c) }) else {
        return Status::Error as fmi2Status;
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        inst.check_allowed(function)?;
        inst.log_call(function);
        body(inst)
    }));
    match result {
        Ok(Ok(status)) => status as fmi2Status,
        Ok(Err(CallError::IllegalCall(msg))) => {
            inst.log(Status::Error, &msg);
            Status::Error as fmi2Status
        }
        Ok(Err(CallError::Failed(e))) => {
            let msg = if e.0.starts_with("fmi2") {
                e.0
            } else {
                format!("{function}: {}", e.0)
            };
            inst.log(Status::Error, &msg);
            inst.mark_error();
            Status::Error as fmi2Status
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("unknown");
            let inst = AssertUnwindSafe(inst);
            let _ = catch_unwind(move || {
                let inst = inst;
                inst.0.log(
                    Status::Fatal,
                    &format!("{function}: internal error ({what}); the instance cannot go on"),
                );
            });
            Status::Fatal as fmi2Status
        }
    }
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
    _n: size_t,
    _categories: *const fmi2String,
) -> fmi2Status {
    guard(c, "fmi2SetDebugLogging", |i| {
        i.logging_on = logging_on != FMI2_FALSE;
        Ok(Status::Ok)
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
            Ok(inst) => Box::into_raw(Box::new(inst)) as fmi2Component,
            Err((log, msg)) => fail(&log, &msg),
        }
    })
    .unwrap_or(null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let Some(inst) = instance(c) else { return };
    if let Err(CallError::IllegalCall(msg)) = inst.check_allowed("fmi2FreeInstance") {
        inst.log(Status::Error, &msg);
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        inst.magic = 0; // a second free of the same pointer is refused, not a double free
        drop(Box::from_raw(c as *mut Instance));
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
    guard(c, "fmi2SetupExperiment", |i| {
        i.setup_experiment(start_time, (stop_time_defined != FMI2_FALSE).then_some(stop_time))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guard(c, "fmi2EnterInitializationMode", |i| i.enter_initialization())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guard(c, "fmi2ExitInitializationMode", |i| i.exit_initialization())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guard(c, "fmi2Terminate", |i| i.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guard(c, "fmi2Reset", |i| i.reset())
}

// ---- Getting and setting values ------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Real,
) -> fmi2Status {
    guard(c, "fmi2GetReal", |i| {
        i.get_real(slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    guard(c, "fmi2GetInteger", |i| {
        i.no_such_variables("Integer", slice(vr, nvr, "vr")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    _value: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, "fmi2GetBoolean", |i| {
        i.no_such_variables("Boolean", slice(vr, nvr, "vr")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    _value: *mut fmi2String,
) -> fmi2Status {
    guard(c, "fmi2GetString", |i| {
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
    guard(c, "fmi2SetReal", |i| {
        i.set_real(slice(vr, nvr, "vr")?, slice(value, nvr, "value")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    _value: *const fmi2Integer,
) -> fmi2Status {
    guard(c, "fmi2SetInteger", |i| {
        i.no_such_variables("Integer", slice(vr, nvr, "vr")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    _value: *const fmi2Boolean,
) -> fmi2Status {
    guard(c, "fmi2SetBoolean", |i| {
        i.no_such_variables("Boolean", slice(vr, nvr, "vr")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    _value: *const fmi2String,
) -> fmi2Status {
    guard(c, "fmi2SetString", |i| {
        i.no_such_variables("String", slice(vr, nvr, "vr")?)
    })
}

// ---- FMU state ---------------------------------------------------------------------------
// An fmi2FMUstate is an opaque handle: the instance's slot index + 1, never a pointer.

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, "fmi2GetFMUstate", |i| {
        let s = out(state, "FMUstate")?;
        *s = i.get_fmu_state(*s as usize)? as fmi2FMUstate;
        Ok(Status::Ok)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    guard(c, "fmi2SetFMUstate", |i| i.set_fmu_state(state as usize))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, "fmi2FreeFMUstate", |i| {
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
    guard(c, "fmi2SerializedFMUstateSize", |i| {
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
    guard(c, "fmi2SerializeFMUstate", |i| {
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
    guard(c, "fmi2DeSerializeFMUstate", |i| {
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
    guard(c, "fmi2GetDirectionalDerivative", |_| {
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
    guard(c, "fmi2SetRealInputDerivatives", |_| {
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
    guard(c, "fmi2GetRealOutputDerivatives", |_| {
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
    guard(c, "fmi2DoStep", |i| i.do_step(t, h))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    guard(c, "fmi2CancelStep", |_| Ok(Status::Ok))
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
    guard(c, "fmi2GetStatus", |i| discard(i, "fmi2GetStatus"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    guard(c, "fmi2GetRealStatus", |i| {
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
    guard(c, "fmi2GetIntegerStatus", |i| discard(i, "fmi2GetIntegerStatus"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, "fmi2GetBooleanStatus", |i| {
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
    guard(c, "fmi2GetStringStatus", |i| discard(i, "fmi2GetStringStatus"))
}

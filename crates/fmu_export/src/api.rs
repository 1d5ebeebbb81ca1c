//! The FMI 2.0 Co-Simulation C functions, generic over the model. The only
//! unsafe code of the project's FMUs: pointers are checked here, turned into
//! slices and strings, and every call runs under `catch_unwind` so that no
//! panic crosses the C boundary. `export_fmi2!` instantiates these under the
//! standard's names.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::ffi::*;
use crate::instance::{Instance, Snapshot};
use crate::logger::Logger;
use crate::model::{Environment, Model, VarTable};
use crate::Status;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// Largest array a master may pass; beyond it the count is taken for garbage.
const MAX_ARRAY: usize = 1 << 24;

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into())
}

/// Runs `f` on the instance behind `c`, catching panics.
unsafe fn call<M: Model>(
    c: fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    let r = catch_unwind(AssertUnwindSafe(|| {
        f(unsafe { &mut *(c as *mut Instance<M>) })
    }));
    match r {
        Ok(s) => s as fmi2Status,
        Err(p) => {
            let inst = unsafe { &mut *(c as *mut Instance<M>) };
            let text = panic_text(&*p);
            let _ = catch_unwind(AssertUnwindSafe(|| inst.set_fatal(func, &text)));
            fmi2Fatal
        }
    }
}

unsafe fn slice<'a, T>(
    inst: &Instance<impl Model>,
    func: &str,
    what: &str,
    p: *const T,
    n: usize,
) -> Result<&'a [T], Status> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(inst.error(func, &format!("{what} is a null pointer")));
    }
    if n > MAX_ARRAY {
        return Err(inst.error(func, &format!("array length {n} is not plausible")));
    }
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

unsafe fn slice_mut<'a, T>(
    inst: &Instance<impl Model>,
    func: &str,
    what: &str,
    p: *mut T,
    n: usize,
) -> Result<&'a mut [T], Status> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(inst.error(func, &format!("{what} is a null pointer")));
    }
    if n > MAX_ARRAY {
        return Err(inst.error(func, &format!("array length {n} is not plausible")));
    }
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

unsafe fn str_arg<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// `file:///a/b%20c`, `file:/a/b` or `file://localhost/a` to a path; other schemes are not usable.
pub fn resource_path_from_uri(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let rest = if let Some(r) = rest.strip_prefix("//") {
        // authority: empty or localhost
        let slash = r.find('/')?;
        let (auth, path) = r.split_at(slash);
        if !(auth.is_empty() || auth.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        path
    } else {
        rest
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 3 <= bytes.len() {
            let h = std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?;
            out.push(u8::from_str_radix(h, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let s = String::from_utf8(out).ok()?;
    Some(PathBuf::from(without_slash_before_drive(&s)))
}

/// `/C:/dir` is how a file URI spells the Windows path `C:/dir`; elsewhere the
/// leading slash stays.
fn without_slash_before_drive(path: &str) -> &str {
    let b = path.as_bytes();
    let is_drive = b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':';
    if cfg!(windows) && is_drive {
        &path[1..]
    } else {
        path
    }
}

pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

pub unsafe extern "C" fn fmi2Instantiate<M: Model>(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let callbacks = if functions.is_null() {
            None
        } else {
            Some(unsafe { *functions })
        };
        let name = unsafe { str_arg(instanceName) };
        let logger = Logger::new(
            callbacks,
            name.unwrap_or("?"),
            <M::Vars as VarTable>::LOG_CATEGORIES,
            loggingOn != fmi2False,
        );
        let fail = |msg: &str| {
            logger.log_always(
                Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {msg}"),
            );
            std::ptr::null_mut()
        };
        let Some(name) = name else {
            return fail("instanceName is null or not UTF-8");
        };
        if fmuType != fmi2CoSimulation {
            return fail("this FMU supports Co-Simulation only (fmuType must be fmi2CoSimulation)");
        }
        let expected = <M::Vars as VarTable>::GUID;
        match unsafe { str_arg(fmuGUID) } {
            Some(g) if g == expected => {}
            g => return fail(&format!("GUID {g:?} does not match this FMU's {expected}")),
        }
        if callbacks.is_none() {
            return fail("functions is a null pointer");
        }
        let resource_dir = unsafe { str_arg(fmuResourceLocation) }.and_then(resource_path_from_uri);
        let env = Environment {
            instance_name: name.to_owned(),
            resource_dir,
            ..Environment::default()
        };
        Box::into_raw(Box::new(Instance::<M>::new(env, logger))) as fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

pub unsafe extern "C" fn fmi2FreeInstance<M: Model>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        drop(unsafe { Box::from_raw(c as *mut Instance<M>) })
    }));
}

pub unsafe extern "C" fn fmi2SetDebugLogging<M: Model>(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SetDebugLogging", |inst| {
            let cats = match slice(
                inst,
                "fmi2SetDebugLogging",
                "categories",
                categories,
                nCategories,
            ) {
                Ok(s) => s,
                Err(s) => return s,
            };
            let mut names = Vec::with_capacity(cats.len());
            for p in cats {
                match str_arg(*p) {
                    Some(s) => names.push(s),
                    None => {
                        return inst.error("fmi2SetDebugLogging", "a category is null or not UTF-8")
                    }
                }
            }
            inst.set_debug_logging(loggingOn != fmi2False, &names)
        })
    }
}

pub unsafe extern "C" fn fmi2SetupExperiment<M: Model>(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SetupExperiment", |inst| {
            inst.setup_experiment(
                (toleranceDefined != fmi2False).then_some(tolerance),
                startTime,
                (stopTimeDefined != fmi2False).then_some(stopTime),
            )
        })
    }
}

pub unsafe extern "C" fn fmi2EnterInitializationMode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2EnterInitializationMode", |i| {
            i.enter_initialization_mode()
        })
    }
}

pub unsafe extern "C" fn fmi2ExitInitializationMode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2ExitInitializationMode", |i| {
            i.exit_initialization_mode()
        })
    }
}

pub unsafe extern "C" fn fmi2Terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, "fmi2Terminate", |i| i.terminate()) }
}

pub unsafe extern "C" fn fmi2Reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, "fmi2Reset", |i| i.reset()) }
}

macro_rules! getter {
    ($name:ident, $cty:ty, $rty:ty, $method:ident, $conv:expr, $def:expr) => {
        pub unsafe extern "C" fn $name<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $cty,
        ) -> fmi2Status {
            const F: &str = stringify!($name);
            unsafe {
                call::<M>(c, F, |inst| {
                    let vrs = match slice(inst, F, "vr", vr, nvr) {
                        Ok(s) => s,
                        Err(s) => return s,
                    };
                    let out = match slice_mut(inst, F, "value", value, nvr) {
                        Ok(s) => s,
                        Err(s) => return s,
                    };
                    let mut tmp: Vec<$rty> = vec![$def; nvr];
                    let st = inst.$method(vrs, &mut tmp);
                    if st <= Status::Warning {
                        for (o, v) in out.iter_mut().zip(tmp) {
                            *o = $conv(v);
                        }
                    }
                    st
                })
            }
        }
    };
}

pub unsafe extern "C" fn fmi2GetReal<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetReal";
    unsafe {
        call::<M>(c, F, |inst| {
            let vrs = match slice(inst, F, "vr", vr, nvr) {
                Ok(s) => s,
                Err(s) => return s,
            };
            match slice_mut(inst, F, "value", value, nvr) {
                Ok(out) => inst.get_real(vrs, out),
                Err(s) => s,
            }
        })
    }
}

pub unsafe extern "C" fn fmi2GetInteger<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetInteger";
    unsafe {
        call::<M>(c, F, |inst| {
            let vrs = match slice(inst, F, "vr", vr, nvr) {
                Ok(s) => s,
                Err(s) => return s,
            };
            match slice_mut(inst, F, "value", value, nvr) {
                Ok(out) => inst.get_integer(vrs, out),
                Err(s) => s,
            }
        })
    }
}

getter!(
    fmi2GetBoolean,
    fmi2Boolean,
    bool,
    get_boolean,
    |b: bool| b as fmi2Boolean,
    false
);

pub unsafe extern "C" fn fmi2GetString<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetString";
    unsafe {
        call::<M>(c, F, |inst| {
            let vrs = match slice(inst, F, "vr", vr, nvr) {
                Ok(s) => s,
                Err(s) => return s,
            };
            match slice_mut(inst, F, "value", value, nvr) {
                Ok(out) => inst.get_string(vrs, out),
                Err(s) => s,
            }
        })
    }
}

macro_rules! setter {
    ($name:ident, $cty:ty, $method:ident, $conv:expr) => {
        pub unsafe extern "C" fn $name<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $cty,
        ) -> fmi2Status {
            const F: &str = stringify!($name);
            unsafe {
                call::<M>(c, F, |inst| {
                    let vrs = match slice(inst, F, "vr", vr, nvr) {
                        Ok(s) => s,
                        Err(s) => return s,
                    };
                    let vals = match slice(inst, F, "value", value, nvr) {
                        Ok(s) => s,
                        Err(s) => return s,
                    };
                    #[allow(clippy::redundant_closure_call)]
                    let conv: Result<Vec<_>, Status> =
                        vals.iter().map(|v| $conv(inst, *v)).collect();
                    match conv {
                        Ok(v) => inst.$method(vrs, &v),
                        Err(s) => s,
                    }
                })
            }
        }
    };
}

setter!(
    fmi2SetReal,
    fmi2Real,
    set_real,
    |_: &Instance<M>, v: f64| Ok::<f64, Status>(v)
);
setter!(
    fmi2SetInteger,
    fmi2Integer,
    set_integer,
    |_: &Instance<M>, v: i32| Ok::<i32, Status>(v)
);
setter!(
    fmi2SetBoolean,
    fmi2Boolean,
    set_boolean,
    |_: &Instance<M>, v: fmi2Boolean| Ok::<bool, Status>(v != fmi2False)
);
setter!(
    fmi2SetString,
    fmi2String,
    set_string,
    |inst: &Instance<M>, p: fmi2String| {
        str_arg(p).ok_or_else(|| inst.error("fmi2SetString", "a value is null or not UTF-8"))
    }
);

pub unsafe extern "C" fn fmi2GetFMUstate<M: Model>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    unsafe {
        call::<M>(c, F, |inst| {
            if state.is_null() {
                return inst.error(F, "FMUstate is a null pointer");
            }
            if !(*state).is_null() {
                return inst.update_fmu_state(&mut *(*state as *mut Snapshot<M>));
            }
            match inst.get_fmu_state() {
                Ok(b) => {
                    *state = Box::into_raw(b) as fmi2FMUstate;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

pub unsafe extern "C" fn fmi2SetFMUstate<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2SetFMUstate", |inst| {
            if state.is_null() {
                return inst.error("fmi2SetFMUstate", "FMUstate is a null pointer");
            }
            inst.set_fmu_state(&*(state as *const Snapshot<M>))
        })
    }
}

pub unsafe extern "C" fn fmi2FreeFMUstate<M: Model>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    unsafe {
        call::<M>(c, F, |inst| {
            if state.is_null() {
                return inst.error(F, "FMUstate is a null pointer");
            }
            if (*state).is_null() {
                return Status::Ok;
            }
            if let Err(s) = inst.check_snapshot(F, &*(*state as *const Snapshot<M>)) {
                return s;
            }
            drop(Box::from_raw(*state as *mut Snapshot<M>));
            *state = std::ptr::null_mut();
            Status::Ok
        })
    }
}

pub unsafe extern "C" fn fmi2SerializedFMUstateSize<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    unsafe {
        call::<M>(c, F, |inst| {
            if state.is_null() || size.is_null() {
                return inst.error(F, "FMUstate or size is a null pointer");
            }
            let snap = &*(state as *const Snapshot<M>);
            if let Err(s) = inst.check_snapshot(F, snap) {
                return s;
            }
            *size = Instance::<M>::serialize(snap).len();
            Status::Ok
        })
    }
}

pub unsafe extern "C" fn fmi2SerializeFMUstate<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    unsafe {
        call::<M>(c, F, |inst| {
            if state.is_null() {
                return inst.error(F, "FMUstate is a null pointer");
            }
            let snap = &*(state as *const Snapshot<M>);
            if let Err(s) = inst.check_snapshot(F, snap) {
                return s;
            }
            let bytes = Instance::<M>::serialize(snap);
            if size != bytes.len() {
                return inst.error(
                    F,
                    &format!(
                        "size {size} differs from fmi2SerializedFMUstateSize = {}",
                        bytes.len()
                    ),
                );
            }
            match slice_mut(inst, F, "serializedState", serializedState as *mut u8, size) {
                Ok(out) => {
                    out.copy_from_slice(&bytes);
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

pub unsafe extern "C" fn fmi2DeSerializeFMUstate<M: Model>(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    unsafe {
        call::<M>(c, F, |inst| {
            if state.is_null() {
                return inst.error(F, "FMUstate is a null pointer");
            }
            let bytes = match slice(
                inst,
                F,
                "serializedState",
                serializedState as *const u8,
                size,
            ) {
                Ok(b) => b,
                Err(s) => return s,
            };
            match inst.deserialize(bytes) {
                Ok(snap) => {
                    if !(*state).is_null() {
                        if let Err(s) = inst.check_snapshot(F, &*(*state as *const Snapshot<M>)) {
                            return s;
                        }
                        drop(Box::from_raw(*state as *mut Snapshot<M>));
                    }
                    *state = Box::into_raw(snap) as fmi2FMUstate;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// Capability flags in the XML say these are not provided; they still check
/// the state and answer with an error and a reason.
fn unsupported<M: Model>(inst: &Instance<M>, func: &str, allowed: u8, why: &str) -> Status {
    match inst.check(func, allowed) {
        Err(s) => s,
        Ok(()) => inst.error(func, why),
    }
}

pub unsafe extern "C" fn fmi2GetDirectionalDerivative<M: Model>(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    unsafe {
        call::<M>(c, F, |i| {
            unsupported(
                i,
                F,
                crate::instance::allowed::GET,
                "not provided (providesDirectionalDerivative=\"false\")",
            )
        })
    }
}

pub unsafe extern "C" fn fmi2SetRealInputDerivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    unsafe {
        call::<M>(c, F, |i| {
            unsupported(
                i,
                F,
                crate::instance::allowed::SET,
                "inputs are held over a step (canInterpolateInputs=\"false\")",
            )
        })
    }
}

pub unsafe extern "C" fn fmi2GetRealOutputDerivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    unsafe {
        call::<M>(c, F, |i| {
            unsupported(
                i,
                F,
                crate::instance::allowed::AFTER_INIT,
                "not provided (maxOutputDerivativeOrder=\"0\")",
            )
        })
    }
}

pub unsafe extern "C" fn fmi2DoStep<M: Model>(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2DoStep", |i| {
            i.do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

pub unsafe extern "C" fn fmi2CancelStep<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2CancelStep";
    unsafe {
        call::<M>(c, F, |i| {
            i.error(
                F,
                &format!(
                    "no asynchronous step is in progress (state {})",
                    i.machine_state().name()
                ),
            )
        })
    }
}

pub unsafe extern "C" fn fmi2GetStatus<M: Model>(
    c: fmi2Component,
    _s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    const F: &str = "fmi2GetStatus";
    unsafe {
        call::<M>(c, F, |i| {
            let _ = value;
            unsupported(
                i,
                F,
                crate::instance::allowed::STATUS,
                "fmi2DoStep never returns fmi2Pending, so there is no status to query",
            )
        })
    }
}

pub unsafe extern "C" fn fmi2GetRealStatus<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealStatus";
    unsafe {
        call::<M>(c, F, |i| {
            if value.is_null() {
                return i.error(F, "value is a null pointer");
            }
            if s != fmi2LastSuccessfulTime {
                return i.error(
                    F,
                    &format!("status kind {s} has no Real value (use fmi2LastSuccessfulTime)"),
                );
            }
            match i.last_successful_time() {
                Ok(t) => {
                    *value = t;
                    Status::Ok
                }
                Err(st) => st,
            }
        })
    }
}

pub unsafe extern "C" fn fmi2GetIntegerStatus<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetIntegerStatus";
    unsafe {
        call::<M>(c, F, |i| {
            unsupported(
                i,
                F,
                crate::instance::allowed::STATUS,
                &format!("status kind {s} has no Integer value"),
            )
        })
    }
}

pub unsafe extern "C" fn fmi2GetBooleanStatus<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBooleanStatus";
    unsafe {
        call::<M>(c, F, |i| {
            if value.is_null() {
                return i.error(F, "value is a null pointer");
            }
            if s != fmi2Terminated {
                return i.error(
                    F,
                    &format!("status kind {s} has no Boolean value (use fmi2Terminated)"),
                );
            }
            match i.terminated_status() {
                Ok(b) => {
                    *value = b as fmi2Boolean;
                    Status::Ok
                }
                Err(st) => st,
            }
        })
    }
}

pub unsafe extern "C" fn fmi2GetStringStatus<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetStringStatus";
    unsafe {
        call::<M>(c, F, |i| {
            unsupported(
                i,
                F,
                crate::instance::allowed::STATUS,
                &format!("status kind {s} has no String value (no pending status)"),
            )
        })
    }
}

#[cfg(test)]
mod uri_tests {
    use super::resource_path_from_uri;
    use std::path::PathBuf;

    #[test]
    fn file_uris_of_both_forms_decode_their_escapes_to_the_end() {
        let expect = Some(PathBuf::from("/tmp/my resources/a "));
        assert_eq!(
            resource_path_from_uri("file:///tmp/my%20resources/a%20"),
            expect
        );
        assert_eq!(
            resource_path_from_uri("file:/tmp/my%20resources/a%20"),
            expect
        );
        assert_eq!(
            resource_path_from_uri("file://localhost/tmp/my%20resources/a%20"),
            expect
        );
        assert_eq!(resource_path_from_uri("file://elsewhere/tmp"), None);
        assert_eq!(resource_path_from_uri("http:///tmp"), None);
        assert_eq!(resource_path_from_uri("file:///tmp/%zz"), None);
    }

    #[test]
    fn a_drive_letter_loses_the_uri_slash_on_windows_only() {
        let path = resource_path_from_uri("file:///C:/fmu/resources").unwrap();
        if cfg!(windows) {
            assert_eq!(path, PathBuf::from("C:/fmu/resources"));
        } else {
            assert_eq!(path, PathBuf::from("/C:/fmu/resources"));
        }
    }
}

//! The FMI 2.0 Co-Simulation C functions, generic over the model. The only
//! unsafe code of the project's FMUs: pointers are checked here, turned into
//! slices and strings, and every call runs under `catch_unwind` so that no
//! panic crosses the C boundary. `export_fmi2!` instantiates these under the
//! standard's names, with the signatures of [`fmi2_abi::fmi2_functions!`].
//!
//! No call in a step (the get and set functions of Real, Integer and Boolean,
//! fmi2DoStep, the status queries) allocates, unless it fails or `logCalls`
//! is enabled.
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

/// What the body of an entry point returns: `Err` for a refused call, so
/// that each check is one `?`.
pub(crate) type CallResult = Result<Status, Status>;

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into())
}

/// Runs `f` on the instance behind `c`, catching panics.
pub(crate) unsafe fn call<M: Model>(
    c: fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    let r = catch_unwind(AssertUnwindSafe(|| {
        f(unsafe { &mut *(c as *mut Instance<M>) })
    }));
    match r {
        Ok(Ok(s) | Err(s)) => s as fmi2Status,
        Err(p) => {
            let inst = unsafe { &mut *(c as *mut Instance<M>) };
            let text = panic_text(&*p);
            let _ = catch_unwind(AssertUnwindSafe(|| inst.set_fatal(func, &text)));
            fmi2Fatal
        }
    }
}

/// The `n` elements at `p`; a null pointer is refused unless `n` is 0.
pub(crate) unsafe fn slice<'a, T>(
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

pub(crate) unsafe fn slice_mut<'a, T>(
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

/// The pointer behind `p`, refused if null.
pub(crate) unsafe fn non_null<'a, T>(
    inst: &Instance<impl Model>,
    func: &str,
    what: &str,
    p: *mut T,
) -> Result<&'a mut T, Status> {
    match unsafe { p.as_mut() } {
        Some(r) => Ok(r),
        None => Err(inst.error(func, &format!("{what} is a null pointer"))),
    }
}

pub(crate) unsafe fn str_arg<'a>(p: fmi2String) -> Option<&'a str> {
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

pub extern "C" fn fmi2GetTypesPlatform<M: Model>() -> *const c_char {
    c"default".as_ptr()
}

pub extern "C" fn fmi2GetVersion<M: Model>() -> *const c_char {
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
    const F: &str = "fmi2SetDebugLogging";
    unsafe {
        call::<M>(c, F, |inst| {
            let cats = slice(inst, F, "categories", categories, nCategories)?;
            let names = cats
                .iter()
                .map(|p| {
                    str_arg(*p).ok_or_else(|| inst.error(F, "a category is null or not UTF-8"))
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(inst.set_debug_logging(loggingOn != fmi2False, &names))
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
            Ok(inst.setup_experiment(
                (toleranceDefined != fmi2False).then_some(tolerance),
                startTime,
                (stopTimeDefined != fmi2False).then_some(stopTime),
            ))
        })
    }
}

pub unsafe extern "C" fn fmi2EnterInitializationMode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2EnterInitializationMode", |i| {
            Ok(i.enter_initialization_mode())
        })
    }
}

pub unsafe extern "C" fn fmi2ExitInitializationMode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, "fmi2ExitInitializationMode", |i| {
            Ok(i.exit_initialization_mode())
        })
    }
}

pub unsafe extern "C" fn fmi2Terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, "fmi2Terminate", |i| Ok(i.terminate())) }
}

pub unsafe extern "C" fn fmi2Reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, "fmi2Reset", |i| Ok(i.reset())) }
}

/// The get and set functions of the four variable types, one row each:
/// `fmi2Get..., fmi2Set...: C type => getter(the C output array as the getter
/// takes it), setter(the C input array as the setter takes it)`. Only the
/// String setter converts into a new array: strings are parameters, never set
/// in a step.
macro_rules! get_set {
    ($($get:ident, $set:ident: $cty:ty => $getter:ident($out:expr), $setter:ident($conv:expr);)*) => {$(
        pub unsafe extern "C" fn $get<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $cty,
        ) -> fmi2Status {
            const F: &str = stringify!($get);
            unsafe {
                call::<M>(c, F, |inst| {
                    let vrs = slice(inst, F, "vr", vr, nvr)?;
                    let out = slice_mut(inst, F, "value", value, nvr)?;
                    #[allow(clippy::redundant_closure_call)]
                    Ok(inst.$getter(vrs, ($out)(out)))
                })
            }
        }

        pub unsafe extern "C" fn $set<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $cty,
        ) -> fmi2Status {
            const F: &str = stringify!($set);
            unsafe {
                call::<M>(c, F, |inst| {
                    let vrs = slice(inst, F, "vr", vr, nvr)?;
                    let values = slice(inst, F, "value", value, nvr)?;
                    #[allow(clippy::redundant_closure_call)]
                    let values = ($conv)(&*inst, values)?;
                    Ok(inst.$setter(vrs, &values))
                })
            }
        }
    )*};
}

get_set! {
    fmi2GetReal, fmi2SetReal: fmi2Real =>
        get_real(|o| o), set_real(|_, v| Ok::<_, Status>(v));
    fmi2GetInteger, fmi2SetInteger: fmi2Integer =>
        get_integer(|o| o), set_integer(|_, v| Ok::<_, Status>(v));
    fmi2GetBoolean, fmi2SetBoolean: fmi2Boolean =>
        get_boolean(CBoolean::from_c_mut), set_boolean(|_, v| Ok::<_, Status>(CBoolean::from_c(v)));
    fmi2GetString, fmi2SetString: fmi2String =>
        get_string(|o| o), set_string(|inst: &Instance<M>, v: &[fmi2String]| {
            v.iter()
                .map(|p| str_arg(*p).ok_or_else(|| inst.error("fmi2SetString", "a value is null or not UTF-8")))
                .collect::<Result<Vec<_>, _>>()
        });
}

/// A C Boolean as the instance's getters and setters take it: the layout of
/// `fmi2Boolean`, any non-zero value true, shown as `true` or `false` in the
/// `logCalls` log.
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct CBoolean(pub fmi2Boolean);

impl CBoolean {
    pub fn from_c(values: &[fmi2Boolean]) -> &[CBoolean] {
        // SAFETY: CBoolean is a repr(transparent) fmi2Boolean.
        unsafe { std::slice::from_raw_parts(values.as_ptr().cast(), values.len()) }
    }
    pub fn from_c_mut(values: &mut [fmi2Boolean]) -> &mut [CBoolean] {
        // SAFETY: CBoolean is a repr(transparent) fmi2Boolean.
        unsafe { std::slice::from_raw_parts_mut(values.as_mut_ptr().cast(), values.len()) }
    }
}

impl std::fmt::Debug for CBoolean {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        bool::from(*self).fmt(f)
    }
}

impl From<CBoolean> for bool {
    fn from(b: CBoolean) -> bool {
        b.0 != fmi2False
    }
}

impl From<bool> for CBoolean {
    fn from(b: bool) -> CBoolean {
        CBoolean(b as fmi2Boolean)
    }
}

/// The snapshot behind an `fmi2FMUstate`, checked to be this model's.
unsafe fn snapshot<'a, M: Model>(
    inst: &Instance<M>,
    func: &str,
    state: fmi2FMUstate,
) -> Result<&'a Snapshot<M>, Status> {
    let snap = unsafe { &*(state as *const Snapshot<M>) };
    inst.check_snapshot(func, snap)?;
    Ok(snap)
}

pub unsafe extern "C" fn fmi2GetFMUstate<M: Model>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    unsafe {
        call::<M>(c, F, |inst| {
            let state = non_null(inst, F, "FMUstate", state)?;
            if !state.is_null() {
                return Ok(inst.update_fmu_state(&mut *(*state as *mut Snapshot<M>)));
            }
            *state = Box::into_raw(inst.get_fmu_state()?) as fmi2FMUstate;
            Ok(Status::Ok)
        })
    }
}

pub unsafe extern "C" fn fmi2SetFMUstate<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    unsafe {
        call::<M>(c, F, |inst| {
            if state.is_null() {
                return Err(inst.error(F, "FMUstate is a null pointer"));
            }
            Ok(inst.set_fmu_state(&*(state as *const Snapshot<M>)))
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
            let state = non_null(inst, F, "FMUstate", state)?;
            if state.is_null() {
                return Ok(Status::Ok);
            }
            snapshot(inst, F, *state)?;
            drop(Box::from_raw(*state as *mut Snapshot<M>));
            *state = std::ptr::null_mut();
            Ok(Status::Ok)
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
                return Err(inst.error(F, "FMUstate or size is a null pointer"));
            }
            *size = Instance::<M>::serialize(snapshot(inst, F, state)?).len();
            Ok(Status::Ok)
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
                return Err(inst.error(F, "FMUstate is a null pointer"));
            }
            let bytes = Instance::<M>::serialize(snapshot(inst, F, state)?);
            if size != bytes.len() {
                let e = format!(
                    "size {size} differs from fmi2SerializedFMUstateSize = {}",
                    bytes.len()
                );
                return Err(inst.error(F, &e));
            }
            slice_mut(inst, F, "serializedState", serializedState as *mut u8, size)?
                .copy_from_slice(&bytes);
            Ok(Status::Ok)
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
            let state = non_null(inst, F, "FMUstate", state)?;
            let bytes = slice(
                inst,
                F,
                "serializedState",
                serializedState as *const u8,
                size,
            )?;
            let snap = inst.deserialize(bytes)?;
            if !state.is_null() {
                snapshot(inst, F, *state)?;
                drop(Box::from_raw(*state as *mut Snapshot<M>));
            }
            *state = Box::into_raw(snap) as fmi2FMUstate;
            Ok(Status::Ok)
        })
    }
}

/// Capability flags in the XML say these are not provided; they still check
/// the state and answer with an error and a reason.
pub(crate) fn unsupported<M: Model>(
    inst: &Instance<M>,
    func: &str,
    allowed: u8,
    why: &str,
) -> CallResult {
    inst.check(func, allowed)?;
    Err(inst.error(func, why))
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
            Ok(i.do_step(currentCommunicationPoint, communicationStepSize))
        })
    }
}

pub unsafe extern "C" fn fmi2CancelStep<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2CancelStep";
    unsafe {
        call::<M>(c, F, |i| {
            let e = format!(
                "no asynchronous step is in progress (state {})",
                i.machine_state().name()
            );
            Err(i.error(F, &e))
        })
    }
}

pub unsafe extern "C" fn fmi2GetStatus<M: Model>(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    const F: &str = "fmi2GetStatus";
    unsafe {
        call::<M>(c, F, |i| {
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
            let value = non_null(i, F, "value", value)?;
            if s != fmi2LastSuccessfulTime {
                let e = format!("status kind {s} has no Real value (use fmi2LastSuccessfulTime)");
                return Err(i.error(F, &e));
            }
            *value = i.last_successful_time()?;
            Ok(Status::Ok)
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
            let value = non_null(i, F, "value", value)?;
            if s != fmi2Terminated {
                let e = format!("status kind {s} has no Boolean value (use fmi2Terminated)");
                return Err(i.error(F, &e));
            }
            *value = i.terminated_status()? as fmi2Boolean;
            Ok(Status::Ok)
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

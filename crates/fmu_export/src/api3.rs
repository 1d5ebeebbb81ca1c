//! The FMI 3.0 Co-Simulation C functions, generic over the same [`Model`] and
//! the same [`Instance`] state machine as the FMI 2.0 ones of [`crate::api`]:
//! `export_fmi2!` exports both sets from one library (the names differ).
//!
//! FMI 3.0's Float64, Int32, Boolean and String are FMI 2.0's Real, Integer,
//! Boolean and String; the FMU-state functions are the same; FMI 3.0's
//! `fmi3EnterInitializationMode` carries what `fmi2SetupExperiment` did. The
//! independent variable `time`, which FMI 3.0 requires, is read through
//! fmi3GetFloat64. Everything the FMU does not provide (Model Exchange,
//! Scheduled Execution, event mode, clocks, the other variable types,
//! derivatives) answers fmi3Error with a logged reason. As in `api`, every
//! call runs under `catch_unwind`: no panic crosses the C boundary.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::api::{self, non_null, slice, slice_mut, str_arg, unsupported, CallResult};
use crate::instance::{allowed, Api, Instance};
use crate::logger::Logger;
use crate::model::{Environment, Model, VarTable};
use crate::Status;
use fmi3_abi::*;
use std::ffi::{c_char, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// Runs `f` on the instance behind `c`, catching panics (as `api::call`).
unsafe fn call<M: Model>(
    c: fmi3Instance,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi3Status {
    (unsafe { api::call::<M>(c, func, f) }) as fmi3Status
}

/// The FMI 2.0 function's status as FMI 3.0's (the same numbers).
fn status3(s: fmi2_abi::fmi2Status) -> fmi3Status {
    s as fmi3Status
}

/// Refuses `nValues` other than the number of references: every variable of
/// these FMUs is a scalar.
fn check_n_values<M: Model>(
    inst: &Instance<M>,
    func: &str,
    n_refs: usize,
    n_values: usize,
) -> Result<(), Status> {
    if n_values == n_refs {
        Ok(())
    } else {
        Err(inst.error(
            func,
            &format!(
                "nValues = {n_values} differs from nValueReferences = {n_refs} (every variable of this FMU is a scalar)"
            ),
        ))
    }
}

pub extern "C" fn fmi3GetVersion<M: Model>() -> *const c_char {
    c"3.0".as_ptr()
}

pub unsafe extern "C" fn fmi3SetDebugLogging<M: Model>(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    status3(unsafe {
        api::fmi2SetDebugLogging::<M>(instance, loggingOn.into(), nCategories, categories)
    })
}

/// Logs why an instantiation is refused, through the callback the master gave.
fn refuse_instantiation<M: Model>(
    func: &str,
    name: fmi3String,
    environment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    why: &str,
) -> fmi3Instance {
    let name = unsafe { str_arg(name) }.unwrap_or("?");
    let logger = Logger::new_fmi3(
        logMessage,
        environment,
        name,
        <M::Vars as VarTable>::LOG_CATEGORIES,
        false,
    );
    logger.log_always(Status::Error, "logStatusError", &format!("{func}: {why}"));
    std::ptr::null_mut()
}

pub unsafe extern "C" fn fmi3InstantiateModelExchange<M: Model>(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    catch_unwind(AssertUnwindSafe(|| {
        refuse_instantiation::<M>(
            "fmi3InstantiateModelExchange",
            instanceName,
            instanceEnvironment,
            logMessage,
            "this FMU supports Co-Simulation only (use fmi3InstantiateCoSimulation)",
        )
    }))
    .unwrap_or(std::ptr::null_mut())
}

pub unsafe extern "C" fn fmi3InstantiateScheduledExecution<M: Model>(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    _clockUpdate: Option<fmi3ClockUpdateCallback>,
    _lockPreemption: Option<fmi3LockPreemptionCallback>,
    _unlockPreemption: Option<fmi3UnlockPreemptionCallback>,
) -> fmi3Instance {
    catch_unwind(AssertUnwindSafe(|| {
        refuse_instantiation::<M>(
            "fmi3InstantiateScheduledExecution",
            instanceName,
            instanceEnvironment,
            logMessage,
            "this FMU supports Co-Simulation only (use fmi3InstantiateCoSimulation)",
        )
    }))
    .unwrap_or(std::ptr::null_mut())
}

/// FMI 3.0 passes the resources folder as a native path (with a trailing
/// separator), not as a URI.
fn resource_dir(path: Option<&str>) -> Option<PathBuf> {
    let p = path.filter(|p| !p.is_empty())?;
    Some(PathBuf::from(p))
}

pub unsafe extern "C" fn fmi3InstantiateCoSimulation<M: Model>(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    _eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    _intermediateUpdate: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    const F: &str = "fmi3InstantiateCoSimulation";
    let r = catch_unwind(AssertUnwindSafe(|| {
        let fail = |why: &str| {
            refuse_instantiation::<M>(F, instanceName, instanceEnvironment, logMessage, why)
        };
        let Some(name) = (unsafe { str_arg(instanceName) }) else {
            return fail("instanceName is null or not UTF-8");
        };
        let expected = <M::Vars as VarTable>::GUID;
        match unsafe { str_arg(instantiationToken) } {
            Some(g) if g == expected => {}
            Some(g) => {
                return fail(&format!(
                    "instantiationToken \"{g}\" does not match this FMU's {expected}"
                ))
            }
            None => return fail("instantiationToken is null or not UTF-8"),
        }
        if nRequiredIntermediateVariables != 0 {
            return fail(
                "no intermediate variables are provided (providesIntermediateUpdate=\"false\")",
            );
        }
        // eventModeUsed and earlyReturnAllowed change nothing: the FMU never
        // asks for event handling and never returns early (hasEventMode and
        // mightReturnEarlyFromDoStep are false).
        let logger = Logger::new_fmi3(
            logMessage,
            instanceEnvironment,
            name,
            <M::Vars as VarTable>::LOG_CATEGORIES,
            loggingOn != fmi3False,
        );
        let env = Environment {
            instance_name: name.to_owned(),
            resource_dir: resource_dir(unsafe { str_arg(resourcePath) }),
            ..Environment::default()
        };
        Box::into_raw(Box::new(Instance::<M>::with_api(env, logger, Api::Fmi3))) as fmi3Instance
    }));
    r.unwrap_or(std::ptr::null_mut())
}

pub unsafe extern "C" fn fmi3FreeInstance<M: Model>(instance: fmi3Instance) {
    unsafe { api::fmi2FreeInstance::<M>(instance) }
}

pub unsafe extern "C" fn fmi3EnterInitializationMode<M: Model>(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    unsafe {
        call::<M>(instance, "fmi3EnterInitializationMode", |i| {
            let s = i.setup_experiment(
                (toleranceDefined != fmi3False).then_some(tolerance),
                startTime,
                (stopTimeDefined != fmi3False).then_some(stopTime),
            );
            if s > Status::Warning {
                return Err(s);
            }
            Ok(s.max(i.enter_initialization_mode()))
        })
    }
}

pub unsafe extern "C" fn fmi3ExitInitializationMode<M: Model>(
    instance: fmi3Instance,
) -> fmi3Status {
    status3(unsafe { api::fmi2ExitInitializationMode::<M>(instance) })
}

pub unsafe extern "C" fn fmi3EnterEventMode<M: Model>(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EnterEventMode";
    unsafe {
        call::<M>(instance, F, |i| {
            unsupported(
                i,
                F,
                allowed::ANY_BUT_FATAL,
                "this FMU has no event mode (hasEventMode=\"false\")",
            )
        })
    }
}

pub unsafe extern "C" fn fmi3Terminate<M: Model>(instance: fmi3Instance) -> fmi3Status {
    status3(unsafe { api::fmi2Terminate::<M>(instance) })
}

pub unsafe extern "C" fn fmi3Reset<M: Model>(instance: fmi3Instance) -> fmi3Status {
    status3(unsafe { api::fmi2Reset::<M>(instance) })
}

/// An `fmi3Boolean` (C's one-byte `bool`) as the instance's getters and
/// setters take it: any non-zero byte true.
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct CBool(pub fmi3Boolean);

impl std::fmt::Debug for CBool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        bool::from(*self).fmt(f)
    }
}

impl From<CBool> for bool {
    fn from(b: CBool) -> bool {
        b.0 != fmi3False
    }
}

impl From<bool> for CBool {
    fn from(b: bool) -> CBool {
        CBool(b as fmi3Boolean)
    }
}

/// The get and set functions of the four types the FMU has, one row each:
/// `fmi3Get..., fmi3Set...: C type as the instance's element type => getter,
/// setter(the conversion of the C input array)`. Every variable is a scalar,
/// so `nValues` must equal `nValueReferences`. Only the String setter
/// converts into a new array: strings are parameters, never set in a step.
macro_rules! get_set {
    ($($get:ident, $set:ident: $cty:ty as $ety:ty => $getter:ident, $setter:ident($conv:expr);)*) => {$(
        pub unsafe extern "C" fn $get<M: Model>(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $cty,
            nValues: usize,
        ) -> fmi3Status {
            const F: &str = stringify!($get);
            unsafe {
                call::<M>(instance, F, |inst| {
                    check_n_values(inst, F, nValueReferences, nValues)?;
                    let vrs = slice(inst, F, "valueReferences", valueReferences, nValueReferences)?;
                    // SAFETY (the cast): the element type is the C type or its repr(transparent) wrapper.
                    let out = slice_mut(inst, F, "values", values.cast::<$ety>(), nValues)?;
                    Ok(inst.$getter(vrs, out))
                })
            }
        }

        pub unsafe extern "C" fn $set<M: Model>(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $cty,
            nValues: usize,
        ) -> fmi3Status {
            const F: &str = stringify!($set);
            unsafe {
                call::<M>(instance, F, |inst| {
                    check_n_values(inst, F, nValueReferences, nValues)?;
                    let vrs = slice(inst, F, "valueReferences", valueReferences, nValueReferences)?;
                    let v = slice(inst, F, "values", values.cast::<$ety>(), nValues)?;
                    #[allow(clippy::redundant_closure_call)]
                    let v = ($conv)(&*inst, v)?;
                    Ok(inst.$setter(vrs, &v))
                })
            }
        }
    )*};
}

get_set! {
    fmi3GetFloat64, fmi3SetFloat64: fmi3Float64 as f64 =>
        get_real, set_real(|_, v| Ok::<_, Status>(v));
    fmi3GetInt32, fmi3SetInt32: fmi3Int32 as i32 =>
        get_integer, set_integer(|_, v| Ok::<_, Status>(v));
    fmi3GetInt64, fmi3SetInt64: fmi3Int64 as i64 =>
        get_enumeration, set_enumeration(|_, v| Ok::<_, Status>(v));
    fmi3GetBoolean, fmi3SetBoolean: fmi3Boolean as CBool =>
        get_boolean, set_boolean(|_, v| Ok::<_, Status>(v));
    fmi3GetString, fmi3SetString: fmi3String as fmi3String =>
        get_string, set_string(|inst: &Instance<M>, v: &[fmi3String]| {
            v.iter()
                .map(|p| str_arg(*p).ok_or_else(|| inst.error("fmi3SetString", "a value is null or not UTF-8")))
                .collect::<Result<Vec<_>, _>>()
        });
}

/// The get and set functions of the types this FMU has no variable of, one row
/// each: `name(the arguments after the references) in allowed states => type`.
macro_rules! absent_types {
    ($($name:ident($($arg:ident: $ty:ty),*) in $allowed:expr => $type_name:literal;)*) => {$(
        pub unsafe extern "C" fn $name<M: Model>(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            $($arg: $ty),*
        ) -> fmi3Status {
            const F: &str = stringify!($name);
            $(let _ = $arg;)*
            unsafe {
                call::<M>(instance, F, |inst| {
                    let vrs = slice(inst, F, "valueReferences", valueReferences, nValueReferences)?;
                    Ok(inst.refuse_absent_type(F, $allowed, vrs, $type_name))
                })
            }
        }
    )*};
}

absent_types! {
    fmi3GetFloat32(_values: *mut fmi3Float32, _nValues: usize) in allowed::GET => "Float32";
    fmi3GetInt8(_values: *mut fmi3Int8, _nValues: usize) in allowed::GET => "Int8";
    fmi3GetUInt8(_values: *mut fmi3UInt8, _nValues: usize) in allowed::GET => "UInt8";
    fmi3GetInt16(_values: *mut fmi3Int16, _nValues: usize) in allowed::GET => "Int16";
    fmi3GetUInt16(_values: *mut fmi3UInt16, _nValues: usize) in allowed::GET => "UInt16";
    fmi3GetUInt32(_values: *mut fmi3UInt32, _nValues: usize) in allowed::GET => "UInt32";
    fmi3GetUInt64(_values: *mut fmi3UInt64, _nValues: usize) in allowed::GET => "UInt64";
    fmi3GetBinary(
        _valueSizes: *mut usize, _values: *mut fmi3Binary, _nValues: usize
    ) in allowed::GET => "Binary";
    fmi3GetClock(_values: *mut fmi3Clock) in allowed::GET => "Clock";
    fmi3SetFloat32(_values: *const fmi3Float32, _nValues: usize) in allowed::SET => "Float32";
    fmi3SetInt8(_values: *const fmi3Int8, _nValues: usize) in allowed::SET => "Int8";
    fmi3SetUInt8(_values: *const fmi3UInt8, _nValues: usize) in allowed::SET => "UInt8";
    fmi3SetInt16(_values: *const fmi3Int16, _nValues: usize) in allowed::SET => "Int16";
    fmi3SetUInt16(_values: *const fmi3UInt16, _nValues: usize) in allowed::SET => "UInt16";
    fmi3SetUInt32(_values: *const fmi3UInt32, _nValues: usize) in allowed::SET => "UInt32";
    fmi3SetUInt64(_values: *const fmi3UInt64, _nValues: usize) in allowed::SET => "UInt64";
    fmi3SetBinary(
        _valueSizes: *const usize, _values: *const fmi3Binary, _nValues: usize
    ) in allowed::SET => "Binary";
    fmi3SetClock(_values: *const fmi3Clock) in allowed::SET => "Clock";
}

/// Functions the FMU does not provide, each with its reason, refused after
/// the state check: `name(arguments) in allowed states: reason;`.
macro_rules! not_provided {
    ($($name:ident($($arg:ident: $ty:ty),*) in $allowed:expr => $why:literal;)*) => {$(
        pub unsafe extern "C" fn $name<M: Model>(instance: fmi3Instance, $($arg: $ty),*) -> fmi3Status {
            const F: &str = stringify!($name);
            $(let _ = $arg;)*
            unsafe { call::<M>(instance, F, |i| unsupported(i, F, $allowed, $why)) }
        }
    )*};
}

const ANY: u8 = allowed::ANY_BUT_FATAL;

not_provided! {
    fmi3GetNumberOfVariableDependencies(
        _valueReference: fmi3ValueReference, _nDependencies: *mut usize
    ) in ANY => "not provided (providesPerElementDependencies=\"false\"; the dependencies are in <ModelStructure>)";
    fmi3GetVariableDependencies(
        _dependent: fmi3ValueReference, _elementIndicesOfDependent: *mut usize,
        _independents: *mut fmi3ValueReference, _elementIndicesOfIndependents: *mut usize,
        _dependencyKinds: *mut fmi3DependencyKind, _nDependencies: usize
    ) in ANY => "not provided (providesPerElementDependencies=\"false\"; the dependencies are in <ModelStructure>)";
    fmi3GetDirectionalDerivative(
        _unknowns: *const fmi3ValueReference, _nUnknowns: usize,
        _knowns: *const fmi3ValueReference, _nKnowns: usize,
        _seed: *const fmi3Float64, _nSeed: usize,
        _sensitivity: *mut fmi3Float64, _nSensitivity: usize
    ) in allowed::GET => "not provided (providesDirectionalDerivatives=\"false\")";
    fmi3GetAdjointDerivative(
        _unknowns: *const fmi3ValueReference, _nUnknowns: usize,
        _knowns: *const fmi3ValueReference, _nKnowns: usize,
        _seed: *const fmi3Float64, _nSeed: usize,
        _sensitivity: *mut fmi3Float64, _nSensitivity: usize
    ) in allowed::GET => "not provided (providesAdjointDerivatives=\"false\")";
    fmi3EnterConfigurationMode() in ANY => "this FMU has no structural parameters, so no configuration mode";
    fmi3ExitConfigurationMode() in ANY => "this FMU has no structural parameters, so no configuration mode";
    fmi3GetIntervalDecimal(
        _valueReferences: *const fmi3ValueReference, _nValueReferences: usize,
        _intervals: *mut fmi3Float64, _qualifiers: *mut fmi3IntervalQualifier
    ) in ANY => "this FMU has no clocks";
    fmi3GetIntervalFraction(
        _valueReferences: *const fmi3ValueReference, _nValueReferences: usize,
        _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64,
        _qualifiers: *mut fmi3IntervalQualifier
    ) in ANY => "this FMU has no clocks";
    fmi3GetShiftDecimal(
        _valueReferences: *const fmi3ValueReference, _nValueReferences: usize,
        _shifts: *mut fmi3Float64
    ) in ANY => "this FMU has no clocks";
    fmi3GetShiftFraction(
        _valueReferences: *const fmi3ValueReference, _nValueReferences: usize,
        _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64
    ) in ANY => "this FMU has no clocks";
    fmi3SetIntervalDecimal(
        _valueReferences: *const fmi3ValueReference, _nValueReferences: usize,
        _intervals: *const fmi3Float64
    ) in ANY => "this FMU has no clocks";
    fmi3SetIntervalFraction(
        _valueReferences: *const fmi3ValueReference, _nValueReferences: usize,
        _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64
    ) in ANY => "this FMU has no clocks";
    fmi3SetShiftDecimal(
        _valueReferences: *const fmi3ValueReference, _nValueReferences: usize,
        _shifts: *const fmi3Float64
    ) in ANY => "this FMU has no clocks";
    fmi3SetShiftFraction(
        _valueReferences: *const fmi3ValueReference, _nValueReferences: usize,
        _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64
    ) in ANY => "this FMU has no clocks";
    fmi3EvaluateDiscreteStates() in ANY => "this FMU has no event mode (hasEventMode=\"false\")";
    fmi3UpdateDiscreteStates(
        _discreteStatesNeedUpdate: *mut fmi3Boolean, _terminateSimulation: *mut fmi3Boolean,
        _nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
        _valuesOfContinuousStatesChanged: *mut fmi3Boolean,
        _nextEventTimeDefined: *mut fmi3Boolean, _nextEventTime: *mut fmi3Float64
    ) in ANY => "this FMU has no event mode (hasEventMode=\"false\")";
    fmi3EnterContinuousTimeMode() in ANY => "a Model Exchange function; this FMU is Co-Simulation only";
    fmi3CompletedIntegratorStep(
        _noSetFMUStatePriorToCurrentPoint: fmi3Boolean, _enterEventMode: *mut fmi3Boolean,
        _terminateSimulation: *mut fmi3Boolean
    ) in ANY => "a Model Exchange function; this FMU is Co-Simulation only";
    fmi3SetTime(_time: fmi3Float64) in ANY => "a Model Exchange function; this FMU is Co-Simulation only";
    fmi3SetContinuousStates(
        _continuousStates: *const fmi3Float64, _nContinuousStates: usize
    ) in ANY => "a Model Exchange function; this FMU is Co-Simulation only";
    fmi3GetContinuousStateDerivatives(
        _derivatives: *mut fmi3Float64, _nContinuousStates: usize
    ) in ANY => "a Model Exchange function; this FMU is Co-Simulation only";
    fmi3GetEventIndicators(
        _eventIndicators: *mut fmi3Float64, _nEventIndicators: usize
    ) in ANY => "a Model Exchange function; this FMU is Co-Simulation only";
    fmi3GetContinuousStates(
        _continuousStates: *mut fmi3Float64, _nContinuousStates: usize
    ) in ANY => "a Model Exchange function; this FMU is Co-Simulation only";
    fmi3GetNominalsOfContinuousStates(
        _nominals: *mut fmi3Float64, _nContinuousStates: usize
    ) in ANY => "a Model Exchange function; this FMU is Co-Simulation only";
    fmi3GetNumberOfEventIndicators(
        _nEventIndicators: *mut usize
    ) in ANY => "a Model Exchange function; this FMU is Co-Simulation only";
    fmi3GetNumberOfContinuousStates(
        _nContinuousStates: *mut usize
    ) in ANY => "a Model Exchange function; this FMU is Co-Simulation only";
    fmi3EnterStepMode() in ANY => "this FMU has no event mode to leave (hasEventMode=\"false\"); fmi3ExitInitializationMode enters step mode";
    fmi3GetOutputDerivatives(
        _valueReferences: *const fmi3ValueReference, _nValueReferences: usize,
        _orders: *const fmi3Int32, _values: *mut fmi3Float64, _nValues: usize
    ) in allowed::AFTER_INIT => "not provided (maxOutputDerivativeOrder=\"0\")";
    fmi3ActivateModelPartition(
        _clockReference: fmi3ValueReference, _activationTime: fmi3Float64
    ) in ANY => "a Scheduled Execution function; this FMU is Co-Simulation only";
}

pub unsafe extern "C" fn fmi3GetFMUState<M: Model>(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    status3(unsafe { api::fmi2GetFMUstate::<M>(instance, FMUState) })
}

pub unsafe extern "C" fn fmi3SetFMUState<M: Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    status3(unsafe { api::fmi2SetFMUstate::<M>(instance, FMUState) })
}

pub unsafe extern "C" fn fmi3FreeFMUState<M: Model>(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    status3(unsafe { api::fmi2FreeFMUstate::<M>(instance, FMUState) })
}

pub unsafe extern "C" fn fmi3SerializedFMUStateSize<M: Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    status3(unsafe { api::fmi2SerializedFMUstateSize::<M>(instance, FMUState, size) })
}

pub unsafe extern "C" fn fmi3SerializeFMUState<M: Model>(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    status3(unsafe {
        api::fmi2SerializeFMUstate::<M>(instance, FMUState, serializedState.cast(), size)
    })
}

pub unsafe extern "C" fn fmi3DeserializeFMUState<M: Model>(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    status3(unsafe {
        api::fmi2DeSerializeFMUstate::<M>(instance, serializedState.cast(), size, FMUState)
    })
}

pub unsafe extern "C" fn fmi3DoStep<M: Model>(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    unsafe {
        call::<M>(instance, F, |i| {
            let event = non_null(i, F, "eventHandlingNeeded", eventHandlingNeeded)?;
            let terminate = non_null(i, F, "terminateSimulation", terminateSimulation)?;
            let early = non_null(i, F, "earlyReturn", earlyReturn)?;
            let last = non_null(i, F, "lastSuccessfulTime", lastSuccessfulTime)?;
            let s = i.do_step(currentCommunicationPoint, communicationStepSize);
            // The step is complete or refused: never early, never an event.
            *event = fmi3False;
            *terminate = fmi3False;
            *early = fmi3False;
            *last = i.time();
            Ok(s)
        })
    }
}

/// The opaque pointer types are the same in both standards.
const _: () = assert!(std::mem::size_of::<fmi3Instance>() == std::mem::size_of::<*mut c_void>());

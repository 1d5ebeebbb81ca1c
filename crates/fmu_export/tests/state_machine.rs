//! The export layer's state machine, through the C functions on the tiny
//! model: in each state an FMU can be in, which calls are carried out and
//! which are refused (fmi2Error, the state unchanged), as the FMI 2.0
//! standard's table of the Co-Simulation state machine says (section 4.2.4).
//! fmi2DoStep completes synchronously, so stepInProgress, stepFailed and
//! stepCanceled never occur.

mod common;

use common::{vr, Tiny, FAIL_INPUT, PANIC_INPUT};
use fmu_export::ffi::*;
use fmu_export::{api, Instance, MachineState, VarTable};
use std::ffi::CString;
use std::ptr::null_mut;
use MachineState::*;

type M = Tiny;

const CALLBACKS: fmi2CallbackFunctions = fmi2CallbackFunctions {
    logger: None,
    allocateMemory: None,
    freeMemory: None,
    stepFinished: None,
    componentEnvironment: null_mut(),
};

fn state_of(c: fmi2Component) -> MachineState {
    // SAFETY: a live component of this model.
    unsafe { &*(c as *const Instance<M>) }.machine_state()
}

/// A new instance brought into `state` through the C API.
fn instance_in(state: MachineState) -> fmi2Component {
    let guid = CString::new(<M as fmu_export::Model>::Vars::GUID).unwrap();
    unsafe {
        let c = api::fmi2Instantiate::<M>(
            c"sm".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &CALLBACKS,
            fmi2False,
            fmi2False,
        );
        assert!(!c.is_null());
        let ok = |s| assert_eq!(s, fmi2OK, "bringing an instance to {state:?}");
        if state != Instantiated {
            ok(api::fmi2SetupExperiment::<M>(
                c, fmi2False, 0.0, 0.0, fmi2True, 10.0,
            ));
            ok(api::fmi2EnterInitializationMode::<M>(c));
        }
        if !matches!(state, Instantiated | InitializationMode) {
            ok(api::fmi2ExitInitializationMode::<M>(c));
        }
        match state {
            Terminated => ok(api::fmi2Terminate::<M>(c)),
            Error | Fatal => {
                let u = if state == Error {
                    FAIL_INPUT
                } else {
                    PANIC_INPUT
                };
                ok(api::fmi2SetReal::<M>(c, &vr::U, 1, &u));
                let expected = if state == Error { fmi2Error } else { fmi2Fatal };
                assert_eq!(api::fmi2DoStep::<M>(c, 0.0, 0.1, fmi2True), expected);
            }
            _ => {}
        }
        assert_eq!(state_of(c), state);
        c
    }
}

/// A saved state of another instance (StepComplete), and its bytes.
fn foreign_state() -> (fmi2Component, fmi2FMUstate, Vec<u8>) {
    let other = instance_in(StepComplete);
    let mut s: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(api::fmi2GetFMUstate::<M>(other, &mut s), fmi2OK);
        let mut n = 0;
        assert_eq!(
            api::fmi2SerializedFMUstateSize::<M>(other, s, &mut n),
            fmi2OK
        );
        let mut bytes = vec![0u8; n];
        let p = bytes.as_mut_ptr() as *mut fmi2Byte;
        assert_eq!(api::fmi2SerializeFMUstate::<M>(other, s, p, n), fmi2OK);
        (other, s, bytes)
    }
}

type Probe = fn(fmi2Component) -> fmi2Status;

const ALL_BUT_FATAL: &[MachineState] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
];
const GET: &[MachineState] = &[InitializationMode, StepComplete, Terminated, Error];
const SET: &[MachineState] = &[Instantiated, InitializationMode, StepComplete];
const STATES: [MachineState; 6] = [
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
    Fatal,
];

/// Each function with a call that succeeds where the standard allows it, and
/// the states where it does.
fn probes() -> Vec<(&'static str, Probe, &'static [MachineState])> {
    unsafe fn get_state(c: fmi2Component) -> fmi2Status {
        let mut s: fmi2FMUstate = null_mut();
        let status = unsafe { api::fmi2GetFMUstate::<M>(c, &mut s) };
        if !s.is_null() {
            unsafe { api::fmi2FreeFMUstate::<M>(c, &mut s) };
        }
        status
    }
    vec![
        (
            "fmi2SetDebugLogging",
            |c| unsafe { api::fmi2SetDebugLogging::<M>(c, fmi2True, 0, std::ptr::null()) },
            ALL_BUT_FATAL,
        ),
        (
            "fmi2SetupExperiment",
            |c| unsafe { api::fmi2SetupExperiment::<M>(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) },
            &[Instantiated],
        ),
        (
            "fmi2EnterInitializationMode",
            |c| unsafe { api::fmi2EnterInitializationMode::<M>(c) },
            &[Instantiated],
        ),
        (
            "fmi2ExitInitializationMode",
            |c| unsafe { api::fmi2ExitInitializationMode::<M>(c) },
            &[InitializationMode],
        ),
        (
            "fmi2Terminate",
            |c| unsafe { api::fmi2Terminate::<M>(c) },
            &[StepComplete],
        ),
        (
            "fmi2Reset",
            |c| unsafe { api::fmi2Reset::<M>(c) },
            ALL_BUT_FATAL,
        ),
        (
            "fmi2GetReal",
            |c| unsafe { api::fmi2GetReal::<M>(c, &vr::Y, 1, &mut 0.0) },
            GET,
        ),
        (
            "fmi2GetInteger",
            |c| unsafe { api::fmi2GetInteger::<M>(c, &vr::M, 1, &mut 0) },
            GET,
        ),
        (
            "fmi2GetBoolean",
            |c| unsafe { api::fmi2GetBoolean::<M>(c, &vr::NB, 1, &mut 0) },
            GET,
        ),
        (
            "fmi2GetString",
            |c| unsafe { api::fmi2GetString::<M>(c, &vr::LABEL, 1, &mut std::ptr::null()) },
            GET,
        ),
        (
            "fmi2SetReal",
            |c| unsafe { api::fmi2SetReal::<M>(c, &vr::U, 1, &2.0) },
            SET,
        ),
        (
            "fmi2SetInteger",
            |c| unsafe { api::fmi2SetInteger::<M>(c, &vr::N, 1, &3) },
            SET,
        ),
        (
            "fmi2SetBoolean",
            |c| unsafe { api::fmi2SetBoolean::<M>(c, &vr::B, 1, &fmi2True) },
            SET,
        ),
        (
            // A fixed parameter: before and during initialization only.
            "fmi2SetString",
            |c| unsafe { api::fmi2SetString::<M>(c, &vr::LABEL, 1, &c"new".as_ptr()) },
            &[Instantiated, InitializationMode],
        ),
        (
            "fmi2GetFMUstate",
            |c| unsafe { get_state(c) },
            ALL_BUT_FATAL,
        ),
        (
            "fmi2SetFMUstate",
            |c| {
                let (other, s, _) = foreign_state();
                unsafe { api::fmi2SetFMUstate::<M>(c, s) }.max(free_foreign(other, s))
            },
            ALL_BUT_FATAL,
        ),
        (
            "fmi2FreeFMUstate",
            |c| {
                let (other, mut s, _) = foreign_state();
                let status = unsafe { api::fmi2FreeFMUstate::<M>(c, &mut s) };
                status.max(free_foreign(other, s))
            },
            ALL_BUT_FATAL,
        ),
        (
            "fmi2SerializedFMUstateSize",
            |c| {
                let (other, s, bytes) = foreign_state();
                let mut n = 0;
                let status = unsafe { api::fmi2SerializedFMUstateSize::<M>(c, s, &mut n) };
                assert!(status != fmi2OK || n == bytes.len());
                status.max(free_foreign(other, s))
            },
            ALL_BUT_FATAL,
        ),
        (
            "fmi2SerializeFMUstate",
            |c| {
                let (other, s, bytes) = foreign_state();
                let mut out = vec![0u8; bytes.len()];
                let p = out.as_mut_ptr() as *mut fmi2Byte;
                let status = unsafe { api::fmi2SerializeFMUstate::<M>(c, s, p, out.len()) };
                assert!(status != fmi2OK || out == bytes);
                status.max(free_foreign(other, s))
            },
            ALL_BUT_FATAL,
        ),
        (
            "fmi2DeSerializeFMUstate",
            |c| {
                let (other, s, bytes) = foreign_state();
                let mut mine: fmi2FMUstate = null_mut();
                let p = bytes.as_ptr() as *const fmi2Byte;
                let status =
                    unsafe { api::fmi2DeSerializeFMUstate::<M>(c, p, bytes.len(), &mut mine) };
                if !mine.is_null() {
                    unsafe { api::fmi2FreeFMUstate::<M>(c, &mut mine) };
                }
                status.max(free_foreign(other, s))
            },
            ALL_BUT_FATAL,
        ),
        (
            "fmi2DoStep",
            |c| unsafe { api::fmi2DoStep::<M>(c, 0.0, 0.1, fmi2True) },
            &[StepComplete],
        ),
        (
            "fmi2GetRealStatus",
            |c| unsafe { api::fmi2GetRealStatus::<M>(c, fmi2LastSuccessfulTime, &mut 0.0) },
            &[StepComplete, Terminated],
        ),
        (
            "fmi2GetBooleanStatus",
            |c| unsafe { api::fmi2GetBooleanStatus::<M>(c, fmi2Terminated, &mut 0) },
            &[StepComplete, Terminated],
        ),
    ]
}

fn free_foreign(other: fmi2Component, mut s: fmi2FMUstate) -> fmi2Status {
    unsafe {
        let status = api::fmi2FreeFMUstate::<M>(other, &mut s);
        api::fmi2FreeInstance::<M>(other);
        status
    }
}

#[test]
fn each_call_is_carried_out_exactly_in_the_states_the_standard_allows() {
    let mut failures = Vec::new();
    for (name, probe, allowed) in probes() {
        for state in STATES {
            let c = instance_in(state);
            let status = probe(c);
            let expected = if allowed.contains(&state) {
                fmi2OK
            } else {
                fmi2Error
            };
            if status != expected {
                failures.push(format!(
                    "{name} in {state:?}: {status}, expected {expected}"
                ));
            }
            if expected == fmi2Error && state_of(c) != state {
                failures.push(format!("{name} in {state:?} changed the state"));
            }
            unsafe { api::fmi2FreeInstance::<M>(c) };
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn functions_not_provided_are_errors_in_every_state_and_change_nothing() {
    let probes: [(&str, Probe); 7] = [
        ("fmi2GetDirectionalDerivative", |c| unsafe {
            api::fmi2GetDirectionalDerivative::<M>(c, &vr::Y, 1, &vr::U, 1, &1.0, &mut 0.0)
        }),
        ("fmi2SetRealInputDerivatives", |c| unsafe {
            api::fmi2SetRealInputDerivatives::<M>(c, &vr::U, 1, &1, &1.0)
        }),
        ("fmi2GetRealOutputDerivatives", |c| unsafe {
            api::fmi2GetRealOutputDerivatives::<M>(c, &vr::Y, 1, &1, &mut 0.0)
        }),
        ("fmi2CancelStep", |c| unsafe { api::fmi2CancelStep::<M>(c) }),
        ("fmi2GetStatus", |c| unsafe {
            api::fmi2GetStatus::<M>(c, fmi2DoStepStatus, &mut 0)
        }),
        ("fmi2GetIntegerStatus", |c| unsafe {
            api::fmi2GetIntegerStatus::<M>(c, fmi2DoStepStatus, &mut 0)
        }),
        ("fmi2GetStringStatus", |c| unsafe {
            api::fmi2GetStringStatus::<M>(c, fmi2PendingStatus, &mut std::ptr::null())
        }),
    ];
    for (name, probe) in probes {
        for state in STATES {
            let c = instance_in(state);
            assert_eq!(probe(c), fmi2Error, "{name} in {state:?}");
            assert_eq!(state_of(c), state, "{name} in {state:?}");
            unsafe { api::fmi2FreeInstance::<M>(c) };
        }
    }
}

#[test]
fn the_common_functions_answer_in_every_state_and_a_null_instance_is_an_error() {
    for state in STATES {
        let c = instance_in(state);
        let version = unsafe { std::ffi::CStr::from_ptr(api::fmi2GetVersion::<M>()) };
        assert_eq!(version, c"2.0");
        let platform = unsafe { std::ffi::CStr::from_ptr(api::fmi2GetTypesPlatform::<M>()) };
        assert_eq!(platform, c"default");
        unsafe { api::fmi2FreeInstance::<M>(c) };
    }
    for (name, probe, _) in probes() {
        assert_eq!(probe(null_mut()), fmi2Error, "{name} on NULL");
    }
}

#[test]
fn a_failed_step_is_the_error_state_and_a_panic_the_fatal_one_until_reset() {
    let c = instance_in(Error);
    unsafe {
        assert_eq!(api::fmi2Reset::<M>(c), fmi2OK);
        assert_eq!(state_of(c), Instantiated);
        api::fmi2FreeInstance::<M>(c);
    }
    let c = instance_in(Fatal);
    unsafe {
        assert_eq!(api::fmi2Reset::<M>(c), fmi2Error, "no way out of Fatal");
        assert_eq!(state_of(c), Fatal);
        api::fmi2FreeInstance::<M>(c);
    }
}

#[test]
fn reset_restores_the_start_values_and_the_start_time() {
    let c = instance_in(StepComplete);
    unsafe {
        assert_eq!(api::fmi2SetReal::<M>(c, &vr::K, 1, &7.0), fmi2OK);
        assert_eq!(api::fmi2DoStep::<M>(c, 0.0, 0.5, fmi2True), fmi2OK);
        assert_eq!(api::fmi2Reset::<M>(c), fmi2OK);
        let i = &*(c as *const Instance<M>);
        assert_eq!(i.machine_state(), Instantiated);
        assert_eq!(i.time(), 0.0);
        assert_eq!(*i.vars(), common::Vars::default());
        api::fmi2FreeInstance::<M>(c);
    }
}

#[test]
fn a_refused_boolean_get_leaves_the_masters_array_as_it_was() {
    let c = instance_in(StepComplete);
    unsafe {
        let vrs = [vr::NB, 999];
        let mut out = [7, 7];
        let status = api::fmi2GetBoolean::<M>(c, vrs.as_ptr(), 2, out.as_mut_ptr());
        assert_eq!(status, fmi2Error);
        assert_eq!(out, [7, 7]);
        assert_eq!(
            api::fmi2GetBoolean::<M>(c, vrs.as_ptr(), 1, out.as_mut_ptr()),
            fmi2OK
        );
        assert_eq!(out, [fmi2True, 7], "nb = !b, b false at the start");
        api::fmi2FreeInstance::<M>(c);
    }
}

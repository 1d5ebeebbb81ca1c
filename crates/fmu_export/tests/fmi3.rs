//! The FMI 3.0 functions of the export layer (`api3`), through the C ABI on the
//! tiny model: a run with every value type, the independent variable `time`, the
//! four outputs of fmi3DoStep, refusals that name the fmi3 function and FMI 3.0's
//! Step Mode, a panic that becomes fmi3Fatal instead of crossing C, and the log
//! going to the master's fmi3LogMessageCallback with its instance environment.

mod common;

use common::{vr, Tiny, PANIC_INPUT};
use fmu_export::api3;
use fmu_export::fmi3_abi::*;
use fmu_export::{Model, VarTable};
use std::ffi::{c_char, c_void, CStr, CString};

type M = Tiny;

/// What the FMU logged: (status, category, message).
type Log = Vec<(fmi3Status, String, String)>;

unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the environment is the test's Log; the strings are the FMU's C strings.
    let log = unsafe { &mut *(env as *mut Log) };
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.push((status, text(category), text(message)));
}

fn instantiate(log: &mut Log, token: &str) -> fmi3Instance {
    let token = CString::new(token).unwrap();
    unsafe {
        api3::fmi3InstantiateCoSimulation::<M>(
            c"t3".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            fmi3False,
            fmi3False,
            fmi3False,
            fmi3False,
            std::ptr::null(),
            0,
            log as *mut Log as *mut c_void,
            Some(log_message),
            None,
        )
    }
}

fn guid() -> &'static str {
    <<M as Model>::Vars as VarTable>::GUID
}

/// The value reference of `time`: one past the largest of the table.
fn time_vr() -> u32 {
    <<M as Model>::Vars as VarTable>::variables()
        .iter()
        .map(|v| v.vr)
        .max()
        .unwrap()
        + 1
}

#[test]
fn a_run_through_the_fmi3_functions() {
    let mut log = Log::new();
    let c = instantiate(&mut log, guid());
    assert!(!c.is_null());
    unsafe {
        assert_eq!(
            api3::fmi3EnterInitializationMode::<M>(c, fmi3False, 0.0, 0.0, fmi3True, 1.0),
            fmi3OK
        );
        let (u, n, b) = (2.0, 4, 2u8); // a Boolean byte other than 1 is true
        assert_eq!(api3::fmi3SetFloat64::<M>(c, &vr::U, 1, &u, 1), fmi3OK);
        assert_eq!(api3::fmi3SetInt32::<M>(c, &vr::N, 1, &n, 1), fmi3OK);
        assert_eq!(api3::fmi3SetBoolean::<M>(c, &vr::B, 1, &b, 1), fmi3OK);
        assert_eq!(api3::fmi3ExitInitializationMode::<M>(c), fmi3OK);
        let (mut event, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, -1.0);
        assert_eq!(
            api3::fmi3DoStep::<M>(
                c,
                0.0,
                0.25,
                fmi3True,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last
            ),
            fmi3OK
        );
        assert_eq!((event, terminate, early, last), (0, 0, 0, 0.25));
        let mut reals = [0.0; 2];
        let refs = [vr::Y, time_vr()];
        assert_eq!(
            api3::fmi3GetFloat64::<M>(c, refs.as_ptr(), 2, reals.as_mut_ptr(), 2),
            fmi3OK
        );
        // y = k u + x with x = x0 + u h (the tiny model's explicit step) and time 0.25.
        let mut k = 0.0;
        let mut x0 = 0.0;
        api3::fmi3GetFloat64::<M>(c, &vr::K, 1, &mut k, 1);
        api3::fmi3GetFloat64::<M>(c, &vr::X0, 1, &mut x0, 1);
        assert_eq!(reals, [k * u + x0 + u * 0.25, 0.25]);
        let (mut m, mut nb) = (0, 7u8);
        assert_eq!(api3::fmi3GetInt32::<M>(c, &vr::M, 1, &mut m, 1), fmi3OK);
        assert_eq!(api3::fmi3GetBoolean::<M>(c, &vr::NB, 1, &mut nb, 1), fmi3OK);
        assert_eq!((m, nb), (n + 1, 0));
        let mut label: fmi3String = std::ptr::null();
        assert_eq!(
            api3::fmi3GetString::<M>(c, &vr::LABEL, 1, &mut label, 1),
            fmi3OK
        );
        assert!(!label.is_null());
        assert_eq!(api3::fmi3Terminate::<M>(c), fmi3OK);
        api3::fmi3FreeInstance::<M>(c);
    }
    assert!(log.is_empty(), "{log:?}");
}

#[test]
fn refusals_name_the_fmi3_function_and_the_step_mode() {
    let mut log = Log::new();
    let c = instantiate(&mut log, guid());
    unsafe {
        api3::fmi3EnterInitializationMode::<M>(c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
        api3::fmi3ExitInitializationMode::<M>(c);
        assert_eq!(
            api3::fmi3EnterInitializationMode::<M>(c, fmi3False, 0.0, 0.0, fmi3False, 0.0),
            fmi3Error
        );
        let mut y = [0.0; 2];
        assert_eq!(
            api3::fmi3GetFloat64::<M>(c, &vr::Y, 1, y.as_mut_ptr(), 2),
            fmi3Error
        );
        let mut f = 0.0f32;
        assert_eq!(
            api3::fmi3GetFloat32::<M>(c, &vr::Y, 1, &mut f, 1),
            fmi3Error
        );
        assert_eq!(api3::fmi3EnterEventMode::<M>(c), fmi3Error);
        api3::fmi3FreeInstance::<M>(c);
    }
    let messages: Vec<&str> = log.iter().map(|(_, _, m)| m.as_str()).collect();
    assert_eq!(
        messages,
        [
            "fmi3EnterInitializationMode: not allowed in state StepMode",
            "fmi3GetFloat64: nValues = 2 differs from nValueReferences = 1 (every variable of this FMU is a scalar)",
            "fmi3GetFloat32: value reference 2 is y of type Real, not Float32: this FMU has no Float32 variables",
            "fmi3EnterEventMode: this FMU has no event mode (hasEventMode=\"false\")",
        ]
    );
    assert!(log
        .iter()
        .all(|(s, c, _)| *s == fmi3Error && c == "logStatusError"));
}

#[test]
fn a_panic_becomes_fmi3_fatal_and_a_wrong_token_no_instance() {
    let mut log = Log::new();
    assert!(instantiate(&mut log, "{another}").is_null());
    assert_eq!(log.len(), 1);
    assert!(
        log[0].2.starts_with(
            "fmi3InstantiateCoSimulation: instantiationToken \"{another}\" does not match"
        ),
        "{:?}",
        log[0]
    );
    log.clear();
    let c = instantiate(&mut log, guid());
    unsafe {
        api3::fmi3EnterInitializationMode::<M>(c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
        api3::fmi3ExitInitializationMode::<M>(c);
        assert_eq!(
            api3::fmi3SetFloat64::<M>(c, &vr::U, 1, &PANIC_INPUT, 1),
            fmi3OK
        );
        let (mut e, mut t, mut r, mut last) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(
            api3::fmi3DoStep::<M>(c, 0.0, 0.1, fmi3True, &mut e, &mut t, &mut r, &mut last),
            fmi3Fatal
        );
        // Fatal: nothing but fmi3FreeInstance any more.
        assert_eq!(api3::fmi3Reset::<M>(c), fmi3Error);
        api3::fmi3FreeInstance::<M>(c);
    }
    assert!(
        log.iter()
            .any(|(s, _, m)| *s == fmi3Fatal && m.starts_with("fmi3DoStep: internal error")),
        "{log:?}"
    );
}

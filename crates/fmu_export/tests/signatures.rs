//! The ABI against the FMI 2.0 standard, written out here independently of
//! the table in `fmi2_abi`: the 34 function names of `fmi2Functions.h` in its
//! order, each function type of `fmi2FunctionTypes.h` in the primitive C types
//! its typedefs expand to (on the platforms FMI 2.0 binaries run on: 32-bit
//! `int`, pointer-sized `size_t`), the sizes and layout of the types and the
//! callback struct, and the values of the enums.
//!
//! Both the table's pointer types and the export layer's generic functions
//! (`fmu_export::api`) must coerce to each function type below; as Rust has no
//! implicit conversion between function pointer types, a difference in any
//! argument or result type is a compile error of this test.

mod common;

use common::Tiny;
use fmu_export::api;
use fmu_export::ffi;
use std::ffi::{c_char, c_int, c_uint, c_void};
use std::mem::{align_of, offset_of, size_of};

type M = Tiny;

// The C types of fmi2TypesPlatform.h and fmi2FunctionTypes.h, in primitives.
type Component = *mut c_void; // fmi2Component, fmi2ComponentEnvironment, fmi2FMUstate
type Str = *const c_char; // fmi2String
type Int = c_int; // fmi2Integer, fmi2Boolean
type Vr = c_uint; // fmi2ValueReference
type Enum = c_uint; // fmi2Status, fmi2Type, fmi2StatusKind (all values non-negative)

/// Compiles only if `A` and `B` are one type.
fn same_type<A, B>()
where
    A: Same<B>,
{
}
trait Same<T> {}
impl<T> Same<T> for T {}

/// `header! { name: fn(C argument types) -> C result; ... }` checks each row
/// against the table and the export layer, and lists the names.
macro_rules! header {
    ($($name:ident: fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {{
        $(
            same_type::<ffi::types::$name, unsafe extern "C" fn($($arg),*) $(-> $ret)?>();
            let _: unsafe extern "C" fn($($arg),*) $(-> $ret)? = api::$name::<M>;
        )*
        [$(stringify!($name)),*]
    }};
}

#[test]
fn every_function_has_the_standard_name_and_signature() {
    let names = header! {
        fmi2GetTypesPlatform: fn() -> Str;
        fmi2GetVersion: fn() -> Str;
        fmi2SetDebugLogging: fn(Component, Int, usize, *const Str) -> Enum;
        fmi2Instantiate: fn(Str, Enum, Str, Str, *const ffi::fmi2CallbackFunctions, Int, Int) -> Component;
        fmi2FreeInstance: fn(Component);
        fmi2SetupExperiment: fn(Component, Int, f64, f64, Int, f64) -> Enum;
        fmi2EnterInitializationMode: fn(Component) -> Enum;
        fmi2ExitInitializationMode: fn(Component) -> Enum;
        fmi2Terminate: fn(Component) -> Enum;
        fmi2Reset: fn(Component) -> Enum;
        fmi2GetReal: fn(Component, *const Vr, usize, *mut f64) -> Enum;
        fmi2GetInteger: fn(Component, *const Vr, usize, *mut Int) -> Enum;
        fmi2GetBoolean: fn(Component, *const Vr, usize, *mut Int) -> Enum;
        fmi2GetString: fn(Component, *const Vr, usize, *mut Str) -> Enum;
        fmi2SetReal: fn(Component, *const Vr, usize, *const f64) -> Enum;
        fmi2SetInteger: fn(Component, *const Vr, usize, *const Int) -> Enum;
        fmi2SetBoolean: fn(Component, *const Vr, usize, *const Int) -> Enum;
        fmi2SetString: fn(Component, *const Vr, usize, *const Str) -> Enum;
        fmi2GetFMUstate: fn(Component, *mut Component) -> Enum;
        fmi2SetFMUstate: fn(Component, Component) -> Enum;
        fmi2FreeFMUstate: fn(Component, *mut Component) -> Enum;
        fmi2SerializedFMUstateSize: fn(Component, Component, *mut usize) -> Enum;
        fmi2SerializeFMUstate: fn(Component, Component, *mut c_char, usize) -> Enum;
        fmi2DeSerializeFMUstate: fn(Component, *const c_char, usize, *mut Component) -> Enum;
        fmi2GetDirectionalDerivative: fn(Component, *const Vr, usize, *const Vr, usize, *const f64, *mut f64) -> Enum;
        fmi2SetRealInputDerivatives: fn(Component, *const Vr, usize, *const Int, *const f64) -> Enum;
        fmi2GetRealOutputDerivatives: fn(Component, *const Vr, usize, *const Int, *mut f64) -> Enum;
        fmi2DoStep: fn(Component, f64, f64, Int) -> Enum;
        fmi2CancelStep: fn(Component) -> Enum;
        fmi2GetStatus: fn(Component, Enum, *mut Enum) -> Enum;
        fmi2GetRealStatus: fn(Component, Enum, *mut f64) -> Enum;
        fmi2GetIntegerStatus: fn(Component, Enum, *mut Int) -> Enum;
        fmi2GetBooleanStatus: fn(Component, Enum, *mut Int) -> Enum;
        fmi2GetStringStatus: fn(Component, Enum, *mut Str) -> Enum;
    };
    // The names and order of fmi2Functions.h: the common functions, then the
    // Co-Simulation ones. An FMU exports exactly these.
    assert_eq!(names.len(), 34);
    assert_eq!(fmu_export::FMI2_CS_FUNCTIONS, names);
    assert_eq!(ffi::FUNCTION_NAMES, names);
}

#[test]
fn types_and_the_callback_struct_have_the_header_layout() {
    let ptr = size_of::<*const c_void>();
    assert_eq!(size_of::<ffi::fmi2Real>(), 8);
    assert_eq!(size_of::<ffi::fmi2Integer>(), 4);
    assert_eq!(size_of::<ffi::fmi2Boolean>(), 4);
    assert_eq!(size_of::<ffi::fmi2ValueReference>(), 4);
    assert_eq!(size_of::<ffi::fmi2Char>(), 1);
    assert_eq!(size_of::<ffi::fmi2Byte>(), 1);
    assert_eq!(size_of::<ffi::fmi2Status>(), 4);
    assert_eq!(size_of::<ffi::fmi2Type>(), 4);
    assert_eq!(size_of::<ffi::fmi2StatusKind>(), 4);
    assert_eq!(size_of::<ffi::fmi2Component>(), ptr);
    assert_eq!(size_of::<ffi::fmi2String>(), ptr);

    // typedef struct { logger; allocateMemory; freeMemory; stepFinished;
    // componentEnvironment; } fmi2CallbackFunctions: five pointers in order,
    // the function pointers nullable (None is NULL).
    type Callbacks = ffi::fmi2CallbackFunctions;
    assert_eq!(size_of::<Callbacks>(), 5 * ptr);
    assert_eq!(align_of::<Callbacks>(), align_of::<*const c_void>());
    assert_eq!(offset_of!(Callbacks, logger), 0);
    assert_eq!(offset_of!(Callbacks, allocateMemory), ptr);
    assert_eq!(offset_of!(Callbacks, freeMemory), 2 * ptr);
    assert_eq!(offset_of!(Callbacks, stepFinished), 3 * ptr);
    assert_eq!(offset_of!(Callbacks, componentEnvironment), 4 * ptr);
    assert_eq!(size_of::<Option<ffi::fmi2CallbackLogger>>(), ptr);
    same_type::<ffi::fmi2CallbackAllocateMemory, unsafe extern "C" fn(usize, usize) -> *mut c_void>(
    );
    same_type::<ffi::fmi2CallbackFreeMemory, unsafe extern "C" fn(*mut c_void)>();
    same_type::<ffi::fmi2StepFinished, unsafe extern "C" fn(Component, Enum)>();
    same_type::<ffi::fmi2CallbackLogger, unsafe extern "C" fn(Component, Str, Enum, Str, Str, ...)>(
    );
}

#[test]
fn enum_values_are_the_standard_ones() {
    assert_eq!((ffi::fmi2False, ffi::fmi2True), (0, 1));
    assert_eq!(
        [
            ffi::fmi2OK,
            ffi::fmi2Warning,
            ffi::fmi2Discard,
            ffi::fmi2Error,
            ffi::fmi2Fatal,
            ffi::fmi2Pending
        ],
        [0, 1, 2, 3, 4, 5]
    );
    assert_eq!((ffi::fmi2ModelExchange, ffi::fmi2CoSimulation), (0, 1));
    assert_eq!(
        [
            ffi::fmi2DoStepStatus,
            ffi::fmi2PendingStatus,
            ffi::fmi2LastSuccessfulTime,
            ffi::fmi2Terminated
        ],
        [0, 1, 2, 3]
    );
    // The layer's status enum has the same values.
    use fmu_export::Status;
    assert_eq!(Status::Ok as ffi::fmi2Status, ffi::fmi2OK);
    assert_eq!(Status::Warning as ffi::fmi2Status, ffi::fmi2Warning);
    assert_eq!(Status::Discard as ffi::fmi2Status, ffi::fmi2Discard);
    assert_eq!(Status::Error as ffi::fmi2Status, ffi::fmi2Error);
    assert_eq!(Status::Fatal as ffi::fmi2Status, ffi::fmi2Fatal);
}

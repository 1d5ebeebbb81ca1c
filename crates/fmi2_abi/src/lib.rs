//! The FMI 2.0 Co-Simulation C ABI, declared once: the types of
//! `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h`, and the 34 functions of
//! `fmi2Functions.h` as one table, [`fmi2_functions!`].
//!
//! The export layer (`fmu_export`) generates the FMUs' exported functions from
//! the table; the importer (`cosim`) derives its function-pointer struct and
//! the symbol names it resolves from it. Neither writes a signature of its own.
//!
//! Only declarations: no code, no dependencies, `no_std`.
#![no_std]
#![forbid(unsafe_code)]
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use core::ffi::{c_char, c_int, c_uint, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

/// The C enums `fmi2Status`, `fmi2Type` and `fmi2StatusKind` (all values are
/// non-negative, so C compilers give them the representation of `unsigned int`).
pub type fmi2Status = c_uint;
pub type fmi2Type = c_uint;
pub type fmi2StatusKind = c_uint;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

pub const fmi2OK: fmi2Status = 0;
pub const fmi2Warning: fmi2Status = 1;
pub const fmi2Discard: fmi2Status = 2;
pub const fmi2Error: fmi2Status = 3;
pub const fmi2Fatal: fmi2Status = 4;
pub const fmi2Pending: fmi2Status = 5;

pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: a printf format and its arguments after `message`.
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    componentEnvironment: fmi2ComponentEnvironment,
    instanceName: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
    ...
);
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void;
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(obj: *mut c_void);
pub type fmi2StepFinished =
    unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status);

/// `fmi2CallbackFunctions`. FMI 2.0 lets the FMU keep the pointer to it, so the
/// master keeps it alive as long as the instance.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    pub stepFinished: Option<fmi2StepFinished>,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// The 34 functions of the FMI 2.0 Co-Simulation API, in the order of
/// `fmi2Functions.h`: each row is `name / snake_case_name: fn(arguments) -> result;`.
///
/// `fmi2_functions!(callback!(extra tokens))` expands to
/// `callback! { (extra tokens) rows... }`, so that a user generates what it
/// needs (extern functions, a struct of function pointers, a list of names)
/// from this one table. The types are written with full paths into this crate.
///
/// The table writes once what the header repeats: in a `component` group a row
/// `name / snake(arguments);` takes the component first and returns
/// `fmi2Status`; a `values` row `get / get_snake, set / set_snake: T;` is the
/// getter and the setter of a `T` array (the getters first, in the table's
/// order, then the setters); a bare `{ }` group holds full rows.
///
/// ```
/// macro_rules! names {
///     (() $($name:ident / $snake:ident: fn($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
///         [$(stringify!($name)),*]
///     };
/// }
/// let names = fmi2_abi::fmi2_functions!(names!());
/// assert_eq!(names.len(), 34);
/// assert_eq!(names[27], "fmi2DoStep");
/// ```
#[macro_export]
macro_rules! fmi2_functions {
    ($($callback:ident)::+ ! ( $($extra:tt)* )) => {
        $crate::__fmi2_rows! {
            [[$($callback)::+] ($($extra)*)] []
            // Common functions
            {
                fmi2GetTypesPlatform / get_types_platform: fn() -> *const ::core::ffi::c_char;
                fmi2GetVersion / get_version: fn() -> *const ::core::ffi::c_char;
            }
            component {
                fmi2SetDebugLogging / set_debug_logging(
                    loggingOn: $crate::fmi2Boolean,
                    nCategories: usize,
                    categories: *const $crate::fmi2String,
                );
            }
            {
                fmi2Instantiate / instantiate: fn(
                    instanceName: $crate::fmi2String,
                    fmuType: $crate::fmi2Type,
                    fmuGUID: $crate::fmi2String,
                    fmuResourceLocation: $crate::fmi2String,
                    functions: *const $crate::fmi2CallbackFunctions,
                    visible: $crate::fmi2Boolean,
                    loggingOn: $crate::fmi2Boolean
                ) -> $crate::fmi2Component;
                fmi2FreeInstance / free_instance: fn(c: $crate::fmi2Component);
            }
            component {
                fmi2SetupExperiment / setup_experiment(
                    toleranceDefined: $crate::fmi2Boolean,
                    tolerance: $crate::fmi2Real,
                    startTime: $crate::fmi2Real,
                    stopTimeDefined: $crate::fmi2Boolean,
                    stopTime: $crate::fmi2Real,
                );
                fmi2EnterInitializationMode / enter_initialization_mode();
                fmi2ExitInitializationMode / exit_initialization_mode();
                fmi2Terminate / terminate();
                fmi2Reset / reset();
            }
            values {
                fmi2GetReal / get_real, fmi2SetReal / set_real: $crate::fmi2Real;
                fmi2GetInteger / get_integer, fmi2SetInteger / set_integer: $crate::fmi2Integer;
                fmi2GetBoolean / get_boolean, fmi2SetBoolean / set_boolean: $crate::fmi2Boolean;
                fmi2GetString / get_string, fmi2SetString / set_string: $crate::fmi2String;
            }
            component {
                fmi2GetFMUstate / get_fmu_state(FMUstate: *mut $crate::fmi2FMUstate);
                fmi2SetFMUstate / set_fmu_state(FMUstate: $crate::fmi2FMUstate);
                fmi2FreeFMUstate / free_fmu_state(FMUstate: *mut $crate::fmi2FMUstate);
                fmi2SerializedFMUstateSize / serialized_fmu_state_size(FMUstate: $crate::fmi2FMUstate, size: *mut usize);
                fmi2SerializeFMUstate / serialize_fmu_state(
                    FMUstate: $crate::fmi2FMUstate,
                    serializedState: *mut $crate::fmi2Byte,
                    size: usize,
                );
                fmi2DeSerializeFMUstate / deserialize_fmu_state(
                    serializedState: *const $crate::fmi2Byte,
                    size: usize,
                    FMUstate: *mut $crate::fmi2FMUstate,
                );
                fmi2GetDirectionalDerivative / get_directional_derivative(
                    vUnknown_ref: *const $crate::fmi2ValueReference,
                    nUnknown: usize,
                    vKnown_ref: *const $crate::fmi2ValueReference,
                    nKnown: usize,
                    dvKnown: *const $crate::fmi2Real,
                    dvUnknown: *mut $crate::fmi2Real,
                );
                // Co-Simulation functions
                fmi2SetRealInputDerivatives / set_real_input_derivatives(
                    vr: *const $crate::fmi2ValueReference,
                    nvr: usize,
                    order: *const $crate::fmi2Integer,
                    value: *const $crate::fmi2Real,
                );
                fmi2GetRealOutputDerivatives / get_real_output_derivatives(
                    vr: *const $crate::fmi2ValueReference,
                    nvr: usize,
                    order: *const $crate::fmi2Integer,
                    value: *mut $crate::fmi2Real,
                );
                fmi2DoStep / do_step(
                    currentCommunicationPoint: $crate::fmi2Real,
                    communicationStepSize: $crate::fmi2Real,
                    noSetFMUStatePriorToCurrentPoint: $crate::fmi2Boolean,
                );
                fmi2CancelStep / cancel_step();
                fmi2GetStatus / get_status(s: $crate::fmi2StatusKind, value: *mut $crate::fmi2Status);
                fmi2GetRealStatus / get_real_status(s: $crate::fmi2StatusKind, value: *mut $crate::fmi2Real);
                fmi2GetIntegerStatus / get_integer_status(s: $crate::fmi2StatusKind, value: *mut $crate::fmi2Integer);
                fmi2GetBooleanStatus / get_boolean_status(s: $crate::fmi2StatusKind, value: *mut $crate::fmi2Boolean);
                fmi2GetStringStatus / get_string_status(s: $crate::fmi2StatusKind, value: *mut $crate::fmi2String);
            }
        }
    };
}

/// The expansion of [`fmi2_functions!`]: each group of rows is turned into
/// full rows and appended, in order, to the second bracket, which goes to the
/// callback once all groups are read.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_rows {
    ([[$($callback:ident)::+] $extra:tt] [$($rows:tt)*]) => {
        $($callback)::+ ! { $extra $($rows)* }
    };
    ($head:tt [$($rows:tt)*] { $($row:tt)* } $($groups:tt)*) => {
        $crate::__fmi2_rows! { $head [$($rows)* $($row)*] $($groups)* }
    };
    ($head:tt [$($rows:tt)*] component {
        $($name:ident / $snake:ident($($arg:ident: $ty:ty),* $(,)?);)*
    } $($groups:tt)*) => {
        $crate::__fmi2_rows! { $head [$($rows)* $(
            $name / $snake: fn(c: $crate::fmi2Component $(, $arg: $ty)*) -> $crate::fmi2Status;
        )*] $($groups)* }
    };
    ($head:tt $rows:tt values {
        $($get:ident / $get_snake:ident, $set:ident / $set_snake:ident: $element:ty;)*
    } $($groups:tt)*) => {
        $crate::__fmi2_rows! { $head $rows component {
            $($get / $get_snake(vr: *const $crate::fmi2ValueReference, nvr: usize, value: *mut $element);)*
            $($set / $set_snake(vr: *const $crate::fmi2ValueReference, nvr: usize, value: *const $element);)*
        } $($groups)* }
    };
}

/// The header's `fmi2<Name>TYPE` typedefs, one per row of the table.
macro_rules! function_types {
    (() $($name:ident / $snake:ident: fn($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
        /// The function types of `fmi2FunctionTypes.h` (`fmi2GetRealTYPE`, ...), as pointers.
        pub mod types {
            $(
                #[doc = concat!("`", stringify!($name), "TYPE*`")]
                pub type $name = unsafe extern "C" fn($($arg: $ty),*) $(-> $ret)?;
            )*
        }

        /// The symbol names of the 34 functions, in the order of the table.
        pub const FUNCTION_NAMES: [&str; 34] = [$(stringify!($name)),*];
    };
}

fmi2_functions!(function_types!());

/// Declares a vocabulary enum of the standard: its variants with their XML
/// names, `NAMES` in that order, `parse` and `name`, and `Display` as the name.
macro_rules! vocabulary {
    ($(#[$doc:meta])* $ty:ident { $($variant:ident = $name:literal),* $(,)? }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $ty {
            $($variant),*
        }

        impl $ty {
            /// The XML names, in the order of the variants.
            pub const NAMES: &'static [&'static str] = &[$($name),*];

            /// The variant an XML attribute names.
            pub fn parse(s: &str) -> Option<Self> {
                match s {
                    $($name => Some(Self::$variant),)*
                    _ => None,
                }
            }

            /// The XML name.
            pub fn name(self) -> &'static str {
                match self {
                    $(Self::$variant => $name),*
                }
            }
        }

        impl core::fmt::Display for $ty {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

vocabulary!(
    /// A variable's causality (FMI 2.0 section 2.2.7; FMI 3.0 keeps these
    /// and adds structuralParameter, which the project does not use).
    Causality {
        Parameter = "parameter",
        CalculatedParameter = "calculatedParameter",
        Input = "input",
        Output = "output",
        Local = "local",
        Independent = "independent",
    }
);

vocabulary!(
    /// A variable's variability (FMI 2.0 section 2.2.7).
    Variability {
        Constant = "constant",
        Fixed = "fixed",
        Tunable = "tunable",
        Discrete = "discrete",
        Continuous = "continuous",
    }
);

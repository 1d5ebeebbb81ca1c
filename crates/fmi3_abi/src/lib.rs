//! The FMI 3.0 C ABI, declared once: the types of `fmi3PlatformTypes.h` and
//! `fmi3FunctionTypes.h`, and the 75 functions of `fmi3Functions.h` as one
//! table, [`fmi3_functions!`] — the sibling of `fmi2_abi`'s table.
//!
//! The export layer (`fmu_export`) generates the FMUs' `fmi3*` exports from
//! the table beside their `fmi2*` ones (the names differ, so one library
//! carries both sets); the importer (`cosim`) derives its function-pointer
//! struct and the symbol names it resolves from it.
//!
//! Only declarations: no code, no dependencies, `no_std`.
#![no_std]
#![forbid(unsafe_code)]
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use core::ffi::{c_char, c_int, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
/// The numeric types of `fmi3PlatformTypes.h`, each the Rust type of its size.
macro_rules! numeric_types {
    ($($fmi:ident = $rust:ty),* $(,)?) => {
        $(#[doc = concat!("`", stringify!($rust), "`")] pub type $fmi = $rust;)*
    };
}
numeric_types! {
    fmi3Float32 = f32, fmi3Float64 = f64,
    fmi3Int8 = i8, fmi3UInt8 = u8, fmi3Int16 = i16, fmi3UInt16 = u16,
    fmi3Int32 = i32, fmi3UInt32 = u32, fmi3Int64 = i64, fmi3UInt64 = u64,
}
/// C's `bool`, one byte. Declared as `u8` rather than Rust's `bool`, so that a
/// byte other than 0 or 1 from a master is read as true instead of being
/// undefined behaviour.
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
/// C's `bool`, as [`fmi3Boolean`].
pub type fmi3Clock = u8;

pub const fmi3True: fmi3Boolean = 1;
pub const fmi3False: fmi3Boolean = 0;
pub const fmi3ClockActive: fmi3Clock = 1;
pub const fmi3ClockInactive: fmi3Clock = 0;

/// The C enums `fmi3Status`, `fmi3DependencyKind` and `fmi3IntervalQualifier`
/// (non-negative values: C compilers give them the representation of `int`
/// or `unsigned int`, the same in the calling conventions of the platforms).
pub type fmi3Status = c_int;
pub type fmi3DependencyKind = c_int;
pub type fmi3IntervalQualifier = c_int;

pub const fmi3OK: fmi3Status = 0;
pub const fmi3Warning: fmi3Status = 1;
pub const fmi3Discard: fmi3Status = 2;
pub const fmi3Error: fmi3Status = 3;
pub const fmi3Fatal: fmi3Status = 4;

/// `fmi3LogMessageCallback`: the message is a complete string (no format).
pub type fmi3LogMessageCallback = unsafe extern "C" fn(
    instanceEnvironment: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
);
pub type fmi3ClockUpdateCallback =
    unsafe extern "C" fn(instanceEnvironment: fmi3InstanceEnvironment);
pub type fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    instanceEnvironment: fmi3InstanceEnvironment,
    intermediateUpdateTime: fmi3Float64,
    intermediateVariableSetRequested: fmi3Boolean,
    intermediateVariableGetAllowed: fmi3Boolean,
    intermediateStepFinished: fmi3Boolean,
    canReturnEarly: fmi3Boolean,
    earlyReturnRequested: *mut fmi3Boolean,
    earlyReturnTime: *mut fmi3Float64,
);
pub type fmi3LockPreemptionCallback = unsafe extern "C" fn();
pub type fmi3UnlockPreemptionCallback = unsafe extern "C" fn();

/// The 75 functions of the FMI 3.0 API, in the order of `fmi3Functions.h`:
/// each row the callback gets is `name / snake_case_name: fn(arguments) -> result;`.
///
/// The table writes once what the header repeats: an `instantiate` row lists
/// the arguments after the five that the three `fmi3Instantiate*` share; in an
/// `instance` group a row
/// `name / snake(arguments);` takes the instance first and returns `fmi3Status`;
/// in a `references` group the value references and their number follow the
/// instance; a `values` row `get / get_snake, set / set_snake: T;` is the getter
/// and the setter of a `T` array (`values`, `nValues`), the getters in the
/// table's order followed by the `then_get` rows, then the setters and the
/// `then_set` rows; a `shared(arguments)`
/// group lists functions of one signature; a bare `{ }` group holds full rows.
///
/// `fmi3_functions!(callback!(extra tokens))` expands to
/// `callback! { (extra tokens) rows... }`, as `fmi2_abi::fmi2_functions!` does.
///
/// ```
/// macro_rules! names {
///     (() $($name:ident / $snake:ident: fn($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
///         [$(stringify!($name)),*]
///     };
/// }
/// let names = fmi3_abi::fmi3_functions!(names!());
/// assert_eq!(names.len(), 75);
/// assert_eq!(names[3], "fmi3InstantiateCoSimulation");
/// assert_eq!(names[73], "fmi3DoStep");
/// ```
#[macro_export]
macro_rules! fmi3_functions {
    ($($callback:ident)::+ ! ( $($extra:tt)* )) => {
        $crate::__fmi3_rows! {
            [[$($callback)::+] ($($extra)*)] []
            // Common functions
            {
                fmi3GetVersion / get_version: fn() -> *const ::core::ffi::c_char;
            }
            instance {
                fmi3SetDebugLogging / set_debug_logging(
                    loggingOn: $crate::fmi3Boolean,
                    nCategories: usize,
                    categories: *const $crate::fmi3String,
                );
            }
            instantiate {
                fmi3InstantiateModelExchange / instantiate_model_exchange(
                    instanceEnvironment: $crate::fmi3InstanceEnvironment,
                    logMessage: Option<$crate::fmi3LogMessageCallback>,
                );
                fmi3InstantiateCoSimulation / instantiate_co_simulation(
                    eventModeUsed: $crate::fmi3Boolean,
                    earlyReturnAllowed: $crate::fmi3Boolean,
                    requiredIntermediateVariables: *const $crate::fmi3ValueReference,
                    nRequiredIntermediateVariables: usize,
                    instanceEnvironment: $crate::fmi3InstanceEnvironment,
                    logMessage: Option<$crate::fmi3LogMessageCallback>,
                    intermediateUpdate: Option<$crate::fmi3IntermediateUpdateCallback>,
                );
                fmi3InstantiateScheduledExecution / instantiate_scheduled_execution(
                    instanceEnvironment: $crate::fmi3InstanceEnvironment,
                    logMessage: Option<$crate::fmi3LogMessageCallback>,
                    clockUpdate: Option<$crate::fmi3ClockUpdateCallback>,
                    lockPreemption: Option<$crate::fmi3LockPreemptionCallback>,
                    unlockPreemption: Option<$crate::fmi3UnlockPreemptionCallback>,
                );
            }
            {
                fmi3FreeInstance / free_instance: fn(instance: $crate::fmi3Instance);
            }
            instance {
                fmi3EnterInitializationMode / enter_initialization_mode(
                    toleranceDefined: $crate::fmi3Boolean,
                    tolerance: $crate::fmi3Float64,
                    startTime: $crate::fmi3Float64,
                    stopTimeDefined: $crate::fmi3Boolean,
                    stopTime: $crate::fmi3Float64,
                );
                fmi3ExitInitializationMode / exit_initialization_mode();
                fmi3EnterEventMode / enter_event_mode();
                fmi3Terminate / terminate();
                fmi3Reset / reset();
            }
            // Getting and setting variable values
            values {
                fmi3GetFloat32 / get_float32, fmi3SetFloat32 / set_float32: f32;
                fmi3GetFloat64 / get_float64, fmi3SetFloat64 / set_float64: f64;
                fmi3GetInt8 / get_int8, fmi3SetInt8 / set_int8: i8;
                fmi3GetUInt8 / get_uint8, fmi3SetUInt8 / set_uint8: u8;
                fmi3GetInt16 / get_int16, fmi3SetInt16 / set_int16: i16;
                fmi3GetUInt16 / get_uint16, fmi3SetUInt16 / set_uint16: u16;
                fmi3GetInt32 / get_int32, fmi3SetInt32 / set_int32: i32;
                fmi3GetUInt32 / get_uint32, fmi3SetUInt32 / set_uint32: u32;
                fmi3GetInt64 / get_int64, fmi3SetInt64 / set_int64: i64;
                fmi3GetUInt64 / get_uint64, fmi3SetUInt64 / set_uint64: u64;
                fmi3GetBoolean / get_boolean, fmi3SetBoolean / set_boolean: $crate::fmi3Boolean;
                fmi3GetString / get_string, fmi3SetString / set_string: $crate::fmi3String;
            } then_get {
                fmi3GetBinary / get_binary(valueSizes: *mut usize, values: *mut $crate::fmi3Binary, nValues: usize);
                fmi3GetClock / get_clock(values: *mut $crate::fmi3Clock);
            } then_set {
                fmi3SetBinary / set_binary(valueSizes: *const usize, values: *const $crate::fmi3Binary, nValues: usize);
                fmi3SetClock / set_clock(values: *const $crate::fmi3Clock);
            }
            // Variable dependencies
            instance {
                fmi3GetNumberOfVariableDependencies / get_number_of_variable_dependencies(
                    valueReference: $crate::fmi3ValueReference,
                    nDependencies: *mut usize,
                );
                fmi3GetVariableDependencies / get_variable_dependencies(
                    dependent: $crate::fmi3ValueReference,
                    elementIndicesOfDependent: *mut usize,
                    independents: *mut $crate::fmi3ValueReference,
                    elementIndicesOfIndependents: *mut usize,
                    dependencyKinds: *mut $crate::fmi3DependencyKind,
                    nDependencies: usize,
                );
            }
            // FMU state
            instance {
                fmi3GetFMUState / get_fmu_state(FMUState: *mut $crate::fmi3FMUState);
                fmi3SetFMUState / set_fmu_state(FMUState: $crate::fmi3FMUState);
                fmi3FreeFMUState / free_fmu_state(FMUState: *mut $crate::fmi3FMUState);
                fmi3SerializedFMUStateSize / serialized_fmu_state_size(
                    FMUState: $crate::fmi3FMUState,
                    size: *mut usize,
                );
                fmi3SerializeFMUState / serialize_fmu_state(
                    FMUState: $crate::fmi3FMUState,
                    serializedState: *mut $crate::fmi3Byte,
                    size: usize,
                );
                fmi3DeserializeFMUState / deserialize_fmu_state(
                    serializedState: *const $crate::fmi3Byte,
                    size: usize,
                    FMUState: *mut $crate::fmi3FMUState,
                );
            }
            // Partial derivatives
            shared(
                unknowns: *const $crate::fmi3ValueReference,
                nUnknowns: usize,
                knowns: *const $crate::fmi3ValueReference,
                nKnowns: usize,
                seed: *const $crate::fmi3Float64,
                nSeed: usize,
                sensitivity: *mut $crate::fmi3Float64,
                nSensitivity: usize,
            ) {
                fmi3GetDirectionalDerivative / get_directional_derivative;
                fmi3GetAdjointDerivative / get_adjoint_derivative;
            }
            // Configuration mode
            instance {
                fmi3EnterConfigurationMode / enter_configuration_mode();
                fmi3ExitConfigurationMode / exit_configuration_mode();
            }
            // Clocks
            references {
                fmi3GetIntervalDecimal / get_interval_decimal(
                    intervals: *mut $crate::fmi3Float64,
                    qualifiers: *mut $crate::fmi3IntervalQualifier,
                );
                fmi3GetIntervalFraction / get_interval_fraction(
                    counters: *mut u64,
                    resolutions: *mut u64,
                    qualifiers: *mut $crate::fmi3IntervalQualifier,
                );
                fmi3GetShiftDecimal / get_shift_decimal(shifts: *mut $crate::fmi3Float64);
                fmi3GetShiftFraction / get_shift_fraction(
                    counters: *mut u64,
                    resolutions: *mut u64,
                );
                fmi3SetIntervalDecimal / set_interval_decimal(
                    intervals: *const $crate::fmi3Float64,
                );
                fmi3SetIntervalFraction / set_interval_fraction(
                    counters: *const u64,
                    resolutions: *const u64,
                );
                fmi3SetShiftDecimal / set_shift_decimal(shifts: *const $crate::fmi3Float64);
                fmi3SetShiftFraction / set_shift_fraction(
                    counters: *const u64,
                    resolutions: *const u64,
                );
            }
            instance {
                fmi3EvaluateDiscreteStates / evaluate_discrete_states();
                fmi3UpdateDiscreteStates / update_discrete_states(
                    discreteStatesNeedUpdate: *mut $crate::fmi3Boolean,
                    terminateSimulation: *mut $crate::fmi3Boolean,
                    nominalsOfContinuousStatesChanged: *mut $crate::fmi3Boolean,
                    valuesOfContinuousStatesChanged: *mut $crate::fmi3Boolean,
                    nextEventTimeDefined: *mut $crate::fmi3Boolean,
                    nextEventTime: *mut $crate::fmi3Float64,
                );
            }
            // Model Exchange
            instance {
                fmi3EnterContinuousTimeMode / enter_continuous_time_mode();
                fmi3CompletedIntegratorStep / completed_integrator_step(
                    noSetFMUStatePriorToCurrentPoint: $crate::fmi3Boolean,
                    enterEventMode: *mut $crate::fmi3Boolean,
                    terminateSimulation: *mut $crate::fmi3Boolean,
                );
                fmi3SetTime / set_time(time: $crate::fmi3Float64);
                fmi3SetContinuousStates / set_continuous_states(continuousStates: *const $crate::fmi3Float64, nContinuousStates: usize);
                fmi3GetContinuousStateDerivatives / get_continuous_state_derivatives(derivatives: *mut $crate::fmi3Float64, nContinuousStates: usize);
                fmi3GetEventIndicators / get_event_indicators(eventIndicators: *mut $crate::fmi3Float64, nEventIndicators: usize);
                fmi3GetContinuousStates / get_continuous_states(continuousStates: *mut $crate::fmi3Float64, nContinuousStates: usize);
                fmi3GetNominalsOfContinuousStates / get_nominals_of_continuous_states(nominals: *mut $crate::fmi3Float64, nContinuousStates: usize);
                fmi3GetNumberOfEventIndicators / get_number_of_event_indicators(nEventIndicators: *mut usize);
                fmi3GetNumberOfContinuousStates / get_number_of_continuous_states(nContinuousStates: *mut usize);
            }
            // Co-Simulation
            instance {
                fmi3EnterStepMode / enter_step_mode();
            }
            references {
                fmi3GetOutputDerivatives / get_output_derivatives(
                    orders: *const i32,
                    values: *mut $crate::fmi3Float64,
                    nValues: usize,
                );
            }
            instance {
                fmi3DoStep / do_step(
                    currentCommunicationPoint: $crate::fmi3Float64,
                    communicationStepSize: $crate::fmi3Float64,
                    noSetFMUStatePriorToCurrentPoint: $crate::fmi3Boolean,
                    eventHandlingNeeded: *mut $crate::fmi3Boolean,
                    terminateSimulation: *mut $crate::fmi3Boolean,
                    earlyReturn: *mut $crate::fmi3Boolean,
                    lastSuccessfulTime: *mut $crate::fmi3Float64,
                );
            }
            // Scheduled Execution
            instance {
                fmi3ActivateModelPartition / activate_model_partition(
                    clockReference: $crate::fmi3ValueReference,
                    activationTime: $crate::fmi3Float64,
                );
            }
        }
    };
}

/// The expansion of [`fmi3_functions!`]: each group of rows is turned into
/// full rows and appended, in order, to the second bracket, which goes to the
/// callback once all groups are read.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_rows {
    ([[$($callback:ident)::+] $extra:tt] [$($rows:tt)*]) => {
        $($callback)::+ ! { $extra $($rows)* }
    };
    ($head:tt [$($rows:tt)*] { $($row:tt)* } $($groups:tt)*) => {
        $crate::__fmi3_rows! { $head [$($rows)* $($row)*] $($groups)* }
    };
    ($head:tt [$($rows:tt)*] instance {
        $($name:ident / $snake:ident($($arg:ident: $ty:ty),* $(,)?);)*
    } $($groups:tt)*) => {
        $crate::__fmi3_rows! { $head [$($rows)* $(
            $name / $snake: fn(instance: $crate::fmi3Instance $(, $arg: $ty)*) -> $crate::fmi3Status;
        )*] $($groups)* }
    };
    ($head:tt [$($rows:tt)*] instantiate {
        $($name:ident / $snake:ident($($arg:ident: $ty:ty),* $(,)?);)*
    } $($groups:tt)*) => {
        $crate::__fmi3_rows! { $head [$($rows)* $(
            $name / $snake: fn(
                instanceName: $crate::fmi3String,
                instantiationToken: $crate::fmi3String,
                resourcePath: $crate::fmi3String,
                visible: $crate::fmi3Boolean,
                loggingOn: $crate::fmi3Boolean
                $(, $arg: $ty)*
            ) -> $crate::fmi3Instance;
        )*] $($groups)* }
    };
    ($head:tt $rows:tt references {
        $($name:ident / $snake:ident($($arg:ident: $ty:ty),* $(,)?);)*
    } $($groups:tt)*) => {
        $crate::__fmi3_rows! { $head $rows instance { $(
            $name / $snake(
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize
                $(, $arg: $ty)*
            );
        )* } $($groups)* }
    };
    ($head:tt $rows:tt values {
        $($get:ident / $get_snake:ident, $set:ident / $set_snake:ident: $element:ty;)*
    } then_get { $($get_rest:tt)* } then_set { $($set_rest:tt)* } $($groups:tt)*) => {
        $crate::__fmi3_rows! { $head $rows references {
            $($get / $get_snake(values: *mut $element, nValues: usize);)*
            $($get_rest)*
        } references {
            $($set / $set_snake(values: *const $element, nValues: usize);)*
            $($set_rest)*
        } $($groups)* }
    };
    ($head:tt $rows:tt shared $arguments:tt { $($name:ident / $snake:ident;)* } $($groups:tt)*) => {
        $crate::__fmi3_rows! { $head $rows instance { $($name / $snake $arguments;)* } $($groups)* }
    };
}

/// The header's `fmi3<Name>TYPE` typedefs, one per row of the table.
macro_rules! function_types {
    (() $($name:ident / $snake:ident: fn($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
        /// The function types of `fmi3FunctionTypes.h` (`fmi3GetFloat64TYPE`, ...), as pointers.
        pub mod types {
            $(
                #[doc = concat!("`", stringify!($name), "TYPE*`")]
                pub type $name = unsafe extern "C" fn($($arg: $ty),*) $(-> $ret)?;
            )*
        }

        /// The symbol names of the 75 functions, in the order of the table.
        pub const FUNCTION_NAMES: [&str; 75] = [$(stringify!($name)),*];
    };
}

fmi3_functions!(function_types!());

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
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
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
/// each row is `name / snake_case_name: fn(arguments) -> result;`.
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
        $($callback)::+ ! {
            ($($extra)*)
            // Common functions
            fmi3GetVersion / get_version: fn() -> *const ::core::ffi::c_char;
            fmi3SetDebugLogging / set_debug_logging: fn(
                instance: $crate::fmi3Instance,
                loggingOn: $crate::fmi3Boolean,
                nCategories: usize,
                categories: *const $crate::fmi3String
            ) -> $crate::fmi3Status;
            fmi3InstantiateModelExchange / instantiate_model_exchange: fn(
                instanceName: $crate::fmi3String,
                instantiationToken: $crate::fmi3String,
                resourcePath: $crate::fmi3String,
                visible: $crate::fmi3Boolean,
                loggingOn: $crate::fmi3Boolean,
                instanceEnvironment: $crate::fmi3InstanceEnvironment,
                logMessage: Option<$crate::fmi3LogMessageCallback>
            ) -> $crate::fmi3Instance;
            fmi3InstantiateCoSimulation / instantiate_co_simulation: fn(
                instanceName: $crate::fmi3String,
                instantiationToken: $crate::fmi3String,
                resourcePath: $crate::fmi3String,
                visible: $crate::fmi3Boolean,
                loggingOn: $crate::fmi3Boolean,
                eventModeUsed: $crate::fmi3Boolean,
                earlyReturnAllowed: $crate::fmi3Boolean,
                requiredIntermediateVariables: *const $crate::fmi3ValueReference,
                nRequiredIntermediateVariables: usize,
                instanceEnvironment: $crate::fmi3InstanceEnvironment,
                logMessage: Option<$crate::fmi3LogMessageCallback>,
                intermediateUpdate: Option<$crate::fmi3IntermediateUpdateCallback>
            ) -> $crate::fmi3Instance;
            fmi3InstantiateScheduledExecution / instantiate_scheduled_execution: fn(
                instanceName: $crate::fmi3String,
                instantiationToken: $crate::fmi3String,
                resourcePath: $crate::fmi3String,
                visible: $crate::fmi3Boolean,
                loggingOn: $crate::fmi3Boolean,
                instanceEnvironment: $crate::fmi3InstanceEnvironment,
                logMessage: Option<$crate::fmi3LogMessageCallback>,
                clockUpdate: Option<$crate::fmi3ClockUpdateCallback>,
                lockPreemption: Option<$crate::fmi3LockPreemptionCallback>,
                unlockPreemption: Option<$crate::fmi3UnlockPreemptionCallback>
            ) -> $crate::fmi3Instance;
            fmi3FreeInstance / free_instance: fn(instance: $crate::fmi3Instance);
            fmi3EnterInitializationMode / enter_initialization_mode: fn(
                instance: $crate::fmi3Instance,
                toleranceDefined: $crate::fmi3Boolean,
                tolerance: $crate::fmi3Float64,
                startTime: $crate::fmi3Float64,
                stopTimeDefined: $crate::fmi3Boolean,
                stopTime: $crate::fmi3Float64
            ) -> $crate::fmi3Status;
            fmi3ExitInitializationMode / exit_initialization_mode: fn(instance: $crate::fmi3Instance) -> $crate::fmi3Status;
            fmi3EnterEventMode / enter_event_mode: fn(instance: $crate::fmi3Instance) -> $crate::fmi3Status;
            fmi3Terminate / terminate: fn(instance: $crate::fmi3Instance) -> $crate::fmi3Status;
            fmi3Reset / reset: fn(instance: $crate::fmi3Instance) -> $crate::fmi3Status;
            // Getting and setting variable values
            fmi3GetFloat32 / get_float32: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut f32,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetFloat64 / get_float64: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut f64,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetInt8 / get_int8: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut i8,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetUInt8 / get_uint8: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut u8,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetInt16 / get_int16: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut i16,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetUInt16 / get_uint16: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut u16,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetInt32 / get_int32: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut i32,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetUInt32 / get_uint32: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut u32,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetInt64 / get_int64: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut i64,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetUInt64 / get_uint64: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut u64,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetBoolean / get_boolean: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut $crate::fmi3Boolean,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetString / get_string: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut $crate::fmi3String,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetBinary / get_binary: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                valueSizes: *mut usize,
                values: *mut $crate::fmi3Binary,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3GetClock / get_clock: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *mut $crate::fmi3Clock
            ) -> $crate::fmi3Status;
            fmi3SetFloat32 / set_float32: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const f32,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetFloat64 / set_float64: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const f64,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetInt8 / set_int8: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const i8,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetUInt8 / set_uint8: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const u8,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetInt16 / set_int16: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const i16,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetUInt16 / set_uint16: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const u16,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetInt32 / set_int32: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const i32,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetUInt32 / set_uint32: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const u32,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetInt64 / set_int64: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const i64,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetUInt64 / set_uint64: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const u64,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetBoolean / set_boolean: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const $crate::fmi3Boolean,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetString / set_string: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const $crate::fmi3String,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetBinary / set_binary: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                valueSizes: *const usize,
                values: *const $crate::fmi3Binary,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3SetClock / set_clock: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                values: *const $crate::fmi3Clock
            ) -> $crate::fmi3Status;
            // Variable dependencies
            fmi3GetNumberOfVariableDependencies / get_number_of_variable_dependencies: fn(
                instance: $crate::fmi3Instance,
                valueReference: $crate::fmi3ValueReference,
                nDependencies: *mut usize
            ) -> $crate::fmi3Status;
            fmi3GetVariableDependencies / get_variable_dependencies: fn(
                instance: $crate::fmi3Instance,
                dependent: $crate::fmi3ValueReference,
                elementIndicesOfDependent: *mut usize,
                independents: *mut $crate::fmi3ValueReference,
                elementIndicesOfIndependents: *mut usize,
                dependencyKinds: *mut $crate::fmi3DependencyKind,
                nDependencies: usize
            ) -> $crate::fmi3Status;
            // FMU state
            fmi3GetFMUState / get_fmu_state: fn(
                instance: $crate::fmi3Instance,
                FMUState: *mut $crate::fmi3FMUState
            ) -> $crate::fmi3Status;
            fmi3SetFMUState / set_fmu_state: fn(
                instance: $crate::fmi3Instance,
                FMUState: $crate::fmi3FMUState
            ) -> $crate::fmi3Status;
            fmi3FreeFMUState / free_fmu_state: fn(
                instance: $crate::fmi3Instance,
                FMUState: *mut $crate::fmi3FMUState
            ) -> $crate::fmi3Status;
            fmi3SerializedFMUStateSize / serialized_fmu_state_size: fn(
                instance: $crate::fmi3Instance,
                FMUState: $crate::fmi3FMUState,
                size: *mut usize
            ) -> $crate::fmi3Status;
            fmi3SerializeFMUState / serialize_fmu_state: fn(
                instance: $crate::fmi3Instance,
                FMUState: $crate::fmi3FMUState,
                serializedState: *mut $crate::fmi3Byte,
                size: usize
            ) -> $crate::fmi3Status;
            fmi3DeserializeFMUState / deserialize_fmu_state: fn(
                instance: $crate::fmi3Instance,
                serializedState: *const $crate::fmi3Byte,
                size: usize,
                FMUState: *mut $crate::fmi3FMUState
            ) -> $crate::fmi3Status;
            // Partial derivatives
            fmi3GetDirectionalDerivative / get_directional_derivative: fn(
                instance: $crate::fmi3Instance,
                unknowns: *const $crate::fmi3ValueReference,
                nUnknowns: usize,
                knowns: *const $crate::fmi3ValueReference,
                nKnowns: usize,
                seed: *const $crate::fmi3Float64,
                nSeed: usize,
                sensitivity: *mut $crate::fmi3Float64,
                nSensitivity: usize
            ) -> $crate::fmi3Status;
            fmi3GetAdjointDerivative / get_adjoint_derivative: fn(
                instance: $crate::fmi3Instance,
                unknowns: *const $crate::fmi3ValueReference,
                nUnknowns: usize,
                knowns: *const $crate::fmi3ValueReference,
                nKnowns: usize,
                seed: *const $crate::fmi3Float64,
                nSeed: usize,
                sensitivity: *mut $crate::fmi3Float64,
                nSensitivity: usize
            ) -> $crate::fmi3Status;
            // Configuration mode
            fmi3EnterConfigurationMode / enter_configuration_mode: fn(instance: $crate::fmi3Instance) -> $crate::fmi3Status;
            fmi3ExitConfigurationMode / exit_configuration_mode: fn(instance: $crate::fmi3Instance) -> $crate::fmi3Status;
            // Clocks
            fmi3GetIntervalDecimal / get_interval_decimal: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                intervals: *mut $crate::fmi3Float64,
                qualifiers: *mut $crate::fmi3IntervalQualifier
            ) -> $crate::fmi3Status;
            fmi3GetIntervalFraction / get_interval_fraction: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                counters: *mut u64,
                resolutions: *mut u64,
                qualifiers: *mut $crate::fmi3IntervalQualifier
            ) -> $crate::fmi3Status;
            fmi3GetShiftDecimal / get_shift_decimal: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                shifts: *mut $crate::fmi3Float64
            ) -> $crate::fmi3Status;
            fmi3GetShiftFraction / get_shift_fraction: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                counters: *mut u64,
                resolutions: *mut u64
            ) -> $crate::fmi3Status;
            fmi3SetIntervalDecimal / set_interval_decimal: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                intervals: *const $crate::fmi3Float64
            ) -> $crate::fmi3Status;
            fmi3SetIntervalFraction / set_interval_fraction: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                counters: *const u64,
                resolutions: *const u64
            ) -> $crate::fmi3Status;
            fmi3SetShiftDecimal / set_shift_decimal: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                shifts: *const $crate::fmi3Float64
            ) -> $crate::fmi3Status;
            fmi3SetShiftFraction / set_shift_fraction: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                counters: *const u64,
                resolutions: *const u64
            ) -> $crate::fmi3Status;
            fmi3EvaluateDiscreteStates / evaluate_discrete_states: fn(instance: $crate::fmi3Instance) -> $crate::fmi3Status;
            fmi3UpdateDiscreteStates / update_discrete_states: fn(
                instance: $crate::fmi3Instance,
                discreteStatesNeedUpdate: *mut $crate::fmi3Boolean,
                terminateSimulation: *mut $crate::fmi3Boolean,
                nominalsOfContinuousStatesChanged: *mut $crate::fmi3Boolean,
                valuesOfContinuousStatesChanged: *mut $crate::fmi3Boolean,
                nextEventTimeDefined: *mut $crate::fmi3Boolean,
                nextEventTime: *mut $crate::fmi3Float64
            ) -> $crate::fmi3Status;
            // Model Exchange
            fmi3EnterContinuousTimeMode / enter_continuous_time_mode: fn(instance: $crate::fmi3Instance) -> $crate::fmi3Status;
            fmi3CompletedIntegratorStep / completed_integrator_step: fn(
                instance: $crate::fmi3Instance,
                noSetFMUStatePriorToCurrentPoint: $crate::fmi3Boolean,
                enterEventMode: *mut $crate::fmi3Boolean,
                terminateSimulation: *mut $crate::fmi3Boolean
            ) -> $crate::fmi3Status;
            fmi3SetTime / set_time: fn(
                instance: $crate::fmi3Instance,
                time: $crate::fmi3Float64
            ) -> $crate::fmi3Status;
            fmi3SetContinuousStates / set_continuous_states: fn(
                instance: $crate::fmi3Instance,
                continuousStates: *const $crate::fmi3Float64,
                nContinuousStates: usize
            ) -> $crate::fmi3Status;
            fmi3GetContinuousStateDerivatives / get_continuous_state_derivatives: fn(
                instance: $crate::fmi3Instance,
                derivatives: *mut $crate::fmi3Float64,
                nContinuousStates: usize
            ) -> $crate::fmi3Status;
            fmi3GetEventIndicators / get_event_indicators: fn(
                instance: $crate::fmi3Instance,
                eventIndicators: *mut $crate::fmi3Float64,
                nEventIndicators: usize
            ) -> $crate::fmi3Status;
            fmi3GetContinuousStates / get_continuous_states: fn(
                instance: $crate::fmi3Instance,
                continuousStates: *mut $crate::fmi3Float64,
                nContinuousStates: usize
            ) -> $crate::fmi3Status;
            fmi3GetNominalsOfContinuousStates / get_nominals_of_continuous_states: fn(
                instance: $crate::fmi3Instance,
                nominals: *mut $crate::fmi3Float64,
                nContinuousStates: usize
            ) -> $crate::fmi3Status;
            fmi3GetNumberOfEventIndicators / get_number_of_event_indicators: fn(
                instance: $crate::fmi3Instance,
                nEventIndicators: *mut usize
            ) -> $crate::fmi3Status;
            fmi3GetNumberOfContinuousStates / get_number_of_continuous_states: fn(
                instance: $crate::fmi3Instance,
                nContinuousStates: *mut usize
            ) -> $crate::fmi3Status;
            // Co-Simulation
            fmi3EnterStepMode / enter_step_mode: fn(instance: $crate::fmi3Instance) -> $crate::fmi3Status;
            fmi3GetOutputDerivatives / get_output_derivatives: fn(
                instance: $crate::fmi3Instance,
                valueReferences: *const $crate::fmi3ValueReference,
                nValueReferences: usize,
                orders: *const i32,
                values: *mut $crate::fmi3Float64,
                nValues: usize
            ) -> $crate::fmi3Status;
            fmi3DoStep / do_step: fn(
                instance: $crate::fmi3Instance,
                currentCommunicationPoint: $crate::fmi3Float64,
                communicationStepSize: $crate::fmi3Float64,
                noSetFMUStatePriorToCurrentPoint: $crate::fmi3Boolean,
                eventHandlingNeeded: *mut $crate::fmi3Boolean,
                terminateSimulation: *mut $crate::fmi3Boolean,
                earlyReturn: *mut $crate::fmi3Boolean,
                lastSuccessfulTime: *mut $crate::fmi3Float64
            ) -> $crate::fmi3Status;
            // Scheduled Execution
            fmi3ActivateModelPartition / activate_model_partition: fn(
                instance: $crate::fmi3Instance,
                clockReference: $crate::fmi3ValueReference,
                activationTime: $crate::fmi3Float64
            ) -> $crate::fmi3Status;
        }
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

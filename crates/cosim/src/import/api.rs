//! The 34 functions of the FMI 2.0 Co-Simulation C API, resolved from a loaded library.

use std::ffi::{c_char, c_int, c_uint, c_void};

/// fmi2Component, fmi2FMUstate, fmi2ComponentEnvironment.
pub type Pointer = *mut c_void;
pub type Fmi2String = *const c_char;
pub type Fmi2Boolean = c_int;
pub type Fmi2Integer = c_int;
pub type Fmi2ValueReference = c_uint;
pub type Fmi2Status = c_int;
/// fmi2Type and fmi2StatusKind are C enums.
pub type Fmi2Enum = c_int;

/// `fmi2CallbackFunctions`. FMI 2.0 lets the FMU keep the pointer to it, so it lives as
/// long as the instance.
#[repr(C)]
pub struct CallbackFunctions {
    /// The variadic `fmi2CallbackLogger` (csrc/logger.c).
    pub logger: Option<super::logger::LoggerCallback>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(Pointer, Fmi2Status)>,
    pub component_environment: Pointer,
}

macro_rules! fmi2_api {
    ($($field:ident = $symbol:literal: fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The FMI 2.0 functions of one library, as C function pointers (valid while the
        /// library stays loaded). All 34 are resolved so that an incomplete library is refused
        /// when it is loaded; the master does not call every one of them.
        #[allow(dead_code)]
        pub struct Api {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        /// The names of the 34 FMI 2.0 Co-Simulation functions.
        pub const FMI2_CS_FUNCTIONS: &[&str] = &[$($symbol),*];

        impl Api {
            /// Resolve every function; the error lists the missing ones.
            pub fn resolve(library: &libloading::Library) -> Result<Api, Vec<&'static str>> {
                let mut missing = Vec::new();
                $(
                    // SAFETY: the symbol is only read as the function pointer type that the
                    // FMI 2.0 header (fmi2FunctionTypes.h) declares for this name.
                    let $field = unsafe {
                        library.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(
                            concat!($symbol, "\0").as_bytes(),
                        )
                    }
                    .map(|symbol| *symbol)
                    .map_err(|_| missing.push($symbol))
                    .ok();
                )*
                $(
                    let Some($field) = $field else { return Err(missing) };
                )*
                Ok(Api { $($field,)* })
            }
        }
    };
}

fmi2_api! {
    get_types_platform = "fmi2GetTypesPlatform": fn() -> Fmi2String;
    get_version = "fmi2GetVersion": fn() -> Fmi2String;
    set_debug_logging = "fmi2SetDebugLogging": fn(Pointer, Fmi2Boolean, usize, *const Fmi2String) -> Fmi2Status;
    instantiate = "fmi2Instantiate": fn(Fmi2String, Fmi2Enum, Fmi2String, Fmi2String, *const CallbackFunctions, Fmi2Boolean, Fmi2Boolean) -> Pointer;
    free_instance = "fmi2FreeInstance": fn(Pointer);
    setup_experiment = "fmi2SetupExperiment": fn(Pointer, Fmi2Boolean, f64, f64, Fmi2Boolean, f64) -> Fmi2Status;
    enter_initialization_mode = "fmi2EnterInitializationMode": fn(Pointer) -> Fmi2Status;
    exit_initialization_mode = "fmi2ExitInitializationMode": fn(Pointer) -> Fmi2Status;
    terminate = "fmi2Terminate": fn(Pointer) -> Fmi2Status;
    reset = "fmi2Reset": fn(Pointer) -> Fmi2Status;
    get_real = "fmi2GetReal": fn(Pointer, *const Fmi2ValueReference, usize, *mut f64) -> Fmi2Status;
    get_integer = "fmi2GetInteger": fn(Pointer, *const Fmi2ValueReference, usize, *mut Fmi2Integer) -> Fmi2Status;
    get_boolean = "fmi2GetBoolean": fn(Pointer, *const Fmi2ValueReference, usize, *mut Fmi2Boolean) -> Fmi2Status;
    get_string = "fmi2GetString": fn(Pointer, *const Fmi2ValueReference, usize, *mut Fmi2String) -> Fmi2Status;
    set_real = "fmi2SetReal": fn(Pointer, *const Fmi2ValueReference, usize, *const f64) -> Fmi2Status;
    set_integer = "fmi2SetInteger": fn(Pointer, *const Fmi2ValueReference, usize, *const Fmi2Integer) -> Fmi2Status;
    set_boolean = "fmi2SetBoolean": fn(Pointer, *const Fmi2ValueReference, usize, *const Fmi2Boolean) -> Fmi2Status;
    set_string = "fmi2SetString": fn(Pointer, *const Fmi2ValueReference, usize, *const Fmi2String) -> Fmi2Status;
    get_fmu_state = "fmi2GetFMUstate": fn(Pointer, *mut Pointer) -> Fmi2Status;
    set_fmu_state = "fmi2SetFMUstate": fn(Pointer, Pointer) -> Fmi2Status;
    free_fmu_state = "fmi2FreeFMUstate": fn(Pointer, *mut Pointer) -> Fmi2Status;
    serialized_fmu_state_size = "fmi2SerializedFMUstateSize": fn(Pointer, Pointer, *mut usize) -> Fmi2Status;
    serialize_fmu_state = "fmi2SerializeFMUstate": fn(Pointer, Pointer, *mut c_char, usize) -> Fmi2Status;
    deserialize_fmu_state = "fmi2DeSerializeFMUstate": fn(Pointer, *const c_char, usize, *mut Pointer) -> Fmi2Status;
    get_directional_derivative = "fmi2GetDirectionalDerivative": fn(Pointer, *const Fmi2ValueReference, usize, *const Fmi2ValueReference, usize, *const f64, *mut f64) -> Fmi2Status;
    set_real_input_derivatives = "fmi2SetRealInputDerivatives": fn(Pointer, *const Fmi2ValueReference, usize, *const Fmi2Integer, *const f64) -> Fmi2Status;
    get_real_output_derivatives = "fmi2GetRealOutputDerivatives": fn(Pointer, *const Fmi2ValueReference, usize, *const Fmi2Integer, *mut f64) -> Fmi2Status;
    do_step = "fmi2DoStep": fn(Pointer, f64, f64, Fmi2Boolean) -> Fmi2Status;
    cancel_step = "fmi2CancelStep": fn(Pointer) -> Fmi2Status;
    get_status = "fmi2GetStatus": fn(Pointer, Fmi2Enum, *mut Fmi2Status) -> Fmi2Status;
    get_real_status = "fmi2GetRealStatus": fn(Pointer, Fmi2Enum, *mut f64) -> Fmi2Status;
    get_integer_status = "fmi2GetIntegerStatus": fn(Pointer, Fmi2Enum, *mut Fmi2Integer) -> Fmi2Status;
    get_boolean_status = "fmi2GetBooleanStatus": fn(Pointer, Fmi2Enum, *mut Fmi2Boolean) -> Fmi2Status;
    get_string_status = "fmi2GetStringStatus": fn(Pointer, Fmi2Enum, *mut Fmi2String) -> Fmi2Status;
}

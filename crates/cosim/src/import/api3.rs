//! The 75 functions of the FMI 3.0 C API, resolved from a loaded library, with the
//! signatures of the one table in `fmi3_abi` (the sibling of `api.rs`).

/// The FMI 3.0 functions of one library, as C function pointers (valid while the library
/// stays loaded). The ones a Co-Simulation master calls are required; the others are
/// resolved when present (a Co-Simulation FMU need not export Model Exchange's).
macro_rules! fmi3_api {
    (() $($symbol:ident / $field:ident: fn($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
        #[allow(dead_code)]
        pub struct Api {
            $(pub $field: Option<fmi3_abi::types::$symbol>,)*
        }

        /// The names of the 75 FMI 3.0 functions.
        pub const FMI3_FUNCTIONS: &[&str] = &[$(stringify!($symbol)),*];

        impl Api {
            /// Whether the library exports `name`.
            fn has(&self, name: &str) -> bool {
                match name {
                    $(stringify!($symbol) => self.$field.is_some(),)*
                    _ => false,
                }
            }

            fn lookup(library: &libloading::Library) -> Api {
                Api {
                    $(
                        // SAFETY: the symbol is only read as the function pointer type that
                        // the FMI 3.0 header (fmi3FunctionTypes.h) declares for this name.
                        $field: unsafe {
                            library.get::<fmi3_abi::types::$symbol>(
                                concat!(stringify!($symbol), "\0").as_bytes(),
                            )
                        }
                        .map(|symbol| *symbol)
                        .ok(),
                    )*
                }
            }
        }
    };
}

fmi3_abi::fmi3_functions!(fmi3_api!());

/// What a Co-Simulation master calls (FMI 3.0, section 4: the functions of the
/// Co-Simulation interface it uses).
pub const FMI3_CS_REQUIRED: &[&str] = &[
    "fmi3GetVersion",
    "fmi3InstantiateCoSimulation",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat64",
    "fmi3SetFloat64",
    "fmi3GetInt32",
    "fmi3SetInt32",
    "fmi3GetBoolean",
    "fmi3SetBoolean",
    "fmi3GetString",
    "fmi3SetString",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3DoStep",
];

/// The functions the master calls, resolved (the others stay optional).
pub struct Cs {
    pub instantiate: fmi3_abi::types::fmi3InstantiateCoSimulation,
    pub free_instance: fmi3_abi::types::fmi3FreeInstance,
    pub enter_initialization_mode: fmi3_abi::types::fmi3EnterInitializationMode,
    pub exit_initialization_mode: fmi3_abi::types::fmi3ExitInitializationMode,
    pub terminate: fmi3_abi::types::fmi3Terminate,
    pub reset: fmi3_abi::types::fmi3Reset,
    pub get_float64: fmi3_abi::types::fmi3GetFloat64,
    pub set_float64: fmi3_abi::types::fmi3SetFloat64,
    pub get_int32: fmi3_abi::types::fmi3GetInt32,
    pub set_int32: fmi3_abi::types::fmi3SetInt32,
    pub get_boolean: fmi3_abi::types::fmi3GetBoolean,
    pub set_boolean: fmi3_abi::types::fmi3SetBoolean,
    pub get_string: fmi3_abi::types::fmi3GetString,
    pub set_string: fmi3_abi::types::fmi3SetString,
    pub get_fmu_state: fmi3_abi::types::fmi3GetFMUState,
    pub set_fmu_state: fmi3_abi::types::fmi3SetFMUState,
    pub free_fmu_state: fmi3_abi::types::fmi3FreeFMUState,
    pub serialized_fmu_state_size: fmi3_abi::types::fmi3SerializedFMUStateSize,
    pub serialize_fmu_state: fmi3_abi::types::fmi3SerializeFMUState,
    pub deserialize_fmu_state: fmi3_abi::types::fmi3DeserializeFMUState,
    pub do_step: fmi3_abi::types::fmi3DoStep,
    /// For Enumerations (which FMI 3.0 reads and writes as Int64).
    pub get_int64: Option<fmi3_abi::types::fmi3GetInt64>,
    pub set_int64: Option<fmi3_abi::types::fmi3SetInt64>,
}

impl Cs {
    /// Resolve the functions the master calls; the error lists the missing ones.
    pub fn resolve(library: &libloading::Library) -> Result<Cs, Vec<&'static str>> {
        let api = Api::lookup(library);
        let missing: Vec<&'static str> = FMI3_CS_REQUIRED
            .iter()
            .copied()
            .filter(|name| !api.has(name))
            .collect();
        let (
            Some(instantiate),
            Some(free_instance),
            Some(enter_initialization_mode),
            Some(exit_initialization_mode),
            Some(terminate),
            Some(reset),
            Some(get_float64),
            Some(set_float64),
            Some(get_int32),
            Some(set_int32),
            Some(get_boolean),
            Some(set_boolean),
            Some(get_string),
            Some(set_string),
            Some(get_fmu_state),
            Some(set_fmu_state),
            Some(free_fmu_state),
            Some(serialized_fmu_state_size),
            Some(serialize_fmu_state),
            Some(deserialize_fmu_state),
            Some(do_step),
            Some(_),
        ) = (
            api.instantiate_co_simulation,
            api.free_instance,
            api.enter_initialization_mode,
            api.exit_initialization_mode,
            api.terminate,
            api.reset,
            api.get_float64,
            api.set_float64,
            api.get_int32,
            api.set_int32,
            api.get_boolean,
            api.set_boolean,
            api.get_string,
            api.set_string,
            api.get_fmu_state,
            api.set_fmu_state,
            api.free_fmu_state,
            api.serialized_fmu_state_size,
            api.serialize_fmu_state,
            api.deserialize_fmu_state,
            api.do_step,
            api.get_version,
        )
        else {
            return Err(missing);
        };
        Ok(Cs {
            instantiate,
            free_instance,
            enter_initialization_mode,
            exit_initialization_mode,
            terminate,
            reset,
            get_float64,
            set_float64,
            get_int32,
            set_int32,
            get_boolean,
            set_boolean,
            get_string,
            set_string,
            get_fmu_state,
            set_fmu_state,
            free_fmu_state,
            serialized_fmu_state_size,
            serialize_fmu_state,
            deserialize_fmu_state,
            do_step,
            get_int64: api.get_int64,
            set_int64: api.set_int64,
        })
    }
}

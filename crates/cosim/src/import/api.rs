//! The 34 functions of the FMI 2.0 Co-Simulation C API, resolved from a loaded library,
//! with the signatures of the one table in `fmi2_abi`.

pub use fmi2_abi::{
    fmi2Boolean as Fmi2Boolean, fmi2CallbackFunctions as CallbackFunctions,
    fmi2Status as Fmi2Status, fmi2Type as Fmi2Type,
};

/// fmi2Component, fmi2FMUstate, fmi2ComponentEnvironment.
pub type Pointer = *mut std::ffi::c_void;

macro_rules! fmi2_api {
    (() $($symbol:ident / $field:ident: fn($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
        /// The FMI 2.0 functions of one library, as C function pointers (valid while the
        /// library stays loaded). All 34 are resolved so that an incomplete library is refused
        /// when it is loaded; the master does not call every one of them.
        #[allow(dead_code)]
        pub struct Api {
            $(pub $field: fmi2_abi::types::$symbol,)*
        }

        /// The names of the 34 FMI 2.0 Co-Simulation functions.
        pub const FMI2_CS_FUNCTIONS: &[&str] = &[$(stringify!($symbol)),*];

        impl Api {
            /// Resolve every function; the error lists the missing ones.
            pub fn resolve(library: &libloading::Library) -> Result<Api, Vec<&'static str>> {
                let mut missing = Vec::new();
                $(
                    // SAFETY: the symbol is only read as the function pointer type that the
                    // FMI 2.0 header (fmi2FunctionTypes.h) declares for this name.
                    let $field = unsafe {
                        library.get::<fmi2_abi::types::$symbol>(
                            concat!(stringify!($symbol), "\0").as_bytes(),
                        )
                    }
                    .map(|symbol| *symbol)
                    .map_err(|_| missing.push(stringify!($symbol)))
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

fmi2_abi::fmi2_functions!(fmi2_api!());

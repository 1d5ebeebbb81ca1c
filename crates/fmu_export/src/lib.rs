//! The FMI 2.0 Co-Simulation export layer shared by every FMU of the project.
//!
//! An FMU crate supplies
//! 1. `modelDescription/<Name>.xml`, turned by `fmu_codegen` (in its `build.rs`)
//!    into a `Vars` struct implementing [`VarTable`], and
//! 2. its physics as a [`Model`],
//!
//! then calls [`export_fmi2!`] once. This crate provides the rest: the 34
//! Co-Simulation functions of the standard with its state machine, argument
//! and value-reference checks, logging through the master's callback for
//! enabled categories, FMU-state get/set and a checked serialization format,
//! a panic barrier on every entry point, and the bounded reading of file
//! parameters ([`file_param`]) and fallible allocation ([`memory`]) the models
//! use. No global state: instances are independent and may live in different
//! threads.

pub mod api;
pub mod api3;
pub mod ffi;
pub mod file_backed;
pub mod file_param;
pub mod instance;
pub mod logger;
pub mod memory;
pub mod model;
pub mod state;
#[cfg(any(feature = "testing", fmu_export_count_allocations))]
pub mod testing;

pub use file_backed::{FileBacked, FileStamp};
pub use file_param::{excerpt, read_text_file, shown_path, FileError};
/// The FMI 3.0 C types and function table (for `export_fmi2!`'s FMI 3.0 half).
pub use fmi3_abi;
pub use instance::{Api, Instance, MachineState};
pub use logger::Logger;
pub use model::{
    resolve_resource_file, Causality, Environment, Model, ModelState, Outcome, Report, Standalone,
    VarInfo, VarTable, VarType, Variability,
};
pub use state::{fnv1a, Fnv1a, StateError, StateReader, StateWriter};

/// Return status of an FMI call, ordered by severity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// A [`Report`] that discards everything: for running a model without a master
/// (unit tests, documentation figures).
#[derive(Default)]
pub struct SilentReport {
    pub warnings: Vec<String>,
}

impl Report for SilentReport {
    fn warning(&mut self, message: &str) {
        self.warnings.push(message.to_owned());
    }
    fn event(&mut self, _message: &str) {}
    fn events_enabled(&self) -> bool {
        false
    }
}

/// The FMU's generated variables (`Vars`, the value references `vr`, the log
/// categories), from `modelDescription/<Name>.xml` through `fmu_codegen` in the
/// crate's `build.rs`.
#[macro_export]
macro_rules! variables {
    () => {
        #[allow(dead_code)]
        mod variables {
            include!(concat!(env!("OUT_DIR"), "/variables.rs"));
        }
        pub use variables::{vr, Params, Vars};
    };
}

/// Exports the FMI 2.0 and the FMI 3.0 Co-Simulation C API for the model
/// type `$model`: the only `#[no_mangle]` symbols of an FMU's shared library,
/// so that one binary serves the FMI 2.0 archive and the FMI 3.0 one. Each of
/// the 34 FMI 2.0 functions is generated from its row of
/// [`fmi2_abi::fmi2_functions!`] and calls the generic function of the same
/// name in [`api`]; each of the 75 FMI 3.0 functions from its row of
/// [`fmi3_abi::fmi3_functions!`], calling [`api3`]. Each is checked at
/// compile time to have its row's type.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        mod fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            type M = $model;
            $crate::ffi::fmi2_functions!($crate::__export_fmi2_functions!());
        }
        mod fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            type M = $model;
            $crate::fmi3_abi::fmi3_functions!($crate::__export_fmi3_functions!());
        }
    };
}

/// The FMI 3.0 half of [`export_fmi2!`]: one exported function per row of the table.
#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi3_functions {
    (() $($name:ident / $snake:ident: fn($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
        $(
            const _: $crate::fmi3_abi::types::$name = $crate::api3::$name::<M>;

            #[unsafe(no_mangle)]
            #[allow(unused_unsafe)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
                unsafe { $crate::api3::$name::<M>($($arg),*) }
            }
        )*
    };
}

/// The body of [`export_fmi2!`]: one exported function per row of the table.
#[doc(hidden)]
#[macro_export]
macro_rules! __export_fmi2_functions {
    (() $($name:ident / $snake:ident: fn($($arg:ident: $ty:ty),*) $(-> $ret:ty)?;)*) => {
        $(
            const _: $crate::ffi::types::$name = $crate::api::$name::<M>;

            #[unsafe(no_mangle)]
            #[allow(unused_unsafe)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
                unsafe { $crate::api::$name::<M>($($arg),*) }
            }
        )*
    };
}

/// The 34 functions an FMI 2.0 Co-Simulation FMU exports (and nothing else).
pub const FMI2_CS_FUNCTIONS: [&str; 34] = fmi2_abi::FUNCTION_NAMES;

/// The 75 functions of FMI 3.0 the same library exports beside them.
pub const FMI3_FUNCTIONS: [&str; 75] = fmi3_abi::FUNCTION_NAMES;

//! The C types of the FMI 2.0 standard, from the one declaration in `fmi2_abi`.

pub use fmi2_abi::*;

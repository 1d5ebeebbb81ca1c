//! Numerical building blocks shared by the FMUs.
//!
//! Everything here works on fixed-size arrays so that an FMU's `fmi2DoStep`
//! never touches the heap.

pub mod dopri;
pub mod linalg;
pub mod ode;

pub use ode::{
    integrate, integrate_ode23s, integrate_with, IntegrationError, Method, OdeStats, OdeSystem,
    Tolerances,
};

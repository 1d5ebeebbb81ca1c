//! Allocation-free integration of `dy/dt = f(t, y)` over one communication
//! step, the small dense linear algebra it needs, and bisection, shared by the
//! FMUs.
//!
//! Everything works on fixed-size arrays so that an FMU's `fmi2DoStep` never
//! touches the heap. [`integrate`] chooses per call between the explicit
//! Dormand–Prince 5(4) pair, where the step lies well inside its stability
//! region, and the L-stable Rosenbrock method RODAS4 otherwise; both under
//! the same error control.
//!
//! # Modules
//!
//! | module | holds |
//! |---|---|
//! | `system` | [`OdeSystem`], [`Tolerances`], [`OdeStats`], [`IntegrationError`] |
//! | [`linalg`] | LU factorisation of small matrices, full or leading block |
//! | `control` | step-size control: error norm, growth and reduction, next step, starting step |
//! | `rosenbrock` | Rosenbrock tableau form, one step, the adaptive driver |
//! | `rodas4` | the RODAS4 coefficients |
//! | `runge_kutta` | explicit first-same-as-last tableau form, one step, the adaptive driver |
//! | `dopri5` | the Dormand–Prince 5(4) coefficients |
//! | `dispatch` | [`integrate`], [`integrate_with`], [`Method`]: the per-call choice |
//! | `roots` | [`bisect`]: a root of a scalar function in a bracket |
//!
//! What each module's `use crate::...` imports, outside its tests; every
//! module imports only modules listed below it, so the graph is acyclic
//! (`tests/module_graph.rs` checks both against the sources):
//!
//! ```text
//! dispatch    -> rodas4, dopri5, rosenbrock, runge_kutta, control, system
//! rodas4      -> rosenbrock
//! dopri5      -> runge_kutta
//! rosenbrock  -> control, linalg, system
//! runge_kutta -> control, system
//! control     -> system
//! linalg      ->
//! system      ->
//! roots       ->
//! ```
//!
//! `test_systems`, compiled for tests only, imports `system`; the tests of a
//! module import it and modules below that module.

#![forbid(unsafe_code)]

mod control;
mod dispatch;
mod dopri5;
pub mod linalg;
mod rodas4;
mod roots;
mod rosenbrock;
mod runge_kutta;
mod system;
#[cfg(test)]
mod test_systems;

pub use dispatch::{integrate, integrate_with, Method, EXPLICIT_STIFFNESS_LIMIT};
pub use roots::bisect;
pub use system::{IntegrationError, OdeStats, OdeSystem, Tolerances};

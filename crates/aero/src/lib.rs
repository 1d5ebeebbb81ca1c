//! Rotor aerodynamics shared by the `WindTurbine` FMU and its controller.
//!
//! The built-in power-coefficient surface of the 2-bladed NREL CART is the
//! Heier / Slootweg exponential form (S. Heier, *Grid Integration of Wind
//! Energy Conversion Systems*, Wiley; J. G. Slootweg et al., "General model for
//! representing variable speed wind turbines in power system dynamics
//! simulations", IEEE Trans. Power Systems 18(1), 2003):
//!
//! ```text
//! C_P = 0.5176 (116/lambda_i - 0.4 beta - 5) exp(-21/lambda_i) + 0.0068 lambda_m
//! 1/lambda_i = 1/(lambda_m + 0.08 beta) - 0.035/(beta^3 + 1)      (beta in degrees)
//! lambda_m = LAMBDA_SCALE * lambda
//! ```
//!
//! With the standard coefficients the curve peaks at `lambda_m = 8.1001172...`;
//! the tip-speed ratio is scaled by [`LAMBDA_SCALE`] `= 8.1001172383190161 / 7.7`
//! so the fine-pitch peak sits exactly at the paper's `lambda_opt = 7.7`
//! (Table I), with `C_Pmax = 0.480011903` ([`cp_max`]). A published analytic
//! form is used because no public C_P table of the 2-bladed CART exists (the
//! paper's Fig. 1 is a plot only); users with tabulated data load it through
//! the turbine's `cp_table` parameter instead.
//!
//! See [`cp_surface`] for the edge behaviour (lambda -> 0, lambda -> infinity,
//! braking at high tip-speed ratio) and the torque coefficient `C_Q = C_P / lambda`.

#![forbid(unsafe_code)]

pub mod cp_surface;

pub use cp_surface::{
    cp, cp_cq, cp_max, cq, k_opt, optimal_mode_gain, CP_BRAKING_LIMIT, CQ_SLOPE_BOUND,
    CQ_SLOPE_BOUND_LOW_PITCH, LAMBDA_OPT, LAMBDA_SCALE, LOW_PITCH_RAD,
};

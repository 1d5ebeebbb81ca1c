//! WindTurbine FMU: a variable-speed NREL CART turbine (paper Section II) with
//! a one-mass (Eq. 1) or two-mass drive train, as an FMI 2.0 Co-Simulation FMU.
//!
//! Physics modules: [`rotor`] (aerodynamic torque and power, C_P source),
//! [`cp_table`] (ROSCO `Cp_Ct_Cq.<turbine>.txt` reader and bicubic
//! interpolant), [`drivetrain`] (one- and two-mass ODEs for `numerics`).
//!
//! This file maps them onto the FMU's variables (generated from
//! `modelDescription/WindTurbine.xml`): the rotor (with its C_P table, shared
//! through an [`Arc`] so FMU states clone cheaply) is built at initialization;
//! every step integrates the drive train with the inputs held over the step.

#![forbid(unsafe_code)]

pub mod cp_table;
pub mod drivetrain;
pub mod rotor;

use cp_table::{load_cp_table, CpTable};
use drivetrain::{Inputs, OneMass, OneMassParams, TwoMass, TwoMassParams, STANDSTILL_SPEED};
use fmu_export::{Environment, Model, Report, StateError, StateReader, StateWriter, VarTable};
use numerics::Tolerances;
use rotor::{CpSource, Rotor, V_MIN};
use std::path::PathBuf;
use std::sync::Arc;

mod variables {
    include!(concat!(env!("OUT_DIR"), "/variables.rs"));
}
pub use variables::{vr, Vars};

/// Where the power coefficient comes from; two equal origins give the same surface.
#[derive(Clone, Debug, PartialEq)]
enum CpOrigin {
    /// The built-in analytic CART surface of the `aero` crate.
    Analytic,
    /// A ROSCO table at this (resolved) path.
    File(PathBuf),
}

/// The rotor in use, shared between clones (FMU states) of an instance.
#[derive(Clone, Debug)]
struct Built {
    origin: CpOrigin,
    rotor: Arc<Rotor>,
    /// FNV-1a 64 of the table's axes and nodes (0 for the analytic surface): a
    /// restored state checks that a reloaded table is the one it was saved with.
    fingerprint: u64,
    /// Peak of C_P(lambda, 0) and where it lies.
    c_p_max: f64,
    lambda_opt: f64,
}

/// The drive-train model chosen by `drive_train`, with its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Train {
    One(OneMassParams),
    Two(TwoMassParams),
}

#[derive(Clone, Debug)]
pub struct WindTurbine {
    v: Vars,
    /// The unpacked `resources/` folder, for a relative `cp_table` path.
    resource_dir: Option<PathBuf>,
    built: Option<Built>,
    train: Option<Train>,
    /// The variables the rotor and drive train were built from (at the last
    /// successful initialization): a saved state rebuilds from these, since the
    /// variables may have been changed since in initialization mode.
    built_from: Option<Box<Vars>>,
    /// `[omega_r, omega_g, theta]`; the one-mass model integrates `omega_r` only
    /// and keeps `omega_g = n_g omega_r`, `theta = 0`.
    y: [f64; 3],
    /// The integrator's step-size guess, carried from step to step.
    h_internal: f64,
    rtol: f64,
    /// A warning was given for the current low-wind episode (v <= 0.1 m/s).
    warned_low_wind: bool,
    /// A warning was given for the current stall episode (held at standstill).
    warned_stall: bool,
}

/// Refuses a Real parameter that is not finite and > 0.
fn positive(name: &str, unit: &str, x: f64) -> Result<(), String> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "parameter {name} = {x} {unit} must be a finite number > 0"
        ))
    }
}

/// Refuses a Real parameter that is not finite and >= 0.
fn non_negative(name: &str, unit: &str, x: f64) -> Result<(), String> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(format!(
            "parameter {name} = {x} {unit} must be a finite number >= 0"
        ))
    }
}

fn fingerprint(t: &CpTable) -> u64 {
    let mut h = fmu_export::Fnv1a::new();
    t.tsr().iter().for_each(|&x| h.write_f64(x));
    t.pitch_rad().iter().for_each(|&x| h.write_f64(x));
    for i in 0..t.tsr().len() {
        for j in 0..t.pitch_rad().len() {
            h.write_f64(t.node(i, j).unwrap_or(f64::NAN));
        }
    }
    h.finish()
}

/// `(C_Pmax, lambda_opt)` of `C_P(lambda, 0)` over the table's TSR range: a
/// scan of the nodes' neighbourhood refined by golden-section search.
fn table_peak(t: &CpTable) -> (f64, f64) {
    let tsr = t.tsr();
    let (lo, hi) = (tsr[0], tsr[tsr.len() - 1]);
    let n = 2000;
    let at = |k: usize| lo + (hi - lo) * k as f64 / n as f64;
    let best = (0..=n)
        .max_by(|&a, &b| t.cp(at(a), 0.0).total_cmp(&t.cp(at(b), 0.0)))
        .unwrap_or(0);
    let (mut a, mut b) = (at(best.saturating_sub(1)), at((best + 1).min(n)));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if t.cp(c, 0.0) >= t.cp(d, 0.0) {
            b = d;
        } else {
            a = c;
        }
    }
    let lambda = 0.5 * (a + b);
    let (c_p, lambda) = if t.cp(lambda, 0.0) >= t.cp(at(best), 0.0) {
        (t.cp(lambda, 0.0), lambda)
    } else {
        (t.cp(at(best), 0.0), at(best))
    };
    (c_p, lambda)
}

impl WindTurbine {
    /// The C_P origin named by `cp_table`, resolved against the resources folder.
    fn origin(&self) -> Result<CpOrigin, String> {
        let file = self.v.cp_table.trim();
        if file.is_empty() {
            return Ok(CpOrigin::Analytic);
        }
        fmu_export::resolve_resource_file("cp_table", file, self.resource_dir.as_deref())
            .map(CpOrigin::File)
    }

    /// Checks every parameter (by its FMU name) and returns the drive train.
    fn train(&self) -> Result<Train, String> {
        let v = &self.v;
        positive("R", "m", v.R)?;
        positive("rho", "kg/m3", v.rho)?;
        positive("J_T", "kg.m2", v.J_T)?;
        non_negative("K_T", "N.m.s/rad", v.K_T)?;
        positive("n_g", "", v.n_g)?;
        non_negative("omega_r_start", "rad/s", v.omega_r_start)?;
        positive("P_base", "W", v.P_base)?;
        positive("J_g", "kg.m2", v.J_g)?;
        non_negative("K_g", "N.m.s/rad", v.K_g)?;
        positive("k_s", "N.m/rad", v.k_s)?;
        non_negative("c_s", "N.m.s/rad", v.c_s)?;
        if !(v.eta_gen.is_finite() && v.eta_gen > 0.0 && v.eta_gen <= 1.0) {
            return Err(format!(
                "parameter eta_gen = {} must lie in (0, 1]",
                v.eta_gen
            ));
        }
        if !(v.tolerance > 0.0 && v.tolerance < 0.1) {
            return Err(format!(
                "parameter tolerance = {} must lie in (0, 0.1)",
                v.tolerance
            ));
        }
        let one = OneMassParams {
            j_t: v.J_T,
            k_t: v.K_T,
        };
        match v.drive_train {
            1 => Ok(Train::One(one)),
            2 => {
                let two = TwoMassParams::from_one_mass(one, v.n_g, v.J_g, v.K_g, v.k_s, v.c_s);
                if two.j_r <= 0.0 {
                    return Err(format!(
                        "parameters J_T = {} kg.m2 and n_g^2 J_g = {} kg.m2 leave no rotor inertia \
                         J_r = J_T - n_g^2 J_g for the two-mass model (drive_train = 2)",
                        v.J_T,
                        v.n_g * v.n_g * v.J_g
                    ));
                }
                if two.k_r < 0.0 {
                    return Err(format!(
                        "parameters K_T = {} N.m.s/rad and n_g^2 K_g = {} N.m.s/rad give a negative \
                         rotor damping K_r = K_T - n_g^2 K_g for the two-mass model (drive_train = 2)",
                        v.K_T,
                        v.n_g * v.n_g * v.K_g
                    ));
                }
                Ok(Train::Two(two))
            }
            n => Err(format!(
                "parameter drive_train = {n} must be 1 (one-mass, Eq. 1) or 2 (two-mass)"
            )),
        }
    }

    /// The rotor for the current parameters; reuses the built one when nothing changed.
    fn build(&self, origin: CpOrigin) -> Result<Built, String> {
        let (radius, rho) = (self.v.R, self.v.rho);
        if let Some(b) = &self.built {
            if b.origin == origin {
                if b.rotor.radius == radius && b.rotor.rho == rho {
                    return Ok(b.clone());
                }
                let rotor = Rotor {
                    radius,
                    rho,
                    cp_source: b.rotor.cp_source.clone(),
                };
                return Ok(Built {
                    rotor: Arc::new(rotor),
                    ..b.clone()
                });
            }
        }
        let (cp_source, fingerprint, c_p_max, lambda_opt) = match &origin {
            CpOrigin::Analytic => (CpSource::Analytic, 0, aero::cp_max(), aero::LAMBDA_OPT),
            CpOrigin::File(path) => {
                let table =
                    load_cp_table(path).map_err(|e| format!("parameter cp_table refused: {e}"))?;
                let (c_p_max, lambda_opt) = table_peak(&table);
                if !(c_p_max > 0.0 && lambda_opt > 0.0) {
                    return Err(format!(
                        "parameter cp_table refused: {}: C_P(lambda, 0) has no positive peak \
                         over the TSR range (maximum {c_p_max} at lambda = {lambda_opt})",
                        fmu_export::shown_path(path)
                    ));
                }
                let f = fingerprint(&table);
                (CpSource::Table(Box::new(table)), f, c_p_max, lambda_opt)
            }
        };
        Ok(Built {
            origin,
            rotor: Arc::new(Rotor {
                radius,
                rho,
                cp_source,
            }),
            fingerprint,
            c_p_max,
            lambda_opt,
        })
    }

    /// The input that is not finite, if any.
    fn bad_input(&self) -> Option<(&'static str, f64)> {
        let v = &self.v;
        [("v", v.v), ("T_g", v.T_g), ("beta", v.beta)]
            .into_iter()
            .find(|(_, x)| !x.is_finite())
    }

    fn inputs(&self) -> Inputs {
        Inputs {
            v: self.v.v,
            t_g: self.v.T_g,
            beta: self.v.beta,
        }
    }

    /// The initial state: `omega_r_start` on both shafts and, for the two-mass
    /// model, the shaft twist of the rigid motion (both inertias with the
    /// acceleration of Eq. 1), so the run starts without a torsional transient.
    fn initial_state(&self, rotor: &Rotor, train: Train) -> [f64; 3] {
        let w0 = self.v.omega_r_start;
        match train {
            Train::One(_) => [w0, self.v.n_g * w0, 0.0],
            Train::Two(p) => {
                let one = OneMass {
                    rotor,
                    params: p.one_mass(),
                    inputs: self.inputs(),
                };
                let accel = one.acceleration(w0);
                let n2 = p.n_g * p.n_g;
                let t_ls = n2 * p.j_g * accel + n2 * p.k_g * w0 + self.v.T_g;
                [w0, p.n_g * w0, t_ls / p.k_s]
            }
        }
    }

    /// Sets the outputs from the state and the (finite) inputs: allocation-free.
    fn write_outputs(&mut self) {
        let (Some(b), Some(train)) = (&self.built, self.train) else {
            return;
        };
        let v = &mut self.v;
        let [omega_r, y_g, theta] = self.y;
        let a = b.rotor.aero(omega_r, v.v, v.beta);
        let (omega_g, shaft_torque) = match train {
            Train::One(_) => (v.n_g * omega_r, v.T_g),
            Train::Two(p) => (y_g, p.k_s * theta + p.c_s * (omega_r - y_g / p.n_g)),
        };
        v.omega_r = omega_r;
        v.omega_g = omega_g;
        v.T_a = a.t_aero;
        v.lambda = a.lambda;
        v.C_p = a.c_p;
        v.P_aero = a.p_aero;
        v.P_e = v.eta_gen * v.T_g * omega_g / v.n_g;
        v.P_e_pu = v.P_e / v.P_base;
        v.shaft_torque = shaft_torque;
        v.C_Pmax = b.c_p_max;
        v.lambda_opt = b.lambda_opt;
        v.K_opt = aero::optimal_mode_gain(v.rho, v.R, b.c_p_max, b.lambda_opt);
    }

    /// Warns once per episode of low wind and of a stalled rotor.
    fn watch(&mut self, t: f64, report: &mut dyn Report) {
        let low = self.v.v <= V_MIN;
        if low && !self.warned_low_wind {
            report.warning(&format!(
                "wind speed v = {} m/s at or below {V_MIN} m/s from t = {t} s: lambda is formed with \
                 v = {V_MIN} m/s and the aerodynamic torque goes to zero with v^2",
                self.v.v
            ));
        }
        self.warned_low_wind = low;
        // Net torque on a rotor at (or ramping into) standstill: T_a - T_ls
        // (T_ls = T_g when rigid); the friction K_T omega_r is negligible there.
        let net = self.v.T_a - self.v.shaft_torque;
        let stalled = self.y[0] < STANDSTILL_SPEED && net < 0.0;
        if stalled && !self.warned_stall {
            report.warning(&format!(
                "rotor stalled at t = {t} s: omega_r = {:.3e} rad/s with a net torque T_a - T_ls = {net:.6e} N.m \
                 < 0 (v = {} m/s, T_g = {} N.m); the rotor is held at standstill, never reversed",
                self.y[0], self.v.v, self.v.T_g
            ));
        }
        self.warned_stall = stalled;
    }

    fn tolerances1(&self) -> Tolerances<1> {
        Tolerances::new(self.rtol, [self.rtol * 1e-2])
    }

    fn tolerances3(&self, p: &TwoMassParams) -> Tolerances<3> {
        // Speeds to 1e-2 rad/s (rotor) and n_g 1e-2 rad/s, the twist to the
        // angle of 1 kN.m of shaft torque, each times rtol.
        let r = self.rtol;
        Tolerances::new(r, [r * 1e-2, r * 1e-2 * p.n_g, r * 1e3 / p.k_s])
    }
}

impl Model for WindTurbine {
    type Vars = Vars;

    fn new(v: Vars, env: &Environment) -> Self {
        Self {
            v,
            resource_dir: env.resource_dir.clone(),
            built: None,
            train: None,
            built_from: None,
            y: [0.0; 3],
            h_internal: 0.0,
            rtol: 1e-6,
            warned_low_wind: false,
            warned_stall: false,
        }
    }
    fn vars(&self) -> &Vars {
        &self.v
    }
    fn vars_mut(&mut self) -> &mut Vars {
        &mut self.v
    }

    fn initialize(&mut self, env: &Environment, report: &mut dyn Report) -> Result<(), String> {
        if env.resource_dir.is_some() {
            self.resource_dir.clone_from(&env.resource_dir);
        }
        let train = self.train()?;
        let rtol = env.tolerance.unwrap_or(self.v.tolerance);
        if !(rtol > 0.0 && rtol < 0.1) {
            return Err(format!(
                "tolerance {rtol} from fmi2SetupExperiment must lie in (0, 0.1)"
            ));
        }
        if let Some((name, x)) = self.bad_input() {
            return Err(format!("input {name} = {x} must be finite"));
        }
        let origin = self.origin()?;
        let built = self.build(origin)?;
        self.y = self.initial_state(&built.rotor, train);
        if report.events_enabled() {
            let what = match &built.origin {
                CpOrigin::Analytic => "built-in analytic CART C_P surface".to_string(),
                CpOrigin::File(p) => format!("C_P table {}", fmu_export::shown_path(p)),
            };
            let k_opt =
                aero::optimal_mode_gain(self.v.rho, self.v.R, built.c_p_max, built.lambda_opt);
            report.event(&format!(
                "{what}: C_Pmax = {:.9} at lambda_opt = {:.6}, K_opt = {k_opt:.6} N.m.s2/rad2; {} drive train",
                built.c_p_max,
                built.lambda_opt,
                if matches!(train, Train::One(_)) { "one-mass" } else { "two-mass" }
            ));
        }
        self.built = Some(built);
        self.train = Some(train);
        self.built_from = Some(Box::new(self.v.clone()));
        self.rtol = rtol;
        self.h_internal = 0.0;
        self.warned_low_wind = false;
        self.warned_stall = false;
        self.write_outputs();
        Ok(())
    }

    fn update_outputs(&mut self, report: &mut dyn Report) {
        if let Some((name, x)) = self.bad_input() {
            report.warning(&format!(
                "input {name} = {x} is not finite: the outputs keep their last values and the next \
                 step will be refused"
            ));
            return;
        }
        self.write_outputs();
    }

    fn do_step(&mut self, t: f64, h: f64, report: &mut dyn Report) -> Result<(), String> {
        if let Some((name, x)) = self.bad_input() {
            return Err(format!(
                "input {name} = {x} is not finite; the state is left as it was"
            ));
        }
        let (Some(b), Some(train)) = (&self.built, self.train) else {
            return Err("the model is not initialized".into());
        };
        let rotor: &Rotor = &b.rotor;
        let inputs = self.inputs();
        let mut h_int = self.h_internal;
        let y = match train {
            Train::One(params) => {
                let sys = OneMass {
                    rotor,
                    params,
                    inputs,
                };
                let mut y1 = [self.y[0]];
                sys.advance(t, t + h, &mut y1, &self.tolerances1(), &mut h_int)
                    .map_err(|e| e.to_string())?;
                [y1[0], self.v.n_g * y1[0], 0.0]
            }
            Train::Two(params) => {
                let sys = TwoMass {
                    rotor,
                    params,
                    inputs,
                };
                let mut y3 = self.y;
                sys.advance(t, t + h, &mut y3, &self.tolerances3(&params), &mut h_int)
                    .map_err(|e| e.to_string())?;
                y3
            }
        };
        self.y = y;
        self.h_internal = h_int;
        self.write_outputs();
        self.watch(t + h, report);
        Ok(())
    }

    fn save_state(&self, w: &mut StateWriter) {
        w.f64s(&self.y);
        w.f64(&self.h_internal);
        w.f64(&self.rtol);
        w.bool(&self.warned_low_wind);
        w.bool(&self.warned_stall);
        w.bool(&self.built.is_some());
        w.u64(self.built.as_ref().map_or(0, |b| b.fingerprint));
        if let Some(v) = &self.built_from {
            v.save(w);
        }
    }

    /// Rebuilds the rotor from the variables it was built from: the C_P table is
    /// reloaded from that `cp_table` and must be the one the state was saved with.
    /// Past initialization: the parameters as `initialize` checks them, and a
    /// rotor and drive train built.
    fn check_restored(&self, _env: &Environment) -> Result<(), String> {
        self.train()?;
        if self.built.is_none() || self.train.is_none() {
            return Err("the model holds no rotor and drive train".into());
        }
        Ok(())
    }

    /// The integrator's values are checked as at initialization: `rtol` in
    /// (0, 0.1), the state and step finite, the rotor speed not negative.
    fn load_state(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        self.y = r.f64s()?;
        self.h_internal = r.f64()?;
        self.rtol = r.f64()?;
        if !(self.rtol > 0.0 && self.rtol < 0.1) {
            return Err(StateError::Invalid(format!(
                "the integrator's relative tolerance {} must lie in (0, 0.1)",
                self.rtol
            )));
        }
        if let Some(x) = self.y.iter().find(|x| !x.is_finite()) {
            return Err(StateError::Invalid(format!(
                "the drive train state {:?} holds the non-finite value {x}",
                self.y
            )));
        }
        if self.y[0] < 0.0 {
            return Err(StateError::Invalid(format!(
                "the rotor speed omega_r = {} rad/s is negative",
                self.y[0]
            )));
        }
        if !(self.h_internal.is_finite() && self.h_internal >= 0.0) {
            return Err(StateError::Invalid(format!(
                "the integrator's step {} s must be finite and >= 0",
                self.h_internal
            )));
        }
        self.warned_low_wind = r.bool()?;
        self.warned_stall = r.bool()?;
        let initialized = r.bool()?;
        let saved_fingerprint = r.u64()?;
        self.built = None;
        self.train = None;
        if initialized {
            let mut from = Vars::default();
            from.load(r)?;
            let mut m = self.clone();
            m.v = from;
            let rebuild = |m: &Self| -> Result<(Built, Train), String> {
                let train = m.train()?;
                let built = m.build(m.origin()?)?;
                if built.fingerprint != saved_fingerprint {
                    return Err(match &built.origin {
                        CpOrigin::File(p) => format!(
                            "C_P table {} differs from the one the state was saved with",
                            fmu_export::shown_path(p)
                        ),
                        CpOrigin::Analytic => {
                            "the state was saved with a C_P table, not the built-in surface".into()
                        }
                    });
                }
                Ok((built, train))
            };
            let (built, train) = rebuild(&m)
                .map_err(|e| StateError::Invalid(format!("cannot rebuild the rotor: {e}")))?;
            self.built = Some(built);
            self.train = Some(train);
            self.built_from = Some(Box::new(m.v));
        }
        Ok(())
    }
}

fmu_export::export_fmi2!(WindTurbine);

#[cfg(test)]
mod tests;

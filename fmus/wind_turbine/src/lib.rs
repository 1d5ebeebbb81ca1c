//! WindTurbine FMU: a variable-speed NREL CART turbine (paper Section II) with
//! a one-mass (Eq. 1) or two-mass drive train, as an FMI 2.0 Co-Simulation FMU.
//!
//! Physics modules: [`rotor`] (aerodynamic torque and power, C_P source),
//! [`cp_table`] (ROSCO `Cp_Ct_Cq.<turbine>.txt` reader and bicubic
//! interpolant), [`drivetrain`] (one- and two-mass ODEs for `numerics`).
//!
//! This file maps them onto the FMU's variables (generated from
//! `modelDescription/WindTurbine.xml`, which also holds the parameters'
//! ranges the export layer enforces): the rotor (with its C_P table, shared
//! through an [`Arc`] so FMU states clone cheaply) is built at initialization;
//! every step integrates the drive train with the inputs held over the step.

#![forbid(unsafe_code)]

pub mod cp_table;
pub mod drivetrain;
pub mod rotor;

use cp_table::CpTable;
use drivetrain::{Inputs, OneMass, OneMassParams, TwoMass, TwoMassParams, STANDSTILL_SPEED};
use fmu_export::{Environment, FileBacked, FileStamp, Model, Outcome, Report};
use numerics::Tolerances;
use rotor::{CpSource, Rotor, V_MIN};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fmu_export::variables!();

/// A C_P table file with the peak of its surface.
#[derive(Debug)]
struct Table {
    table: Arc<CpTable>,
    path: PathBuf,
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

/// The dynamic state: what an FMU state keeps of the model.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    /// `[omega_r, omega_g, theta]`; the one-mass model integrates `omega_r` only
    /// and keeps `omega_g = n_g omega_r`, `theta = 0`.
    pub y: [f64; 3],
    /// The integrator's step-size guess, carried from step to step.
    pub h_internal: f64,
    /// A warning was given for the current low-wind episode (v <= 0.1 m/s).
    pub warned_low_wind: bool,
    /// A warning was given for the current stall episode (held at standstill).
    pub warned_stall: bool,
    /// The stamp of the `cp_table` file (none for the built-in surface).
    pub cp_table: FileStamp,
}

fmu_export::model_state!(State {
    y,
    h_internal,
    warned_low_wind,
    warned_stall,
    cp_table
});

#[derive(Clone, Debug, Default)]
pub struct WindTurbine {
    /// The `cp_table` file, shared between clones (FMU states) of an instance.
    table: FileBacked<Table>,
    rotor: Rotor,
    /// Peak of the active surface's C_P(lambda, 0) and where it lies.
    c_p_max: f64,
    lambda_opt: f64,
    train: Option<Train>,
    rtol: f64,
    s: State,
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

/// Reads a `cp_table` file: the table and its peak, which must be positive.
fn load_table(text: &str, path: &Path) -> Result<Table, String> {
    let table = cp_table::parse_cp_table(text, path)
        .map_err(|e| format!("parameter cp_table refused: {e}"))?;
    let (c_p_max, lambda_opt) = table_peak(&table);
    if !(c_p_max > 0.0 && lambda_opt > 0.0) {
        return Err(format!(
            "parameter cp_table refused: {}: C_P(lambda, 0) has no positive peak \
             over the TSR range (maximum {c_p_max} at lambda = {lambda_opt})",
            fmu_export::shown_path(path)
        ));
    }
    Ok(Table {
        table: Arc::new(table),
        path: path.to_path_buf(),
        c_p_max,
        lambda_opt,
    })
}

/// The drive train of the parameters, with the relations between them that
/// the two-mass model needs (the XML bounds each of them).
fn train(v: &Vars) -> Result<Train, String> {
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
            "parameter drive_train = {n} is neither 1 (one-mass, Eq. 1) nor 2 (two-mass)"
        )),
    }
}

fn inputs(v: &Vars) -> Inputs {
    Inputs {
        v: v.v,
        t_g: v.T_g,
        beta: v.beta,
    }
}

/// The initial state: `omega_r_start` on both shafts and, for the two-mass
/// model, the shaft twist of the rigid motion (both inertias with the
/// acceleration of Eq. 1), so the run starts without a torsional transient.
fn initial_state(v: &Vars, rotor: &Rotor, train: Train) -> [f64; 3] {
    let w0 = v.omega_r_start;
    match train {
        Train::One(_) => [w0, v.n_g * w0, 0.0],
        Train::Two(p) => {
            let one = OneMass {
                rotor,
                params: p.one_mass(),
                inputs: inputs(v),
            };
            let accel = one.acceleration(w0);
            let n2 = p.n_g * p.n_g;
            let t_ls = n2 * p.j_g * accel + n2 * p.k_g * w0 + v.T_g;
            [w0, p.n_g * w0, t_ls / p.k_s]
        }
    }
}

impl WindTurbine {
    /// Sets the outputs from the state and the inputs: allocation-free.
    fn write_outputs(&self, v: &mut Vars) {
        let Some(train) = self.train else {
            return;
        };
        let [omega_r, y_g, theta] = self.s.y;
        let a = self.rotor.aero(omega_r, v.v, v.beta);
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
        v.C_Pmax = self.c_p_max;
        v.lambda_opt = self.lambda_opt;
        v.K_opt = aero::optimal_mode_gain(v.rho, v.R, self.c_p_max, self.lambda_opt);
    }

    /// Warns once per episode of low wind and of a stalled rotor.
    fn watch(&mut self, v: &Vars, t: f64, report: &mut dyn Report) {
        let low = v.v <= V_MIN;
        if low && !self.s.warned_low_wind {
            report.warning(&format!(
                "wind speed v = {} m/s at or below {V_MIN} m/s from t = {t} s: lambda is formed with \
                 v = {V_MIN} m/s and the aerodynamic torque goes to zero with v^2",
                v.v
            ));
        }
        self.s.warned_low_wind = low;
        // Net torque on a rotor at (or ramping into) standstill: T_a - T_ls
        // (T_ls = T_g when rigid); the friction K_T omega_r is negligible there.
        let net = v.T_a - v.shaft_torque;
        let stalled = self.s.y[0] < STANDSTILL_SPEED && net < 0.0;
        if stalled && !self.s.warned_stall {
            report.warning(&format!(
                "rotor stalled at t = {t} s: omega_r = {:.3e} rad/s with a net torque T_a - T_ls = {net:.6e} N.m \
                 < 0 (v = {} m/s, T_g = {} N.m); the rotor is held at standstill, never reversed",
                self.s.y[0], v.v, v.T_g
            ));
        }
        self.s.warned_stall = stalled;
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
    type State = State;

    /// The drive train, the integrator's tolerance and the rotor with its C_P
    /// surface; a `cp_table` file is read again only when the parameter (or
    /// what it resolves to) changed.
    fn prepare(&mut self, v: &Vars, env: &Environment) -> Outcome {
        let train = train(v)?;
        let rtol = env.relative_tolerance(v.tolerance)?;
        let file = v.cp_table.trim();
        let (cp_source, c_p_max, lambda_opt) = if file.is_empty() {
            self.table.clear();
            (CpSource::Analytic, aero::cp_max(), aero::LAMBDA_OPT)
        } else {
            let t = self.table.load(
                "cp_table",
                file,
                env,
                |e, path| {
                    format!(
                        "parameter cp_table refused: {}",
                        cp_table::read_error(e, path)
                    )
                },
                load_table,
            )?;
            (
                CpSource::Table(Arc::clone(&t.table)),
                t.c_p_max,
                t.lambda_opt,
            )
        };
        self.rotor = Rotor {
            radius: v.R,
            rho: v.rho,
            cp_source,
        };
        self.c_p_max = c_p_max;
        self.lambda_opt = lambda_opt;
        self.train = Some(train);
        self.rtol = rtol;
        Ok(())
    }

    fn start(&mut self, v: &mut Vars, _: &Environment, report: &mut dyn Report) -> Outcome {
        let train = self.train.ok_or("the model is not initialized")?;
        self.s = State {
            y: initial_state(v, &self.rotor, train),
            h_internal: 0.0,
            warned_low_wind: false,
            warned_stall: false,
            cp_table: self.table.stamp(),
        };
        if report.events_enabled() {
            let what = match self.table.get() {
                None => "built-in analytic CART C_P surface".to_string(),
                Some(t) => format!("C_P table {}", fmu_export::shown_path(&t.path)),
            };
            let k_opt = aero::optimal_mode_gain(v.rho, v.R, self.c_p_max, self.lambda_opt);
            report.event(&format!(
                "{what}: C_Pmax = {:.9} at lambda_opt = {:.6}, K_opt = {k_opt:.6} N.m.s2/rad2; {} drive train",
                self.c_p_max,
                self.lambda_opt,
                if matches!(train, Train::One(_)) { "one-mass" } else { "two-mass" }
            ));
        }
        self.write_outputs(v);
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Vars, _: &mut dyn Report) {
        self.write_outputs(v);
    }

    fn do_step(&mut self, v: &mut Vars, t: f64, h: f64, report: &mut dyn Report) -> Outcome {
        let train = self.train.ok_or("the model is not initialized")?;
        let rotor = &self.rotor;
        let inputs = inputs(v);
        let mut h_int = self.s.h_internal;
        let y = match train {
            Train::One(params) => {
                let sys = OneMass {
                    rotor,
                    params,
                    inputs,
                };
                let mut y1 = [self.s.y[0]];
                sys.advance(t, t + h, &mut y1, &self.tolerances1(), &mut h_int)
                    .map_err(|e| e.to_string())?;
                [y1[0], v.n_g * y1[0], 0.0]
            }
            Train::Two(params) => {
                let sys = TwoMass {
                    rotor,
                    params,
                    inputs,
                };
                let mut y3 = self.s.y;
                sys.advance(t, t + h, &mut y3, &self.tolerances3(&params), &mut h_int)
                    .map_err(|e| e.to_string())?;
                y3
            }
        };
        self.s.y = y;
        self.s.h_internal = h_int;
        self.write_outputs(v);
        self.watch(v, t + h, report);
        Ok(())
    }

    fn state(&self) -> State {
        self.s
    }

    /// After `prepare` from the restored variables (which read a `cp_table`
    /// file again as at initialization): the table must be the one the state
    /// was saved with, and the integrator's values as a run leaves them (the
    /// state and step finite, the rotor speed not negative).
    fn set_state(&mut self, _: &Vars, s: State) -> Outcome {
        self.table.check("cp_table", s.cp_table)?;
        if let Some(x) = s.y.iter().find(|x| !x.is_finite()) {
            return Err(format!(
                "the drive train state {:?} holds the non-finite value {x}",
                s.y
            ));
        }
        if s.y[0] < 0.0 {
            return Err(format!(
                "the rotor speed omega_r = {} rad/s is negative",
                s.y[0]
            ));
        }
        if !(s.h_internal.is_finite() && s.h_internal >= 0.0) {
            return Err(format!(
                "the integrator's step {} s is not a finite number >= 0",
                s.h_internal
            ));
        }
        self.s = s;
        Ok(())
    }
}

fmu_export::export_fmi2!(WindTurbine);

#[cfg(test)]
mod tests;

//! Bit-for-bit regression of the FMU: 600 s closed loops (an in-test
//! one-mass rotor with pitch, turbulent-ish wind) in every law and mode,
//! through `fmu_export::Instance`, with a tunable switch and an FMU-state
//! round trip on the way. Every Real output at every communication point is
//! hashed; the hashes were recorded before the parameter mirror went (issue
//! #21) and must not move. Two robust-law cases were recorded again when the
//! damping law took the dead-zoned error itself instead of ω − (ω − e_dz),
//! which differs by up to an ulp of ω (a rounding-level change). `PFC_REGRESSION_DIR=<dir>` also writes the bits
//! of T_g, beta and omega_ref per step, one file per case.
//!
//! The timing (`cargo test --release -p power_flow_controller -- --ignored
//! do_step_timing --nocapture`) prints ns per doStep of the default case.

use super::*;
use fmu_export::{Causality, Instance, Logger, Status, VarTable, VarType};
use std::fmt::Write as _;

type Pfc = Instance<PowerFlowController>;

const H: f64 = 0.01;
const STEPS: usize = 60_000;

/// One case: integer and real parameters set in initialization, mean wind,
/// and whether the grid frequency moves.
struct Case {
    name: &'static str,
    ints: &'static [(u32, i32)],
    reals: &'static [(u32, f64)],
    bools: &'static [(u32, bool)],
    v_mean: f64,
    grid_event: bool,
    /// At t = 200 s: the law and K_D are changed (tunables).
    switch: Option<(i32, f64)>,
    /// At t = 300 s: an FMU state taken, 5 s stepped, the state restored.
    state_round_trip: bool,
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "law2_robust_8",
            ints: &[],
            reals: &[],
            bools: &[],
            v_mean: 8.0,
            grid_event: false,
            switch: None,
            state_round_trip: true,
        },
        Case {
            name: "law1_8",
            ints: &[(vr::law, 1)],
            reals: &[],
            bools: &[],
            v_mean: 8.0,
            grid_event: false,
            switch: None,
            state_round_trip: false,
        },
        Case {
            name: "law3_9",
            ints: &[(vr::law, 3)],
            reals: &[],
            bools: &[],
            v_mean: 9.0,
            grid_event: false,
            switch: None,
            state_round_trip: true,
        },
        Case {
            name: "law4_7",
            ints: &[(vr::law, 4)],
            reals: &[],
            bools: &[],
            v_mean: 7.0,
            grid_event: false,
            switch: None,
            state_round_trip: false,
        },
        Case {
            name: "law2_paper_windmodel_literal",
            ints: &[(vr::adaptation, 1), (vr::aero_torque_model, 2)],
            reals: &[(vr::tau_v, 1.0)],
            bools: &[
                (vr::consistent_reference, false),
                (vr::braking_limits, false),
            ],
            v_mean: 7.5,
            grid_event: false,
            switch: None,
            state_round_trip: false,
        },
        Case {
            name: "law2_support_estimator_11",
            ints: &[(vr::frequency_support, 1), (vr::wind_estimator, 1)],
            reals: &[],
            bools: &[],
            v_mean: 11.0,
            grid_event: true,
            switch: None,
            state_round_trip: true,
        },
        Case {
            name: "law2_region3_15",
            ints: &[],
            reals: &[],
            bools: &[],
            v_mean: 15.0,
            grid_event: false,
            switch: Some((3, 3e5)),
            state_round_trip: false,
        },
        Case {
            name: "law3_support_14",
            ints: &[(vr::law, 3), (vr::frequency_support, 1)],
            reals: &[],
            bools: &[],
            v_mean: 14.0,
            grid_event: true,
            switch: Some((2, 2e5)),
            state_round_trip: true,
        },
    ]
}

/// A deterministic turbulent-ish wind: two slow sines and an AR(1) of an LCG.
struct Wind {
    mean: f64,
    seed: u64,
    noise: f64,
}

impl Wind {
    fn next(&mut self, t: f64) -> f64 {
        self.seed = self
            .seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let white = ((self.seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0;
        self.noise = 0.995 * self.noise + 0.1 * white;
        let v = self.mean
            + 0.12 * self.mean * (0.05 * t).sin()
            + 0.05 * self.mean * (0.61 * t + 1.0).sin()
            + self.noise;
        v.max(2.0)
    }
}

/// The rotor `J dω/dt = T_a(ω, v, β) - K_T ω - T_g`, ten Euler substeps.
fn rotor(omega: f64, v: f64, t_g: f64, beta: f64) -> f64 {
    let (rho, radius, j, k) = (1.225, 21.65, 3.9e5, 400.0);
    let mut w = omega;
    for _ in 0..10 {
        let cp = aero::cp(w * radius / v, beta);
        let t_a = crate::control_laws::aero_torque(rho, radius, cp, v, w, 0.1);
        w += 0.1 * H * (t_a - k * w - t_g) / j;
    }
    w.max(0.05)
}

fn fnv(h: &mut u64, x: u64) {
    for b in x.to_le_bytes() {
        *h ^= u64::from(b);
        *h = h.wrapping_mul(0x100000001b3);
    }
}

fn real_outputs() -> Vec<u32> {
    Vars::variables()
        .iter()
        .filter(|i| i.causality == Causality::Output && i.ty == VarType::Real)
        .map(|i| i.vr)
        .collect()
}

fn started(case: &Case, omega: f64, v: f64) -> Pfc {
    let mut i = Pfc::new(
        Environment::default(),
        Logger::new(None, "regression", variables::LOG_CATEGORIES, false),
    );
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    for (r, x) in case.ints {
        assert_eq!(i.set_integer(&[*r], &[*x]), Status::Ok, "{}", case.name);
    }
    for (r, x) in case.reals {
        assert_eq!(i.set_real(&[*r], &[*x]), Status::Ok, "{}", case.name);
    }
    for (r, x) in case.bools {
        assert_eq!(i.set_boolean(&[*r], &[*x]), Status::Ok, "{}", case.name);
    }
    assert_eq!(
        i.set_real(&[vr::omega_r, vr::v_meas], &[omega, v]),
        Status::Ok
    );
    assert_eq!(i.exit_initialization_mode(), Status::Ok, "{}", case.name);
    i
}

/// Runs a case; returns the hash of every Real output at every point and,
/// per step, the bits of T_g, beta and omega_ref.
fn run(case: &Case) -> (u64, String) {
    let mut wind = Wind {
        mean: case.v_mean,
        seed: 0x5eed ^ case.v_mean.to_bits(),
        noise: 0.0,
    };
    let mut v = wind.next(0.0);
    let mut omega = (7.7 * v / 21.65).min(4.3668);
    let mut i = started(case, omega, v);
    let outs = real_outputs();
    let mut y = vec![0.0; outs.len()];
    let mut hash = 0xcbf29ce484222325u64;
    let mut trace = String::new();
    let record = |i: &mut Pfc, y: &mut Vec<f64>, hash: &mut u64, trace: &mut String| {
        assert_eq!(i.get_real(&outs, y), Status::Ok);
        y.iter().for_each(|x| fnv(hash, x.to_bits()));
        let mut tb = [0.0; 3];
        i.get_real(&[vr::T_g, vr::beta, vr::omega_ref], &mut tb);
        let _ = writeln!(
            trace,
            "{:016x} {:016x} {:016x}",
            tb[0].to_bits(),
            tb[1].to_bits(),
            tb[2].to_bits()
        );
        (tb[0], tb[1])
    };
    record(&mut i, &mut y, &mut hash, &mut trace);
    for k in 0..STEPS {
        let t = k as f64 * H;
        if let (Some((law, k_d)), 20_000) = (case.switch, k) {
            assert_eq!(i.set_integer(&[vr::law], &[law]), Status::Ok);
            assert_eq!(i.set_real(&[vr::K_D], &[k_d]), Status::Ok);
        }
        if case.state_round_trip && k == 30_000 {
            let snap = i.get_fmu_state().expect("state");
            let bytes = Pfc::serialize(&snap);
            for j in 0..500 {
                let tj = t + j as f64 * H;
                assert_eq!(i.set_real(&[vr::v_meas], &[v + 1.0]), Status::Ok);
                assert_eq!(i.do_step(tj, H), Status::Ok);
            }
            let back = i.deserialize(&bytes).expect("deserialize");
            assert_eq!(i.set_fmu_state(&back), Status::Ok);
        }
        let f_grid = if case.grid_event {
            match t {
                t if (100.0..104.0).contains(&t) => 50.0 - 0.2 * (t - 100.0),
                t if (104.0..140.0).contains(&t) => 49.2 + 0.02 * (t - 104.0),
                t if (300.0..303.0).contains(&t) => 50.0 + 0.25 * (t - 300.0),
                t if (303.0..340.0).contains(&t) => 50.75 - 0.02 * (t - 303.0),
                _ => 50.0,
            }
        } else {
            50.0
        };
        let p_ref = if case.grid_event && (400.0..450.0).contains(&t) {
            450e3
        } else {
            600e3
        };
        assert_eq!(
            i.set_real(
                &[vr::omega_r, vr::v_meas, vr::f_grid, vr::P_ref],
                &[omega, v, f_grid, p_ref]
            ),
            Status::Ok
        );
        assert_eq!(i.do_step(t, H), Status::Ok, "{} at t = {t}", case.name);
        let (t_g, beta) = record(&mut i, &mut y, &mut hash, &mut trace);
        omega = rotor(omega, v, t_g, beta);
        v = wind.next(t + H);
    }
    (hash, trace)
}

/// The hashes of the code before issue #21's refactor (ed780ba).
const EXPECTED: &[(&str, u64)] = &[
    ("law2_robust_8", 0x13c78be35623ca84),
    ("law1_8", 0xc4a39b01387483f7),
    ("law3_9", 0x8ae989ad86a9ccb5),
    ("law4_7", 0x4e582bb4c64c32f2),
    ("law2_paper_windmodel_literal", 0x318def721b665518),
    ("law2_support_estimator_11", 0x862738c6aeb61bcf),
    ("law2_region3_15", 0xb0819c25d3ac7ba0),
    ("law3_support_14", 0x2f3b64e6cb3a0973),
];

#[test]
fn every_output_of_600_s_closed_loops_is_bit_for_bit_the_recorded() {
    let dir = std::env::var("PFC_REGRESSION_DIR").ok();
    let mut report = String::new();
    let mut failures = Vec::new();
    for case in cases() {
        let (hash, trace) = run(&case);
        let _ = writeln!(report, "    (\"{}\", 0x{hash:016x}),", case.name);
        if let Some(d) = &dir {
            std::fs::create_dir_all(d).unwrap();
            std::fs::write(format!("{d}/{}.txt", case.name), trace).unwrap();
        }
        let want = EXPECTED.iter().find(|(n, _)| *n == case.name).map(|e| e.1);
        if want != Some(hash) {
            failures.push(case.name);
        }
    }
    eprintln!("{report}");
    assert!(failures.is_empty(), "hash changed: {failures:?}\n{report}");
}

#[test]
#[ignore = "timing: run in release with --ignored --nocapture"]
fn do_step_timing() {
    let case = &cases()[0];
    for round in 0..5 {
        let mut wind = Wind {
            mean: case.v_mean,
            seed: 1,
            noise: 0.0,
        };
        let mut v = wind.next(0.0);
        let mut omega = 7.7 * v / 21.65;
        let mut i = started(case, omega, v);
        let mut out = [0.0; 2];
        let t0 = std::time::Instant::now();
        for k in 0..STEPS {
            let t = k as f64 * H;
            i.set_real(&[vr::omega_r, vr::v_meas], &[omega, v]);
            i.do_step(t, H);
            i.get_real(&[vr::T_g, vr::beta], &mut out);
            omega = 0.999 * omega + 0.001 * 7.7 * v / 21.65 + 1e-9 * out[0];
            v = wind.next(t + H);
        }
        let ns = t0.elapsed().as_nanos() as f64 / STEPS as f64;
        println!("round {round}: {ns:.0} ns per set + doStep + get");
    }
}

//! Writes the seed corpora: `cargo run --release --bin seeds [DIR]` (default
//! `fuzz/corpus`), one subdirectory per target. Seeds are generated, not
//! committed, so that they follow the model (GUID, variables, state layout).
//!
//! * state_deserialize: every valid serialized state of `omib::valid_states`
//!   in each of the target's modes (raw, payload, edited valid state);
//! * call_sequence: call sequences that instantiate, initialize, step and
//!   save / restore / serialize FMU states;
//! * wind_file, cp_table: small valid files in each format and the
//!   project's Cp table.

#[path = "omib.rs"]
mod omib;

use fmu_export::{state, VarTable};
use omib_upfc::Vars;
use std::path::{Path, PathBuf};

fn write(dir: &Path, target: &str, name: &str, bytes: &[u8]) {
    let d = dir.join(target);
    std::fs::create_dir_all(&d).expect("create corpus dir");
    std::fs::write(d.join(format!("seed-{name}")), bytes).expect("write seed");
}

const INFLOW_WIND: &str = "\
! OpenFAST InflowWind uniform wind file
! Time  Wind    Wind   Vert.   Horiz.  Pwr.Law  Lin.Vert.  Gust   Upflow
!       Speed   Dir    Speed   Shear   Vert.Shr Shear      Speed
! (s)   (m/s)   (deg)  (m/s)   (-)     (-)      (-)        (m/s)  (deg)

  0.0   7.0     0.0    0.0     0.0     0.2      0.0        0.0    0.0
  1.0   8.5     5.0    0.1     0.0     0.2      0.0        0.0    0.0
  2.5   6.0     0.0    0.0     0.0     0.2      0.0        0.0    0.0
! a comment between rows
  4.0   6.0     0.0    0.0     0.0     0.2      0.0        0.0    0.0
";

const CSV: [&str; 4] = [
    "time,speed\n# a comment\n0.0,7.0\n0.5, 7.25 # trailing comment\n1.0,7.5,extra\n",
    "t [s]; v [m/s]\n0;7\n1;8\n",
    "0 7\n1\t8\n2 9\n",
    "\u{feff}time,speed\n0,1\n1e-3,2\n2.5e1,0\n",
];

const CP_SMALL: &str = "\
# ----- Rotor performance tables for the test wind turbine -----
# Pitch angle vector - x axis (matrix columns) (deg)
-1.0   0.0   2.0
# TSR vector - y axis (matrix rows) (-)
3.0    5.0   7.0   9.0
# Wind speed vector - z axis (m/s)
11.4

# Power coefficient

0.20 0.21 0.19
0.38 0.40 0.37
0.45 0.47 0.44
0.30 0.33 0.29

# Thrust coefficient
0.5 0.5 0.5
0.6 0.6 0.6
0.7 0.7 0.7
0.8 0.8 0.8
# Torque coefficient
0.05 0.05 0.05
0.06 0.06 0.06
0.07 0.07 0.07
0.08 0.08 0.08
";

/// call_sequence bytes: flags, then ops (see the target's op table).
fn call_sequences() -> Vec<(&'static str, Vec<u8>)> {
    const SETUP: u8 = 1;
    const ENTER: u8 = 2;
    const EXIT: u8 = 3;
    const STEP: u8 = 4; // then: t choice (2 = now), h choice (0 = 1e-3), noSetPrior
    const GET_STATE: u8 = 15;
    const SET_STATE: u8 = 16;
    const FREE_STATE: u8 = 17;
    const SERIALIZE: u8 = 18;
    const DESERIALIZE: u8 = 19;
    const TERMINATE: u8 = 14;
    const RESET: u8 = 13;
    const GET_REAL: u8 = 7; // then: n, vrs..., null choice
    let init = vec![0u8, SETUP, ENTER, EXIT];
    let mut steps = init.clone();
    for _ in 0..8 {
        steps.extend([STEP, 2, 4, 0]); // h = 0.1
    }
    steps.extend([GET_REAL, 3, 16, 17, 18, 1]);
    let mut states = init.clone();
    states.extend([STEP, 2, 2, 0, GET_STATE, 0, STEP, 2, 2, 0, SERIALIZE, 0, 1]);
    states.extend([DESERIALIZE, 1, 0, SET_STATE, 1, STEP, 2, 2, 0, SET_STATE, 0]);
    states.extend([FREE_STATE, 0, TERMINATE, RESET, ENTER, EXIT, STEP, 2, 0, 0]);
    let mut logging = vec![
        1u8, 20, 0, 1, SETUP, ENTER, 8, 1, 0, 0, EXIT, STEP, 2, 0, 0, 21, 2, 1,
    ];
    logging.extend([9, 2, 0, 11, 13, 16, 12, 8, 3, 1, 2]);
    vec![
        ("init", init),
        ("steps", steps),
        ("states", states),
        ("logging", logging),
    ]
}

fn main() {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("corpus"));
    for (k, s) in omib::valid_states().iter().enumerate() {
        let payload = state::unframe(Vars::GUID, Vars::LAYOUT_HASH, s).expect("valid state");
        write(
            &dir,
            "state_deserialize",
            &format!("raw{k}"),
            &[&[0], &s[..]].concat(),
        );
        write(
            &dir,
            "state_deserialize",
            &format!("payload{k}"),
            &[&[1], payload].concat(),
        );
        write(
            &dir,
            "state_deserialize",
            &format!("edit{k}"),
            &[2, k as u8, 40, 0, 1],
        );
        write(
            &dir,
            "state_deserialize",
            &format!("stale{k}"),
            &[3, k as u8, 40, 0, 1],
        );
    }
    for (name, bytes) in call_sequences() {
        write(&dir, "call_sequence", name, &bytes);
    }
    // wind_file: the first byte picks the name (0 = w.csv, 2 = w.wnd).
    write(
        &dir,
        "wind_file",
        "inflow",
        &[&[2], INFLOW_WIND.as_bytes()].concat(),
    );
    write(
        &dir,
        "wind_file",
        "inflow2",
        &[&[3], &b"! t v\n0 5\n\n10 6\n"[..]].concat(),
    );
    for (k, c) in CSV.iter().enumerate() {
        write(
            &dir,
            "wind_file",
            &format!("csv{k}"),
            &[&[0], c.as_bytes()].concat(),
        );
    }
    write(&dir, "cp_table", "small", CP_SMALL.as_bytes());
    let cart = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fmus/wind_turbine/resources/Cp_Ct_Cq.CART_analytic.txt");
    if let Ok(text) = std::fs::read(&cart) {
        write(&dir, "cp_table", "cart", &text);
    }
    // master_loading: the first byte picks the mode (0 model description, 2 it inside an
    // archive, 3 a description file).
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for id in ["Gain", "OmibUpfc", "WindTurbine"] {
        if let Ok(xml) = std::fs::read(root.join(format!("modelDescription/{id}.xml"))) {
            write(
                &dir,
                "master_loading",
                &format!("md-{id}"),
                &[&[0], &xml[..]].concat(),
            );
            write(
                &dir,
                "master_loading",
                &format!("archive-{id}"),
                &[&[2], &xml[..]].concat(),
            );
        }
    }
    let plan = "[experiment]\nstop = 1.0\nstep = 0.1\noutput = \"out.csv\"\n";
    write(
        &dir,
        "master_loading",
        "plan",
        &[&[3], plan.as_bytes()].concat(),
    );
    // description: appended to the [[fmu]] entries "grid" (OmibUpfc) and "g" (Gain); the
    // first 8 bytes are also a stop override.
    for (name, text) in [
        ("parameters", "\n[fmu.parameters]\nK_Pe = 2.0\n"),
        (
            "connection",
            "\n[[connection]]\nfrom = \"grid.P_e\"\nto = \"g.u\"\n\n[record]\nsignals = [\"grid.delta\", \"g.y\"]\n",
        ),
    ] {
        write(&dir, "description", name, &[&[0u8; 8], text.as_bytes()].concat());
    }
    println!("seeds written to {}", dir.display());
}

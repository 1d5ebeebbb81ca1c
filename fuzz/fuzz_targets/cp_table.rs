//! `wind_turbine::cp_table::parse_cp_table` on fuzzed text. Never panics; an
//! error's reason stays short (at most an excerpt of the text); a parsed
//! table has finite, strictly increasing axes and a finite C_P on a grid of
//! tip-speed ratios and pitch angles (nodes, midpoints, and outside the
//! table's range, where the edge value is held), equal to the table at its
//! nodes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use wind_turbine::cp_table::parse_cp_table;

fn grid(axis: &[f64]) -> Vec<f64> {
    let (lo, hi) = (axis[0], axis[axis.len() - 1]);
    let mut g = vec![
        lo - 1.0,
        hi + 1.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    g.extend(axis);
    g.extend(axis.windows(2).map(|w| w[0] + 0.5 * (w[1] - w[0])));
    g
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let table = match parse_cp_table(text, Path::new("fuzz.txt")) {
        Ok(t) => t,
        Err(e) => {
            // An error quotes at most a short excerpt of the file.
            let reason = e.reason.len();
            assert!(reason < 600, "a {reason}-byte reason: {e}");
            return;
        }
    };
    let (tsr, pitch) = (table.tsr(), table.pitch_rad());
    assert!(tsr.len() >= 2 && !pitch.is_empty());
    for axis in [tsr, pitch] {
        assert!(axis.iter().all(|x| x.is_finite()), "{axis:?}");
        assert!(axis.windows(2).all(|w| w[0] < w[1]), "{axis:?}");
    }
    for (i, &l) in tsr.iter().enumerate() {
        for (j, &b) in pitch.iter().enumerate() {
            let node = table.node(i, j).expect("node");
            let cp = table.cp(l, b);
            assert!(
                cp == node || (cp - node).abs() <= 1e-9 * node.abs().max(1.0),
                "cp({l}, {b}) = {cp}, table {node}"
            );
        }
    }
    let (gl, gb) = (grid(tsr), grid(pitch));
    // A bounded grid: large tables get the nodes' neighbourhood only.
    for &l in gl.iter().take(64) {
        for &b in gb.iter().take(64) {
            let cp = table.cp(l, b);
            assert!(cp.is_finite(), "cp({l}, {b}) = {cp}");
        }
    }
});

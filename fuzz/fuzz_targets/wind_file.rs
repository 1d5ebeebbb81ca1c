//! `turbulent_wind::wind_file::load_wind_file` on fuzzed file contents, in
//! both formats (chosen by the extension: the first byte). The file is
//! written to a per-process temporary directory. Never panics; an error's
//! reason stays short (it quotes at most an excerpt of the file); a loaded
//! record has at least 2 nodes, finite strictly increasing times, finite
//! non-negative speeds, and finite playback (value and derivative) at and
//! between the nodes and outside the span.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;
use turbulent_wind::wind_file::load_wind_file;

fn dir() -> &'static PathBuf {
    static D: OnceLock<PathBuf> = OnceLock::new();
    D.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("fmus-fuzz-wind-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("temp dir");
        d
    })
}

const NAMES: [&str; 6] = ["w.csv", "w.CSV", "w.wnd", "w.dat", "w", "w.hh"];

fuzz_target!(|data: &[u8]| {
    let Some((&mode, text)) = data.split_first() else {
        return;
    };
    let path = dir().join(NAMES[mode as usize % NAMES.len()]);
    std::fs::write(&path, text).expect("write temp file");
    let rec = match load_wind_file(&path) {
        Ok(rec) => rec,
        Err(e) => {
            // An error quotes at most a short excerpt of the file.
            let reason = e.reason.len();
            assert!(reason < 600, "a {reason}-byte reason: {e}");
            return;
        }
    };
    let n = rec.len();
    assert!(n >= 2, "{n} nodes");
    let times: Vec<f64> = (0..n)
        .map(|i| rec.node_time(i).expect("node time"))
        .collect();
    assert!(times.iter().all(|t| t.is_finite()), "{times:?}");
    assert!(
        times.windows(2).all(|w| w[0] < w[1]),
        "times not increasing: {times:?}"
    );
    let speeds = rec.node_speeds();
    assert_eq!(speeds.len(), n);
    assert!(
        speeds.iter().all(|v| v.is_finite() && *v >= 0.0),
        "{speeds:?}"
    );
    let mut at = vec![times[0] - 1.0, times[n - 1] + 1.0];
    for w in times.windows(2) {
        at.extend([w[0], w[0] + 0.5 * (w[1] - w[0]), w[1]]);
    }
    for t in at {
        let (v, dv) = rec.eval(t);
        assert!(
            v.is_finite() && dv.is_finite(),
            "eval({t}) = ({v}, {dv}) on {n} nodes"
        );
    }
});

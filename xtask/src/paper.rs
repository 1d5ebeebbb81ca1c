//! `cargo xtask paper`: the paper's study through the FMUs, and the figures
//! the bundler draws into the documentation.

use crate::bundle::{self, Table};
use crate::env::{self, run, step};
use crate::svg::{self, Series};
use crate::{root, Result};
use std::process::Command;

/// Figures named by `{{FIGURE:name}}` in an FMU's documentation template.
pub fn named_figure(name: &str, reference: &Table) -> Result<String> {
    match name {
        "cp_curves" => Ok(cp_curves()),
        "wind_spectrum" => wind_spectrum(reference),
        other => Err(format!("unknown figure {{{{FIGURE:{other}}}}}")),
    }
}

fn cp_curves() -> String {
    let lambdas: Vec<f64> = (0..=400).map(|i| i as f64 * 0.05).collect();
    let series: Vec<Series> = [0.0f64, 2.0, 5.0, 10.0, 15.0]
        .iter()
        .map(|deg| Series {
            label: format!("beta = {deg} deg"),
            x: lambdas.clone(),
            y: lambdas
                .iter()
                .map(|l| aero::cp(*l, deg.to_radians()))
                .collect(),
        })
        .collect();
    svg::line_plot(
        &format!(
            "Built-in CART C_P(lambda, beta): peak {:.4} at lambda = {}",
            aero::cp_max(),
            aero::LAMBDA_OPT
        ),
        "tip-speed ratio lambda [1]",
        "C_P [1]",
        &series,
    )
}

/// One-sided Welch estimate (Hann windows, 50 % overlap) of a uniformly sampled record.
pub fn welch(x: &[f64], dt: f64, seg: usize) -> (Vec<f64>, Vec<f64>) {
    use rustfft::{num_complex::Complex, FftPlanner};
    let seg = seg.min(x.len()).max(8);
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let win: Vec<f64> = (0..seg)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / seg as f64).cos())
        .collect();
    let u: f64 = win.iter().map(|w| w * w).sum();
    let fft = FftPlanner::new().plan_fft_forward(seg);
    let mut psd = vec![0.0; seg / 2 + 1];
    let mut count = 0;
    let mut start = 0;
    while start + seg <= x.len() {
        let mut buf: Vec<Complex<f64>> = (0..seg)
            .map(|i| Complex::new((x[start + i] - mean) * win[i], 0.0))
            .collect();
        fft.process(&mut buf);
        for (k, p) in psd.iter_mut().enumerate() {
            let scale = if k == 0 || k == seg / 2 { 1.0 } else { 2.0 };
            *p += scale * buf[k].norm_sqr() * dt / u;
        }
        count += 1;
        start += seg / 2;
    }
    let f = (0..psd.len())
        .map(|k| k as f64 / (seg as f64 * dt))
        .collect();
    (
        f,
        psd.into_iter().map(|p| p / count.max(1) as f64).collect(),
    )
}

fn wind_spectrum(reference: &Table) -> Result<String> {
    let t = reference.column("time").ok_or("no time column")?;
    let v = reference.column("v").ok_or("the reference run has no v")?;
    let dt = t[1] - t[0];
    let (f, s) = welch(v, dt, 2048);
    // IEC 61400-1 Kaimal spectrum at the FMU's defaults (V_hub 7, class A, z_hub 36.6 m).
    let (v_hub, sigma, length) = (7.0, 0.16 * (0.75 * 7.0 + 5.6), 8.1 * 0.7 * 36.6);
    let kaimal: Vec<f64> = f
        .iter()
        .map(|f| {
            4.0 * sigma * sigma * length / v_hub / (1.0 + 6.0 * f * length / v_hub).powf(5.0 / 3.0)
        })
        .collect();
    Ok(svg::plot(
        "Welch spectrum of the reference record (600 s, seed 1) and the Kaimal target",
        "frequency [Hz]",
        "S(f) [m2/s2/Hz]",
        &[
            Series {
                label: "record (Welch)".into(),
                x: f.clone(),
                y: s,
            },
            Series {
                label: "Kaimal, IEC 61400-1".into(),
                x: f,
                y: kaimal,
            },
        ],
        true,
    ))
}

/// Bundles, then runs `examples/paper_study.py`, which drives the Rust master through
/// every co-simulation of the study and writes `results/`.
pub fn paper() -> Result<()> {
    let started = std::time::Instant::now();
    env::ensure_system_packages()?;
    let py = env::ensure_venv()?;
    bundle::bundle_all(crate::platforms::Platforms::All)?;
    let build_done = started.elapsed();
    let results = root().join("results");
    step("the paper's study (examples/paper_study.py driving target/release/cosim)");
    run(Command::new(&py)
        .arg(root().join("examples/paper_study.py"))
        .arg(&results))?;
    step("the coupled system as SSP (examples/ssp/make_ssp.py -> results/coupled.ssp)");
    run(Command::new(&py)
        .arg(root().join("examples/ssp/make_ssp.py"))
        .arg(results.join("coupled.ssp")))?;
    println!(
        "\nxtask: results in {} (build and bundle {:.0} s, study {:.1} s)",
        results.display(),
        build_done.as_secs_f64(),
        (started.elapsed() - build_done).as_secs_f64()
    );
    Ok(())
}

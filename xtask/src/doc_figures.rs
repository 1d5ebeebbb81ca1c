//! The figures named by `{{FIGURE:name}}` in an FMU's documentation template,
//! drawn by the bundler from the FMU's own code and reference run.

use crate::env::Result;
use crate::svg::{self, Series};
use crate::table::Table;

/// Figures named by `{{FIGURE:name}}` in an FMU's documentation template.
pub fn named_figure(
    name: &str,
    md: &fmu_codegen::ModelDescription,
    reference: &Table,
) -> Result<String> {
    match name {
        "cp_curves" => Ok(cp_curves()),
        "wind_spectrum" => wind_spectrum(md, reference),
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

/// A parameter's start value in the model description.
fn start_value(md: &fmu_codegen::ModelDescription, name: &str) -> Result<f64> {
    md.variables
        .iter()
        .find(|v| v.name == name)
        .and_then(|v| v.start.as_deref()?.parse().ok())
        .ok_or(format!(
            "{}: no numeric start value of {name}",
            md.model_identifier
        ))
}

fn wind_spectrum(md: &fmu_codegen::ModelDescription, reference: &Table) -> Result<String> {
    let t = reference.column("time").ok_or("no time column")?;
    let v = reference.column("v").ok_or("the reference run has no v")?;
    let dt = t[1] - t[0];
    let (f, s) = welch(v, dt, 2048);
    // The target spectrum of the FMU itself, at its start values.
    let v_hub = start_value(md, "V_hub")?;
    let sigma = turbulent_wind::kaimal::sigma_1(v_hub, start_value(md, "I_ref")?);
    let length = turbulent_wind::kaimal::kaimal_length(start_value(md, "z_hub")?);
    let kaimal: Vec<f64> = f
        .iter()
        .map(|&f| turbulent_wind::kaimal::kaimal_spectrum(f, sigma, length, v_hub))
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

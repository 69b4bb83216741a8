//! `biopilot frf`: frequency response of a model file.
use std::path::PathBuf;

use anyhow::{bail, Result};
use biopilot::lti::{self, ChannelResponse};
use biopilot::plot::{bode_plot, BodeCurve};
use clap::Args;
use serde_json::json;

use super::freq_spec::parse_freq_spec;
use super::output::{load_model, num, print_json};

#[derive(Args, Debug)]
pub struct FrfArgs {
    /// A biopilot-lti/1 JSON file (continuous or discrete)
    #[arg(long)]
    pub model: PathBuf,
    /// Frequencies in Hz: START:STOP:N (linear; see --log) or a comma-separated list
    #[arg(long, allow_hyphen_values = true)]
    pub freqs: String,
    /// Space a START:STOP:N range logarithmically
    #[arg(long)]
    pub log: bool,
    /// Only this input (repeatable); default: all inputs
    #[arg(long)]
    pub input: Vec<String>,
    /// Only this output (repeatable); default: all outputs
    #[arg(long)]
    pub output: Vec<String>,
    /// Print JSON: {"frequencies_hz": [...], "responses": [{"input", "output", "magnitude", "phase_deg"}]}
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print CSV: frequency_hz, then magnitude and phase_deg per output/input pair
    #[arg(long)]
    pub csv: bool,
    /// Also write a Bode plot (.svg or .png)
    #[arg(long, value_name = "OUT")]
    pub plot: Option<PathBuf>,
}

pub fn run(args: &FrfArgs) -> Result<()> {
    let file = load_model(&args.model)?;
    let freqs = parse_freq_spec(&args.freqs, args.log)?;
    let all_in: Vec<String> = file.model.inputs().iter().map(|p| p.name.clone()).collect();
    let all_out: Vec<String> = file
        .model
        .outputs()
        .iter()
        .map(|p| p.name.clone())
        .collect();
    let ins: Vec<&str> = if args.input.is_empty() {
        &all_in
    } else {
        &args.input
    }
    .iter()
    .map(String::as_str)
    .collect();
    let outs: Vec<&str> = if args.output.is_empty() {
        &all_out
    } else {
        &args.output
    }
    .iter()
    .map(String::as_str)
    .collect();
    let sys = file.model.select(&ins, &outs)?;
    if let Some(dt) = sys.sample_time() {
        let nyquist = 0.5 / dt;
        if let Some(f) = freqs.iter().find(|&&f| f > nyquist) {
            bail!("--freqs: {f} Hz is above the Nyquist frequency {nyquist} Hz of this discrete model");
        }
    }
    let frf = lti::freq_response(&sys, &freqs)?;
    let responses = lti::channels(&sys, &frf);
    check_finite(&sys, &freqs, &responses)?;
    if let Some(path) = &args.plot {
        let curves = bode_curves(&responses);
        let log_x = args.log || freqs_span_decades(&freqs) > 1.5;
        bode_plot(
            path,
            &format!("{} frequency response", file.name),
            &freqs,
            &curves,
            log_x,
        )?;
        eprintln!("wrote {}", path.display());
    }
    if args.json {
        return print_json(&json!({
            "model": file.name,
            "sample_time": sys.sample_time(),
            "frequencies_hz": freqs,
            "responses": responses,
        }));
    }
    if args.csv {
        print_csv(&freqs, &responses);
        return Ok(());
    }
    print_table(&sys, &freqs, &responses);
    Ok(())
}

/// Refuses to print a response that is not finite (it used to print NaN and exit 0): the
/// model has a pole exactly at that frequency, on the imaginary axis (continuous; e.g. an
/// integrator at 0 Hz or an undamped mode) or on the unit circle (discrete), or its
/// entries overflow.
fn check_finite(sys: &lti::StateSpace, freqs: &[f64], responses: &[ChannelResponse]) -> Result<()> {
    for r in responses {
        let bad =
            (0..freqs.len()).find(|&k| !(r.magnitude[k].is_finite() && r.phase_deg[k].is_finite()));
        if let Some(k) = bad {
            let axis = if sys.sample_time().is_some() {
                "the unit circle"
            } else {
                "the imaginary axis"
            };
            let largest = [sys.a(), sys.b(), sys.c(), sys.d()]
                .iter()
                .flat_map(|m| {
                    (0..m.nrows()).flat_map(move |i| (0..m.ncols()).map(move |j| m[(i, j)].abs()))
                })
                .fold(0.0f64, f64::max);
            let why = if largest > 1e150 {
                format!(
                    "the model's entries (up to {largest:e}) overflow double precision in \
                     the response; rescale the model's units"
                )
            } else {
                format!(
                    "the model has a pole on {axis} at that frequency (an integrator at \
                     0 Hz, an undamped mode); leave that frequency out of --freqs"
                )
            };
            bail!(
                "the response {} <- {} is not finite at {} Hz (magnitude {}): {why}",
                r.output,
                r.input,
                freqs[k],
                r.magnitude[k]
            );
        }
    }
    Ok(())
}

/// One Bode curve per input/output pair, labelled "input -> output".
pub fn bode_curves(responses: &[ChannelResponse]) -> Vec<BodeCurve> {
    responses
        .iter()
        .map(|r| BodeCurve {
            label: format!("{} -> {}", r.input, r.output),
            magnitude: r.magnitude.clone(),
            phase_deg: r.phase_deg.clone(),
        })
        .collect()
}

fn freqs_span_decades(freqs: &[f64]) -> f64 {
    let pos: Vec<f64> = freqs.iter().copied().filter(|f| *f > 0.0).collect();
    match (
        pos.iter().copied().reduce(f64::min),
        pos.iter().copied().reduce(f64::max),
    ) {
        (Some(lo), Some(hi)) => (hi / lo).log10(),
        _ => 0.0,
    }
}

fn print_csv(freqs: &[f64], responses: &[ChannelResponse]) {
    let mut header = vec!["frequency_hz".to_string()];
    for r in responses {
        header.push(format!("mag[{}<-{}]", r.output, r.input));
        header.push(format!("phase_deg[{}<-{}]", r.output, r.input));
    }
    println!("{}", header.join(","));
    for (k, f) in freqs.iter().enumerate() {
        let mut row = vec![format!("{f}")];
        for r in responses {
            row.push(format!("{}", r.magnitude[k]));
            row.push(format!("{}", r.phase_deg[k]));
        }
        println!("{}", row.join(","));
    }
}

fn print_table(sys: &lti::StateSpace, freqs: &[f64], responses: &[ChannelResponse]) {
    for r in responses {
        let unit = |names: &[lti::Port], n: &str| {
            names
                .iter()
                .find(|p| p.name == n)
                .map(|p| p.unit.clone())
                .unwrap_or_default()
        };
        println!(
            "{} [{}] <- {} [{}]",
            r.output,
            unit(sys.outputs(), &r.output),
            r.input,
            unit(sys.inputs(), &r.input)
        );
        println!(
            "  {:>12} {:>14} {:>12}",
            "freq [Hz]", "magnitude", "phase [deg]"
        );
        for (k, f) in freqs.iter().enumerate() {
            println!(
                "  {:>12} {:>14} {:>12.3}",
                num(*f),
                num(r.magnitude[k]),
                r.phase_deg[k]
            );
        }
    }
}

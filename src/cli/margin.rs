//! `biopilot margin`: is the pilot-vehicle loop stable at this gearing, and how much gearing
//! is left? The verdict from the closed-loop eigenvalues first, then for every axis, both
//! cyclics together and all axes together every gearing at which a closed-loop pole crosses
//! the stability boundary (0 Hz to the Nyquist frequency of the step), with the margins
//! that follow (`closed_loop::pao_analysis`). With `--sample N`, the same over a sampled
//! pilot population (`margin_population`).
use std::path::PathBuf;

use anyhow::{ensure, Result};
use biopilot::closed_loop::pao_analysis::CONTINUATION_MIN;
use biopilot::closed_loop::{analyze, AnalysisOptions, LoopModel, PaoAnalysis};
use clap::Args;
use serde_json::json;

use super::output::{num, print_json};
use super::pilot_select::{pilot_model, vehicle_model, PilotArgs};

#[derive(Args, Debug)]
pub struct MarginArgs {
    #[command(flatten)]
    pub pilot: PilotArgs,
    /// Vehicle linearization (biopilot-lti/1); default: the embedded Puma hover model
    #[arg(long)]
    pub vehicle: Option<PathBuf>,
    /// Current gearing per axis: collective,cyclic_longitudinal,cyclic_lateral,pedals
    #[arg(long, value_delimiter = ',', default_values_t = [1.0, 1.0, 1.0, 1.0])]
    pub gearing: Vec<f64>,
    /// Step of the loop as it runs (pilot_node, biopilot sim), s: crossings are reported
    /// from 0 Hz to its Nyquist frequency 0.5/dt (any above it are found and flagged)
    #[arg(long, default_value_t = 0.001)]
    pub dt: f64,
    /// Eigenvalue continuation of every ray from gearing 0 up to this multiple of its
    /// current gearing (at least 4): the truth the Nyquist count is checked against
    #[arg(long, default_value_t = CONTINUATION_MIN)]
    pub continuation: f64,
    /// Skip the continuation: the generalized Nyquist count, checked against the closed-loop
    /// eigenvalues at the current gearing only (what pilot_node recomputes live)
    #[arg(long)]
    pub fast: bool,
    /// Population: sample N pilots from the assumed population as `biopilot sweep --sample`
    /// does (reduced full pilot each; --task then sets their task, default PT)
    #[arg(long, value_name = "N")]
    pub sample: Option<usize>,
    /// Seed of the population sample
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Collective setting (0-1) of the sampled pilots
    #[arg(long, default_value_t = 0.5)]
    pub collective: f64,
    /// Worker threads for the population (default: available cores)
    #[arg(long)]
    pub jobs: Option<usize>,
    /// With --sample: write the critical gearings' distribution (CDF per axis) as .svg/.png
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
}

impl MarginArgs {
    pub fn gearing(&self) -> Result<[f64; 4]> {
        ensure!(self.gearing.len() == 4, "--gearing needs 4 values");
        for g in &self.gearing {
            ensure!(
                g.is_finite() && *g >= 0.0,
                "--gearing {g}: every gearing must be finite and >= 0"
            );
        }
        Ok([
            self.gearing[0],
            self.gearing[1],
            self.gearing[2],
            self.gearing[3],
        ])
    }

    pub fn analysis(&self) -> Result<AnalysisOptions> {
        ensure!(
            self.dt.is_finite() && self.dt > 0.0 && self.dt <= 1.0,
            "--dt {}: must be in (0, 1] s",
            self.dt
        );
        ensure!(
            self.continuation.is_finite() && (1.0..=1e3).contains(&self.continuation),
            "--continuation {}: must be in [1, 1000]",
            self.continuation
        );
        Ok(AnalysisOptions {
            step_s: self.dt,
            continuation: (!self.fast).then_some(self.continuation),
            ..AnalysisOptions::default()
        })
    }
}

pub fn run(a: &MarginArgs) -> Result<()> {
    ensure!(
        a.plot.is_none(),
        "--plot needs --sample (the population's distribution)"
    );
    let g = a.gearing()?;
    let opts = a.analysis()?;
    let (pname, pilot) = pilot_model(&a.pilot)?;
    let (vname, vehicle) = vehicle_model(&a.vehicle)?;
    let mut lm = LoopModel::new(&vehicle, &pilot)?;
    let an = analyze(&mut lm, &g, &opts)?;
    if a.json {
        return print_json(&json!({
            "pilot": pname, "vehicle": vname,
            "convention": "u = G theta added to the vehicle input (positive feedback, critical \
                           point +1); a ray moves the gearings of its axes as k x direction with \
                           the other axes at their gearing",
            "analysis": an,
        }));
    }
    print_text(&pname, &vname, &an);
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_else(|| "none".into())
}

fn print_text(pname: &str, vname: &str, an: &PaoAnalysis) {
    println!("pilot   {pname}\nvehicle {vname}");
    let v = &an.verdict;
    println!(
        "gearing {}",
        an.axes
            .iter()
            .zip(&an.rays)
            .map(|(ax, r)| format!("{ax} {}", num(r.gearing)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "\nverdict {}  ({} unstable closed-loop eigenvalues; {} without pilot feedback)",
        v.verdict.as_str(),
        v.unstable_count,
        v.open_loop_unstable
    );
    for m in &v.unstable_modes {
        println!(
            "  {:>9} Hz  growth {:>9} 1/s  damping {:>8}  {:<20} {}",
            num(m.freq_hz),
            num(m.growth_rate_per_s),
            num(m.damping),
            m.dominant_axis,
            if m.pao {
                "PAO (created by the pilot-vehicle loop)"
            } else {
                "the vehicle's own (unstable without pilot feedback)"
            }
        );
    }
    println!(
        "\nmargins: every crossing from 0 to {} Hz (Nyquist of the {} s step); \
         gain margin = critical / current gearing, < 1 unstable on that ray",
        num(an.band_hz.1),
        num(0.5 / an.band_hz.1)
    );
    println!(
        "{:<20} {:>8} {:>7} {:>11} {:>11} {:>11} {:>11} {:>11}  check",
        "ray", "gearing", "stable", "critical", "f_crit [Hz]", "gain m.", "lower m.", "phase m."
    );
    for r in &an.rays {
        let check = match &r.continuation {
            Some(c) if c.agrees => format!("Nyquist = continuation to {}", num(c.k_max)),
            Some(c) => format!("Nyquist DISAGREED; continuation to {} used", num(c.k_max)),
            None if r.count_check => "Nyquist count = eigenvalues".into(),
            None => "count check failed".into(),
        };
        println!(
            "{:<20} {:>8} {:>7} {:>11} {:>11} {:>11} {:>11} {:>11}  {check}",
            r.ray,
            num(r.gearing),
            if r.stable { "yes" } else { "NO" },
            opt(r.critical_gearing),
            opt(r.critical_freq_hz),
            opt(r.gain_margin),
            opt(r.lower_gain_margin),
            opt(r.phase_margin_deg),
        );
    }
    println!("\ncrossings (ray parameter, frequency, change of the unstable count):");
    for r in &an.rays {
        let list: Vec<String> = r
            .crossings
            .iter()
            .take(8)
            .map(|c| {
                format!(
                    "{} @ {} Hz ({:+}){}",
                    num(c.gearing),
                    num(c.freq_hz),
                    c.change,
                    if c.above_nyquist {
                        " above Nyquist"
                    } else {
                        ""
                    }
                )
            })
            .collect();
        let more = r.crossings.len().saturating_sub(8);
        println!(
            "  {:<20} {}{}",
            r.ray,
            if list.is_empty() {
                "none".into()
            } else {
                list.join(", ")
            },
            if more > 0 {
                format!(", ... {more} more (--json)")
            } else {
                String::new()
            }
        );
    }
}

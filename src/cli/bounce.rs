//! `biopilot bounce`: collective bounce of the coupled pilot-vehicle loop (paper section 3.3):
//! critical collective gearing and frequency, the bounce mode against gearing (root locus),
//! and optionally its confirmation by the nonlinear coupled simulation.
use std::path::PathBuf;

use anyhow::{Context, Result};
use biopilot::closed_loop::rotor_frames_plot::{self, rotor_frames_svg};
use biopilot::closed_loop::{
    self, analyze, rotor_frames, track_mode, AnalysisOptions, LoopModel, LoopSettings, Scenario,
    TrimmedVehicle,
};
use biopilot::plot::panels_plot;
use biopilot::vehicle::Params;
use clap::Args;
use serde_json::json;

use super::output::{num, print_json};
use super::pilot_select::{parse_gearings, pilot_model, vehicle_model, PilotArgs};

#[derive(Args, Debug)]
pub struct BounceArgs {
    /// Collective gearings (relative to nominal): START:STOP:N or a comma-separated list
    #[arg(long, default_value = "0:3:13")]
    pub gearing: String,
    #[command(flatten)]
    pub pilot: PilotArgs,
    /// Vehicle linearization (biopilot-lti/1); default: the embedded Puma hover model
    #[arg(long)]
    pub vehicle: Option<PathBuf>,
    /// Confirm in time with the nonlinear coupled simulation at these multiples of the
    /// critical gearing (e.g. 0.8,1.2); trims the Puma first (a few seconds)
    #[arg(long, value_delimiter = ',')]
    pub confirm: Vec<f64>,
    /// Duration of each confirmation run, s
    #[arg(long, default_value_t = 6.0)]
    pub duration: f64,
    /// Also track the branch that crosses at the phase crossover nearest this frequency, Hz
    /// (e.g. 4 for the 2-5 Hz bounce when another mode is critical first)
    #[arg(long)]
    pub branch_hz: Option<f64>,
    /// Write the root locus (frequency and damping against gearing) as .svg or .png
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Draw frames of the rotor motion during the limit cycle (paper Figure 7) as .svg
    /// (or .png): the nonlinear loop, collective fed back only, at --frames-factor x the
    /// critical gearing for --duration s; the last complete coning cycle
    #[arg(long, value_name = "FILE.svg")]
    pub frames: Option<PathBuf>,
    /// Collective gearing of the frames run, as a multiple of the critical gearing
    #[arg(long, default_value_t = 2.0)]
    pub frames_factor: f64,
    /// Number of frames through one oscillation cycle
    #[arg(long, default_value_t = 5)]
    pub frames_count: usize,
    /// Drawing factor on the flap and lag perturbations about their cycle means (1: as
    /// simulated)
    #[arg(long, default_value_t = 1.0)]
    pub frames_exaggeration: f64,
    #[arg(long)]
    pub json: bool,
}

/// Envelope growth of accel_z: ln(peak of the last second / peak of the second after the
/// pulse) per second (> 0 grows, < 0 decays); and the peak |theta_collective| and saturation.
fn envelope(h: &closed_loop::TimeHistory) -> (f64, f64, f64, bool) {
    let peak = |t0: f64, t1: f64| {
        h.samples
            .iter()
            .filter(|s| s.t >= t0 && s.t < t1)
            .map(|s| s.y[2].abs())
            .fold(0.0, f64::max)
    };
    let t_end = h.samples.last().map(|s| s.t).unwrap_or(0.0);
    let (a, b) = (peak(0.7, 1.7), peak(t_end - 1.0, t_end + 1.0));
    let span = (t_end - 1.0 - 0.7).max(1e-9);
    let rate = if a > 0.0 && b > 0.0 {
        (b / a).ln() / span
    } else {
        0.0
    };
    let th = h
        .samples
        .iter()
        .map(|s| s.theta[0].abs())
        .fold(0.0, f64::max);
    let sat = h.samples.iter().any(|s| s.saturated);
    (rate, b, th, sat)
}

pub fn run(a: &BounceArgs) -> Result<()> {
    let gs = parse_gearings(&a.gearing)?;
    let (pname, pilot) = pilot_model(&a.pilot)?;
    let (vname, vehicle) = vehicle_model(&a.vehicle)?;
    let mut g = [1.0; 4];
    // The collective ray of the whole-band analysis (every crossing 0 Hz..Nyquist, the
    // Nyquist count checked against the closed-loop eigenvalues) at nominal gearing.
    let mut lm = LoopModel::new(&vehicle, &pilot).context("pilot x vehicle loop")?;
    let an = analyze(&mut lm, &g, &AnalysisOptions::default()).context("collective loop margin")?;
    let m = an
        .ray("collective")
        .context("the pilot model has no collective output")?
        .clone();
    let locus = match (m.critical_gearing, m.critical_freq_hz) {
        (Some(gc), Some(fc)) => {
            let step = (gc / 20.0).max(0.01);
            track_mode(&vehicle, &pilot, &g, 0, (gc, fc), &gs, step)?
        }
        _ => Vec::new(),
    };
    // The extra branch: (critical gearing, frequency) of the crossover nearest branch_hz.
    let branch = match a.branch_hz {
        Some(fb) => {
            anyhow::ensure!(fb.is_finite() && fb > 0.0, "--branch-hz {fb}: must be > 0");
            let c = m
                .crossings
                .iter()
                .filter(|c| c.change > 0)
                .min_by(|x, y| (x.freq_hz - fb).abs().total_cmp(&(y.freq_hz - fb).abs()))
                .map(|c| (c.gearing, c.freq_hz))
                .with_context(|| format!("no destabilizing crossing near {fb} Hz"))?;
            let step = (c.0 / 20.0).max(0.01);
            let l = track_mode(&vehicle, &pilot, &g, 0, c, &gs, step)?;
            Some((c, l))
        }
        None => None,
    };
    let mut confirm = Vec::new();
    if !a.confirm.is_empty() {
        let gc = m
            .critical_gearing
            .context("no critical gearing: nothing to confirm in time")?;
        let tv = TrimmedVehicle::new(Params::default(), 0.0)?;
        let sc: Scenario = "bounce".parse()?;
        for &f in &a.confirm {
            g[0] = f * gc;
            let st = LoopSettings {
                gearing: g,
                ..Default::default()
            };
            let h = closed_loop::run(&tv, &pilot, st, &sc, a.duration, 1)?;
            let (rate, last_peak, th, sat) = envelope(&h);
            confirm.push(json!({
                "factor": f, "gearing": g[0], "growth_rate_per_s": rate,
                "last_second_peak_accel_z": last_peak, "peak_theta_collective_rad": th,
                "saturated": sat, "stopped": h.stopped,
            }));
        }
    }
    let frames = match &a.frames {
        Some(path) => Some(draw_frames(a, path, &pname, &pilot, m.critical_gearing)?),
        None => None,
    };
    if let Some(p) = &a.plot {
        if locus.len() >= 2 {
            let x: Vec<f64> = locus.iter().map(|l| l.gearing).collect();
            let mut names = vec![match m.critical_freq_hz {
                Some(f) => format!("critical mode (crosses at {f:.2} Hz)"),
                None => "critical mode".to_string(),
            }];
            let mut fr = vec![locus.iter().map(|l| l.freq_hz).collect::<Vec<f64>>()];
            let mut dm = vec![locus.iter().map(|l| l.damping).collect::<Vec<f64>>()];
            if let Some(((_, fb), bl)) = &branch {
                names.push(format!("branch crossing at {fb:.2} Hz"));
                fr.push(bl.iter().map(|l| l.freq_hz).collect());
                dm.push(bl.iter().map(|l| l.damping).collect());
            }
            panels_plot(
                p,
                &format!("Collective bounce root locus ({pname})"),
                "Collective gearing G / nominal",
                &x,
                &names,
                &[
                    ("Frequency [Hz]".into(), fr),
                    ("Damping ratio [-]".into(), dm),
                ],
            )?;
            eprintln!("wrote {}", p.display());
        }
    }
    if a.json {
        return print_json(&json!({
            "pilot": pname, "vehicle": vname, "band_hz": [an.band_hz.0, an.band_hz.1],
            "verdict": an.verdict, "margin": m, "locus": locus, "confirm": confirm, "frames": frames,
            "branch": branch.as_ref().map(|((k, f), l)| json!({
                "critical_gearing": k, "critical_freq_hz": f, "locus": l,
            })),
        }));
    }
    println!("pilot   {pname}\nvehicle {vname}");
    println!("verdict at nominal gearing: {}", an.verdict.summary());
    match (m.critical_gearing, m.critical_freq_hz) {
        (Some(gc), Some(fc)) => println!(
            "critical collective gearing {} x nominal at {} Hz (gain margin at nominal {}{})",
            num(gc),
            num(fc),
            m.gain_margin.map(num).unwrap_or_else(|| "none".into()),
            if m.stable {
                ""
            } else {
                ": the collective loop is unstable at nominal"
            }
        ),
        _ => println!(
            "no critical collective gearing from 0 to {} Hz (no stability change on the \
             collective ray)",
            num(an.band_hz.1)
        ),
    }
    if let Some(pm) = m.phase_margin_deg {
        println!("phase margin at nominal gearing {} deg", num(pm));
    }
    if !locus.is_empty() {
        println!(
            "{:>10} {:>12} {:>12} {:>12}",
            "gearing", "freq [Hz]", "damping", "Re [1/s]"
        );
        for l in &locus {
            println!(
                "{:>10} {:>12} {:>12} {:>12}",
                num(l.gearing),
                num(l.freq_hz),
                num(l.damping),
                num(l.re)
            );
        }
    }
    if let Some(((k, f), bl)) = &branch {
        println!(
            "branch crossing at {} Hz: critical collective gearing {}",
            num(*f),
            num(*k)
        );
        for l in bl {
            println!(
                "{:>10} {:>12} {:>12} {:>12}",
                num(l.gearing),
                num(l.freq_hz),
                num(l.damping),
                num(l.re)
            );
        }
    }
    for c in &confirm {
        println!("time check: {c}");
    }
    if let Some(f) = &frames {
        let n = |k: &str| f[k].as_f64().unwrap_or(f64::NAN);
        println!(
            "rotor frames: {} at collective gearing {} ({} x critical), cycle {} Hz, coning {} +- {} deg{}",
            f["file"].as_str().unwrap_or(""),
            num(n("gearing")),
            num(n("factor")),
            num(1.0 / n("period_s")),
            num(n("coning_mean_rad").to_degrees()),
            num(n("coning_amplitude_rad").to_degrees()),
            if f["saturated"].as_bool() == Some(true) { ", collective on its travel limits" } else { "" }
        );
    }
    Ok(())
}

/// The limit-cycle frames (`closed_loop::rotor_frames`) at `frames_factor` x the critical
/// collective gearing, drawn to `path`; returns their summary for the output.
fn draw_frames(
    a: &BounceArgs,
    path: &std::path::Path,
    pname: &str,
    pilot: &biopilot::lti::StateSpace,
    critical: Option<f64>,
) -> Result<serde_json::Value> {
    rotor_frames_plot::check_request(path, a.frames_exaggeration)?;
    let gc = critical.context("no critical gearing: no limit cycle to draw")?;
    anyhow::ensure!(
        a.frames_factor.is_finite() && a.frames_factor > 1.0,
        "--frames-factor {}: must be > 1 (above the critical gearing)",
        a.frames_factor
    );
    let tv = TrimmedVehicle::new(Params::default(), 0.0)?;
    let sc: Scenario = "bounce".parse()?;
    // Collective motion fed back only (the paper's bounce is a collective-axis loop; with
    // the cyclics fed back the full pilot's hover departs in roll instead).
    let g = [a.frames_factor * gc, 0.0, 0.0, 0.0];
    let st = LoopSettings {
        gearing: g,
        ..Default::default()
    };
    let rf = rotor_frames::capture(&tv, pilot, st, &sc, a.duration, a.frames_count)?;
    rotor_frames_svg(
        path,
        &rf,
        a.frames_exaggeration,
        &format!("Rotor frames ({pname})"),
    )?;
    eprintln!("wrote {}", path.display());
    Ok(json!({
        "file": path.display().to_string(), "gearing": g[0], "factor": a.frames_factor,
        "period_s": rf.period_s, "cycle_start_s": rf.cycle_start_s,
        "coning_mean_rad": rf.coning_mean, "coning_amplitude_rad": rf.coning_amplitude,
        "saturated": rf.saturated, "exaggeration": a.frames_exaggeration,
        "lag_mean_rad": rf.lag_mean, "frames": rf.frames,
    }))
}

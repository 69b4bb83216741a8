//! `biopilot bdft --config arms`: arms-only biodynamic feedthrough of the
//! musculoskeletal pilot model (left hand on collective, right on cyclic).
use std::path::PathBuf;

use anyhow::{Context, Result};
use biopilot::lti;
use biopilot::model_file::ModelFile;
use biopilot::pilot::arms::{bdft_arms, ArmsConfig};
use biopilot::pilot::muscle::Task;
use biopilot::plot::bode_plot;
use clap::{Args, ValueEnum};
use serde_json::json;

use super::freq_spec::parse_freq_spec;
use super::output::{num, print_json};

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BdftConfig {
    /// Both arms, shoulders moving with the seat (no torso)
    Arms,
    /// Torso (CMS) and both arms coupled at the shoulders; arms-only beside it
    Full,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskArg {
    /// Position task (stiff)
    #[value(name = "PT", alias = "pt")]
    Pt,
    /// Force task (compliant)
    #[value(name = "FT", alias = "ft")]
    Ft,
    /// Relax task
    #[value(name = "RT", alias = "rt")]
    Rt,
}

impl From<TaskArg> for Task {
    fn from(t: TaskArg) -> Task {
        match t {
            TaskArg::Pt => Task::PT,
            TaskArg::Ft => Task::FT,
            TaskArg::Rt => Task::RT,
        }
    }
}

#[derive(Args, Debug)]
pub struct BdftArgs {
    /// Which pilot model
    #[arg(long, value_enum)]
    pub config: BdftConfig,
    /// Neuromuscular task (Venrooij et al.): PT, FT or RT
    #[arg(long, value_enum)]
    pub task: TaskArg,
    /// Collective reference position, 0-1 (0.5 and 0.9 in the paper)
    #[arg(long, default_value_t = 0.5)]
    pub collective: f64,
    /// Frequencies in Hz: START:STOP:N (linear; see --log) or a comma-separated list
    #[arg(long, allow_hyphen_values = true)]
    pub freqs: String,
    /// Space a START:STOP:N range logarithmically
    #[arg(long)]
    pub log: bool,
    /// Data directory with upper_limb/, anthropometry/, cockpit/ (default: the shipped data)
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Print JSON (same layout as `biopilot frf --json`)
    #[arg(long)]
    pub json: bool,
    /// Also write a Bode plot (.svg or .png)
    #[arg(long, value_name = "OUT")]
    pub plot: Option<PathBuf>,
    /// Also save the linear model as a biopilot-lti/1 file
    #[arg(long, value_name = "FILE")]
    pub export: Option<PathBuf>,
    /// Torso-arm coupling of --config full: two-way (arm reactions load the
    /// torso) or one-way (cascade, arm masses lumped on the torso)
    #[arg(long, default_value = "two-way")]
    pub coupling: String,
    /// Trunk support of --config full: none (the paper's passive torso), upright
    /// (postural stiffness) or cockpit (upright + backrest and harness); the arms-only
    /// model has no torso and ignores it
    #[arg(long, value_enum, default_value = "cockpit")]
    pub seat: super::seat::SeatArg,
    #[command(flatten)]
    pub subject: super::subject::SubjectArgs,
}

pub fn arms_config(data: &Option<PathBuf>) -> Result<ArmsConfig> {
    Ok(match data {
        Some(d) => ArmsConfig::from_data_dir(d)?,
        None => ArmsConfig::shipped()?,
    })
}

pub fn run(args: &BdftArgs) -> Result<()> {
    let freqs = parse_freq_spec(&args.freqs, args.log)?;
    let mut cfg = arms_config(&args.data)?;
    cfg.subject = args.subject.subject()?;
    let task: Task = args.task.into();
    let sys = bdft_arms(task, args.collective, &cfg).with_context(|| {
        format!(
            "building the arms BDFT ({} at {} collective)",
            task.name(),
            args.collective
        )
    })?;
    let name = format!("arms-bdft-{}-{:.0}", task.name(), args.collective * 100.0);
    if let Some(path) = &args.export {
        let desc = format!(
            "Arms-only BDFT of the musculoskeletal pilot model, task {}, collective {:.0} %: cockpit accelerations [m/s^2] to inceptor rotations [rad]",
            task.name(),
            args.collective * 100.0
        );
        ModelFile::new(&name, desc, sys.clone()).save(path)?;
        eprintln!("wrote {}", path.display());
    }
    let frf = lti::freq_response(&sys, &freqs)?;
    let responses = lti::channels(&sys, &frf);
    if let Some(path) = &args.plot {
        let curves = super::frf::bode_curves(&responses);
        bode_plot(path, &format!("{name} BDFT"), &freqs, &curves, true)?;
        eprintln!("wrote {}", path.display());
    }
    if args.json {
        return print_json(&json!({
            "model": name,
            "sample_time": null,
            "frequencies_hz": freqs,
            "responses": responses,
        }));
    }
    for r in &responses {
        println!("{} [rad] <- {} [m/s^2]", r.output, r.input);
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
    Ok(())
}

//! `biopilot build`: the reduced-order full pilot model as a biopilot-lti/1
//! file (what `pilot_node` runs; the embedded default is `--task PT
//! --collective 0.5` with the default subject).
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use biopilot::pilot::coupled::{build_reduced, BuildOptions, Coupling, PilotOptions};
use biopilot::pilot::muscle::Task;
use clap::Args;
use serde_json::json;

use super::bdft::{arms_config, TaskArg};
use super::output::print_json;
use super::subject::SubjectArgs;

#[derive(Args, Debug)]
pub struct BuildArgs {
    #[command(flatten)]
    pub subject: SubjectArgs,
    /// Neuromuscular task: PT, FT or RT
    #[arg(long, value_enum, default_value = "PT")]
    pub task: TaskArg,
    /// Collective reference position, 0-1
    #[arg(long, default_value_t = 0.5)]
    pub collective: f64,
    /// Relative FRF error allowed on every channel over the band (0.01 = 1 %)
    #[arg(long, default_value_t = 0.01)]
    pub tolerance: f64,
    /// Torso-arm coupling: two-way or one-way
    #[arg(long, default_value = "two-way")]
    pub coupling: String,
    /// Trunk support: none (the paper's passive torso), upright (postural stiffness) or
    /// cockpit (upright + backrest and harness); recorded in the file's metadata
    #[arg(long, value_enum, default_value = "cockpit")]
    pub seat: super::seat::SeatArg,
    /// Data directory with upper_limb/, anthropometry/, cockpit/ (default: the shipped data)
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Output model file
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// Print a JSON summary instead of text
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &BuildArgs) -> Result<()> {
    let t0 = Instant::now();
    let mut cfg = arms_config(&args.data)?;
    cfg.subject = args.subject.subject()?;
    let task: Task = args.task.into();
    let coupling: Coupling = args.coupling.parse().map_err(anyhow::Error::msg)?;
    let opts = BuildOptions {
        pilot: PilotOptions {
            task,
            collective: args.collective,
            coupling,
            seat: args.seat.into(),
            ..PilotOptions::default()
        },
        tolerance: args.tolerance,
        ..BuildOptions::default()
    };
    let mut progress = |msg: &str| eprintln!("[{:7.3} s] {msg}", t0.elapsed().as_secs_f64());
    let built = build_reduced(&opts, &cfg, &mut progress).with_context(|| {
        format!(
            "building the pilot model ({} at {} collective)",
            task.name(),
            args.collective
        )
    })?;
    built.file.save(&args.output)?;
    progress(&format!("wrote {}", args.output.display()));
    if args.json {
        return print_json(&json!({
            "output": args.output,
            "name": built.file.name,
            "full_order": built.full.ss.n_states(),
            "order": built.order,
            "max_relative_error": built.max_error,
            "channel_errors": built.channel_errors,
            "elapsed_s": t0.elapsed().as_secs_f64(),
        }));
    }
    println!(
        "{}: {} -> {} states, worst channel error {:.3} % (tolerance {:.3} %, 0.1-15 Hz)",
        built.file.name,
        built.full.ss.n_states(),
        built.order,
        100.0 * built.max_error,
        100.0 * args.tolerance
    );
    for e in &built.channel_errors {
        println!(
            "  {:>20} <- {:<12} error {:>8.4} %  (peak |G| {:.3e})",
            e.output,
            e.input,
            100.0 * e.relative_error,
            e.peak_magnitude
        );
    }
    Ok(())
}

//! Shared options of the closed-loop commands: which pilot and vehicle models, gearing ranges.
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use biopilot::closed_loop;
use biopilot::lti::StateSpace;
use biopilot::model_file::ModelFile;
use biopilot::pilot::arms::bdft_arms;
use clap::Args;

use super::bdft::{arms_config, TaskArg};

#[derive(Args, Debug, Clone)]
pub struct PilotArgs {
    /// Pilot model (biopilot-lti/1: accel_* / ang_accel_* in, collective / cyclic_* out);
    /// default: the model pilot_node embeds
    #[arg(long, conflicts_with = "task")]
    pub pilot: Option<PathBuf>,
    /// Use the arms-only musculoskeletal pilot (bdft --config arms) with this task instead
    #[arg(long, value_enum)]
    pub task: Option<TaskArg>,
}

/// The chosen pilot model and a name for it.
pub fn pilot_model(a: &PilotArgs) -> Result<(String, StateSpace)> {
    if let Some(p) = &a.pilot {
        let mf = ModelFile::load(p)?;
        return Ok((p.display().to_string(), mf.model));
    }
    if let Some(t) = a.task {
        let cfg = arms_config(&None)?;
        let task = t.into();
        let sys = bdft_arms(task, 0.5, &cfg).context("building the arms-only pilot")?;
        return Ok((format!("arms-bdft-{}-50", task.name()), sys));
    }
    let mf = closed_loop::default_pilot();
    Ok((format!("embedded default ({})", mf.name), mf.model))
}

/// The vehicle linearization: a file, or the embedded Puma hover model.
pub fn vehicle_model(path: &Option<PathBuf>) -> Result<(String, StateSpace)> {
    match path {
        Some(p) => Ok((p.display().to_string(), ModelFile::load(p)?.model)),
        None => Ok((
            closed_loop::DEFAULT_VEHICLE_PATH.to_string(),
            closed_loop::default_vehicle()?.model,
        )),
    }
}

/// START:STOP:N (linear, inclusive) or a comma-separated list of gearings >= 0.
pub fn parse_gearings(s: &str) -> Result<Vec<f64>> {
    let parse = |t: &str| -> Result<f64> {
        let v: f64 = t
            .trim()
            .parse()
            .with_context(|| format!("gearing '{t}' is not a number"))?;
        if !(v.is_finite() && v >= 0.0) {
            bail!("gearing {v} must be finite and >= 0");
        }
        Ok(v)
    };
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() == 3 {
        let (a, b) = (parse(parts[0])?, parse(parts[1])?);
        let n: usize = parts[2]
            .trim()
            .parse()
            .with_context(|| format!("N in '{s}' is not a count"))?;
        if !(2..=10_000).contains(&n) || b <= a {
            bail!("'{s}': need STOP > START and 2 <= N <= 10000");
        }
        return Ok((0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect());
    }
    if parts.len() != 1 {
        bail!("'{s}': expected START:STOP:N or a comma-separated list");
    }
    s.split(',').map(parse).collect()
}

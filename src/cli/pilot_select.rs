//! Shared options of the closed-loop commands: which pilot and vehicle models, gearing ranges.
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use biopilot::closed_loop;
use biopilot::lti::StateSpace;
use biopilot::model_file::ModelFile;
use biopilot::pilot::arms::{bdft_arms, ArmsConfig};
use biopilot::pilot::coupled::{build_reduced, BuildOptions, PilotOptions};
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
    /// Build the reduced full pilot (PT, 50 %, default subject, as `biopilot build`) with
    /// this trunk support instead of using the embedded default (which is `cockpit`)
    #[arg(long, value_enum, conflicts_with_all = ["pilot", "task"])]
    pub seat: Option<super::seat::SeatArg>,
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
    if let Some(seat) = a.seat {
        let opts = BuildOptions {
            pilot: PilotOptions {
                seat: seat.into(),
                ..PilotOptions::default()
            },
            ..BuildOptions::default()
        };
        let built = build_reduced(&opts, &ArmsConfig::shipped()?, &mut |_| {})
            .context("building the full pilot")?;
        return Ok((
            format!("{} (seat {})", built.file.name, opts.pilot.seat),
            built.file.model,
        ));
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
        return Ok(linspace(a, b, n));
    }
    if parts.len() != 1 {
        bail!("'{s}': expected START:STOP:N or a comma-separated list");
    }
    s.split(',').map(parse).collect()
}

/// n >= 2 points from a to b inclusive: a + i (b - a) / (n - 1), both endpoints exact (the
/// last one otherwise can round past STOP). (The `bounce --gearing 0:3:7` error
/// "gearing -5.6e-17" came from the root-locus continuation, fixed in `track_mode`.)
fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    let h = (b - a) / (n - 1) as f64;
    (0..n)
        .map(|i| match i {
            0 => a,
            _ if i == n - 1 => b,
            _ => a + i as f64 * h,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_is_exact_at_the_ends_and_never_below_start() {
        for (a, b, n) in [
            (0.0, 3.0, 7),
            (0.0, 1.0, 11),
            (0.1, 0.7, 13),
            (0.0, 3.0, 31),
        ] {
            let v = parse_gearings(&format!("{a}:{b}:{n}")).unwrap();
            assert_eq!(v.len(), n);
            assert_eq!((v[0], v[n - 1]), (a, b));
            let h = (b - a) / (n - 1) as f64;
            for (i, x) in v.iter().enumerate() {
                assert!(*x >= a && *x <= b, "{x} outside [{a}, {b}]");
                assert!((x - (a + i as f64 * h)).abs() <= 4.0 * f64::EPSILON * b);
            }
        }
        // The reported case: 0:3:7 is exactly 0, 0.5, ..., 3 (halves are representable).
        assert_eq!(
            parse_gearings("0:3:7").unwrap(),
            vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
        );
    }

    #[test]
    fn bad_ranges_are_errors() {
        for s in ["3:1:5", "0:1:1", "0:1:x", "-1:1:3", "0:nan:3", "1:2"] {
            assert!(parse_gearings(s).is_err(), "{s}");
        }
    }
}

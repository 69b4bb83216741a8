//! `biopilot sim`: the coupled nonlinear pilot-vehicle simulation (one process, 1 ms RK4,
//! deterministic), writing CSV time histories (long format: one block of rows per gearing).
use std::path::PathBuf;

use anyhow::Result;
use biopilot::closed_loop::{self, LoopSettings, Scenario, TrimmedVehicle};
use biopilot::model_file::write_atomic;
use biopilot::plot::panels_plot;
use biopilot::vehicle::Params;
use clap::Args;
use serde_json::json;

use super::output::print_json;
use super::pilot_select::{parse_gearings, pilot_model, PilotArgs};

#[derive(Args, Debug)]
pub struct SimArgs {
    /// bounce (collective pulse) or roll-doublet (lateral cyclic doublet, paper Figure 8)
    #[arg(long)]
    pub scenario: String,
    #[command(flatten)]
    pub pilot: PilotArgs,
    /// Gearing of every pilot axis relative to nominal; several (comma-separated, or
    /// START:STOP:N) run one simulation each; 0 = inceptor motion not fed back (baseline)
    #[arg(long, default_value = "1")]
    pub gearing: String,
    /// Hold the collective gearing at this value in every run (e.g. 0: the collective
    /// motion not fed back while the cyclic gearing varies)
    #[arg(long)]
    pub collective_gearing: Option<f64>,
    /// Simulated time, s
    #[arg(long, default_value_t = 5.0)]
    pub duration: f64,
    /// Step, s (1 ms: the vehicle model's design step)
    #[arg(long, default_value_t = 1e-3)]
    pub dt: f64,
    /// Record every N-th step in the CSV
    #[arg(long, default_value_t = 1)]
    pub every: usize,
    /// CSV file (default: stdout unless --json)
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Figure (.svg/.png): seat accelerations, attitude, inceptor rotations against time
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Print a JSON summary instead of the CSV on stdout
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &SimArgs) -> Result<()> {
    let sc: Scenario = a.scenario.parse()?;
    let gs = parse_gearings(&a.gearing)?;
    let (pname, pilot) = pilot_model(&a.pilot)?;
    let tv = TrimmedVehicle::new(Params::default(), 0.0)?;
    let mut runs = Vec::with_capacity(gs.len());
    if let Some(c) = a.collective_gearing {
        anyhow::ensure!(
            c.is_finite() && c >= 0.0,
            "--collective-gearing {c}: must be finite and >= 0"
        );
    }
    for &g in &gs {
        let mut gearing = [g; 4];
        if let Some(c) = a.collective_gearing {
            gearing[0] = c;
        }
        let st = LoopSettings {
            dt: a.dt,
            gearing,
            ..Default::default()
        };
        runs.push(closed_loop::run(&tv, &pilot, st, &sc, a.duration, a.every)?);
    }
    let csv = closed_loop::to_csv(&runs);
    match &a.output {
        Some(p) => {
            write_atomic(p, csv.as_bytes())?;
            eprintln!("wrote {}", p.display());
        }
        None if !a.json => print!("{csv}"),
        None => {}
    }
    if let Some(p) = &a.plot {
        plot(p, &sc, &pname, &runs)?;
        eprintln!("wrote {}", p.display());
    }
    if a.json {
        let summary: Vec<_> = runs
            .iter()
            .map(|r| {
                let max = |f: &dyn Fn(&closed_loop::Sample) -> f64| {
                    r.samples.iter().map(|s| f(s).abs()).fold(0.0, f64::max)
                };
                json!({
                    "gearing": r.settings.gearing, "samples": r.samples.len(),
                    "stopped": r.stopped,
                    "max_abs_accel_z": max(&|s| s.y[2]), "max_abs_accel_y": max(&|s| s.y[1]),
                    "max_abs_roll_rad": max(&|s| s.roll), "max_abs_rate_x": max(&|s| s.y[6]),
                    "max_abs_theta_collective": max(&|s| s.theta[0]),
                    "max_abs_theta_cyclic_lateral": max(&|s| s.theta[2]),
                    "saturated": r.samples.iter().any(|s| s.saturated),
                })
            })
            .collect();
        return print_json(&json!({"scenario": sc.name(), "pilot": pname, "runs": summary}));
    }
    Ok(())
}

fn plot(
    p: &std::path::Path,
    sc: &Scenario,
    pname: &str,
    runs: &[closed_loop::TimeHistory],
) -> Result<()> {
    let n = runs.iter().map(|r| r.samples.len()).min().unwrap_or(0);
    anyhow::ensure!(n >= 2, "too few samples to plot");
    let t: Vec<f64> = runs[0].samples[..n].iter().map(|s| s.t).collect();
    let labels: Vec<String> = runs
        .iter()
        .map(|r| {
            let g = r.gearing_label();
            if g == 0.0 {
                "baseline (not fed back)".to_string()
            } else {
                format!("G = {g}")
            }
        })
        .collect();
    let col = |f: &dyn Fn(&closed_loop::Sample) -> f64| -> Vec<Vec<f64>> {
        runs.iter()
            .map(|r| r.samples[..n].iter().map(f).collect())
            .collect()
    };
    let panels: Vec<(String, Vec<Vec<f64>>)> = match sc {
        Scenario::RollDoublet { .. } => vec![
            ("Roll rate p [deg/s]".into(), col(&|s| s.y[6].to_degrees())),
            ("Roll angle [deg]".into(), col(&|s| s.roll.to_degrees())),
            (
                "Lateral cyclic, pilot [deg]".into(),
                col(&|s| s.theta[2].to_degrees()),
            ),
            ("Seat lateral accel [m/s^2]".into(), col(&|s| s.y[1])),
        ],
        Scenario::Bounce { .. } => vec![
            ("Seat vertical accel [m/s^2]".into(), col(&|s| s.y[2])),
            (
                "Collective, pilot [deg]".into(),
                col(&|s| s.theta[0].to_degrees()),
            ),
            ("Coning [deg]".into(), col(&|s| s.coning.to_degrees())),
        ],
    };
    panels_plot(
        p,
        &format!("{} ({pname})", sc.name()),
        "Time [s]",
        &t,
        &labels,
        &panels,
    )
}

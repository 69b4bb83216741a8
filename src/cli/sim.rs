//! `biopilot sim`: the coupled nonlinear pilot-vehicle simulation (one process, 1 ms RK4,
//! deterministic), writing CSV time histories (long format: one block of rows per gearing).
use std::path::PathBuf;

use anyhow::Result;
use biopilot::closed_loop::{self, GearingRamp, Hold, LoopSettings, Scenario, TrimmedVehicle};
use biopilot::model_file::write_atomic;
use biopilot::plot::panels_plot;
use biopilot::vehicle::excitation::{Excitation, Kind};
use biopilot::vehicle::gearing_ramp::AXES;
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
    /// Replace the scenario's forced input by a `puma_node` excitation:
    /// TYPE:CHANNEL:AMPLITUDE:START_S:DURATION_S[:FREQ_HZ[:FREQ_END_HZ]] (the
    /// `excitation.*` parameters; TYPE step|doublet|sine|sweep)
    #[arg(long, value_name = "SPEC")]
    pub excitation: Option<String>,
    /// Ramp the gearing linearly: RATE[:START_S[:MAX]] (1/s from START_S, default 0, capped
    /// at MAX, default 10), on the axes of --gearing-ramp-axis (`puma_node`'s gearing_ramp.*)
    #[arg(long, value_name = "RATE[:START[:MAX]]")]
    pub gearing_ramp: Option<String>,
    /// Axis (or comma-separated axes) the ramp applies to
    #[arg(long, default_value = "collective")]
    pub gearing_ramp_axis: String,
    /// Low-bandwidth attitude and vertical-speed hold (a voluntary pilot keeping the hover;
    /// `vehicle::hold`, `puma_node` hold.*)
    #[arg(long)]
    pub hold: bool,
    /// Hold gains PITCH,ROLL,VZ (rad/rad, rad/rad, rad per m/s); default the ASSUMED ones
    #[arg(long, value_name = "PITCH,ROLL,VZ")]
    pub hold_gains: Option<String>,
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
    /// Also record the run as MCAP (rosbag2 layout, as `pilot_node -p record:=`):
    /// /cockpit/accel, /pilot/inceptors, /vehicle/gearing and /vehicle/gearing_axes, stamped
    /// with simulation time (one gearing only)
    #[arg(long, value_name = "FILE.mcap")]
    pub mcap: Option<PathBuf>,
}

/// Parses --excitation (see [`SimArgs::excitation`]); the excitation's own checks apply.
pub fn parse_excitation(spec: &str) -> Result<Excitation> {
    let f: Vec<&str> = spec.split(':').collect();
    anyhow::ensure!(
        (5..=7).contains(&f.len()),
        "--excitation {spec}: expected TYPE:CHANNEL:AMPLITUDE:START_S:DURATION_S[:FREQ_HZ[:FREQ_END_HZ]]"
    );
    let kind = Kind::parse(f[0]).ok_or_else(|| {
        anyhow::anyhow!(
            "--excitation type '{}': expected none, step, doublet, sine or sweep",
            f[0]
        )
    })?;
    let axis = AXES.iter().position(|a| *a == f[1]).ok_or_else(|| {
        anyhow::anyhow!(
            "--excitation channel '{}': expected one of {}",
            f[1],
            AXES.join(", ")
        )
    })?;
    let num = |i: usize, what: &str| -> Result<f64> {
        f[i].parse::<f64>()
            .map_err(|_| anyhow::anyhow!("--excitation {what} '{}' is not a number", f[i]))
    };
    let d = Excitation::default();
    let e = Excitation {
        kind,
        axis,
        amplitude: num(2, "amplitude")?,
        start_s: num(3, "start_s")?,
        duration_s: num(4, "duration_s")?,
        frequency_hz: if f.len() > 5 {
            num(5, "frequency_hz")?
        } else {
            d.frequency_hz
        },
        frequency_end_hz: if f.len() > 6 {
            num(6, "frequency_end_hz")?
        } else {
            d.frequency_end_hz
        },
    };
    e.validate()
        .map_err(|r| anyhow::anyhow!("--excitation: {r}"))?;
    anyhow::ensure!(
        e.amplitude.abs() <= 0.35,
        "--excitation amplitude {}: at most 0.35 rad",
        e.amplitude
    );
    Ok(e)
}

/// Parses --gearing-ramp RATE[:START[:MAX]] on `axes` (comma-separated names).
pub fn parse_ramp(spec: &str, axes: &str) -> Result<GearingRamp> {
    let f: Vec<&str> = spec.split(':').collect();
    anyhow::ensure!(
        (1..=3).contains(&f.len()),
        "--gearing-ramp {spec}: expected RATE[:START_S[:MAX]]"
    );
    let num = |i: usize| -> Result<f64> {
        f[i].parse::<f64>()
            .map_err(|_| anyhow::anyhow!("--gearing-ramp: '{}' is not a number", f[i]))
    };
    let mut r = GearingRamp::default();
    let rate = num(0)?;
    if f.len() > 1 {
        r.start_s = num(1)?;
    }
    if f.len() > 2 {
        r.max = num(2)?;
    }
    for name in axes.split(',') {
        let k = AXES.iter().position(|a| *a == name.trim()).ok_or_else(|| {
            anyhow::anyhow!(
                "--gearing-ramp-axis '{name}': expected one of {}",
                AXES.join(", ")
            )
        })?;
        r.rate[k] = rate;
    }
    Ok(r)
}

pub fn run(a: &SimArgs) -> Result<()> {
    let mut sc: Scenario = a.scenario.parse()?;
    if let Some(e) = &a.excitation {
        sc = Scenario::Excitation(parse_excitation(e)?);
    }
    let mut hold = Hold {
        enable: a.hold,
        ..Hold::default()
    };
    if let Some(g) = &a.hold_gains {
        let v: Vec<f64> = g
            .split(',')
            .map(|t| t.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| anyhow::anyhow!("--hold-gains {g}: expected PITCH,ROLL,VZ numbers"))?;
        anyhow::ensure!(v.len() == 3, "--hold-gains {g}: expected 3 numbers");
        (hold.pitch_gain, hold.roll_gain, hold.vz_gain) = (v[0], v[1], v[2]);
    }
    let ramp = match &a.gearing_ramp {
        Some(r) => parse_ramp(r, &a.gearing_ramp_axis)?,
        None => GearingRamp::default(),
    };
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
            ramp,
            hold,
            ..Default::default()
        };
        runs.push(closed_loop::run(&tv, &pilot, st, &sc, a.duration, a.every)?);
    }
    if let Some(p) = &a.mcap {
        anyhow::ensure!(
            runs.len() == 1,
            "--mcap records one run; give one --gearing (got {})",
            runs.len()
        );
        let n = super::sim_mcap::write(p, &runs[0], &pname, a.every)?;
        eprintln!("wrote {} ({n} messages)", p.display());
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
                    "final_gearing": r.samples.last().map(|s| s.gearing),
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
    let lateral = match sc {
        Scenario::Bounce { .. } => false,
        Scenario::RollDoublet { .. } => true,
        Scenario::Excitation(e) => e.axis != 0,
    };
    let panels: Vec<(String, Vec<Vec<f64>>)> = match lateral {
        true => vec![
            ("Roll rate p [deg/s]".into(), col(&|s| s.y[6].to_degrees())),
            ("Roll angle [deg]".into(), col(&|s| s.roll.to_degrees())),
            (
                "Lateral cyclic, pilot [deg]".into(),
                col(&|s| s.theta[2].to_degrees()),
            ),
            ("Seat lateral accel [m/s^2]".into(), col(&|s| s.y[1])),
        ],
        false => vec![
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

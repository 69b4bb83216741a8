//! `biopilot puma simulate`: `puma_node`'s real-time core run offline with
//! the node's own parameters (`-p name:=value`, `--params-file`), in lockstep
//! semantics: row 0 is the initial trim state (the node's lockstep kick), row
//! k + 1 the state after the k-th inceptor sample. The DDS integration test
//! compares the node against this, sample for sample.
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use biopilot::puma_node::app::core_config;
use biopilot::puma_node::params::{validate, SPECS};
use biopilot::ros::params::merge_specs;
use biopilot::ros::ros_args::parse_value;
use biopilot::vehicle::core::{InceptorSample, VehicleCore};
use clap::Args;

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// Vehicle steps (one per inceptor sample)
    #[arg(long)]
    pub steps: usize,
    /// puma_node parameter, NAME:=VALUE (repeatable), e.g. -p excitation.type:=step; mode defaults to lockstep (step = dt)
    #[arg(short = 'p', long = "param", value_name = "NAME:=VALUE")]
    pub params: Vec<String>,
    /// ROS 2 parameter file with a /**/puma (or /puma) section
    #[arg(long)]
    pub params_file: Option<PathBuf>,
    /// CSV of inceptor samples, one row per step: collective,cyclic_longitudinal,cyclic_lateral (rad); default zeros
    #[arg(long)]
    pub inputs: Option<PathBuf>,
}

fn read_inputs(path: &PathBuf, steps: usize) -> Result<Vec<[f64; 3]>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with(|c: char| c.is_alphabetic())
        {
            continue;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|f| f.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("{} line {}: not numbers", path.display(), i + 1))?;
        if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
            bail!(
                "{} line {}: expected 3 finite values (collective,cyclic_longitudinal,cyclic_lateral)",
                path.display(),
                i + 1
            );
        }
        rows.push([v[0], v[1], v[2]]);
    }
    if rows.len() < steps {
        bail!("{}: {} rows for {steps} steps", path.display(), rows.len());
    }
    Ok(rows)
}

pub fn run(a: &SimulateArgs) -> Result<()> {
    // Lockstep semantics, so `dt` is the step (a later -p mode:=wall makes it 1/step_hz).
    let mut overrides = vec![(
        "mode".to_string(),
        ros2_client::ParameterValue::String("lockstep".into()),
    )];
    for kv in &a.params {
        let (k, v) = kv
            .split_once(":=")
            .with_context(|| format!("-p expects NAME:=VALUE, got \"{kv}\""))?;
        overrides.push((k.to_string(), parse_value(v, k)?));
    }
    let files = match &a.params_file {
        Some(f) => vec![biopilot::ros::params_yaml::load(f, "/puma").map_err(anyhow::Error::msg)?],
        None => vec![],
    };
    let values = merge_specs(SPECS, &files, &overrides)?;
    let p = validate(&values)?;
    let inputs = match &a.inputs {
        Some(f) => read_inputs(f, a.steps)?,
        None => vec![[0.0; 3]; a.steps],
    };
    let mut core = VehicleCore::new(core_config(&p))
        .and_then(|c| c.with_gearing_ramp(p.gearing_ramp))
        .and_then(|c| c.with_hold(p.hold))
        .map_err(anyhow::Error::msg)?;
    let mut out = String::new();
    out.push_str("step,t,accel_x,accel_y,accel_z,ang_accel_x,ang_accel_y,ang_accel_z\n");
    let mut row = |k: u64, t: f64, y: [f64; 6]| {
        // `{:?}` prints the shortest string that parses back to the same f64.
        out.push_str(&format!(
            "{k},{t:?},{:?},{:?},{:?},{:?},{:?},{:?}\n",
            y[0], y[1], y[2], y[3], y[4], y[5]
        ));
    };
    row(0, 0.0, core.output());
    for (k, u) in inputs.iter().take(a.steps).enumerate() {
        let s = InceptorSample {
            stamp_ns: k as i64 + 1,
            values: *u,
            received_mono_ns: 0,
        };
        if core.accept(&s).is_err() {
            bail!(
                "inceptor sample {k} rejected (|value| > max_input {})",
                p.max_input
            );
        }
        match core.step(false) {
            Some(r) => row(core.steps(), r.t, r.accel),
            None => bail!("vehicle stopped after {k} steps: {:?}", core.health()),
        }
    }
    print!("{out}");
    Ok(())
}

//! `biopilot puma trim|linearize|simulate`: the SA330 Puma vehicle model (docs/puma.md).
use std::path::PathBuf;

use anyhow::{Context, Result};
use biopilot::vehicle::{self, LinearizeOptions, Params};
use clap::{Args, Subcommand, ValueEnum};
use serde_json::json;

use super::output::{num, print_json};
use super::JsonFlag;

#[derive(Subcommand, Debug)]
pub enum PumaCommand {
    /// Newton trim in hover or straight level flight
    Trim(TrimArgs),
    /// Linearize about trim and save a biopilot-lti/1 model
    Linearize(LinearizeArgs),
    /// Run puma_node's core offline (lockstep semantics): seat accelerations per step
    Simulate(super::puma_simulate::SimulateArgs),
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnOff {
    On,
    Off,
}

#[derive(Args, Debug, Clone)]
pub struct VehicleArgs {
    /// Airspeed, kt (0 = hover; up to 160)
    #[arg(long, default_value_t = 0.0)]
    pub speed: f64,
    /// Rate-feedback SCAS
    #[arg(long, value_enum, default_value_t = OnOff::On)]
    pub scas: OnOff,
    /// Gearing ratio G per axis: collective,cyclic_longitudinal,cyclic_lateral,pedals
    #[arg(long, value_delimiter = ',', default_values_t = [1.0, 1.0, 1.0, 1.0])]
    pub gearing: Vec<f64>,
    /// Sensitivity study: multiply the aircraft's yaw inertia Izz (H1: 25889 kg m^2) by K.
    /// A large K removes the collective lag -> airframe yaw -> seat sway path (docs/puma.md)
    #[arg(long, default_value_t = 1.0, value_name = "K")]
    pub izz_scale: f64,
}

#[derive(Args, Debug)]
pub struct TrimArgs {
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    #[command(flatten)]
    pub json: JsonFlag,
}

#[derive(Args, Debug)]
pub struct LinearizeArgs {
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    /// Output model file
    #[arg(short, long)]
    pub output: PathBuf,
    /// Reference azimuths averaged over one revolution
    #[arg(long, default_value_t = 16)]
    pub azimuth_samples: usize,
}

fn params(v: &VehicleArgs) -> Result<Params> {
    let mut p = Params::default();
    p.scas.enabled = v.scas == OnOff::On;
    anyhow::ensure!(v.gearing.len() == 4, "--gearing needs 4 values");
    p.gearing = [v.gearing[0], v.gearing[1], v.gearing[2], v.gearing[3]];
    anyhow::ensure!(
        v.izz_scale.is_finite() && v.izz_scale > 0.0,
        "--izz-scale must be a positive number, got {}",
        v.izz_scale
    );
    p.airframe.izz *= v.izz_scale;
    p.validate()?;
    Ok(p)
}

pub fn run(cmd: &PumaCommand) -> Result<()> {
    match cmd {
        PumaCommand::Trim(a) => trim(a),
        PumaCommand::Linearize(a) => linearize(a),
        PumaCommand::Simulate(a) => super::puma_simulate::run(a),
    }
}

fn trim(a: &TrimArgs) -> Result<()> {
    let p = params(&a.vehicle)?;
    let t = vehicle::trim(a.vehicle.speed, &p)?;
    if a.json.json {
        return print_json(&serde_json::to_value(&t)?);
    }
    let deg = |x: f64| num(x.to_degrees());
    println!(
        "SA330 Puma trim at {} kt (mu = {})",
        num(t.speed_kt),
        num(t.advance_ratio)
    );
    println!(
        "collective theta_0 {} deg (hub centre), theta_1s {} deg, theta_1c {} deg, tail {} deg",
        deg(t.controls.theta_0),
        deg(t.controls.theta_1s),
        deg(t.controls.theta_1c),
        deg(t.controls.theta_tail)
    );
    println!(
        "attitude   phi {} deg, theta {} deg",
        deg(t.attitude.phi),
        deg(t.attitude.theta)
    );
    println!(
        "rotor      thrust {} N (weight {} N), C_T {}, power {} kW, tail thrust {} N",
        num(t.thrust_n),
        num(t.weight_n),
        num(t.ct),
        num(t.main_rotor_power_kw),
        num(t.tail_thrust_n)
    );
    println!(
        "inflow     lambda_0 {} (momentum theory {}), lambda_s {}, lambda_c {}",
        num(t.inflow.lambda_0),
        num(t.inflow.momentum_theory_lambda_0),
        num(t.inflow.lambda_s),
        num(t.inflow.lambda_c)
    );
    println!(
        "flapping   beta_0 {} deg, beta_1c {} deg, beta_1s {} deg; mean lag {} deg",
        deg(t.flapping.beta_0),
        deg(t.flapping.beta_1c),
        deg(t.flapping.beta_1s),
        deg(t.flapping.zeta_0)
    );
    println!(
        "residual   {} (m/s^2 norm) after {} Newton iterations",
        num(t.residual_norm),
        t.iterations
    );
    Ok(())
}

fn linearize(a: &LinearizeArgs) -> Result<()> {
    let p = params(&a.vehicle)?;
    let t = vehicle::trim(a.vehicle.speed, &p)?;
    let opt = LinearizeOptions {
        azimuth_samples: a.azimuth_samples,
        ..Default::default()
    };
    let f = vehicle::model_file(&t, &p, &opt)?;
    f.save(&a.output)
        .with_context(|| format!("writing {}", a.output.display()))?;
    let n = f.model.n_states();
    print_json(
        &json!({"file": a.output.display().to_string(), "n_states": n, "speed_kt": t.speed_kt}),
    )
}

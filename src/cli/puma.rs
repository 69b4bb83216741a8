//! `biopilot puma trim|linearize|simulate`: the SA330 Puma vehicle model (docs/puma.md).
use std::path::PathBuf;

use anyhow::{Context, Result};
use biopilot::vehicle::{self, LinearizeOptions, Params};
use clap::{Args, Subcommand, ValueEnum};
use serde_json::json;

use super::output::JsonFlag;
use super::output::{num, print_json};

#[derive(Subcommand, Debug)]
pub enum PumaCommand {
    /// Newton trim in hover or straight level flight
    Trim(TrimArgs),
    /// Linearize about trim and save a biopilot-lti/1 model
    Linearize(LinearizeArgs),
    /// Run puma_node's core offline (lockstep semantics): seat accelerations per step
    Simulate(super::puma_simulate::SimulateArgs),
    /// Quasi-static stability and control derivatives and the rigid-body modes
    /// (fast states residualized; definitions in docs/puma.md)
    Derivatives(DerivativesArgs),
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rotation {
    /// Clockwise seen from above (the SA330)
    Cw,
    /// Anticlockwise seen from above (Padfield's convention; the mirror image)
    Ccw,
}

#[derive(Args, Debug)]
pub struct DerivativesArgs {
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    /// Reference azimuths averaged over one revolution in the linearization
    #[arg(long, default_value_t = 8)]
    pub azimuth_samples: usize,
    #[command(flatten)]
    pub json: JsonFlag,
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
    /// Sense of rotation of the main rotor seen from above (the model mirrors itself)
    #[arg(long, value_enum, default_value_t = Rotation::Cw)]
    pub rotation: Rotation,
    /// Hold the rotor speed constant (no drive-train or engine dynamics: the model
    /// before issue 14, for comparison)
    #[arg(long)]
    pub constant_rotor_speed: bool,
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
    if v.rotation == Rotation::Ccw {
        p = p.mirrored();
    }
    p.drive.enabled = !v.constant_rotor_speed;
    p.validate()?;
    Ok(p)
}

pub fn run(cmd: &PumaCommand) -> Result<()> {
    match cmd {
        PumaCommand::Trim(a) => trim(a),
        PumaCommand::Linearize(a) => linearize(a),
        PumaCommand::Simulate(a) => super::puma_simulate::run(a),
        PumaCommand::Derivatives(a) => derivatives(a),
    }
}

fn derivatives(a: &DerivativesArgs) -> Result<()> {
    let p = params(&a.vehicle)?;
    let t = vehicle::trim(a.vehicle.speed, &p)?;
    let opt = LinearizeOptions {
        azimuth_samples: a.azimuth_samples,
        ..Default::default()
    };
    let d = vehicle::derivatives(&t, &p, &opt)?;
    if a.json.json {
        return print_json(&serde_json::to_value(&d)?);
    }
    println!(
        "SA330 Puma quasi-static derivatives at {} kt, SCAS {} (body FRD axes, SI, rad)",
        num(d.speed_kt),
        if d.scas { "on" } else { "off" }
    );
    println!("method: {}", d.method);
    println!("definitions: {}", d.inertia_note);
    let rows = ["X", "Y", "Z", "L", "M", "N"];
    let mut head = String::from("      ");
    for s in d.states.iter().chain(d.controls.iter()) {
        head += &format!("{s:>11}");
    }
    println!("{head}");
    for (i, r) in rows.iter().enumerate() {
        let mut line = format!("{r:<6}");
        for v in d.textbook_a[i].iter().chain(d.textbook_b[i].iter()) {
            line += &format!("{:>11.4e}", v);
        }
        println!("{line}");
    }
    let j = |m: &[[f64; 3]; 3]| {
        format!(
            "Ixx {:.0}, Iyy {:.0}, Izz {:.0}, Ixz {:.0}",
            m[0][0], m[1][1], m[2][2], -m[0][2]
        )
    };
    println!("inertia the model accelerates  {}", j(&d.model_inertia));
    println!("aircraft (H1, divides L M N)    {}", j(&d.aircraft_inertia));
    println!(
        "airframe's own (explicit blades) {}",
        j(&d.airframe_own_inertia)
    );
    println!(
        "steady rates: roll {:.4} rad/s per rad theta_1c, pitch {:.4} per rad theta_1s, yaw {:.4} per rad theta_0T",
        d.steady_roll_rate_per_lateral_cyclic,
        d.steady_pitch_rate_per_longitudinal_cyclic,
        d.steady_yaw_rate_per_tail_pitch
    );
    println!("rigid-body modes (residualized model):");
    for m in &d.modes {
        println!(
            "  {:<46} {:>9.4} {:+9.4}i 1/s  {:>7.4} Hz  damping {:>7.3}  ({}, {})",
            m.name, m.re, m.im, m.freq_hz, m.damping, m.dominant[0], m.dominant[1]
        );
    }
    Ok(())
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
    let d = &t.drive;
    println!(
        "drive      rotor speed {} rad/s ({} rpm){}, engine torque {} N m ({} % of max), engine power {} kW",
        num(d.rotor_speed),
        num(d.rotor_rpm),
        if d.rotor_speed_free { "" } else { " held" },
        num(d.engine_torque_nm),
        num(100.0 * d.engine_torque_fraction),
        num(d.engine_power_kw)
    );
    println!(
        "           main rotor {} N m / {} kW, tail rotor {} N m / {} kW at {} rad/s; governor speed select {} rad/s (droop gain {} N m s/rad)",
        num(d.main_rotor_torque_nm),
        num(d.main_rotor_power_kw),
        num(d.tail_rotor_torque_nm),
        num(d.tail_rotor_power_kw),
        num(d.tail_rotor_speed),
        num(d.governor_speed_select),
        num(d.droop_gain)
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

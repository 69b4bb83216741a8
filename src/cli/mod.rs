//! The `biopilot` command line: argument definitions and dispatch.
//! One file per command; each prints human-readable text, or JSON with `--json`.
use clap::{Parser, Subcommand, ValueEnum};

mod arm;
mod bdft;
mod bdft_full;
mod bounce;
mod build;
mod discretize;
pub mod freq_spec;
mod frf;
mod margin;
mod margin_population;
mod model_info;
mod output;
mod pilot_select;
mod puma;
mod puma_simulate;
mod reduce;
mod replay;
mod seat;
mod sim;
mod sim_mcap;
mod subject;
mod sweep;
mod torso;

#[derive(Parser, Debug)]
#[command(
    name = "biopilot",
    version,
    about = "Biodynamic pilot models for rotorcraft-pilot coupling studies",
    long_about = "biopilot builds, analyses and exports linear pilot models (biodynamic \
feedthrough from cockpit acceleration to inceptor deflection) in the biopilot-lti/1 \
JSON format that the real-time ROS 2 node `pilot_node` runs.\n\n\
Units are SI throughout: frequencies in Hz, angles in rad (phase in degrees), \
time in s. Every command that a script would read accepts --json."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Inspect biopilot-lti/1 model files
    #[command(subcommand)]
    Model(ModelCommand),
    /// Frequency response of a model (magnitude and phase per input/output pair)
    Frf(frf::FrfArgs),
    /// Discretize a continuous model (zero-order hold or Tustin)
    Discretize(discretize::DiscretizeArgs),
    /// Reduce a model by balanced or modal truncation
    Reduce(reduce::ReduceArgs),
    /// The lumped-parameter torso: modes, transmissibility, calibration
    #[command(subcommand)]
    Torso(torso::TorsoCommand),
    /// Biodynamic feedthrough of the musculoskeletal pilot model
    Bdft(bdft::BdftArgs),
    /// Reduced-order full pilot model (what pilot_node runs) as a biopilot-lti/1 file
    Build(build::BuildArgs),
    /// Reduced full-pilot builds over a grid or a sampled population, in parallel
    Sweep(sweep::SweepArgs),
    /// Upper-limb model: static optimization results
    #[command(subcommand)]
    Arm(arm::ArmCommand),
    /// SA330 Puma vehicle model: trim and linearization
    #[command(subcommand)]
    Puma(puma::PumaCommand),
    /// Coupled pilot-vehicle simulation (nonlinear Puma, 1 ms), CSV time histories
    Sim(sim::SimArgs),
    /// Collective bounce: critical gearing, root locus, time confirmation
    Bounce(bounce::BounceArgs),
    /// PAO verdict and margins of the pilot-vehicle loop (every crossing 0 Hz..Nyquist, per axis, cyclic pair, all axes; --sample: over a population)
    Margin(margin::MarginArgs),
    /// Publish a recorded /cockpit/accel stream (MCAP) into a lockstep pilot_node and
    /// compare its answers with the recorded ones, bit for bit
    Replay(replay::ReplayArgs),
}

#[derive(Subcommand, Debug)]
pub enum ModelCommand {
    /// Dimensions, ports, poles (Hz, damping), stability and DC gain
    Info(model_info::ModelInfoArgs),
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    Text,
    Json,
    Csv,
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Model(ModelCommand::Info(args)) => model_info::run(&args),
        Command::Frf(args) => frf::run(&args),
        Command::Discretize(args) => discretize::run(&args),
        Command::Reduce(args) => reduce::run(&args),
        Command::Torso(cmd) => torso::run(&cmd),
        // The full pilot's BDFT is its own command file; both take the same arguments.
        Command::Bdft(args) if args.config == bdft::BdftConfig::Full => bdft_full::run(&args),
        Command::Bdft(args) => bdft::run(&args),
        Command::Build(args) => build::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Arm(cmd) => arm::run(&cmd),
        Command::Puma(cmd) => puma::run(&cmd),
        Command::Sim(args) => sim::run(&args),
        Command::Bounce(args) => bounce::run(&args),
        // Over a sampled population (`--sample`): its own command file, same arguments.
        Command::Margin(args) if args.sample.is_some() => margin_population::run(&args),
        Command::Margin(args) => margin::run(&args),
        Command::Replay(args) => replay::run(&args),
    }
}

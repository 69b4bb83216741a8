//! `biopilot torso modes|frf|calibrate`: the lumped-parameter torso (paper sec. 2.1).
use std::path::PathBuf;

use anyhow::Result;
use biopilot::pilot::torso::{self, ArmMasses, CalibrationSettings, Variant};
use biopilot::plot::{bode_plot, BodeCurve};
use clap::{Args, Subcommand, ValueEnum};
use serde_json::json;

use super::freq_spec::parse_freq_spec;
use super::output::{num, print_json};
use super::seat::SeatArg;

#[derive(Subcommand, Debug)]
pub enum TorsoCommand {
    /// Natural frequencies, planes and effective masses of the calibrated model
    Modes(ModesArgs),
    /// Seat-to-head transmissibility and apparent mass of the seated torso
    Frf(TorsoFrfArgs),
    /// Re-run the stiffness calibration against the paper's Tables 1-2 (takes minutes)
    Calibrate(CalibrateArgs),
    /// Re-run the postural (upright trunk) stiffness calibration against the measured
    /// sagittal modes (Kitazaki & Griffin's experiment column; about a second)
    Postural(PosturalArgs),
}

#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum VariantArg {
    /// Full 3D model (Table 2)
    #[value(name = "3d")]
    ThreeD,
    /// Sagittal-plane variant (Table 1)
    Sagittal,
    /// Coronal DOFs only
    Coronal,
}

impl From<VariantArg> for Variant {
    fn from(v: VariantArg) -> Self {
        match v {
            VariantArg::ThreeD => Variant::ThreeD,
            VariantArg::Sagittal => Variant::Sagittal,
            VariantArg::Coronal => Variant::Coronal,
        }
    }
}

#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum ArmsArg {
    /// Arm masses lumped into the upper thorax (as in the paper's Tables 1-2)
    Included,
    /// Arm masses removed (for coupling with the arm models)
    Removed,
}

impl From<ArmsArg> for ArmMasses {
    fn from(a: ArmsArg) -> Self {
        match a {
            ArmsArg::Included => ArmMasses::Included,
            ArmsArg::Removed => ArmMasses::Removed,
        }
    }
}

#[derive(Args, Debug)]
pub struct ModesArgs {
    #[arg(long, value_enum, default_value = "3d")]
    pub variant: VariantArg,
    /// Shorthand for --variant sagittal (the paper's Table 1 model)
    #[arg(long, conflicts_with = "variant")]
    pub sagittal: bool,
    #[arg(long, value_enum, default_value = "included")]
    pub arms: ArmsArg,
    /// Trunk support: none (default here: the paper's passive torso, Tables 1-2), upright
    /// (postural stiffness, the measured condition) or cockpit (upright + backrest and
    /// harness, the pilot's default); with a support the sagittal variant uses the 3D set
    #[arg(long, value_enum, default_value = "none")]
    pub seat: SeatArg,
    /// Number of modes to list
    #[arg(short = 'n', long, default_value_t = 10)]
    pub count: usize,
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct TorsoFrfArgs {
    /// Frequencies in Hz: START:STOP:N (see --log) or a comma-separated list
    #[arg(long, default_value = "0.5:20:200")]
    pub freqs: String,
    #[arg(long)]
    pub log: bool,
    #[arg(long, value_enum, default_value = "3d")]
    pub variant: VariantArg,
    #[arg(long, value_enum, default_value = "included")]
    pub arms: ArmsArg,
    /// Trunk support: none (default here, the paper's passive torso), upright or cockpit
    #[arg(long, value_enum, default_value = "none")]
    pub seat: SeatArg,
    /// Responses to report (repeatable): transmissibility_z, transmissibility_x,
    /// apparent_mass_z, apparent_mass_x, or any `<row>_accel/<input>`
    #[arg(long = "output", visible_alias = "response")]
    pub responses: Vec<String>,
    #[arg(long)]
    pub json: bool,
    /// Also write a Bode plot (.svg or .png)
    #[arg(long, value_name = "OUT")]
    pub plot: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct PosturalArgs {
    /// Where to write the result (the committed default is data/torso/postural.json)
    #[arg(
        short = 'o',
        long = "output",
        default_value = "data/torso/postural.json"
    )]
    pub out: PathBuf,
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// Where to write the result (the committed default is data/torso/calibration.json)
    #[arg(
        short = 'o',
        long = "output",
        default_value = "data/torso/calibration.json"
    )]
    pub out: PathBuf,
    /// Nelder–Mead evaluations per start
    #[arg(long)]
    pub max_evaluations: Option<usize>,
    #[arg(long)]
    pub json: bool,
}

pub fn run(cmd: &TorsoCommand) -> Result<()> {
    match cmd {
        TorsoCommand::Modes(a) => modes(a),
        TorsoCommand::Frf(a) => frf(a),
        TorsoCommand::Calibrate(a) => calibrate(a),
        TorsoCommand::Postural(a) => postural(a),
    }
}

fn modes(args: &ModesArgs) -> Result<()> {
    if args.count == 0 {
        anyhow::bail!("-n/--count must be at least 1");
    }
    let variant = if args.sagittal {
        Variant::Sagittal
    } else {
        args.variant.into()
    };
    let report = torso::modes_on(variant, args.arms.into(), args.seat.into(), args.count)?;
    if args.json {
        return print_json(&serde_json::to_value(&report)?);
    }
    println!(
        "torso {:?}, arms {:?}, seat {}: total mass {} kg, modal damping ζ = {} ({})",
        report.variant,
        report.arms,
        report.seat,
        num(report.total_mass_kg),
        num(report.damping_ratio),
        report.parameters
    );
    println!(
        "{:>4} {:>10} {:>9} {:>10} {:>10} {:>10}",
        "mode", "f [Hz]", "plane", "m_eff,x", "m_eff,y", "m_eff,z"
    );
    for m in &report.modes {
        println!(
            "{:>4} {:>10.3} {:>9} {:>10.2} {:>10.2} {:>10.2}",
            m.index,
            m.frequency_hz,
            format!("{:?}", m.plane).to_lowercase(),
            m.effective_mass_kg.x,
            m.effective_mass_kg.y,
            m.effective_mass_kg.z
        );
    }
    Ok(())
}

fn frf(args: &TorsoFrfArgs) -> Result<()> {
    let freqs = parse_freq_spec(&args.freqs, args.log)?;
    let all = torso::frf_on(
        args.variant.into(),
        args.arms.into(),
        args.seat.into(),
        &freqs,
    )?;
    let names: Vec<String> = if args.responses.is_empty() {
        [
            "transmissibility_z",
            "transmissibility_x",
            "apparent_mass_z",
        ]
        .map(String::from)
        .to_vec()
    } else {
        args.responses.clone()
    };
    let curves = names
        .iter()
        .map(|n| all.curve(n))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    if let Some(path) = &args.plot {
        let bc: Vec<BodeCurve> = curves
            .iter()
            .map(|c| BodeCurve {
                label: format!("{} [{}]", c.name, c.unit),
                magnitude: c.magnitude.clone(),
                phase_deg: c.phase_deg.clone(),
            })
            .collect();
        bode_plot(path, "seated torso", &freqs, &bc, args.log)?;
        eprintln!("wrote {}", path.display());
    }
    if args.json {
        return print_json(&json!({"frequencies_hz": freqs, "responses": curves}));
    }
    for c in curves {
        println!("{} [{}]", c.name, c.unit);
        println!(
            "  {:>10} {:>12} {:>12}",
            "freq [Hz]", "magnitude", "phase [deg]"
        );
        for (k, f) in freqs.iter().enumerate() {
            println!(
                "  {:>10} {:>12} {:>12.2}",
                num(*f),
                num(c.magnitude[k]),
                c.phase_deg[k]
            );
        }
    }
    Ok(())
}

fn calibrate(args: &CalibrateArgs) -> Result<()> {
    let mut settings = CalibrationSettings::default();
    if let Some(n) = args.max_evaluations {
        if n == 0 {
            anyhow::bail!("--max-evaluations must be at least 1");
        }
        settings.max_evaluations = n;
    }
    eprintln!("calibrating torso stiffnesses against Tables 1-2 (a few minutes on 2 cores)...");
    let result = torso::calibrate(&settings)?;
    result.save(&args.out)?;
    if args.json {
        return print_json(&serde_json::to_value(&result)?);
    }
    println!(
        "wrote {}: largest frequency error {:.2} %",
        args.out.display(),
        result.max_error_percent
    );
    for note in &result.notes {
        println!("note: {note}");
    }
    Ok(())
}

fn postural(args: &PosturalArgs) -> Result<()> {
    let result = torso::support::calibrate_postural(&Default::default())?;
    result.save(&args.out)?;
    if args.json {
        return print_json(&serde_json::to_value(&result)?);
    }
    let p = &result.params;
    println!(
        "wrote {}: thoracic {} N m/rad, lumbar {} N m/rad per joint, hip {} N m/rad, tau {} s",
        args.out.display(),
        num(p.thoracic_k),
        num(p.lumbar_k),
        num(p.hip_k),
        num(p.damping_time_s)
    );
    for m in &result.matches {
        match (m.achieved_hz, m.error_percent) {
            (Some(f), Some(e)) => println!(
                "  measured mode {}: {} Hz, model {} Hz ({e:+.1} %)",
                m.mode,
                num(m.measured_hz),
                num(f)
            ),
            _ => println!(
                "  measured mode {}: {} Hz, no model mode",
                m.mode,
                num(m.measured_hz)
            ),
        }
    }
    let (i, f, mz) = result.principal_vertical;
    println!(
        "  principal vertical mode: mode {i}, {} Hz, vertical effective mass {} kg",
        num(f),
        num(mz)
    );
    Ok(())
}

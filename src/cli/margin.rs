//! `biopilot margin`: PAO margins of the pilot-vehicle loop per axis (gain margin = critical
//! gearing / current gearing; critical frequency; phase margin), loop at a time with the other
//! axes closed, and for the cyclic pair the MIMO margin by characteristic loci.
use std::path::PathBuf;

use anyhow::Result;
use biopilot::closed_loop::{axis_margin, mimo};
use clap::Args;
use serde_json::json;

use super::bounce::BAND_HZ;
use super::output::{num, print_json};
use super::pilot_select::{pilot_model, vehicle_model, PilotArgs};

#[derive(Args, Debug)]
pub struct MarginArgs {
    #[command(flatten)]
    pub pilot: PilotArgs,
    /// Vehicle linearization (biopilot-lti/1); default: the embedded Puma hover model
    #[arg(long)]
    pub vehicle: Option<PathBuf>,
    /// Current gearing per axis: collective,cyclic_longitudinal,cyclic_lateral,pedals
    #[arg(long, value_delimiter = ',', default_values_t = [1.0, 1.0, 1.0, 1.0])]
    pub gearing: Vec<f64>,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &MarginArgs) -> Result<()> {
    anyhow::ensure!(a.gearing.len() == 4, "--gearing needs 4 values");
    let g = [a.gearing[0], a.gearing[1], a.gearing[2], a.gearing[3]];
    let (pname, pilot) = pilot_model(&a.pilot)?;
    let (vname, vehicle) = vehicle_model(&a.vehicle)?;
    let mut axes = Vec::new();
    for p in pilot.outputs() {
        axes.push(axis_margin(&vehicle, &pilot, &g, &p.name, BAND_HZ)?);
    }
    let has_cyclic = mimo::CYCLIC.iter().all(|c| pilot.output_index(c).is_ok());
    let mimo_m = if has_cyclic {
        Some(mimo::cyclic_margin(&vehicle, &pilot, &g, BAND_HZ)?)
    } else {
        None
    };
    if a.json {
        return print_json(&json!({
            "pilot": pname, "vehicle": vname, "gearing": g, "band_hz": [BAND_HZ.0, BAND_HZ.1],
            "method": "loop at a time: each axis broken at its vehicle input, the other pilot \
                       axes closed at their gearing; positive feedback (critical point +1)",
            "axes": axes, "cyclic_mimo": mimo_m,
        }));
    }
    println!("pilot   {pname}\nvehicle {vname}");
    let o = |v: Option<f64>| v.map(num).unwrap_or_else(|| "none".into());
    println!(
        "{:<22} {:>8} {:>12} {:>12} {:>12} {:>14}",
        "axis", "gearing", "critical G", "gain margin", "f_crit [Hz]", "phase m. [deg]"
    );
    for m in &axes {
        println!(
            "{:<22} {:>8} {:>12} {:>12} {:>12} {:>14}",
            m.axis,
            num(m.gearing),
            o(m.critical_gearing),
            o(m.gain_margin),
            o(m.critical_freq_hz),
            o(m.phase_margin_deg)
        );
    }
    if let Some(m) = mimo_m {
        println!(
            "cyclic (MIMO, {}): gain margin {} at {} Hz, phase margin {} deg",
            m.method,
            o(m.gain_margin),
            o(m.critical_freq_hz),
            o(m.phase_margin_deg)
        );
    }
    Ok(())
}

//! Regenerates the figures the docs quote from runs, so that they cannot drift (issue 16):
//! `docs/figures.json` (read by `tests/docs_figures.rs`, which checks a few of them against
//! a fresh run of the `biopilot` CLI) and `docs/figures.md` (what people read).
//!
//!     cargo run --release --example docs_figures            # rewrite both files
//!     cargo run --release --example docs_figures -- --check  # exit 1 if they are stale
//!
//! Everything here is computed: torso modes (paper Table 2 beside them), the default pilot's
//! BDFT peaks, and the PAO verdict and critical gearings of the default pilot and the Mayo
//! 1989 pilot against the hover Puma (`biopilot margin`). About 10 s.
use std::fmt::Write as _;

use anyhow::{Context, Result};
use biopilot::closed_loop::{self, analyze, AnalysisOptions, LoopModel};
use biopilot::lti::freq_response::{channels, freq_response};
use biopilot::model_file::ModelFile;
use biopilot::pilot::torso::{self, ArmMasses, Seat, Variant};
use serde_json::{json, Value};

/// Paper Table 2: the 3D torso's first ten modes [Hz] and planes (S sagittal, C coronal).
const TABLE_2: [(f64, &str); 10] = [
    (0.29, "S"),
    (0.94, "C"),
    (1.88, "C"),
    (2.21, "S"),
    (3.38, "C"),
    (3.89, "C"),
    (4.23, "C"),
    (5.27, "S"),
    (5.65, "C"),
    (6.27, "S"),
];

fn round(v: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (v * s).round() / s
}

fn torso_figures() -> Result<Value> {
    let passive = torso::modes_on(Variant::ThreeD, ArmMasses::Included, Seat::None, 10)?;
    let modes: Vec<Value> = passive
        .modes
        .iter()
        .zip(TABLE_2)
        .map(|(m, (paper, plane))| {
            json!({"index": m.index, "freq_hz": round(m.frequency_hz, 4),
                   "plane": format!("{:?}", m.plane).to_lowercase(), "paper_hz": paper,
                   "paper_plane": plane})
        })
        .collect();
    let mut supports = Vec::new();
    for seat in [Seat::Upright, Seat::Cockpit] {
        let r = torso::modes_on(Variant::ThreeD, ArmMasses::Included, seat, 12)?;
        let sag = r
            .modes
            .iter()
            .find(|m| format!("{:?}", m.plane) == "Sagittal")
            .context("no sagittal mode")?;
        let vert = r
            .modes
            .iter()
            .max_by(|a, b| a.effective_mass_kg.z.total_cmp(&b.effective_mass_kg.z))
            .context("no modes")?;
        supports.push(json!({"seat": seat.to_string(),
            "first_sagittal_hz": round(sag.frequency_hz, 4),
            "principal_vertical_hz": round(vert.frequency_hz, 4),
            "principal_vertical_m_eff_z_kg": round(vert.effective_mass_kg.z, 2)}));
    }
    Ok(json!({"passive_3d": modes, "supported": supports}))
}

/// Peak magnitude and its frequency of each seat-translation -> collective channel of the
/// node's default pilot, 0.1-20 Hz on a 600-point log grid.
fn pilot_figures(pilot: &ModelFile) -> Result<Value> {
    let n = 600;
    let freqs: Vec<f64> = (0..n)
        .map(|k| 0.1 * (200f64).powf(k as f64 / (n - 1) as f64))
        .collect();
    let frf = freq_response(&pilot.model, &freqs)?;
    let mut out = serde_json::Map::new();
    for ch in channels(&pilot.model, &frf) {
        if ch.output != "collective" || !ch.input.starts_with("accel_") {
            continue;
        }
        let (k, peak) = ch
            .magnitude
            .iter()
            .copied()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .context("empty response")?;
        out.insert(
            ch.input.clone(),
            json!({"peak_rad_per_m_s2": round(peak, 6), "peak_hz": round(freqs[k], 3)}),
        );
    }
    Ok(json!({"name": pilot.name, "collective_peaks": out}))
}

fn margin_figures(pilot: &ModelFile, vehicle: &ModelFile) -> Result<Value> {
    let mut lm = LoopModel::new(&vehicle.model, &pilot.model)?;
    let an = analyze(&mut lm, &[1.0; 4], &AnalysisOptions::default())?;
    let rays: Vec<Value> = an
        .rays
        .iter()
        .map(|r| {
            json!({"ray": r.ray, "stable": r.stable,
                   "critical_gearing": r.critical_gearing.map(|v| round(v, 4)),
                   "critical_freq_hz": r.critical_freq_hz.map(|v| round(v, 3)),
                   "crossings": r.crossings.iter().filter(|c| c.change > 0).take(4)
                       .map(|c| json!([round(c.gearing, 4), round(c.freq_hz, 3)]))
                       .collect::<Vec<_>>()})
        })
        .collect();
    let modes: Vec<Value> = an
        .verdict
        .unstable_modes
        .iter()
        .map(|m| {
            json!({"freq_hz": round(m.freq_hz, 3), "damping": round(m.damping, 4),
                   "dominant_axis": m.dominant_axis, "pao": m.pao})
        })
        .collect();
    Ok(
        json!({"pilot": pilot.name, "verdict": an.verdict.verdict.as_str(),
              "unstable_modes": modes, "rays": rays}),
    )
}

fn markdown(f: &Value) -> String {
    let mut s = String::from(
        "# Figures from runs\n\nGenerated by `cargo run --release --example docs_figures` \
         (do not edit; `tests/docs_figures.rs` checks the margins and the torso modes against \
         a fresh run of the CLI). The machine-readable copy is `figures.json`.\n\n",
    );
    s +=
        "## Torso modes, passive 3D model (`biopilot torso modes`) against the paper's Table 2\n\n";
    s += "| mode | paper [Hz] | biopilot [Hz] |\n|---|---|---|\n";
    for m in f["torso"]["passive_3d"].as_array().into_iter().flatten() {
        let _ = writeln!(
            s,
            "| {} | {} {} | {:.3} {} |",
            m["index"],
            m["paper_hz"],
            m["paper_plane"].as_str().unwrap_or(""),
            m["freq_hz"].as_f64().unwrap_or(f64::NAN),
            if m["plane"] == "sagittal" { "S" } else { "C" }
        );
    }
    s += "\n| trunk support | first sagittal [Hz] | principal vertical [Hz] | its heave m_eff [kg] |\n|---|---|---|---|\n";
    for m in f["torso"]["supported"].as_array().into_iter().flatten() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            m["seat"].as_str().unwrap_or(""),
            m["first_sagittal_hz"],
            m["principal_vertical_hz"],
            m["principal_vertical_m_eff_z_kg"]
        );
    }
    let _ = writeln!(
        s,
        "\n## The node's default pilot ({}): seat acceleration -> collective, peaks 0.1-20 Hz\n\n| input | peak [rad per m/s^2] | at [Hz] |\n|---|---|---|",
        f["pilot"]["name"].as_str().unwrap_or("")
    );
    if let Some(p) = f["pilot"]["collective_peaks"].as_object() {
        for (k, v) in p {
            let _ = writeln!(s, "| {k} | {} | {} |", v["peak_rad_per_m_s2"], v["peak_hz"]);
        }
    }
    for key in ["margin_default", "margin_mayo"] {
        let m = &f[key];
        let _ = writeln!(
            s,
            "\n## PAO verdict and margins at nominal gearing (`biopilot margin`), pilot {} x hover Puma\n\nverdict **{}**",
            m["pilot"].as_str().unwrap_or(""),
            m["verdict"].as_str().unwrap_or("")
        );
        for u in m["unstable_modes"].as_array().into_iter().flatten() {
            let _ = writeln!(
                s,
                "- unstable mode {} Hz, damping {}, dominated by {}{}",
                u["freq_hz"],
                u["damping"],
                u["dominant_axis"].as_str().unwrap_or(""),
                if u["pao"] == true {
                    " (PAO: created by the loop)"
                } else {
                    " (the vehicle's own)"
                }
            );
        }
        s += "\n| ray | stable at 1 | critical gearing | at [Hz] | first destabilizing crossings (gearing @ Hz) |\n|---|---|---|---|---|\n";
        for r in m["rays"].as_array().into_iter().flatten() {
            let cr: Vec<String> = r["crossings"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|c| format!("{} @ {}", c[0], c[1]))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                r["ray"].as_str().unwrap_or(""),
                if r["stable"] == true { "yes" } else { "NO" },
                r["critical_gearing"],
                r["critical_freq_hz"],
                cr.join(", ")
            );
        }
    }
    s
}

fn main() -> Result<()> {
    let check = std::env::args().any(|a| a == "--check");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let pilot = biopilot::pilot::default_model::load();
    let mayo = ModelFile::load(root.join("models/pilot-default-mayo1989.json"))?;
    let vehicle = closed_loop::default_vehicle()?;
    let figures = json!({
        "generator": "cargo run --release --example docs_figures",
        "torso": torso_figures()?,
        "pilot": pilot_figures(&pilot)?,
        "margin_default": margin_figures(&pilot, &vehicle)?,
        "margin_mayo": margin_figures(&mayo, &vehicle)?,
    });
    let json_text = serde_json::to_string_pretty(&figures)? + "\n";
    let md = markdown(&figures);
    let (jp, mp) = (root.join("docs/figures.json"), root.join("docs/figures.md"));
    if check {
        let stale = std::fs::read_to_string(&jp).ok().as_deref() != Some(json_text.as_str())
            || std::fs::read_to_string(&mp).ok().as_deref() != Some(md.as_str());
        if stale {
            eprintln!("docs/figures.{{json,md}} are stale: run `cargo run --release --example docs_figures`");
            std::process::exit(1);
        }
        println!("docs/figures.{{json,md}} are current");
        return Ok(());
    }
    std::fs::write(&jp, json_text)?;
    std::fs::write(&mp, md)?;
    println!("wrote {} and {}", jp.display(), mp.display());
    Ok(())
}

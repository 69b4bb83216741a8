//! Sensitivity of the seated pilot to the cockpit seat's assumed values
//! (`data/cockpit/seat.csv`, docs/torso.md "Trunk support"): each stiffness
//! scaled by 0, 0.25 and 4 (and the belt angle moved), one at a time, and for
//! each: the torso's first sagittal mode and principal vertical mode
//! (sagittal variant, arm masses included), the full pilot's (PT, 50 %)
//! heave -> collective peak, the collective surge/heave and sway/heave peak
//! ratios (0.1-20 Hz), and the closed loop with the embedded Puma hover model at
//! nominal gearing, analysed as `biopilot margin` does (issue 15: eigenvalue verdict,
//! every crossing 0 Hz..Nyquist, continuation check): the verdict, the collective
//! and the lateral-cyclic critical gearings.
//! `cargo run --release --example seat_sensitivity` prints the markdown table.
use biopilot::closed_loop::{analyze, default_vehicle, AnalysisOptions, LoopModel};
use biopilot::lti::freq_response;
use biopilot::pilot::arms::ArmsConfig;
use biopilot::pilot::coupled::assembly::pilot_from_torso;
use biopilot::pilot::coupled::PilotOptions;
use biopilot::pilot::torso::calibrate::stored_calibration;
use biopilot::pilot::torso::support::postural::calibration_model;
use biopilot::pilot::torso::*;

type Res<T> = std::result::Result<T, Box<dyn std::error::Error>>;

fn row(tag: &str, seat: Seat, p: &SupportParams) -> Res<String> {
    // Torso modes (the measurement model of the postural calibration).
    let (sm, ss) = calibration_model()?;
    let ma = modal_analysis_on(&sm, &ss, &Support::build(&sm, seat, p)?)?;
    let em = ma.effective_mass.ok_or("no effective masses")?;
    let pv = (0..em.len())
        .max_by(|a, b| em[*a][2].total_cmp(&em[*b][2]))
        .ok_or("no modes")?;
    // Full pilot on a torso reduced with these support values.
    let model = TorsoModel::new(ModelOptions {
        variant: Variant::ThreeD,
        arms: ArmMasses::Removed,
        buttocks: true,
    })?;
    let scales = stored_calibration()?.scales_for(Variant::ThreeD)?;
    let cms = craig_bampton_on(
        &model,
        &scales,
        model.default_damping_ratio,
        CMS_CUTOFF_HZ,
        &Support::build(&model, seat, p)?,
    )?;
    let opts = PilotOptions {
        seat,
        ..PilotOptions::default()
    };
    let pilot = pilot_from_torso(&cms, &opts, &ArmsConfig::shipped()?)?;
    let freqs: Vec<f64> = (0..240)
        .map(|k| 0.1 * 200f64.powf(k as f64 / 239.0))
        .collect();
    let fr = freq_response(&pilot.ss, &freqs)?;
    let pk = |i: usize| {
        (0..freqs.len())
            .map(|k| (fr.value(k, 0, i).norm(), freqs[k]))
            .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
    };
    let (hz, fz) = pk(2);
    let vehicle = default_vehicle()?.model;
    let mut lm = LoopModel::new(&vehicle, &pilot.ss)?;
    let an = analyze(&mut lm, &[1.0; 4], &AnalysisOptions::default())?;
    let crit = |ray: &str| match an
        .ray(ray)
        .map(|r| (r.critical_gearing, r.critical_freq_hz))
    {
        Some((Some(g), Some(f))) => format!("{g:.2} at {f:.2} Hz"),
        _ => "none".into(),
    };
    let verdict = an.verdict.verdict.as_str();
    let (crit_col, crit_lat) = (crit("collective"), crit("cyclic_lateral"));
    Ok(format!(
        "| {tag} | {:.2} | {:.2} ({:.0} kg) | {hz:.2e} at {fz:.2} Hz | {:.3} | {:.3} | {verdict} | {crit_col} | {crit_lat} |",
        ma.frequencies_hz[0],
        ma.frequencies_hz[pv],
        em[pv][2],
        pk(0).0 / hz,
        pk(1).0 / hz,
    ))
}

fn main() -> Res<()> {
    let base = SupportParams::stored()?;
    println!("| case | first sagittal [Hz] | principal vertical [Hz] (m_z) | heave -> collective peak [rad/(m/s²)] | surge/heave | sway/heave | verdict at nominal | collective critical gearing | lateral cyclic critical gearing |");
    println!("|---|---|---|---|---|---|---|---|---|");
    println!("{}", row("seat none (passive)", Seat::None, &base)?);
    println!("{}", row("seat upright", Seat::Upright, &base)?);
    println!(
        "{}",
        row("**seat cockpit (default)**", Seat::Cockpit, &base)?
    );
    type Edit = fn(&mut SupportParams, f64);
    let edits: [(&str, Edit); 4] = [
        ("backrest normal k", |p, f| p.seat.backrest_k_normal *= f),
        ("backrest tangential k", |p, f| {
            p.seat.backrest_k_tangential *= f
        }),
        ("lap belt k", |p, f| p.seat.lap_belt_k *= f),
        ("harness k", |p, f| p.seat.harness_k *= f),
    ];
    for (name, edit) in edits {
        for f in [0.0, 0.25, 4.0] {
            let mut p = base.clone();
            edit(&mut p, f);
            println!("{}", row(&format!("{name} x{f}"), Seat::Cockpit, &p)?);
        }
    }
    for f in [0.5, 2.0] {
        let mut p = base.clone();
        p.seat.contact_damping_time_s *= f;
        println!(
            "{}",
            row(&format!("contact damping x{f}"), Seat::Cockpit, &p)?
        );
    }
    for deg in [20.0f64, 70.0] {
        let mut p = base.clone();
        p.seat.lap_belt_angle = deg.to_radians();
        println!(
            "{}",
            row(&format!("belt angle {deg} deg"), Seat::Cockpit, &p)?
        );
    }
    for f in [0.5, 2.0] {
        let mut p = base.clone();
        p.postural.lumbar_k *= f;
        p.postural.hip_k *= f;
        p.postural.thoracic_k *= f;
        println!(
            "{}",
            row(&format!("postural k x{f} (calibrated)"), Seat::Cockpit, &p)?
        );
    }
    Ok(())
}

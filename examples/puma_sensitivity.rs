//! Sensitivity of the hover trim, the hover modes and the critical gearings (default
//! pilot) to the assumed drive-train, engine and governor constants (docs/puma.md,
//! "Rotor speed, drive train and governor"). Prints a markdown table.
//!
//! `cargo run --release --example puma_sensitivity`
use biopilot::closed_loop::{axis_margin, default_pilot, mimo};
use biopilot::lti::poles;
use biopilot::vehicle::*;

const BAND_HZ: (f64, f64) = (1.0, 20.0);

fn case(name: &str, p: Params) {
    let t = match trim(0.0, &p) {
        Ok(t) => t,
        Err(e) => {
            println!("| {name} | trim failed: {e} |");
            return;
        }
    };
    let opt = LinearizeOptions {
        azimuth_samples: 8,
        ..Default::default()
    };
    let sys = linearize(&t, &p, &opt).expect("linearize");
    let pilot = default_pilot().model;
    let g = [1.0; 4];
    let ax = |a: &str| {
        let m = axis_margin(&sys, &pilot, &g, a, BAND_HZ).expect("margin");
        match (m.critical_gearing, m.critical_freq_hz) {
            (Some(gc), Some(f)) => format!("{gc:.3} @ {f:.2}"),
            _ => "none".into(),
        }
    };
    let mm = mimo::cyclic_margin(&sys, &pilot, &g, BAND_HZ).expect("mimo");
    let mimo_s = match (mm.gain_margin, mm.critical_freq_hz) {
        (Some(k), Some(f)) => format!("{k:.3} @ {f:.2}"),
        _ => "none".into(),
    };
    // Vehicle poles 0.5-2.5 Hz (lag, governed rotor speed, drive train).
    let pl = poles(&sys).expect("poles");
    let mid: Vec<String> = pl
        .iter()
        .filter(|q| q.im > 0.0 && (0.5..2.5).contains(&q.natural_freq_hz))
        .map(|q| format!("{:.3}/{:.2}", q.natural_freq_hz, q.damping))
        .collect();
    let real: Vec<String> = pl
        .iter()
        .filter(|q| q.im == 0.0 && q.re.abs() > 0.3 && q.re.abs() < 20.0)
        .map(|q| format!("{:.2}", q.re))
        .collect();
    // Hover oscillations of the residualized rigid-body model (`puma derivatives`).
    let d = derivatives_of(&sys, &t, &p, opt.azimuth_samples).expect("derivatives");
    let osc: Vec<String> = d
        .modes
        .iter()
        .filter(|m| m.im > 0.0)
        .map(|m| format!("{:.3}/{:.2}", m.freq_hz, m.damping))
        .collect();
    println!(
        "| {name} | {:.2} | {:.0} | {:.3} | {} | {} | {} | {} | {} | {} | {} |",
        t.controls.theta_0.to_degrees(),
        t.drive.engine_power_kw,
        t.drive.governor_speed_select,
        osc.join(", "),
        mid.join(", "),
        real.join(", "),
        ax("collective"),
        ax("cyclic_longitudinal"),
        ax("cyclic_lateral"),
        mimo_s
    );
}

fn main() {
    println!("| case | theta_0 (deg) | power (kW) | Omega_i (rad/s) | rigid oscillations Hz/damping | vehicle poles 0.5-2.5 Hz, Hz/damping | real poles 0.3-20 1/s | collective G* @ Hz | long. G* @ Hz | lat. G* @ Hz | cyclic MIMO @ Hz |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let base = Params::default();
    let only: Vec<String> = std::env::args().skip(1).collect();
    let mut cases: Vec<(String, Params)> = vec![("nominal".into(), base.clone())];
    let mut add = |n: &str, f: &dyn Fn(&mut Params)| {
        let mut p = base.clone();
        f(&mut p);
        cases.push((n.into(), p));
    };
    add("constant rotor speed (drive off)", &|p| {
        p.drive.enabled = false
    });
    add("droop 2.5 %", &|p| p.engine.droop = 0.025);
    add("droop 10 %", &|p| p.engine.droop = 0.10);
    add("engine lead/lag 0.15/0.25 s", &|p| {
        p.engine.tau_lead = 0.15;
        p.engine.tau_lag = 0.25
    });
    add("engine lead/lag 0.6/1.0 s", &|p| {
        p.engine.tau_lead = 0.6;
        p.engine.tau_lag = 1.0
    });
    add("gearbox-side inertia x 0.5", &|p| {
        p.drive.engine_inertia *= 0.5;
        p.set_drive_torsion_mode(params::DRIVE_TORSION_HZ, params::DRIVE_TORSION_DAMPING)
    });
    add("gearbox-side inertia x 2", &|p| {
        p.drive.engine_inertia *= 2.0;
        p.set_drive_torsion_mode(params::DRIVE_TORSION_HZ, params::DRIVE_TORSION_DAMPING)
    });
    add("fuel-flow lag 0.05 s", &|p| p.engine.tau_fuel = 0.05);
    add("fuel-flow lag 0.2 s", &|p| p.engine.tau_fuel = 0.2);
    add("torsion damping 5 %", &|p| {
        p.set_drive_torsion_mode(params::DRIVE_TORSION_HZ, 0.05)
    });
    add("torsion mode 2.5 Hz", &|p| {
        p.set_drive_torsion_mode(2.5, 0.02)
    });
    add("torsion mode 6 Hz", &|p| {
        p.set_drive_torsion_mode(6.0, 0.02)
    });
    add("hub inertia 300 kg m^2", &|p| {
        p.rotor.hub_inertia = 300.0;
        p.set_drive_torsion_mode(params::DRIVE_TORSION_HZ, params::DRIVE_TORSION_DAMPING)
    });
    add("lag damper 3000 (the old assumption)", &|p| {
        p.rotor.lag_damper = 3000.0
    });
    add("anticlockwise (mirror image)", &|p| *p = p.mirrored());
    for (n, p) in cases {
        if only.is_empty() || only.iter().any(|o| n.contains(o.as_str())) {
            case(&n, p);
        }
    }
}

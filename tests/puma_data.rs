//! The Rust defaults equal the data files they cite (data/puma/*.csv).
use biopilot::vehicle::Params;

fn rows(path: &str) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            // Split on commas outside double quotes.
            let (mut out, mut cur, mut q) = (Vec::new(), String::new(), false);
            for ch in l.chars() {
                match ch {
                    '"' => q = !q,
                    ',' if !q => out.push(std::mem::take(&mut cur)),
                    c => cur.push(c),
                }
            }
            out.push(cur);
            out
        })
        .collect()
}

fn value(rows: &[Vec<String>], group: &str, quantity: &str) -> f64 {
    let r = rows
        .iter()
        .find(|r| r[0] == group && r[1] == quantity)
        .unwrap_or_else(|| panic!("{group},{quantity}"));
    r[2].split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn copied_configuration_matches_puma_config_csv() {
    let c = rows("data/puma/puma_config.csv");
    let p = Params::default();
    let a = &p.airframe;
    let r = &p.rotor;
    let t = &p.tail_rotor;
    let f = &p.fuselage;
    let checks = [
        (a.mass, value(&c, "airframe", "mass")),
        (a.ixx, value(&c, "airframe", "Ixx")),
        (a.iyy, value(&c, "airframe", "Iyy")),
        (a.izz, value(&c, "airframe", "Izz")),
        (a.ixz, value(&c, "airframe", "Ixz")),
        (-a.hub[2], value(&c, "airframe", "hub_height_above_cg")),
        (-a.hub[0], value(&c, "airframe", "cg_x_offset_from_hub")),
        (a.shaft_tilt, value(&c, "airframe", "forward_shaft_tilt")),
        (r.radius, value(&c, "main_rotor", "radius")),
        (r.omega, value(&c, "main_rotor", "rotor_speed")),
        (r.blades as f64, value(&c, "main_rotor", "blades")),
        (r.chord, value(&c, "main_rotor", "chord")),
        (r.twist, value(&c, "main_rotor", "linear_twist")),
        (r.lift_slope, value(&c, "main_rotor", "lift_curve_slope")),
        (r.cd[0], value(&c, "main_rotor", "profile_drag_cd0_cd1_cd2")),
        (t.radius, value(&c, "tail_rotor", "radius")),
        (t.blades as f64, value(&c, "tail_rotor", "blades")),
        (t.chord, value(&c, "tail_rotor", "chord")),
        (t.omega, value(&c, "tail_rotor", "rotor_speed")),
        (
            -t.position[0],
            value(&c, "tail_rotor", "distance_aft_of_cg"),
        ),
        (-t.position[2], value(&c, "tail_rotor", "height_above_cg")),
        (f.tailplane_area, value(&c, "tailplane", "area")),
        (f.tailplane_incidence, value(&c, "tailplane", "incidence")),
        (f.fin_area, value(&c, "fin", "area")),
        (f.fin_incidence, value(&c, "fin", "incidence")),
    ];
    for (i, (code, file)) in checks.iter().enumerate() {
        assert!(
            (code - file).abs() < 1e-12,
            "check {i}: code {code} vs file {file}"
        );
    }
    // Derived: solidity as listed (the Lock number differs: the blade is M1's).
    assert!((p.solidity() - value(&c, "main_rotor", "solidity")).abs() < 1e-4);
}

/// M1's value of `quantity` in data/puma/mbdyn_as330.csv (first number of the field).
fn m1(rows: &[Vec<String>], quantity: &str) -> f64 {
    let r = rows
        .iter()
        .find(|r| r[0] == quantity)
        .unwrap_or_else(|| panic!("{quantity}"));
    r[1].split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn research_puma_blade_matches_mbdyn_as330_csv_and_its_mass_table() {
    let c = rows("data/puma/mbdyn_as330.csv");
    let p = Params::default();
    let r = &p.rotor;
    assert_eq!(r.hinge_offset, m1(&c, "flap hinge radial position"));
    assert_eq!(r.lag_hinge_offset, m1(&c, "lag hinge radial position"));
    assert_eq!(r.lag_damper, m1(&c, "lag damper"));
    assert_eq!(r.blade_mass, m1(&c, "blade mass outboard of r = 0.28 m"));
    let s = r.blade_mass * r.blade_cg_from_hinge;
    assert!((s - m1(&c, "blade first mass moment about the flap hinge")).abs() < 1e-9);
    assert_eq!(
        r.blade_inertia,
        m1(&c, "blade inertia about the flap hinge")
    );
    let root = m1(&c, "blade root cut-out") / m1(&c, "main rotor radius (standard blade)");
    assert!((r.root_cutout - root).abs() < 1e-12);
    assert_eq!(r.rotation, biopilot::vehicle::RotationSense::Clockwise);
    // The mass table integrated from 0.28 m outward, about the flap hinge (piecewise linear).
    let t: Vec<(f64, f64)> = std::fs::read_to_string("data/puma/blade_mass_table.csv")
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('r'))
        .map(|l| {
            let mut f = l.split(',').map(|v| v.trim().parse::<f64>().unwrap());
            (f.next().unwrap(), f.next().unwrap())
        })
        .collect();
    let (mut m, mut s1, mut i2) = (0.0, 0.0, 0.0);
    for w in t.windows(2) {
        let ((r0, m0), (r1, mm1)) = (w[0], w[1]);
        let n = 200;
        for k in 0..n {
            let a = r0 + (r1 - r0) * (k as f64 + 0.5) / n as f64;
            let mu = m0 + (mm1 - m0) * (k as f64 + 0.5) / n as f64;
            let dm = mu * (r1 - r0) / n as f64;
            let x = a - r.hinge_offset;
            m += dm;
            s1 += dm * x;
            i2 += dm * x * x;
        }
    }
    assert!((m / r.blade_mass - 1.0).abs() < 2e-3, "mass {m}");
    assert!((s1 / s - 1.0).abs() < 2e-3, "first moment {s1}");
    assert!((i2 / r.blade_inertia - 1.0).abs() < 2e-3, "inertia {i2}");
    // Lag frequency and damping ratio as M1 derives them.
    assert!((p.lag_frequency_ratio_sq().sqrt() - 0.2376).abs() < 2e-4);
    let (_, il) = p.lag_hinge_moments();
    let zeta = r.lag_damper / (2.0 * il * p.lag_frequency_ratio_sq().sqrt() * r.omega);
    eprintln!("lag damping ratio at Omega = {}: {zeta}", r.omega);
    assert!(
        (p.rotor_polar_inertia() - r.hub_inertia - m1(&c, "rotor polar inertia (4 blades only)"))
            .abs()
            < 2.0
    );
}

#[test]
fn modes_match_airframe_modes_csv() {
    let m = rows("data/puma/airframe_modes.csv");
    let p = Params::default();
    assert_eq!(m.len(), p.airframe.modes.len());
    for (row, mode) in m.iter().zip(&p.airframe.modes) {
        let v: Vec<f64> = row[1..].iter().map(|s| s.parse().unwrap()).collect();
        assert_eq!(row[0], mode.name);
        let code: Vec<f64> = [mode.freq_hz, mode.damping_ratio, mode.modal_mass]
            .into_iter()
            .chain(mode.hub)
            .chain(mode.hub_rot)
            .chain(mode.tail_rotor)
            .chain(mode.pilot_seat)
            .chain(mode.copilot_seat)
            .collect();
        assert_eq!(v.len(), code.len());
        for (a, b) in v.iter().zip(&code) {
            assert!((a - b).abs() < 1e-12, "{}: {a} vs {b}", mode.name);
        }
    }
}

#[test]
fn assumed_values_match_assumptions_csv() {
    let a = rows("data/puma/assumptions.csv");
    let p = Params::default();
    let r = &p.rotor;
    assert_eq!(value(&a, "main_rotor", "hub_polar_inertia"), r.hub_inertia);
    assert_eq!(value(&a, "main_rotor", "tip_loss_factor_B"), r.tip_loss_b);
    assert_eq!(
        value(&a, "drive", "engine_side_inertia"),
        p.drive.engine_inertia
    );
    assert_eq!(
        value(&a, "drive", "tail_rotor_inertia"),
        p.drive.tail_rotor_inertia
    );
    assert!((value(&a, "drive", "torsion_mode") - p.drive_torsion_hz()).abs() < 1e-9);
    assert!((value(&a, "engine", "max_power") - 1e-3 * p.engine.max_torque * r.omega).abs() < 1e-6);
    assert_eq!(value(&a, "engine", "droop"), p.engine.droop);
    assert_eq!(value(&a, "engine", "tau_fuel"), p.engine.tau_fuel);
    assert_eq!(value(&a, "engine", "tau_lead"), p.engine.tau_lead);
    assert_eq!(value(&a, "engine", "tau_lag"), p.engine.tau_lag);
    assert!((value(&a, "main_rotor", "stall_angle").to_radians() - r.stall_angle).abs() < 1e-12);
    assert_eq!(value(&a, "servo", "natural_frequency"), p.servo[0].freq_hz);
    assert_eq!(
        value(&a, "servo", "damping_ratio"),
        p.servo[0].damping_ratio
    );
    assert_eq!(value(&a, "scas", "gains_p_q_r"), p.scas.k_p);
    assert_eq!(
        value(&a, "airframe", "pilot_seat_frd"),
        p.airframe.pilot_seat[0]
    );
}

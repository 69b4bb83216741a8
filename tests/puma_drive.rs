//! The rotor speed as a degree of freedom (issue 14): the torque balance of the
//! trim, the energy balance of a free rotor spinning down, and the rotor-speed
//! droop and governor recovery after a collective step.
use biopilot::vehicle::*;

fn hover() -> (Params, Trim) {
    let p = Params::default();
    let t = trim(0.0, &p).unwrap();
    (p, t)
}

#[test]
fn trim_balances_the_torques_and_the_released_drive_stays_at_speed() {
    let (p, t) = hover();
    let d = &t.drive;
    eprintln!("{}", serde_json::to_string_pretty(d).unwrap());
    // The balance the trim solves: engines = main rotor + gear ratio x tail rotor.
    let g = p.tail_gear_ratio();
    assert!(
        (d.engine_torque_nm - d.main_rotor_torque_nm - g * d.tail_rotor_torque_nm).abs() < 1e-6
    );
    // Power by hand: P = Q Omega, and the droop law gives Q_e at the nominal speed.
    assert!((d.engine_power_kw * 1e3 - d.engine_torque_nm * p.rotor.omega).abs() < 1e-3);
    let k3 = p.engine.k3(p.rotor.omega);
    assert!((k3 * (d.governor_speed_select - p.rotor.omega) - d.engine_torque_nm).abs() < 1e-6);
    // Released on the held airframe, the drive keeps the speed: the mean rotor and
    // gearbox-side accelerations vanish over whole revolutions.
    let mut m = Model::new(p.clone()).unwrap();
    m.trim = t.controls;
    m.hold_airframe = true;
    m.free_drive = true;
    let l = *m.layout();
    let mut x = t.state.clone();
    let mut rk = Rk4::new(l.len);
    let mut dx = vec![0.0; l.len];
    let (mut mean_r, mut mean_e, mut mean_shaft) = (0.0, 0.0, 0.0);
    let revs = 4 * t.steps_per_rev;
    for k in 0..revs {
        m.derivative(0.0, &x, &Inceptors::default(), &mut dx)
            .unwrap();
        mean_r += dx[l.rotor_speed()] / revs as f64;
        mean_e += dx[l.engine_speed()] / revs as f64;
        mean_shaft += m.out.shaft_torque / revs as f64;
        rk.step(
            &mut m,
            k as f64 * t.step_s,
            t.step_s,
            &mut x,
            &Inceptors::default(),
        )
        .unwrap();
    }
    let scale = d.engine_torque_nm / p.rotor_polar_inertia(); // rad/s^2 of the full torque
    eprintln!("mean rotor accel {mean_r}, gearbox side {mean_e}, torque scale {scale}");
    assert!(mean_r.abs() < 2e-3 * scale, "rotor {mean_r} rad/s^2");
    assert!(mean_e.abs() < 2e-3 * scale, "gearbox side {mean_e} rad/s^2");
    assert!((mean_shaft / d.main_rotor_torque_nm - 1.0).abs() < 2e-3);
    assert!((x[l.rotor_speed()] - p.rotor.omega).abs() < 1e-3);
}

#[test]
fn free_rotor_spin_down_balances_energy() {
    // Engines off, airframe held in hover: the rotor decelerates; the loss of
    // kinetic energy (blades, hub, gearbox side) and of shaft strain energy equals
    // the work of the blades' aerodynamic forces, the tail rotor's drive and the
    // dissipation in the lag dampers and the shaft damper.
    let (mut p, t) = hover();
    p.engine.enabled = false;
    let mut m = Model::new(p.clone()).unwrap();
    m.trim = t.controls;
    m.hold_airframe = true;
    m.free_drive = true;
    let l = *m.layout();
    let mut x = t.state.clone();
    let mut rk = Rk4::new(l.len);
    let mut dx = vec![0.0; l.len];
    let dt = 2.5e-4;
    let u = Inceptors::default();
    let power = |m: &Model| {
        m.out.blade_aero_power + m.out.engine_power - m.out.tail_drive_power - m.out.dissipation
    };
    m.derivative(0.0, &x, &u, &mut dx).unwrap();
    let (e0, mut p0) = (m.energy(0.0, &x), power(&m));
    let mut work = 0.0;
    let n = (2.0 / dt) as usize;
    for k in 0..n {
        rk.step(&mut m, k as f64 * dt, dt, &mut x, &u).unwrap();
        m.derivative(0.0, &x, &u, &mut dx).unwrap();
        let p1 = power(&m);
        work += 0.5 * dt * (p0 + p1);
        p0 = p1;
    }
    let de = m.energy(0.0, &x) - e0;
    let omega = x[l.rotor_speed()];
    eprintln!(
        "spin-down: Omega {} -> {omega} rad/s, dE {de} J, work {work} J",
        p.rotor.omega
    );
    assert!(omega < p.rotor.omega - 0.5, "the free rotor must slow down");
    assert!(de < 0.0);
    assert!(
        (de - work).abs() < 2e-3 * de.abs(),
        "energy change {de} J vs work {work} J"
    );
}

#[test]
fn collective_step_droops_the_rotor_and_the_governor_recovers() {
    let (p, t) = hover();
    let mut m = Model::new(p.clone()).unwrap();
    m.trim = t.controls;
    let l = *m.layout();
    let mut x = t.state.clone();
    let mut rk = Rk4::new(l.len);
    let dt = 1e-3;
    let step = Inceptors {
        collective: 1f64.to_radians(),
        ..Default::default()
    };
    let n = 8000;
    let mut omega = Vec::with_capacity(n);
    for k in 0..n {
        let u = if k >= 500 { step } else { Inceptors::default() };
        rk.step(&mut m, k as f64 * dt, dt, &mut x, &u).unwrap();
        omega.push(x[l.rotor_speed()]);
    }
    let om0 = p.rotor.omega;
    let (k_min, w_min) =
        omega.iter().enumerate().fold(
            (0, f64::INFINITY),
            |a, (k, &w)| if w < a.1 { (k, w) } else { a },
        );
    let last = omega[n - 1];
    let droop_max = om0 - w_min;
    let droop_end = om0 - last;
    // Droop law: the engine's torque increase over K3 is the steady speed loss.
    let dq = m.engine_torque(&x) - t.drive.engine_torque_nm;
    let law = dq / p.engine.k3(om0);
    eprintln!(
        "collective +1 deg: min {w_min} rad/s at {} s, end {last} rad/s, droop max {droop_max} end {droop_end}, law {law}",
        k_min as f64 * dt
    );
    assert!(
        droop_max > 0.05,
        "a collective step must droop the rotor speed"
    );
    assert!(k_min > 500 && k_min < 4000, "the dip comes early");
    assert!(
        droop_end < 0.8 * droop_max,
        "the governor recovers part of the dip"
    );
    assert!(dq > 0.0, "the engines deliver more torque");
    assert!(
        (droop_end / law - 1.0).abs() < 0.15,
        "steady droop {droop_end} vs droop law {law}"
    );
}

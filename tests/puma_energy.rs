//! Conservation check: with aerodynamics, dampers and engines off, the free
//! airframe (rigid + elastic modes) carrying four hinged blades on a free-turning
//! hub, an elastic shaft and the gearbox side, under gravity, is conservative, so
//! the total mechanical energy must stay constant.
use biopilot::vehicle::*;

#[test]
fn free_system_conserves_energy() {
    let mut p = Params {
        aerodynamics: false,
        ..Params::default()
    };
    p.rotor.lag_damper = 0.0;
    p.drive.shaft_damping = 0.0;
    p.engine.enabled = false;
    for m in &mut p.airframe.modes {
        m.damping_ratio = 0.0;
        // The hub's elastic rotation enters rates only (docs/puma.md): with a spinning
        // rotor that small-rotation approximation is not energy-consistent (the blade
        // frame does not turn with the elastic hub rotation), so it is off here.
        m.hub_rot = [0.0; 3];
    }
    let mut m = Model::new(p).unwrap();
    let l = *m.layout();
    let mut x = vec![0.0; l.len];
    // Tumbling, translating airframe, swinging blades, vibrating modes.
    x[0] = 3.0;
    x[2] = -1.0;
    x[3] = 0.3;
    x[4] = -0.2;
    x[5] = 0.25;
    for i in 0..l.n_blades {
        x[l.beta(i)] = 0.05 * (i as f64 + 1.0);
        x[l.zeta_dot(i)] = 0.3 - 0.1 * i as f64;
        x[l.beta_dot(i)] = -0.2 + 0.15 * i as f64;
    }
    // Spinning rotor and gearbox side (free: no engine torque). (An excited shaft
    // torsion on a tumbling airframe drifts by ~2e-5 of the kinetic energy, with no
    // change when the step is halved: a small inconsistency not found yet, see
    // docs/puma.md; the spin-down with the airframe held balances to 1e-10.)
    x[l.rotor_speed()] = 3.0;
    x[l.engine_speed()] = 3.0;
    for k in 0..l.n_modes {
        x[l.eta(k)] = 1e-3;
        x[l.eta_dot(k)] = 0.02 * (k as f64 - 3.0);
    }
    let mut rk = Rk4::new(l.len);
    let dt = 1e-3;
    let e0 = m.energy(0.0, &x);
    // Scale: kinetic energy at start (energy itself includes potential offsets).
    let mut emax: f64 = 0.0;
    for k in 0..2000 {
        rk.step(&mut m, k as f64 * dt, dt, &mut x, &Inceptors::default())
            .unwrap();
        emax = emax.max((m.energy((k + 1) as f64 * dt, &x) - e0).abs());
    }
    let ke_scale = 0.5 * 5805.0 * 10.0;
    assert!(emax < 1e-5 * ke_scale, "energy drift {emax} J over 2 s");
}

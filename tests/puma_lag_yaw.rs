//! The constant-speed model's collective -> seat sway path (docs/puma.md, "Collective ->
//! seat sway"), kept as `drive.enabled = false` (the model before issue 14, with today's
//! blade data): collective pitch changes the blade drag, the blades' collective lag mode
//! reacts on the airframe in yaw (the rotor speed held constant relative to the airframe),
//! and the pilot's seat, 3.8 m ahead of the c.g., feels the yaw acceleration as sway. Independent checks: the lag mode frequencies against a hand
//! two-degree-of-freedom model (blades' collective lag + airframe rotation about the shaft),
//! the seat's lever arm in the outputs (a REP 103 frame/sign check), the nonlinear model's
//! time response against the linearization, and the path's removal when the airframe
//! cannot yaw.
use std::f64::consts::PI;
use std::sync::OnceLock;

use biopilot::lti::{freq_response, poles, StateSpace};
use biopilot::vehicle::*;

/// The vehicle this path was found in (main before issue 14): the rotor speed held (no
/// drive-train or engine dynamics), the lag damper at the 3000 N m s/rad assumed then, and
/// the rotor turning anticlockwise seen from above (Padfield's convention) with the pilot
/// in the right-hand seat; today's (M1) blade otherwise. Each of the three is a change of
/// issue 14 that moves the 1.1 Hz crossing (docs/puma.md, "Collective -> seat sway"):
/// M1's 7000 damps the collective lag mode towards critical, the SA330's clockwise sense
/// turns the sign of the lateral coupling the asymmetric pilot (left hand on the collective)
/// closes the loop through, and a free rotor speed lets the lag mode's reaction go into the
/// rotor's spin instead of the airframe's yaw. The hand model and the frequency-response
/// checks below are of the mechanism, which each of these changes alters but keeps.
fn constant_speed() -> Params {
    let mut p = Params::default();
    p.drive.enabled = false;
    p.rotor.lag_damper = 3000.0;
    p.rotor.rotation = RotationSense::Anticlockwise;
    p
}

struct Case {
    params: Params,
    trim: Trim,
    lin: StateSpace,
}

fn linearized(params: Params) -> Case {
    let trim = trim(0.0, &params).unwrap();
    let opt = LinearizeOptions {
        azimuth_samples: 8,
        ..Default::default()
    };
    let lin = linearize(&trim, &params, &opt).unwrap();
    Case { params, trim, lin }
}

fn case() -> &'static Case {
    static C: OnceLock<Case> = OnceLock::new();
    C.get_or_init(|| linearized(constant_speed()))
}

/// Hand model: collective lag zeta_0 (all blades together) and the free airframe's rotation
/// psi about the shaft axis k. Kinetic energy per blade with the hinge at offset e,
/// 1/2 [m e^2 (W + psi')^2 + 2 S e (W + psi')(W + psi' + zeta') + I (W + psi' + zeta')^2],
/// W = Omega, gives M_pz = N (S e + I), M_zz = N I; the centrifugal lag stiffness is
/// N e S Omega^2; M_pp = 1 / (k^T J^-1 k) for a couple about k on the whole aircraft
/// (inertia J about the c.g., rotor included). Returns (coupled, reactionless) in Hz.
fn hand_lag_frequencies(p: &Params) -> (f64, f64) {
    let r = &p.rotor;
    let a = &p.airframe;
    let n = r.blades as f64;
    // About the lag hinge (the flap-hinge moments moved inboard over the link).
    let e = r.lag_hinge_offset;
    let (s, i) = p.lag_hinge_moments();
    let k = nalgebra::Vector3::new(a.shaft_tilt.sin(), 0.0, -a.shaft_tilt.cos());
    let j = nalgebra::Matrix3::new(a.ixx, 0.0, -a.ixz, 0.0, a.iyy, 0.0, -a.ixz, 0.0, a.izz);
    let m_pp = 1.0 / k.dot(&(j.try_inverse().unwrap() * k));
    let (m_pz, m_zz, stiff) = (n * (s * e + i), n * i, n * e * s * r.omega.powi(2));
    let coupled = (stiff / (m_zz - m_pz * m_pz / m_pp)).sqrt() / (2.0 * PI);
    let reactionless = (e * s / i).sqrt() * r.omega / (2.0 * PI);
    (coupled, reactionless)
}

/// The lightly damped pole pair nearest `f` Hz with damping in (0.1, 0.45).
fn lag_pole_near(sys: &StateSpace, f: f64) -> f64 {
    poles(sys)
        .unwrap()
        .into_iter()
        .filter(|p| p.im > 0.0 && p.damping > 0.1 && p.damping < 0.45)
        .map(|p| p.natural_freq_hz)
        .min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs()))
        .unwrap()
}

fn collective_frf(sys: &StateSpace, out: &str, f: f64) -> faer::c64 {
    let r = freq_response(sys, &[f]).unwrap();
    r.value(
        0,
        sys.output_index(out).unwrap(),
        sys.input_index("collective").unwrap(),
    )
}

#[test]
fn lag_modes_match_the_hand_two_dof_model() {
    let c = case();
    let (coupled, reactionless) = hand_lag_frequencies(&c.params);
    // Hand values with the default data: 1.103 and 0.976 Hz.
    let f_c = lag_pole_near(&c.lin, coupled);
    let f_r = lag_pole_near(&c.lin, reactionless);
    eprintln!("collective lag + yaw: model {f_c:.4} Hz, hand {coupled:.4} Hz");
    eprintln!("reactionless lag: model {f_r:.4} Hz, hand {reactionless:.4} Hz");
    // The hand model has no aerodynamic lag stiffness/damping and rigid blades at zero
    // coning: a few per cent.
    assert!((f_c / coupled - 1.0).abs() < 0.03, "{f_c} vs {coupled}");
    assert!(
        (f_r / reactionless - 1.0).abs() < 0.015,
        "{f_r} vs {reactionless}"
    );
    assert!(
        f_c > f_r * 1.08,
        "the airframe's yaw raises the collective lag mode"
    );
}

#[test]
fn seat_sway_is_the_yaw_acceleration_times_the_seat_lever_arm() {
    // Near the lag mode the sway is rigid-body yaw at the seat: a_y = x_seat r_dot in
    // FRD, and the same in REP 103 (y and r both flip). A sign or frame error in either
    // output would show up as a ratio near -3.8 or far from 3.8.
    let c = case();
    let x_seat = c.params.airframe.pilot_seat[0];
    for f in [0.7, 1.05] {
        let ay = collective_frf(&c.lin, "accel_y", f);
        let rd = collective_frf(&c.lin, "ang_accel_z", f);
        let ratio = ay / rd;
        eprintln!(
            "{f} Hz: |accel_y| {:.1}, |ang_accel_z| {:.2}, ratio {:.3}{:+.3}j",
            ay.norm(),
            rd.norm(),
            ratio.re,
            ratio.im
        );
        assert!((ratio.re / x_seat - 1.0).abs() < 0.05, "{ratio}");
        assert!(ratio.im.abs() < 0.05 * x_seat, "{ratio}");
    }
}

/// Nonlinear outputs (REP 103: accel_y, ang_accel_z) after a collective step `u0`.
fn nonlinear(c: &Case, u0: f64, n: usize) -> Vec<[f64; 2]> {
    let mut m = Model::new(c.params.clone()).unwrap();
    m.trim = c.trim.controls;
    let l = *m.layout();
    let mut x = c.trim.state.clone();
    let mut rk = Rk4::new(l.len);
    let dt = c.trim.step_s;
    let u = Inceptors::from_array([u0, 0.0, 0.0, 0.0]);
    let mut d = vec![0.0; l.len];
    (0..n)
        .map(|k| {
            rk.step(&mut m, k as f64 * dt, dt, &mut x, &u).unwrap();
            m.derivative((k + 1) as f64 * dt, &x, &u, &mut d).unwrap();
            [-m.out.pilot_specific_force.y, -m.out.rigid_accel[5]]
        })
        .collect()
}

/// Linear outputs (accel_y, ang_accel_z) for a collective step, exact ZOH-free RK4.
fn linear(sys: &StateSpace, u0: f64, dt: f64, n: usize) -> Vec<[f64; 2]> {
    let (a, b, cm) = (sys.a(), sys.b(), sys.c());
    let ns = sys.n_states();
    let (oy, or) = (
        sys.output_index("accel_y").unwrap(),
        sys.output_index("ang_accel_z").unwrap(),
    );
    let f = |x: &[f64]| -> Vec<f64> {
        (0..ns)
            .map(|i| (0..ns).map(|j| a[(i, j)] * x[j]).sum::<f64>() + b[(i, 0)] * u0)
            .collect()
    };
    let mut x = vec![0.0; ns];
    (0..n)
        .map(|_| {
            let k1 = f(&x);
            let x2: Vec<f64> = (0..ns).map(|i| x[i] + 0.5 * dt * k1[i]).collect();
            let k2 = f(&x2);
            let x3: Vec<f64> = (0..ns).map(|i| x[i] + 0.5 * dt * k2[i]).collect();
            let k3 = f(&x3);
            let x4: Vec<f64> = (0..ns).map(|i| x[i] + dt * k3[i]).collect();
            let k4 = f(&x4);
            for i in 0..ns {
                x[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
            }
            let y = |o: usize| (0..ns).map(|j| cm[(o, j)] * x[j]).sum::<f64>();
            [y(oy), y(or)]
        })
        .collect()
}

fn rev_average(y: &[f64], w: usize) -> Vec<f64> {
    (w..y.len())
        .map(|k| y[k - w..k].iter().sum::<f64>() / w as f64)
        .collect()
}

#[test]
fn nonlinear_sway_after_a_collective_step_matches_the_linearization() {
    // 0.5 deg collective step, 6 revolutions (1.4 s: one and a half lag-mode cycles),
    // one-revolution means of the nonlinear perturbation against the linear model.
    let c = case();
    let n = 6 * c.trim.steps_per_rev;
    let u0 = 0.5f64.to_radians();
    let (base, pert) = (nonlinear(c, 0.0, n), nonlinear(c, u0, n));
    let lin = linear(&c.lin, u0, c.trim.step_s, n);
    let w = c.trim.steps_per_rev;
    for (o, name) in [(0, "accel_y"), (1, "ang_accel_z")] {
        let dn: Vec<f64> = (0..n).map(|k| pert[k][o] - base[k][o]).collect();
        let dl: Vec<f64> = lin.iter().map(|y| y[o]).collect();
        let (an, al) = (rev_average(&dn, w), rev_average(&dl, w));
        let rms = |v: &mut dyn Iterator<Item = f64>| {
            let (s, k) = v.fold((0.0, 0usize), |(s, k), e| (s + e * e, k + 1));
            (s / k as f64).sqrt()
        };
        let err = rms(&mut an.iter().zip(&al).map(|(a, b)| a - b));
        let scale = rms(&mut an.iter().copied());
        let peak = an.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        eprintln!(
            "{name}: peak {peak:.3} (per 0.5 deg), rms error / rms response {:.4}",
            err / scale
        );
        assert!(peak > 0.1, "{name} responds");
        assert!(err / scale < 0.05, "{name}: {}", err / scale);
    }
}

#[test]
fn the_sway_path_goes_through_airframe_yaw() {
    // With the airframe's yaw inertia 100x larger the collective lag mode decouples
    // (falls to the reactionless frequency) and the seat sway at 1.05 Hz nearly vanishes,
    // while the heave response is almost unchanged.
    let c = case();
    let mut p = constant_speed();
    p.airframe.izz *= 100.0;
    let stiff = linearized(p);
    let (coupled, reactionless) = hand_lag_frequencies(&stiff.params);
    assert!((coupled / reactionless - 1.0).abs() < 0.01);
    let ay = |s: &StateSpace| collective_frf(s, "accel_y", 1.05).norm();
    let az = |s: &StateSpace| collective_frf(s, "accel_z", 1.05).norm();
    eprintln!(
        "1.05 Hz: accel_y {:.1} -> {:.2}, accel_z {:.1} -> {:.1} (m/s^2)/rad",
        ay(&c.lin),
        ay(&stiff.lin),
        az(&c.lin),
        az(&stiff.lin)
    );
    assert!(ay(&stiff.lin) < 0.15 * ay(&c.lin));
    assert!((az(&stiff.lin) / az(&c.lin) - 1.0).abs() < 0.15);
}

#[test]
fn the_low_frequency_collective_coupling_needs_the_yaw_path() {
    // docs/closed_loop.md: with the full pilot on the passive torso (`--seat none`, nothing
    // behind the back: the default until issue 13) the collective loop crosses first near
    // 1.1 Hz, under nominal gearing; without airframe yaw only the 4 Hz bounce is left.
    // The reduced pilot (18 states, as `biopilot build --seat none` writes it): the
    // unreduced 132-state one made this test run for over 15 minutes on the shared machine.
    use biopilot::closed_loop::axis_margin;
    use biopilot::pilot::arms::ArmsConfig;
    use biopilot::pilot::coupled::{build_reduced, BuildOptions, PilotOptions};
    use biopilot::pilot::torso::Seat;
    let opts = BuildOptions {
        pilot: PilotOptions {
            seat: Seat::None,
            ..PilotOptions::default()
        },
        ..BuildOptions::default()
    };
    let pilot = build_reduced(&opts, &ArmsConfig::shipped().unwrap(), &mut |_| {})
        .unwrap()
        .file
        .model;
    let crit = |v: &StateSpace| {
        let m = axis_margin(v, &pilot, &[1.0; 4], "collective", (1.0, 20.0)).unwrap();
        (m.critical_gearing.unwrap(), m.critical_freq_hz.unwrap())
    };
    let mut p = constant_speed();
    p.airframe.izz *= 100.0;
    let (g0, f0) = crit(&case().lin);
    let (g1, f1) = crit(&linearized(p).lin);
    eprintln!("collective critical gearing {g0:.3} at {f0:.2} Hz; yaw x100: {g1:.3} at {f1:.2} Hz");
    // The first crossing without yaw is the bounce, above nominal gearing (1.21 at 3.93 Hz
    // with this pilot, 17 Dec 2026; 2.0 with the issue-6 lever).
    assert!(g0 < 1.0 && (0.9..1.3).contains(&f0));
    assert!(g1 > 1.0 && g1 > 2.0 * g0 && (3.0..5.0).contains(&f1));
    // The same vehicle turning the SA330's way (clockwise), pilot still in the right-hand
    // seat: the coupling closes the loop with the other sign and the crossing is the bounce.
    let mut q = constant_speed();
    q.rotor.rotation = RotationSense::Clockwise;
    let (g2, f2) = crit(&linearized(q).lin);
    eprintln!("clockwise: {g2:.3} at {f2:.2} Hz");
    assert!(g2 > 1.0 && g2 > 2.0 * g0 && (3.0..5.0).contains(&f2));
}

#[test]
fn the_slow_yaw_collective_mode_is_damped_with_the_seated_pilot() {
    // With the SA330's clockwise rotor (the default, rotor speed free, M1 damper) the same
    // path closes through the pilot's collective with the other sign, and the crossing moves
    // from ~1.1 Hz to ~0.3 Hz: with the issue-6 pilot (passive torso, nothing behind the
    // back, old lever) the closed loop (all axes at nominal gearing) had a pole pair near
    // 0.29 Hz, stable at a collective gearing of 0.6 and unstable at 1.0 (re +0.30 1/s,
    // critical gearing 0.71; measured on the merge of issues 14 and 15, 17 Dec 2026). The
    // seated pilot of issue 13 (postural stiffness, backrest, harness, lever along the
    // forearm) does not rock at those frequencies, and the pair is damped at both gearings.
    // With the yaw inertia x 100 the path is gone either way.
    use biopilot::closed_loop::{default_pilot, default_vehicle, linear::poles_at};
    let pilot = default_pilot().model;
    let slow = |v: &StateSpace, g: f64| {
        poles_at(v, &pilot, &[1.0; 4], 0, g)
            .unwrap()
            .into_iter()
            .filter(|q| q.im > 0.0 && (0.2..0.5).contains(&q.natural_freq_hz))
            .map(|q| (q.natural_freq_hz, q.re))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    };
    let v = default_vehicle().unwrap().model;
    let (s06, s10) = (slow(&v, 0.6), slow(&v, 1.0));
    let mut p = Params::default();
    p.airframe.izz *= 100.0;
    let stiff = slow(&linearized(p).lin, 1.0);
    eprintln!("slow collective pairs: G 0.6 {s06:?}; G 1 {s10:?}; yaw x100 {stiff:?}");
    for (g, s) in [(0.6, s06), (1.0, s10), (1.0, stiff)] {
        assert!(
            s.is_none_or(|(_, re)| re < 0.0),
            "G {g}: slow pair {s:?} not damped"
        );
    }
}

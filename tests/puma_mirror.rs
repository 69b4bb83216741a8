//! Rotation sense: the same aircraft turning the other way and mirrored in its x-z
//! plane (`Params::mirrored`: rotor sense, every y position and lateral mode-shape
//! component, the seats with them, fin incidence) trims to the mirrored controls and
//! attitude and answers mirrored inputs with mirrored responses: longitudinal
//! quantities equal, lateral ones (v, p, r, phi, psi, lateral seat force) opposite.
//! The model is exactly mirror-symmetric, so the check is to round-off, not a tolerance.
use biopilot::vehicle::layout::{P, PHI, POS, U};
use biopilot::vehicle::*;

/// The mirror image of a state: lateral rigid-body states negated; blade (azimuth from
/// aft in the sense of rotation), inflow, unsteady-lift, servo (blade pitch in azimuth
/// form), modal (the shapes are mirrored with the aircraft) and drive states unchanged.
fn mirror_state(x: &[f64]) -> Vec<f64> {
    let mut y = x.to_vec();
    for k in [U + 1, P, P + 2, PHI, PHI + 2, POS + 1] {
        y[k] = -y[k];
    }
    y
}

/// Channels recorded: u v w p q r phi theta psi, pilot-seat specific force x y z, rotor
/// speed, tail-rotor thrust along +y (body), main-rotor torque, first two modal coordinates
/// (lateral tail-boom bending, vertical), and the sign each takes in the mirror.
const SIGN: [f64; 17] = [
    1.0, -1.0, 1.0, -1.0, 1.0, -1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0,
];
const LATERAL: [usize; 6] = [1, 3, 5, 6, 8, 10];

/// Inputs staggered in time: collective at 0.05 s, lateral cyclic at 0.3 s, pedals at
/// 0.55 s, longitudinal cyclic at 0.8 s; `lat` = +1 or -1 (mirrored: lateral axes negated).
fn inputs(k: usize, lat: f64) -> Inceptors {
    let on = |t0: f64| if k as f64 * 1e-3 >= t0 { 1.0 } else { 0.0 };
    Inceptors {
        collective: 0.01 * on(0.05),
        cyclic_lateral: lat * 0.01 * on(0.3),
        pedals: lat * 0.01 * on(0.55),
        cyclic_longitudinal: 0.01 * on(0.8),
    }
}

fn run(p: &Params, c: Swashplate, x0: &[f64], lat: f64, steps: usize) -> Vec<[f64; 17]> {
    let mut m = Model::new(p.clone()).unwrap();
    m.trim = c;
    let l = *m.layout();
    let mut x = x0.to_vec();
    let mut rk = Rk4::new(l.len);
    let sense = p.rotor.rotation.sign();
    (0..steps)
        .map(|k| {
            rk.step(&mut m, k as f64 * 1e-3, 1e-3, &mut x, &inputs(k, lat))
                .unwrap();
            let o = m.out;
            let f = o.pilot_specific_force;
            [
                x[U],
                x[U + 1],
                x[U + 2],
                x[P],
                x[P + 1],
                x[P + 2],
                x[PHI],
                x[PHI + 1],
                x[PHI + 2],
                f.x,
                f.y,
                f.z,
                x[l.rotor_speed()],
                sense * o.tail_thrust,
                o.torque,
                x[l.eta(0)],
                x[l.eta(1)],
            ]
        })
        .collect()
}

#[test]
fn mirrored_rotor_gives_mirrored_trim_and_responses() {
    let p = Params::default();
    assert_eq!(p.rotor.rotation, params::RotationSense::Clockwise);
    let q = p.mirrored();
    assert_eq!(q.rotor.rotation, params::RotationSense::Anticlockwise);
    assert_eq!(q.airframe.pilot_seat[1], -p.airframe.pilot_seat[1]);
    let (ta, tb) = (trim(0.0, &p).unwrap(), trim(0.0, &q).unwrap());
    // The two Newton iterations start from mirror-symmetric guesses; their forward-difference
    // Jacobians are not mirror images (a +h roll step is the mirror of a -h one), so the
    // trims agree to the Newton convergence (< 1e-6 rad), well inside the 2e-3 m/s^2 residual.
    let close = |a: f64, b: f64, what: &str| {
        eprintln!("trim {what}: {a:.12} vs {b:.12}");
        assert!((a - b).abs() < 1e-5 * (1.0 + a.abs()), "{what}: {a} vs {b}");
    };
    close(ta.controls.theta_0, tb.controls.theta_0, "theta_0");
    close(ta.controls.theta_1s, tb.controls.theta_1s, "theta_1s");
    // In azimuth form (psi in the sense of rotation) the swashplate is the same.
    close(ta.controls.theta_1c, tb.controls.theta_1c, "theta_1c");
    close(ta.controls.theta_tail, tb.controls.theta_tail, "theta_tail");
    close(ta.attitude.theta, tb.attitude.theta, "pitch");
    close(ta.attitude.phi, -tb.attitude.phi, "roll");
    close(
        ta.tail_thrust_n * 1e-3,
        tb.tail_thrust_n * 1e-3,
        "tail thrust, kN",
    );
    close(
        ta.drive.engine_torque_nm * 1e-3,
        tb.drive.engine_torque_nm * 1e-3,
        "engine torque, kN m",
    );
    assert_eq!(mirror_state(&ta.state).len(), tb.state.len());
    // The clockwise SA330's tail rotor pushes left (above the c.g.): it hovers rolled
    // right, right side low (the mirror of the US types' left skid low).
    assert!(
        ta.tail_thrust_n > 0.0 && ta.attitude.phi > 0.02,
        "hover roll {}",
        ta.attitude.phi
    );
    // The mirrored model from the mirror image of the original's trim state.
    let n = 1200;
    let ya = run(&p, ta.controls, &ta.state, 1.0, n);
    let yb = run(&q, ta.controls, &mirror_state(&ta.state), -1.0, n);
    let (mut err, mut peak, mut size) = ([0.0f64; 17], [0.0f64; 17], [0.0f64; 17]);
    for (a, b) in ya.iter().zip(&yb) {
        for c in 0..17 {
            err[c] = err[c].max((a[c] - SIGN[c] * b[c]).abs());
            peak[c] = peak[c].max((a[c] - ya[0][c]).abs());
            size[c] = size[c].max(a[c].abs());
        }
    }
    for c in 0..17 {
        eprintln!(
            "ch {c}: err {:.3e} response {:.3e} size {:.3e}",
            err[c], peak[c], size[c]
        );
        assert!(
            err[c] <= 1e-9 * (size[c] + 1e-3),
            "channel {c} not mirrored ({} vs size {})",
            err[c],
            size[c]
        );
    }
    // The lateral responses are not trivially zero.
    for c in LATERAL {
        assert!(
            peak[c] > 1e-3,
            "channel {c}: no lateral response ({})",
            peak[c]
        );
    }
}

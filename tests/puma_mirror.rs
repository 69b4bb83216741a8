//! Rotation sense: the same aircraft turning the other way and mirrored in its x-z
//! plane (`Params::mirrored`) trims to the mirrored controls and attitude and
//! answers mirrored inputs with mirrored responses: longitudinal quantities equal,
//! lateral ones (v, p, r, phi, lateral seat force) opposite.
use biopilot::vehicle::layout::{P, PHI, U};
use biopilot::vehicle::*;

/// The mirror image of a state: lateral rigid-body states negated; blade, inflow, servo
/// (blade pitch in azimuth form: the same in the mirror), modal and drive states unchanged.
fn mirror_state(l: &layout::Layout, x: &[f64]) -> Vec<f64> {
    let mut y = x.to_vec();
    for k in [U + 1, P, P + 2, PHI, PHI + 2, layout::POS + 1] {
        y[k] = -y[k];
    }
    y
}

fn run(p: &Params, c: Swashplate, x0: &[f64], u: Inceptors, steps: usize) -> Vec<Vec<f64>> {
    let mut m = Model::new(p.clone()).unwrap();
    m.trim = c;
    let l = *m.layout();
    let mut x = x0.to_vec();
    let mut rk = Rk4::new(l.len);
    let mut out = Vec::new();
    for k in 0..steps {
        rk.step(&mut m, k as f64 * 1e-3, 1e-3, &mut x, &u).unwrap();
        let f = m.out.pilot_specific_force;
        out.push(vec![
            x[U],
            x[U + 1],
            x[U + 2],
            x[P],
            x[P + 1],
            x[P + 2],
            x[PHI],
            x[PHI + 1],
            f.x,
            f.y,
            f.z,
            x[l.rotor_speed()],
        ]);
    }
    out
}

#[test]
fn mirrored_rotor_gives_mirrored_trim_and_responses() {
    let p = Params::default();
    assert_eq!(p.rotor.rotation, params::RotationSense::Clockwise);
    let q = p.mirrored();
    let (ta, tb) = (trim(0.0, &p).unwrap(), trim(0.0, &q).unwrap());
    let close = |a: f64, b: f64, what: &str| {
        assert!((a - b).abs() < 2e-4, "{what}: {a} vs {b}");
    };
    close(ta.controls.theta_0, tb.controls.theta_0, "theta_0");
    close(ta.controls.theta_1s, tb.controls.theta_1s, "theta_1s");
    // In azimuth form (psi in the sense of rotation) the swashplate is the same.
    close(ta.controls.theta_1c, tb.controls.theta_1c, "theta_1c");
    close(ta.controls.theta_tail, tb.controls.theta_tail, "theta_tail");
    close(ta.attitude.theta, tb.attitude.theta, "pitch");
    close(ta.attitude.phi, -tb.attitude.phi, "roll");
    assert!(ta.attitude.phi.abs() > 0.02, "hover roll to balance the tail rotor");
    // Mirrored inputs: collective and longitudinal as they are, lateral and pedals negated.
    let sign = [1.0, 1.0, 1.0, -1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0, 1.0, 1.0];
    let lateral = [1, 3, 5, 6, 9];
    for (name, u, um) in [
        (
            "collective",
            Inceptors {
                collective: 0.01,
                ..Default::default()
            },
            Inceptors {
                collective: 0.01,
                ..Default::default()
            },
        ),
        (
            "lateral cyclic",
            Inceptors {
                cyclic_lateral: 0.01,
                ..Default::default()
            },
            Inceptors {
                cyclic_lateral: -0.01,
                ..Default::default()
            },
        ),
    ] {
        // The mirrored model from the mirror image of the original's trim state.
        let l = layout::Layout::new(&p);
        let cm = ta.controls;
        let ya = run(&p, ta.controls, &ta.state, u, 1500);
        let yb = run(&q, cm, &mirror_state(&l, &ta.state), um, 1500);
        let (mut err, mut peak) = ([0.0f64; 12], [0.0f64; 12]);
        for (a, b) in ya.iter().zip(&yb) {
            for c in 0..12 {
                err[c] = err[c].max((a[c] - sign[c] * b[c]).abs());
                peak[c] = peak[c].max((a[c] - ya[0][c]).abs());
            }
        }
        for c in 0..12 {
            eprintln!("{name} ch {c}: err {:.3e} peak {:.3e}", err[c], peak[c]);
            assert!(
                err[c] <= 1e-8 * (peak[c] + ya[0][c].abs() + 1e-3),
                "{name}: channel {c} not mirrored ({} vs peak {})",
                err[c],
                peak[c]
            );
        }
        // The lateral response is not trivially zero.
        assert!(lateral.iter().any(|&c| peak[c] > 1e-3), "{name}: no lateral response");
    }
}

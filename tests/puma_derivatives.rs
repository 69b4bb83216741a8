//! `vehicle::derivatives` (residualized linearization) against finite differences on
//! the nonlinear model: the airframe held at the perturbed state, the rotor integrated
//! to its periodic steady state, the free accelerations averaged over a revolution
//! (`vehicle::held_accelerations`; no multiblade transform, no azimuth averaging of
//! Jacobians, no residualization). Hover, SCAS off.
use biopilot::vehicle::layout::{P, U};
use biopilot::vehicle::*;

#[test]
fn residualized_derivatives_match_finite_differences_of_the_nonlinear_model() {
    let mut p = Params::default();
    p.scas.enabled = false;
    let t = trim(0.0, &p).unwrap();
    let opt = LinearizeOptions {
        azimuth_samples: 8,
        ..Default::default()
    };
    let d = derivatives(&t, &p, &opt).unwrap();
    eprintln!("{}", serde_json::to_string_pretty(&d).unwrap());
    let revs = 10;
    // (state index in the layout, derivative column, step)
    let states = [(U, 0, 1.0), (U + 1, 1, 1.0), (U + 2, 2, 0.5), (P, 3, 0.02), (P + 1, 4, 0.02), (P + 2, 5, 0.02)];
    let mut checked = 0;
    let mut report = Vec::new();
    for (idx, col, h) in states {
        let plus = held_accelerations(&p, &t, &[(idx, h)], [0.0; 4], revs).unwrap();
        let minus = held_accelerations(&p, &t, &[(idx, -h)], [0.0; 4], revs).unwrap();
        for row in 0..6 {
            let fd = (plus[row] - minus[row]) / (2.0 * h);
            report.push((row, col, d.a[row][col], fd));
        }
    }
    for (k, h) in [0.005, 0.005, 0.005, 0.005].iter().enumerate() {
        let mut c = [0.0; 4];
        c[k] = *h;
        let plus = held_accelerations(&p, &t, &[], c, revs).unwrap();
        c[k] = -h;
        let minus = held_accelerations(&p, &t, &[], c, revs).unwrap();
        for row in 0..6 {
            let fd = (plus[row] - minus[row]) / (2.0 * h);
            report.push((row, 8 + k, d.b[row][k], fd));
        }
    }
    let names = ["u", "v", "w", "p", "q", "r", "phi", "theta", "th0", "th1s", "th1c", "th0T"];
    let rows = ["u_dot", "v_dot", "w_dot", "p_dot", "q_dot", "r_dot"];
    // The derivatives that carry the hover dynamics: each within 15 % of its finite
    // difference (the residualization also lets the elastic modes deflect and the
    // rotor speed droop, which the held evaluation does not).
    let key = [
        (0, 0), (2, 2), (4, 0), (4, 4), (3, 1), (3, 3), (5, 5), (1, 1), (0, 4), (3, 4),
        (2, 8), (4, 9), (3, 10), (5, 11), (0, 9), (1, 10),
    ];
    for (row, col, lin, fd) in &report {
        let is_key = key.contains(&(*row, *col));
        eprintln!(
            "{:>6}/{:<5} residualized {lin:>12.5e}  finite difference {fd:>12.5e}{}",
            rows[*row],
            names[*col],
            if is_key { "  *" } else { "" }
        );
        if is_key {
            assert!(
                (lin - fd).abs() < 0.15 * fd.abs().max(1e-3),
                "{}/{}: residualized {lin} vs finite difference {fd}",
                rows[*row],
                names[*col]
            );
            checked += 1;
        }
    }
    assert_eq!(checked, key.len());
    // Modes: the hover has the heave subsidence at Z_w (first-order, decoupled).
    let heave = d
        .modes
        .iter()
        .find(|m| m.name == "heave subsidence")
        .expect("heave subsidence");
    assert!((heave.re / d.a[2][2] - 1.0).abs() < 0.1);
}

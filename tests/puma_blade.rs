//! Rotating-blade frequencies against the analytic values of a rigid
//! articulated blade on a fixed hub turning at constant speed (no aerodynamics,
//! no gravity): flap nu_beta^2 = 1 + e S/I (+ K_beta/(I Omega^2)) about the flap
//! hinge, lag nu_zeta^2 = e_lag S_lag/I_lag about the lag hinge (moments moved
//! inboard over the link); lag damper decay rate sigma = C_zeta / (2 I_lag).
use biopilot::vehicle::*;

fn vacuum() -> Params {
    Params {
        aerodynamics: false,
        gravity: false,
        ..Params::default()
    }
}

/// Integrates with the hub held and returns samples of state `idx`.
fn run(p: Params, idx: fn(&layout::Layout) -> usize, x0: f64, t_end: f64, dt: f64) -> Vec<f64> {
    let mut m = Model::new(p).unwrap();
    m.hold_airframe = true;
    let l = *m.layout();
    let mut x = vec![0.0; l.len];
    x[l.rotor_speed()] = m.params().rotor.omega;
    x[l.engine_speed()] = m.params().rotor.omega;
    x[idx(&l)] = x0;
    let mut rk = Rk4::new(l.len);
    let n = (t_end / dt) as usize;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        out.push(x[idx(&l)]);
        rk.step(&mut m, k as f64 * dt, dt, &mut x, &Inceptors::default())
            .unwrap();
    }
    out
}

/// Mean period from upward zero crossings (linear interpolation).
fn frequency(y: &[f64], dt: f64) -> f64 {
    let mut t = Vec::new();
    for k in 1..y.len() {
        if y[k - 1] < 0.0 && y[k] >= 0.0 {
            t.push((k - 1) as f64 * dt + dt * (-y[k - 1]) / (y[k] - y[k - 1]));
        }
    }
    assert!(t.len() >= 3, "too few crossings");
    (t.len() - 1) as f64 / (t[t.len() - 1] - t[0])
}

#[test]
fn flap_frequency_matches_hinge_offset_theory() {
    let p = vacuum();
    let om = p.rotor.omega;
    let expect = p.flap_frequency_ratio_sq().sqrt() * om / (2.0 * std::f64::consts::PI);
    let y: Vec<f64> = run(p, |l| l.beta(0), 0.01, 3.0, 1e-3)
        .iter()
        .map(|v| v - 0.0)
        .collect();
    let f = frequency(&y, 1e-3);
    assert!(
        (f / expect - 1.0).abs() < 2e-3,
        "flap {f} Hz vs {expect} Hz"
    );
    // The research Puma's blade (M1): 1.030 /rev.
    assert!((Params::default().flap_frequency_ratio_sq().sqrt() - 1.030).abs() < 1e-3);
}

#[test]
fn lag_frequency_and_damper_decay_match_theory() {
    let mut p = vacuum();
    p.rotor.lag_damper = 0.0;
    let om = p.rotor.omega;
    let nu2 = p.lag_frequency_ratio_sq();
    let expect = nu2.sqrt() * om / (2.0 * std::f64::consts::PI);
    let y = run(p, |l| l.zeta(0), 0.01, 6.0, 1e-3);
    let f = frequency(&y, 1e-3);
    assert!((f / expect - 1.0).abs() < 2e-3, "lag {f} Hz vs {expect} Hz");

    // With the damper: envelope decays as exp(-C t / (2 I)).
    let p = vacuum();
    let sigma = p.rotor.lag_damper / (2.0 * p.lag_hinge_moments().1);
    let y = run(p, |l| l.zeta(0), 0.01, 3.0, 1e-3);
    let peaks: Vec<(usize, f64)> = (1..y.len() - 1)
        .filter(|&k| y[k] > y[k - 1] && y[k] >= y[k + 1] && y[k] > 0.0)
        .map(|k| (k, y[k]))
        .collect();
    assert!(peaks.len() >= 2);
    let (k0, a0) = peaks[0];
    let (k1, a1) = peaks[1];
    let measured = (a0 / a1).ln() / ((k1 - k0) as f64 * 1e-3);
    assert!(
        (measured / sigma - 1.0).abs() < 0.02,
        "decay {measured} vs {sigma}"
    );
}

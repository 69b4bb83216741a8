//! `vehicle::derivatives` (static residualization of the multiblade, azimuth-averaged
//! linearization) against finite differences on the nonlinear model that hold the same
//! things (`vehicle::quasi_static_accelerations`: rigid body held at the perturbed state
//! with a prescribed acceleration, everything else integrated to its periodic steady
//! state, fixed point on the acceleration; no linearization, no multiblade transform,
//! no azimuth averaging). Hover, SCAS off; the rotor speed governed (the default model)
//! and held (the constant-speed model), which differ most in the yaw damping N_r.
use biopilot::vehicle::layout::{P, U};
use biopilot::vehicle::*;

const ROWS: [&str; 6] = ["u_dot", "v_dot", "w_dot", "p_dot", "q_dot", "r_dot"];
const COLS: [&str; 10] = ["u", "v", "w", "p", "q", "r", "th0", "th1s", "th1c", "th0T"];
const REVS: usize = 8;

/// Column `col` (0..6: u..r, 6..10: blade pitches) by central differences.
fn fd_column(p: &Params, t: &Trim, col: usize) -> [f64; 6] {
    let (plus, minus, h) = if col < 6 {
        let idx = [U, U + 1, U + 2, P, P + 1, P + 2][col];
        let h = if col < 3 { 0.5 } else { 0.01 };
        (
            quasi_static_accelerations(p, t, &[(idx, h)], [0.0; 4], REVS).unwrap(),
            quasi_static_accelerations(p, t, &[(idx, -h)], [0.0; 4], REVS).unwrap(),
            h,
        )
    } else {
        let h = 0.005;
        let mut c = [0.0; 4];
        c[col - 6] = h;
        let plus = quasi_static_accelerations(p, t, &[], c, REVS).unwrap();
        c[col - 6] = -h;
        let minus = quasi_static_accelerations(p, t, &[], c, REVS).unwrap();
        (plus, minus, h)
    };
    std::array::from_fn(|r| (plus[r] - minus[r]) / (2.0 * h))
}

fn residualized(d: &Derivatives, row: usize, col: usize) -> f64 {
    if col < 6 {
        d.a[row][col]
    } else {
        d.b[row][col - 6]
    }
}

/// Compares the columns `cols`; returns the worst error relative to the column's scale
/// (largest |entry| of that column over the rows of one kind: forces or moments).
fn compare(p: &Params, cols: &[usize], label: &str) -> (Derivatives, Vec<[f64; 6]>, f64) {
    let t = trim(0.0, p).unwrap();
    let opt = LinearizeOptions {
        azimuth_samples: 8,
        ..Default::default()
    };
    let d = derivatives(&t, p, &opt).unwrap();
    let mut worst: f64 = 0.0;
    let mut fds = Vec::new();
    for &col in cols {
        let fd = fd_column(p, &t, col);
        for half in [0..3, 3..6] {
            let scale = half.clone().map(|r| fd[r].abs()).fold(0.0, f64::max);
            for r in half {
                let lin = residualized(&d, r, col);
                let e = (lin - fd[r]).abs() / scale;
                eprintln!(
                    "{label} {:>5}/{:<4} residualized {lin:>12.5e}  finite difference {:>12.5e}  err/scale {e:.4}",
                    ROWS[r], COLS[col], fd[r]
                );
                worst = worst.max(e);
            }
        }
        fds.push(fd);
    }
    (d, fds, worst)
}

#[test]
fn residualized_derivatives_match_quasi_static_finite_differences() {
    let mut p = Params::default();
    p.scas.enabled = false;
    // Rotor speed governed: every stability column and every control column.
    let all: Vec<usize> = (0..10).collect();
    let (d, fd, worst) = compare(&p, &all, "governed");
    assert_eq!(d.rotor_speed, "governed");
    eprintln!("governed: worst error {worst:.4} of the column scale");
    // What is left is the time-invariant approximation, not the method: the residualized
    // model comes from the azimuth-averaged linearization (constant coefficients), while
    // the finite differences average the periodic rotor's response, which also holds the
    // mean of products of its 2/rev and 4/rev coefficient harmonics (a four-bladed rotor
    // in multiblade coordinates is periodic at 4/rev, its differential modes at 2/rev).
    // Measured: the finite differences change by < 5e-4 of the scale from 8 to 16 and 32
    // settling revolutions, the linearization by < 1e-4 from 8 to 16 azimuths; the largest
    // difference, 3.2 % of the column scale, is the gyroscopic cross-coupling p_dot/q, the
    // direct terms (X_u, Z_w, L_p, M_q, N_r, control) within 1.4 %.
    assert!(worst < 0.04, "governed: worst error {worst}");
    // The rotor speed held (constant-speed model): the yaw-rate column and the collective
    // and tail-rotor control columns, where the drive matters.
    let mut q = p.clone();
    q.drive.enabled = false;
    let (dh, fdh, worst_h) = compare(&q, &[5, 6, 9], "held");
    assert_eq!(dh.rotor_speed, "held");
    eprintln!("held: worst error {worst_h:.4} of the column scale");
    assert!(worst_h < 0.04, "held: worst error {worst_h}");
    // Quasi-statically the rotor speed's freedom does not change the yaw damping: in the
    // steady state the whole change of rotor torque reaches the airframe either way (held:
    // as the reaction that keeps the speed; governed: through the engine mounts once the
    // governor has settled on its droop law, the speed off by the droop's few 1e-4). The
    // free rotor speed matters dynamically (the drive and governor modes, docs/puma.md,
    // "Linearization"), which a quasi-static derivative leaves out. Both methods agree.
    let (nr_g, nr_h) = (d.a[5][5], dh.a[5][5]);
    eprintln!(
        "N_r (r_dot/r): governed {nr_g:.4}, held {nr_h:.4}; finite differences {:.4}, {:.4}",
        fd[5][5], fdh[0][5]
    );
    assert!((nr_h / nr_g - 1.0).abs() < 0.01, "{nr_h} vs {nr_g}");
    assert!((fdh[0][5] / fd[5][5] - 1.0).abs() < 0.01);
    // Modes: the hover has the heave subsidence near Z_w (first-order, decoupled).
    let heave = d
        .modes
        .iter()
        .find(|m| m.name == "heave subsidence")
        .expect("heave subsidence");
    assert!((heave.re / d.a[2][2] - 1.0).abs() < 0.1);
}

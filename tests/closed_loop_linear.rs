//! The coupled linear analysis against hand-built loops with closed-form answers: the sign of
//! the loop (u = G theta, characteristic equation det(I - G P V) = 0), the critical gearing and
//! frequency, the root locus, and the MIMO characteristic-loci margin.
use biopilot::closed_loop::{axis_margin, closed_loop, mimo, track_mode};
use biopilot::lti::{poles, Port, StateSpace, TimeDomain};
use faer::Mat;

/// k / (s + 1)^3 in controllable canonical form, as a vehicle from `input` to `output`.
fn cubic(k: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    // (s+1)^3 = s^3 + 3 s^2 + 3 s + 1.
    let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
        (0, 0) | (0, 1) => -3.0,
        (0, 2) => -1.0,
        (1, 0) | (2, 1) => 1.0,
        _ => 0.0,
    });
    let b = Mat::from_fn(3, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
    let c = Mat::from_fn(1, 3, |_, j| if j == 2 { k } else { 0.0 });
    (a, b, c)
}

fn siso_vehicle(k: f64) -> StateSpace {
    let (a, b, c) = cubic(k);
    StateSpace::new(
        a,
        b,
        c,
        Mat::zeros(1, 1),
        vec![Port::new("collective", "rad")],
        vec![Port::new("accel_z", "m/s^2")],
        TimeDomain::Continuous,
    )
    .unwrap()
}

fn gain_pilot(d: Mat<f64>, inputs: &[&str], outputs: &[&str]) -> StateSpace {
    StateSpace::gain(
        d,
        inputs.iter().map(|n| Port::new(*n, "m/s^2")).collect(),
        outputs.iter().map(|n| Port::new(*n, "rad")).collect(),
        TimeDomain::Continuous,
    )
    .unwrap()
}

fn max_re(sys: &StateSpace) -> f64 {
    poles(sys)
        .unwrap()
        .iter()
        .map(|p| p.re)
        .fold(f64::MIN, f64::max)
}

const BAND: (f64, f64) = (0.01, 20.0);
/// (s+1)^3 + G = 0 reaches the imaginary axis at G = 8, w = sqrt(3).
const W_CRIT_HZ: f64 = 0.275_664_447_710_896_3; // sqrt(3) / (2 pi)

#[test]
fn pilot_opposing_the_vehicle_goes_unstable_at_gearing_eight() {
    // P = -1: the pilot pushes against the acceleration (the hand lags), so the loop is
    // 1 + G/(s+1)^3 = 0: stabilizing at low frequency, unstable at G = 8 (Routh: 3*3 = 1 + G).
    let v = siso_vehicle(1.0);
    let p = gain_pilot(
        Mat::from_fn(1, 1, |_, _| -1.0),
        &["accel_z"],
        &["collective"],
    );
    let m = axis_margin(&v, &p, &[1.0; 4], "collective", BAND).unwrap();
    let gc = m.critical_gearing.unwrap();
    assert!((gc - 8.0).abs() < 1e-6, "critical gearing {gc}");
    assert!((m.critical_freq_hz.unwrap() - W_CRIT_HZ).abs() < 1e-6);
    assert!((m.gain_margin.unwrap() - 8.0).abs() < 1e-6);
    // Closed-loop poles agree: stable just below, unstable just above.
    let below = closed_loop(&v, &p, &[7.9, 1.0, 1.0, 1.0]).unwrap();
    let above = closed_loop(&v, &p, &[8.1, 1.0, 1.0, 1.0]).unwrap();
    assert!(max_re(&below) < 0.0 && max_re(&above) > 0.0);
    // At gearing 2 the margin halves.
    let m2 = axis_margin(&v, &p, &[2.0, 1.0, 1.0, 1.0], "collective", BAND).unwrap();
    assert!((m2.gain_margin.unwrap() - 4.0).abs() < 1e-6);
}

#[test]
fn pilot_aiding_the_vehicle_diverges_statically_at_gearing_one() {
    // P = +1: 1 - G/(s+1)^3 = 0 has a real root at s = G^(1/3) - 1: unstable for G > 1,
    // and its complex roots never cross (cos 120 deg < 0), so no crossover in the band.
    let v = siso_vehicle(1.0);
    let p = gain_pilot(
        Mat::from_fn(1, 1, |_, _| 1.0),
        &["accel_z"],
        &["collective"],
    );
    let m = axis_margin(&v, &p, &[1.0; 4], "collective", BAND).unwrap();
    assert_eq!(m.critical_gearing, None);
    let cl = closed_loop(&v, &p, &[1.1, 1.0, 1.0, 1.0]).unwrap();
    let expect = 1.1f64.cbrt() - 1.0;
    assert!(
        (max_re(&cl) - expect).abs() < 1e-9,
        "{} vs {expect}",
        max_re(&cl)
    );
    let cl = closed_loop(&v, &p, &[0.9, 1.0, 1.0, 1.0]).unwrap();
    assert!(max_re(&cl) < 0.0);
}

#[test]
fn root_locus_follows_the_closed_form_roots() {
    // Roots of (s+1)^3 + G: s = -1 + G^(1/3) e^(+-i pi/3) (the pair that crosses).
    let v = siso_vehicle(1.0);
    let p = gain_pilot(
        Mat::from_fn(1, 1, |_, _| -1.0),
        &["accel_z"],
        &["collective"],
    );
    let gs = [1.0, 4.0, 8.0, 12.0];
    let locus = track_mode(&v, &p, &[1.0; 4], 0, (8.0, W_CRIT_HZ), &gs, 0.25).unwrap();
    assert_eq!(locus.len(), gs.len());
    for l in &locus {
        let r = l.gearing.cbrt();
        let (re, im) = (-1.0 + r * 0.5, r * 3f64.sqrt() / 2.0);
        assert!(
            (l.re - re).abs() < 1e-8 && (l.im - im).abs() < 1e-8,
            "{l:?}"
        );
    }
}

#[test]
fn root_locus_walks_down_to_gearing_zero_exactly() {
    // Walking from g_crit down to 0 in n equal steps, g + (0 - g) * n / n rounds to
    // -5.6e-17 for g = 0.47835933800343217 (n = 20), which the gearing check rejected
    // (`bounce --gearing 0:3:7`). The locus at 0 must be the open-loop pole s = -1 (triple
    // root of (s+1)^3; continuation lands on one of its numerically split copies).
    let v = siso_vehicle(1.0);
    let p = gain_pilot(
        Mat::from_fn(1, 1, |_, _| -1.0),
        &["accel_z"],
        &["collective"],
    );
    for g0 in [
        0.47835933800343217_f64,
        1.879768072303185,
        3.989047195295971,
    ] {
        let r = g0.cbrt();
        let start = (g0, r * 3f64.sqrt() / 2.0 / (2.0 * std::f64::consts::PI));
        let locus = track_mode(&v, &p, &[1.0; 4], 0, start, &[0.0, g0], g0 / 20.0).unwrap();
        assert_eq!(locus[0].gearing, 0.0);
        assert!(
            (locus[0].re + 1.0).abs() < 1e-4 && locus[0].im.abs() < 1e-4,
            "{:?}",
            locus[0]
        );
    }
}

/// Two-axis vehicle: cyclic_longitudinal -> accel_x and cyclic_lateral -> accel_y, each
/// k_i/(s+1)^3, mixed by a rotation R (outputs) so each input moves both accelerations.
fn cyclic_vehicle(k: [f64; 2], angle: f64) -> StateSpace {
    let (a1, b1, _) = cubic(1.0);
    let mut a = Mat::<f64>::zeros(6, 6);
    let mut b = Mat::<f64>::zeros(6, 2);
    for i in 0..3 {
        for j in 0..3 {
            a[(i, j)] = a1[(i, j)];
            a[(3 + i, 3 + j)] = a1[(i, j)];
        }
        b[(i, 0)] = b1[(i, 0)];
        b[(3 + i, 1)] = b1[(i, 0)];
    }
    let (s, c) = angle.sin_cos();
    let mut cm = Mat::<f64>::zeros(2, 6);
    // y = R diag(k) [x1_out; x2_out]
    cm[(0, 2)] = c * k[0];
    cm[(0, 5)] = -s * k[1];
    cm[(1, 2)] = s * k[0];
    cm[(1, 5)] = c * k[1];
    // Inputs rotated by R^T so that V = R diag R^T (eigenvalues k_i/(s+1)^3):
    // column j of B R^T = sum_k B[:, k] R[j, k].
    let mut brt = Mat::<f64>::zeros(6, 2);
    for i in 0..6 {
        brt[(i, 0)] = c * b[(i, 0)] - s * b[(i, 1)];
        brt[(i, 1)] = s * b[(i, 0)] + c * b[(i, 1)];
    }
    StateSpace::new(
        a,
        brt,
        cm,
        Mat::zeros(2, 2),
        vec![
            Port::new("cyclic_longitudinal", "rad"),
            Port::new("cyclic_lateral", "rad"),
        ],
        vec![Port::new("accel_x", "m/s^2"), Port::new("accel_y", "m/s^2")],
        TimeDomain::Continuous,
    )
    .unwrap()
}

fn cyclic_pilot() -> StateSpace {
    gain_pilot(
        Mat::from_fn(2, 2, |i, j| if i == j { -1.0 } else { 0.0 }),
        &["accel_x", "accel_y"],
        &["cyclic_longitudinal", "cyclic_lateral"],
    )
}

#[test]
fn characteristic_loci_margin_is_the_weakest_direction() {
    // V = R diag(1, 2) R^T / (s+1)^3 with P = -I: the closed loop decouples in the rotated
    // directions, (s+1)^3 + k_i g = 0, so the common gearing factor is critical at 8/2 = 4,
    // whatever the rotation; loop-at-a-time margins on the original axes differ from it.
    let p = cyclic_pilot();
    for angle in [0.0, 0.4, 1.1] {
        let v = cyclic_vehicle([1.0, 2.0], angle);
        let m = mimo::cyclic_margin(&v, &p, &[1.0; 4], BAND).unwrap();
        let gm = m.gain_margin.unwrap();
        assert!((gm - 4.0).abs() < 1e-3, "angle {angle}: gain margin {gm}");
        assert!((m.critical_freq_hz.unwrap() - W_CRIT_HZ).abs() < 1e-3);
        let g = |f: f64| [1.0, f, f, 1.0];
        assert!(max_re(&closed_loop(&v, &p, &g(3.96)).unwrap()) < 0.0);
        assert!(max_re(&closed_loop(&v, &p, &g(4.04)).unwrap()) > 0.0);
    }
}

#[test]
fn mismatched_ports_are_errors() {
    let v = siso_vehicle(1.0);
    let p = gain_pilot(
        Mat::from_fn(1, 1, |_, _| -1.0),
        &["accel_q"],
        &["collective"],
    );
    let e = axis_margin(&v, &p, &[1.0; 4], "collective", BAND).unwrap_err();
    assert!(e.to_string().contains("accel_q"), "{e}");
    let p = gain_pilot(
        Mat::from_fn(1, 1, |_, _| -1.0),
        &["accel_z"],
        &["collective"],
    );
    let e = closed_loop(&v, &p, &[f64::NAN, 1.0, 1.0, 1.0]).unwrap_err();
    assert!(e.to_string().contains("gearing"), "{e}");
}

/// Real part of the closed-loop pole nearest j 2 pi f.
fn pole_near(cl: &StateSpace, f_hz: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * f_hz;
    poles(cl)
        .unwrap()
        .iter()
        .filter(|p| p.im > 0.0)
        .min_by(|a, b| {
            let da = a.re.powi(2) + (a.im - w).powi(2);
            let db = b.re.powi(2) + (b.im - w).powi(2);
            da.total_cmp(&db)
        })
        .unwrap()
        .re
}

#[test]
fn puma_margins_are_closed_loop_poles_on_the_imaginary_axis() {
    use biopilot::closed_loop::{default_pilot, default_vehicle};
    use biopilot::pilot::arms::{bdft_arms, ArmsConfig};
    use biopilot::pilot::muscle::Task;
    let v = default_vehicle().unwrap().model;
    // Collective, default pilot: the bounce pole crosses at the critical gearing.
    let p = default_pilot().model;
    let m = axis_margin(&v, &p, &[1.0; 4], "collective", (1.0, 20.0)).unwrap();
    let (gc, fc) = (m.critical_gearing.unwrap(), m.critical_freq_hz.unwrap());
    let g = |x: f64| [x, 1.0, 1.0, 1.0];
    assert!(pole_near(&closed_loop(&v, &p, &g(0.99 * gc)).unwrap(), fc) < 0.0);
    assert!(pole_near(&closed_loop(&v, &p, &g(1.01 * gc)).unwrap(), fc) > 0.0);
    // Cyclic pair, arms-only pilot: the characteristic-loci margin is where a pole crosses
    // with both cyclic gearings scaled together.
    let arms = bdft_arms(Task::PT, 0.5, &ArmsConfig::shipped().unwrap()).unwrap();
    let mm = mimo::cyclic_margin(&v, &arms, &[1.0; 4], (1.0, 20.0)).unwrap();
    let (k, f) = (mm.gain_margin.unwrap(), mm.critical_freq_hz.unwrap());
    let gc = |x: f64| [1.0, x, x, 1.0];
    assert!(pole_near(&closed_loop(&v, &arms, &gc(0.99 * k)).unwrap(), f) < 0.0);
    assert!(pole_near(&closed_loop(&v, &arms, &gc(1.01 * k)).unwrap(), f) > 0.0);
}

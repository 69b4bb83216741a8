//! The coupled nonlinear simulation (pilot model x nonlinear Puma, 1 ms RK4) against the
//! coupled linear system, its determinism, and the bounce confirmation in time: below the
//! critical collective gearing a perturbation decays, above it grows into an oscillation that
//! the collective travel limits bound.
use std::sync::OnceLock;

use biopilot::closed_loop::{
    self, axis_margin, closed_loop, default_pilot, default_vehicle, LoopSettings, Scenario,
    TrimmedVehicle,
};
use biopilot::lti::{discretize, Discretization, StateSpace};
use biopilot::vehicle::Params;

fn vehicle() -> &'static TrimmedVehicle {
    static V: OnceLock<TrimmedVehicle> = OnceLock::new();
    V.get_or_init(|| TrimmedVehicle::new(Params::default(), 0.0).unwrap())
}

fn pilot() -> StateSpace {
    default_pilot().model
}

fn settings(g: f64) -> LoopSettings {
    LoopSettings {
        gearing: [g, 1.0, 1.0, 1.0],
        ..Default::default()
    }
}

/// The Mayo 1989 heave -> collective pilot: its critical mode is the classic 3.5 Hz bounce
/// (the full default pilot's is a 1.1 Hz torso-rocking coupling, docs/closed_loop.md, which
/// grows too slowly for a 6 s check).
fn mayo() -> StateSpace {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/pilot-default-mayo1989.json"
    );
    biopilot::model_file::ModelFile::load(p).unwrap().model
}

fn critical() -> (f64, f64) {
    let v = default_vehicle().unwrap().model;
    let m = axis_margin(&v, &mayo(), &[1.0; 4], "collective", (1.0, 20.0)).unwrap();
    (m.critical_gearing.unwrap(), m.critical_freq_hz.unwrap())
}

/// Linear closed loop (ZOH at dt) driven by the scenario's collective disturbance.
fn linear_accel_z(g: f64, sc: &Scenario, dt: f64, n: usize) -> Vec<f64> {
    let v = default_vehicle().unwrap().model;
    let cl = closed_loop(&v, &pilot(), &[g, 1.0, 1.0, 1.0]).unwrap();
    let cl = cl.select(&["collective"], &["accel_z"]).unwrap();
    let d = discretize(&cl, dt, Discretization::Zoh).unwrap();
    let ns = d.n_states();
    let (a, b, c) = (d.a(), d.b(), d.c());
    let mut x = vec![0.0; ns];
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let u = sc.disturbance(k as f64 * dt)[0];
        out.push((0..ns).map(|j| c[(0, j)] * x[j]).sum::<f64>());
        let xn: Vec<f64> = (0..ns)
            .map(|i| (0..ns).map(|j| a[(i, j)] * x[j]).sum::<f64>() + b[(i, 0)] * u)
            .collect();
        x = xn;
    }
    out
}

fn rev_average(y: &[f64], w: usize) -> Vec<f64> {
    (w..y.len())
        .map(|k| y[k - w..k].iter().sum::<f64>() / w as f64)
        .collect()
}

#[test]
fn nonlinear_coupled_run_matches_the_coupled_linearization() {
    // Default (full) pilot: the loop is unstable above G = 0.44 (a 1.1 Hz mode, damping -0.03
    // at 0.5, -0.14 at 1), which magnifies the small differences between the azimuth-averaged
    // linearization and the periodic nonlinear model over the 3 s compared. (Since the
    // simulation starts from puma_node's start, elastic modes at their static deflection
    // rather than settled by a damped run: G = 0 1.7 % (unchanged), 0.5 2.2 % (was 1.7 %),
    // 1 10.4 % (was 7.7 %).)
    for (g, tol) in [(0.0, 0.02), (0.5, 0.03), (1.0, 0.12)] {
        compare(g, tol);
    }
}

fn compare(g: f64, tol: f64) {
    let sc: Scenario = "bounce".parse().unwrap();
    let dur = 3.0;
    let h = closed_loop::run(vehicle(), &pilot(), settings(g), &sc, dur, 1).unwrap();
    assert!(h.stopped.is_none());
    // The unforced run: the trim is not an exact free-flight equilibrium (slow heave drift of
    // ~0.05 m/s^2 once the elastic modes are settled), so, as in tests/puma_linear.rs, the
    // nonlinear perturbation is the forced run minus the unforced one.
    let quiet = Scenario::Bounce {
        amplitude: 0.0,
        start: 0.5,
        width: 0.1,
    };
    let h0 = closed_loop::run(vehicle(), &pilot(), settings(g), &quiet, dur, 1).unwrap();
    let n = h.samples.len();
    let nl: Vec<f64> = h
        .samples
        .iter()
        .zip(&h0.samples)
        .map(|(s, s0)| s.y[2] - s0.y[2])
        .collect();
    let lin = linear_accel_z(g, &sc, 1e-3, n);
    // One revolution (0.2327 s) moving average removes the 4/rev the averaged model lacks.
    let w = (2.0 * std::f64::consts::PI / 27.0 / 1e-3).round() as usize;
    let (an, al) = (rev_average(&nl, w), rev_average(&lin, w));
    let err = (an
        .iter()
        .zip(&al)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / an.len() as f64)
        .sqrt();
    let scale = (al.iter().map(|a| a * a).sum::<f64>() / al.len() as f64).sqrt();
    eprintln!(
        "G {g}: coupled nonlinear vs linear accel_z: rms error / rms = {:.4}",
        err / scale
    );
    assert!(scale > 1e-3, "the pulse must move the seat: rms {scale}");
    assert!(
        err / scale < tol,
        "G {g}: relative rms error {}",
        err / scale
    );
}

#[test]
fn coupled_simulation_is_deterministic() {
    let sc: Scenario = "bounce".parse().unwrap();
    let a = closed_loop::run(vehicle(), &pilot(), settings(1.5), &sc, 0.8, 1).unwrap();
    let b = closed_loop::run(vehicle(), &pilot(), settings(1.5), &sc, 0.8, 1).unwrap();
    assert_eq!(a.samples, b.samples);
}

/// Peak |accel_z| in [t0, t1).
fn peak(h: &closed_loop::TimeHistory, t0: f64, t1: f64) -> f64 {
    h.samples
        .iter()
        .filter(|s| s.t >= t0 && s.t < t1)
        .map(|s| s.y[2].abs())
        .fold(0.0, f64::max)
}

#[test]
fn bounce_decays_below_and_grows_to_a_bounded_cycle_above_the_critical_gearing() {
    let (gc, fc) = critical();
    eprintln!("critical collective gearing {gc} at {fc} Hz");
    let sc: Scenario = "bounce".parse().unwrap();
    let below = closed_loop::run(vehicle(), &mayo(), settings(0.8 * gc), &sc, 6.0, 1).unwrap();
    assert!(below.stopped.is_none());
    let (b0, b1) = (peak(&below, 0.7, 1.7), peak(&below, 5.0, 6.0));
    eprintln!("below: first {b0}, last {b1}");
    assert!(
        b1 < 0.5 * b0,
        "below critical the bounce must decay: {b0} -> {b1}"
    );
    let above = closed_loop::run(vehicle(), &mayo(), settings(1.25 * gc), &sc, 6.0, 1).unwrap();
    let (a0, a1) = (peak(&above, 0.7, 1.7), peak(&above, 5.0, 6.0));
    eprintln!("above: first {a0}, last {a1}, stopped {:?}", above.stopped);
    assert!(
        a1 > 2.0 * a0,
        "above critical the bounce must grow: {a0} -> {a1}"
    );
    let sat = above.samples.iter().filter(|s| s.saturated).count();
    assert!(
        sat > 0,
        "the limit cycle must reach the collective travel limits"
    );
    let lim = closed_loop::DEFAULT_TRAVEL[0];
    assert!(above.samples.iter().all(|s| s.theta[0].abs() <= lim));
}

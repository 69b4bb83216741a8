//! `biopilot sim` (closed_loop::ClosedLoop) against the two node cores it stands for,
//! stepped by hand in lockstep exactly as the DDS pair runs them (docs/closed_loop.md,
//! "Timing"): `puma_node`'s `VehicleCore` (kick = output of the start state stamped t_0; each
//! inceptor sample stamped t_k steps it to t_k + dt) and `pilot_node`'s `PilotCore` (each
//! acceleration sample stamped t_k answered by inceptors stamped t_k, ZOH model at dt, modal
//! kernel, output limits). The vehicle side is the same code, so any difference comes from
//! the pilot kernels: the simulation's dense row-major product in physical coordinates
//! against the node's modal kernel (z = T^-1 x), which round differently (~1e-16 relative
//! per step); the loop carries those differences along with the signal.
use biopilot::closed_loop::{
    default_pilot, ClosedLoop, GearingRamp, Hold, LoopSettings, Scenario, TrimmedVehicle,
    DEFAULT_TRAVEL,
};
use biopilot::lti::at_step::at_step;
use biopilot::lti::StateSpace;
use biopilot::pilot_node::step::{CoreConfig as PilotConfig, PilotCore, Sample as AccelSample};
use biopilot::vehicle::core::{CoreConfig, InceptorSample, VehicleCore};
use biopilot::vehicle::excitation::{Excitation, Kind};
use biopilot::vehicle::Params;
use std::sync::OnceLock;

const DT: f64 = 1e-3;

fn vehicle() -> &'static TrimmedVehicle {
    static V: OnceLock<TrimmedVehicle> = OnceLock::new();
    V.get_or_init(|| TrimmedVehicle::new(Params::default(), 0.0).unwrap())
}

fn doublet() -> Excitation {
    Excitation {
        kind: Kind::Doublet,
        axis: 0,
        amplitude: 0.01,
        start_s: 0.2,
        duration_s: 0.4,
        ..Excitation::default()
    }
}

/// One recorded run: seat accelerations y_k (6) and pilot inceptors theta_k (3) per step.
struct Run {
    y: Vec<[f64; 6]>,
    theta: Vec<[f64; 3]>,
    gearing: Vec<[f64; 4]>,
}

fn sim(pilot: &StateSpace, g: [f64; 4], ramp: GearingRamp, e: Excitation, n: usize) -> Run {
    sim_hold(pilot, g, ramp, Hold::default(), e, n)
}

fn sim_hold(
    pilot: &StateSpace,
    g: [f64; 4],
    ramp: GearingRamp,
    hold: Hold,
    e: Excitation,
    n: usize,
) -> Run {
    let st = LoopSettings {
        dt: DT,
        gearing: g,
        ramp,
        hold,
        ..Default::default()
    };
    let mut cl = ClosedLoop::new(vehicle(), pilot, st).unwrap();
    let sc = Scenario::Excitation(e);
    let mut r = Run {
        y: vec![],
        theta: vec![],
        gearing: vec![],
    };
    for _ in 0..n {
        let s = cl.step(sc.disturbance(cl.time())).unwrap();
        r.y.push(std::array::from_fn(|i| s.y[i]));
        r.theta.push([s.theta[0], s.theta[1], s.theta[2]]);
        r.gearing.push(s.gearing);
    }
    r
}

/// The DDS pair's cores in lockstep (what pilot_node + puma_node do per round trip).
fn nodes(pilot: &StateSpace, g: [f64; 4], ramp: GearingRamp, e: Excitation, n: usize) -> Run {
    nodes_hold(pilot, g, ramp, Hold::default(), e, n)
}

fn nodes_hold(
    pilot: &StateSpace,
    g: [f64; 4],
    ramp: GearingRamp,
    hold: Hold,
    e: Excitation,
    n: usize,
) -> Run {
    let params = Params {
        gearing: g,
        ..Default::default()
    };
    let mut puma = VehicleCore::new(CoreConfig {
        speed_kt: 0.0,
        params,
        dt: DT,
        max_input: 0.5,
        input_timeout_s: 0.1,
        input_decay_tau_s: 0.05,
        excitation: e,
    })
    .unwrap()
    .with_gearing_ramp(ramp)
    .unwrap()
    .with_hold(hold)
    .unwrap();
    let mut pc = PilotCore::new(
        &at_step(pilot, DT).unwrap(),
        PilotConfig {
            max_input: 100.0,
            output_limits: [DEFAULT_TRAVEL[0], DEFAULT_TRAVEL[1], DEFAULT_TRAVEL[2]],
            input_timeout_s: 0.1,
            input_decay_tau_s: 0.05,
        },
    )
    .unwrap();
    assert_eq!(pc.stepper().kernel_name(), "modal");
    let mut r = Run {
        y: vec![],
        theta: vec![],
        gearing: vec![],
    };
    let mut y = puma.output(); // the kick: the start state, stamped t_0
    for k in 0..n {
        let stamp = 1_000_000 * k as i64 + 1;
        pc.accept(&AccelSample {
            stamp_ns: stamp,
            values: y,
            received_mono_ns: 0,
        })
        .unwrap();
        let th = pc.step(false).inceptors;
        puma.accept(&InceptorSample {
            stamp_ns: stamp,
            values: th,
            received_mono_ns: 0,
        })
        .unwrap();
        r.y.push(y);
        r.theta.push(th);
        let out = puma.step(false).expect("vehicle inside the envelope");
        r.gearing.push(puma.gearing());
        y = out.accel;
    }
    r
}

/// Largest |a - b| over all samples of each channel, relative to that channel's peak |b|
/// (channels with a peak below `floor` are compared absolutely against `floor`).
fn rel_err<const M: usize>(a: &[[f64; M]], b: &[[f64; M]], floor: f64) -> (f64, f64) {
    let mut worst = 0.0f64;
    let mut peak_all = 0.0f64;
    for c in 0..M {
        let peak = b.iter().map(|v| v[c].abs()).fold(0.0, f64::max);
        peak_all = peak_all.max(peak);
        let e = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x[c] - y[c]).abs())
            .fold(0.0, f64::max);
        worst = worst.max(e / peak.max(floor));
    }
    (worst, peak_all)
}

fn envelope(y: &[[f64; 6]], c: usize, from: f64, to: f64) -> f64 {
    let (a, b) = ((from / DT) as usize, (to / DT) as usize);
    y[a..b].iter().map(|v| v[c].abs()).fold(0.0, f64::max)
}

#[test]
fn sim_equals_the_lockstep_node_cores_below_critical() {
    let p = default_pilot().model;
    let g = [0.3, 1.0, 1.0, 1.0];
    let n = 3000;
    let s = sim(&p, g, GearingRamp::default(), doublet(), n);
    let d = nodes(&p, g, GearingRamp::default(), doublet(), n);
    let (ey, peak) = rel_err(&s.y, &d.y, 1e-3);
    let (et, _) = rel_err(&s.theta, &d.theta, 1e-6);
    eprintln!("below critical: rel err accel {ey:.3e} (peak {peak:.3}), inceptors {et:.3e}");
    assert!(peak > 0.1, "the doublet moves the seat ({peak})");
    // The first step (the kick) is the same number on both sides.
    assert_eq!(s.y[0], d.y[0]);
    assert!(ey < 1e-9 && et < 1e-9, "{ey:e} {et:e}");
}

#[test]
fn sim_equals_the_lockstep_node_cores_above_critical_and_both_grow() {
    let p = default_pilot().model;
    // 1.1 x the collective's critical gearing (cyclics at 1), from the linear analysis.
    // Since issue 14 the crossing is the 3.9 Hz bounce (heave, channel 2) at G* ~ 2.25,
    // and the loop grows at ~0.7 1/s at 1.1 G*: its seat heave stays below the inceptor
    // travel limits over the 5 s compared (peak ~40 m/s^2), so sim and nodes are compared
    // on the linear growth, not on a limit cycle. (At 1.6 G*, the factor used when G* was
    // 0.44 at 1.09 Hz, i.e. G = 3.6, the heave saturates the collective travel within
    // 1.5 s and the vehicle leaves its envelope by 3.4 s: nothing left to compare.)
    let v = biopilot::closed_loop::default_vehicle().unwrap().model;
    let m =
        biopilot::closed_loop::axis_margin(&v, &p, &[1.0; 4], "collective", (1.0, 20.0)).unwrap();
    let (g_star, f_star) = (m.critical_gearing.unwrap(), m.critical_freq_hz.unwrap());
    let ch = if f_star > 2.0 { 2 } else { 1 };
    let g = [1.1 * g_star, 1.0, 1.0, 1.0];
    let n = 5000;
    let s = sim(&p, g, GearingRamp::default(), doublet(), n);
    let d = nodes(&p, g, GearingRamp::default(), doublet(), n);
    let (ey, _) = rel_err(&s.y, &d.y, 1e-3);
    let (et, _) = rel_err(&s.theta, &d.theta, 1e-6);
    let (e1, e2) = (envelope(&s.y, ch, 1.0, 3.0), envelope(&s.y, ch, 3.5, 5.0));
    let (f1, f2) = (envelope(&d.y, ch, 1.0, 3.0), envelope(&d.y, ch, 3.5, 5.0));
    eprintln!("above critical (G* {g_star:.3} at {f_star:.2} Hz, G = {:.3}): rel err accel {ey:.3e}, inceptors {et:.3e}; channel {ch} peak {e1:.3}->{e2:.3} (sim), {f1:.3}->{f2:.3} (nodes)", g[0]);
    assert!(e2 > 2.0 * e1 && f2 > 2.0 * f1, "grows");
    assert!(ey < 1e-8 && et < 1e-8, "{ey:e} {et:e}");
}

#[test]
fn a_gearing_ramp_is_the_same_in_sim_and_puma_core() {
    let p = default_pilot().model;
    let g = [0.2, 1.0, 1.0, 1.0];
    let ramp = GearingRamp {
        rate: [0.1, 0.0, 0.0, 0.0],
        start_s: 0.5,
        max: 0.4,
    };
    let n = 3000;
    let s = sim(&p, g, ramp, doublet(), n);
    let d = nodes(&p, g, ramp, doublet(), n);
    for k in 0..n {
        assert_eq!(s.gearing[k], d.gearing[k], "step {k}");
    }
    assert_eq!(s.gearing[0][0], 0.2);
    assert!((s.gearing[1500][0] - 0.3).abs() < 1e-12);
    assert_eq!(s.gearing[n - 1][0], 0.4);
    let (ey, _) = rel_err(&s.y, &d.y, 1e-3);
    assert!(ey < 1e-9, "{ey:e}");
}

#[test]
fn the_hover_hold_is_the_same_in_sim_and_puma_core() {
    let p = default_pilot().model;
    let g = [0.2, 0.0, 0.0, 0.0];
    let hold = Hold {
        enable: true,
        ..Hold::default()
    };
    let n = 3000;
    let s = sim_hold(&p, g, GearingRamp::default(), hold, doublet(), n);
    let d = nodes_hold(&p, g, GearingRamp::default(), hold, doublet(), n);
    let free = sim(&p, g, GearingRamp::default(), doublet(), n);
    let (ey, _) = rel_err(&s.y, &d.y, 1e-3);
    let (et, _) = rel_err(&s.theta, &d.theta, 1e-6);
    // The hold acts (the runs with and without it differ) ...
    let (dh, _) = rel_err(&s.y, &free.y, 1e-3);
    eprintln!("hold: rel err accel {ey:.3e}, inceptors {et:.3e}; hold vs none {dh:.3e}");
    assert!(dh > 1e-6, "{dh:e}");
    // ... identically on both sides.
    assert!(ey < 1e-9 && et < 1e-9, "{ey:e} {et:e}");
}

//! puma_node's real-time core (`vehicle::core`) against an independent
//! loop over the vehicle model, plus input rejection, timeout and the safe stop.
use biopilot::pilot_node::step::Reject;
use biopilot::vehicle::core::{settle_elastic, CoreConfig, Health, InceptorSample, VehicleCore};
use biopilot::vehicle::excitation::{Excitation, Kind};
use biopilot::vehicle::{self, Inceptors, Model, Params, Rk4};

const DT: f64 = 1e-3;

fn config(excitation: Excitation) -> CoreConfig {
    CoreConfig {
        speed_kt: 0.0,
        params: Params::default(),
        dt: DT,
        max_input: 0.5,
        input_timeout_s: 0.01,
        input_decay_tau_s: 0.005,
        excitation,
    }
}

fn collective_step(amplitude: f64, start_s: f64) -> Excitation {
    Excitation {
        kind: Kind::Step,
        axis: 0,
        amplitude,
        start_s,
        duration_s: 0.0,
        ..Default::default()
    }
}

fn sample(k: i64, values: [f64; 3]) -> InceptorSample {
    InceptorSample {
        stamp_ns: k,
        values,
        received_mono_ns: 0,
    }
}

/// The model driven directly: trim (modes at their static deflection), RK4
/// steps with the collective stepped by hand, outputs at the end of each step
/// in REP 103 (x, -y, -z), reference the revolution mean of the held trim.
/// Returns the seat heave (accel_z) series.
fn direct_heave(amplitude: f64, start_s: f64, steps: usize) -> Vec<f64> {
    let p = Params::default();
    let trim = vehicle::trim(0.0, &p).unwrap();
    let mut m = Model::new(p).unwrap();
    m.trim = trim.controls;
    let n = m.layout().len;
    let mut rk = Rk4::new(n);
    let x0 = settle_elastic(&mut m, &mut rk, &trim).unwrap();
    // Reference: mean of -f_z over one revolution of the periodic trim.
    let mut x = x0.clone();
    m.hold_airframe = true;
    let mut mean = 0.0;
    for k in 0..trim.steps_per_rev {
        rk.step(
            &mut m,
            k as f64 * trim.step_s,
            trim.step_s,
            &mut x,
            &Inceptors::default(),
        )
        .unwrap();
        mean += -m.out.pilot_specific_force.z;
    }
    mean /= trim.steps_per_rev as f64;
    m.hold_airframe = false;
    let mut x = x0;
    let mut dx = vec![0.0; n];
    let mut out = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * DT;
        let u = Inceptors {
            collective: if t >= start_s { amplitude } else { 0.0 },
            ..Default::default()
        };
        rk.step(&mut m, t, DT, &mut x, &u).unwrap();
        m.derivative((k + 1) as f64 * DT, &x, &u, &mut dx).unwrap();
        out.push(-m.out.pilot_specific_force.z - mean);
    }
    out
}

#[test]
fn core_reproduces_the_model_and_collective_up_heaves_up() {
    let (amp, start, n) = (0.5f64.to_radians(), 0.25, 600);
    let mut core = VehicleCore::new(config(collective_step(amp, start))).unwrap();
    let mut heave = Vec::new();
    for k in 0..n {
        core.accept(&sample(k as i64 + 1, [0.0; 3])).unwrap();
        let r = core.step(false).unwrap();
        assert!((r.t - (k + 1) as f64 * DT).abs() < 1e-15);
        heave.push(r.accel[2]);
    }
    let direct = direct_heave(amp, start, n);
    let err = heave
        .iter()
        .zip(&direct)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-12, "core vs direct model: max |diff| {err:e}");
    // Before the step the seat sees only the rotor's N/rev vibration about the
    // trim mean; after it the mean heave is upward (collective up -> climb).
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let rev = 233; // one revolution at 27 rad/s is 232.7 ms
    let before = mean(&heave[..rev]);
    let after = mean(&heave[n - rev..]);
    assert!(
        after > 0.3,
        "mean heave after a 0.5 deg collective step: {after}"
    );
    assert!(before.abs() < 0.1 * after, "before {before}, after {after}");
}

#[test]
fn published_channels_are_a_perturbation_about_trim() {
    // No input: over one revolution the mean of every channel is ~0 (the
    // reference is the revolution mean of the held trim; the free airframe
    // drifts only slowly from the trim in 0.23 s).
    let mut core = VehicleCore::new(config(Excitation::default())).unwrap();
    let mut sum = [0.0; 6];
    let n = 233;
    for _ in 0..n {
        let r = core.step(false).unwrap();
        for (s, a) in sum.iter_mut().zip(r.accel) {
            *s += a;
        }
    }
    for (k, s) in sum.iter().enumerate() {
        let m = s / n as f64;
        assert!(m.abs() < 0.05, "channel {k}: revolution mean {m}");
    }
    // The reference itself is the 1 g an accelerometer reads upward at trim
    // (REP 103 z up), tilted by the trim attitude.
    let r = core.reference();
    let g = vehicle::params::G;
    assert!((r[2] - g).abs() < 0.02 * g, "reference accel_z {}", r[2]);
}

#[test]
fn static_deflection_removes_the_modal_start_transient() {
    // Released from the undeformed trim the modes ring with seat accelerations
    // of order 2 g; from the static deflection the seat sees only the rotor's
    // forced vibration: compare the rms perturbation over the first 0.2 s.
    let p = Params::default();
    let trim = vehicle::trim(0.0, &p).unwrap();
    let rms_from = |settle: bool| {
        let mut m = Model::new(p.clone()).unwrap();
        m.trim = trim.controls;
        let n = m.layout().len;
        let mut rk = Rk4::new(n);
        let mut x = if settle {
            settle_elastic(&mut m, &mut rk, &trim).unwrap()
        } else {
            trim.state.clone()
        };
        let mut dx = vec![0.0; n];
        let u = Inceptors::default();
        let mut z = Vec::new();
        for k in 0..200 {
            rk.step(&mut m, k as f64 * DT, DT, &mut x, &u).unwrap();
            m.derivative((k + 1) as f64 * DT, &x, &u, &mut dx).unwrap();
            z.push(m.out.pilot_specific_force.z);
        }
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        (z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / z.len() as f64).sqrt()
    };
    let (raw, settled) = (rms_from(false), rms_from(true));
    eprintln!("seat heave rms over 0.2 s: undeformed start {raw:.3}, settled {settled:.3} m/s^2");
    assert!(settled < 0.2 * raw, "raw {raw}, settled {settled}");
}

#[test]
fn bad_samples_are_rejected_counted_and_change_nothing() {
    let mut a = VehicleCore::new(config(Excitation::default())).unwrap();
    let mut b = VehicleCore::new(config(Excitation::default())).unwrap();
    let good = [0.01, -0.005, 0.002];
    for core in [&mut a, &mut b] {
        core.accept(&sample(10, good)).unwrap();
    }
    let bad = [
        (sample(11, [f64::NAN, 0.0, 0.0]), Reject::NonFinite),
        (sample(12, [0.0, f64::INFINITY, 0.0]), Reject::NonFinite),
        (sample(13, [0.0, 0.0, 0.6]), Reject::OverLimit),
        (sample(10, [0.0; 3]), Reject::Duplicate),
        (sample(9, [0.0; 3]), Reject::Late),
    ];
    for (s, why) in bad {
        assert_eq!(a.accept(&s), Err(why));
    }
    let c = *a.counters();
    assert_eq!(
        (c.accepted, c.nonfinite, c.over_limit, c.duplicate, c.late),
        (1, 2, 1, 1, 1)
    );
    assert_eq!(c.rejected(), 5);
    for _ in 0..20 {
        assert_eq!(a.step(false).unwrap().accel, b.step(false).unwrap().accel);
    }
}

#[test]
fn wall_mode_input_times_out_and_decays_to_trim() {
    let mut core = VehicleCore::new(config(Excitation::default())).unwrap();
    core.accept(&sample(1, [0.01, 0.0, 0.0])).unwrap();
    // Timeout 10 ms = 10 steps: held for 11 steps, then decaying.
    let flags: Vec<bool> = (0..15)
        .map(|_| core.step(true).unwrap().timed_out)
        .collect();
    assert!(flags[..11].iter().all(|f| !f), "{flags:?}");
    assert!(flags[11..].iter().all(|f| *f), "{flags:?}");
    // A fresh sample ends the timeout.
    core.accept(&sample(2, [0.0; 3])).unwrap();
    assert!(!core.step(true).unwrap().timed_out);
}

#[test]
fn leaving_the_envelope_stops_the_vehicle_for_good() {
    // Full right cyclic (0.3 rad of blade pitch) rolls the aircraft past the
    // envelope's rate or bank limit within a few seconds.
    let ex = Excitation {
        kind: Kind::Step,
        axis: 2,
        amplitude: 0.3,
        start_s: 0.0,
        duration_s: 0.0,
        ..Default::default()
    };
    let mut core = VehicleCore::new(config(ex)).unwrap();
    let mut stopped_at = None;
    for k in 0..10_000 {
        if core.step(false).is_none() {
            stopped_at = Some(k);
            break;
        }
    }
    let k = stopped_at.expect("the vehicle must leave the envelope");
    match core.health() {
        Health::Stopped { t, reason } => {
            assert!((t - (k + 1) as f64 * DT).abs() < 1e-9, "{t} at step {k}");
            assert!(reason.contains("envelope"), "{reason}");
        }
        h => panic!("health {h:?}"),
    }
    assert!(
        core.step(false).is_none(),
        "a stopped vehicle stays stopped"
    );
}

fn refused(c: CoreConfig) -> String {
    match VehicleCore::new(c) {
        Ok(_) => panic!("settings accepted"),
        Err(e) => e,
    }
}

#[test]
fn unusable_settings_are_refused() {
    let mut c = config(Excitation::default());
    c.dt = 5e-3;
    assert!(refused(c).contains("2 ms"));
    let mut c = config(Excitation::default());
    c.max_input = f64::NAN;
    assert!(refused(c).contains("max_input"));
    let mut c = config(Excitation {
        kind: Kind::Sweep,
        duration_s: 0.0,
        ..Default::default()
    });
    c.dt = 1e-3;
    assert!(refused(c).contains("duration_s"));
}

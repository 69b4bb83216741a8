//! The PAO monitor's two estimates against a loop with a closed-form margin: a vehicle
//! V = (w0/(s+w0))^3 from collective to accel_z and a static pilot P = -g, so the loop
//! L = P V reaches +1 at w = sqrt(3) w0 with margin 8/g (Routh). (a) from the model, (b) online
//! from the node's signals in closed loop with a probing dither and an unknown disturbance.
use biopilot::lti::{discretize, Discretization, Port, StateSpace, TimeDomain};
use biopilot::pilot_node::pao_live::{dither_band, estimators};
use biopilot::pilot_node::pao_monitor::{
    diagnostic_status, flag_outside_band, message, Entry, Levels, ModelMargins, ModelResult,
    OnlineEstimator, Snapshot,
};
use biopilot::ros::messages::PaoMargin;
use biopilot::ros::messages::{DiagnosticStatus, Header};
use biopilot::runtime::pao_tap::TapSample;
use biopilot::signal::pao_dither::Dither;
use faer::Mat;

const F_CRIT_HZ: f64 = 3.0;

fn w0() -> f64 {
    2.0 * std::f64::consts::PI * F_CRIT_HZ / 3f64.sqrt()
}

fn vehicle() -> StateSpace {
    let w = w0();
    // (s + w)^3 = s^3 + 3w s^2 + 3w^2 s + w^3, numerator w^3.
    let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
        (0, 0) => -3.0 * w,
        (0, 1) => -3.0 * w * w,
        (0, 2) => -w * w * w,
        (1, 0) | (2, 1) => 1.0,
        _ => 0.0,
    });
    StateSpace::new(
        a,
        Mat::from_fn(3, 1, |i, _| if i == 0 { 1.0 } else { 0.0 }),
        Mat::from_fn(1, 3, |_, j| if j == 2 { w * w * w } else { 0.0 }),
        Mat::zeros(1, 1),
        vec![Port::new("collective", "rad")],
        vec![Port::new("accel_z", "m/s^2")],
        TimeDomain::Continuous,
    )
    .unwrap()
}

fn pilot(g: f64) -> StateSpace {
    StateSpace::gain(
        Mat::from_fn(1, 1, |_, _| -g),
        vec![Port::new("accel_z", "m/s^2")],
        vec![Port::new("collective", "rad")],
        TimeDomain::Continuous,
    )
    .unwrap()
}

/// Closed-loop samples as the node's tap records them: theta' = P a + r published, the
/// vehicle driven by theta' + d (d: low-passed noise the node never sees).
fn closed_loop_samples(g: f64, seconds: f64, dither: f64) -> Vec<TapSample> {
    let dt = 1e-3;
    let d = discretize(&vehicle(), dt, Discretization::Zoh).unwrap();
    let (ad, bd, cd) = (d.a(), d.b(), d.c());
    let mut x = [0.0; 3];
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut dist = 0.0;
    let n = (seconds / dt) as usize;
    let mut out = Vec::with_capacity(n);
    let mut probe = probe(dither);
    for k in 0..n {
        let a = (0..3).map(|j| cd[(0, j)] * x[j]).sum::<f64>();
        // The node's dither: a periodic multisine on the collective (pao_dither).
        let r = probe.sample()[0];
        // The disturbance (voluntary inputs, gusts) is unknown to the node: low-passed noise,
        // 0.3 deg rms.
        dist = 0.995 * dist + 5e-4 * rnd();
        let theta = -g * a + r;
        let u = theta + dist;
        let xn: [f64; 3] = std::array::from_fn(|i| {
            (0..3).map(|j| ad[(i, j)] * x[j]).sum::<f64>() + bd[(i, 0)] * u
        });
        x = xn;
        out.push(TapSample {
            accel: [0.0, 0.0, a, 0.0, 0.0, 0.0],
            deflection: [theta, 0.0, 0.0],
            dither: [r, 0.0, 0.0],
            stamp_ns: k as i64,
        });
    }
    out
}

/// The node's collective dither of `rms` rad, period 4.096 s, lines in 0.5..20 Hz.
fn probe(rms: f64) -> Dither {
    Dither::multisine([rms, 0.0, 0.0], 4096, 1e-3, dither_band((1.0, 20.0))).unwrap()
}

/// The model-based result at unit gearing for the pilot gain `g` (node step 1 ms).
fn model(g: f64) -> ModelResult {
    ModelMargins::new(&vehicle(), &pilot(g), 1e-3)
        .unwrap()
        .compute(&[1.0; 4])
        .unwrap()
}

fn snapshot(r: ModelResult) -> Snapshot {
    Snapshot {
        entries: r.entries,
        verdict: Some(r.verdict),
    }
}

/// The node's estimator for that dither.
fn estimator() -> OnlineEstimator {
    estimators(&probe(0.004), 1e-3, (1.0, 20.0), 0.3)
        .pop()
        .unwrap()
        .1
}

#[test]
fn model_margin_is_eight_over_the_pilot_gain() {
    for g in [2.0, 4.0, 6.0] {
        let e = model(g).entries;
        assert_eq!(e.len(), 1);
        assert_eq!(
            e[0].band_hz,
            (0.0, 500.0),
            "0 Hz to the Nyquist frequency of 1 ms"
        );
        let m = e[0].gain_margin.unwrap();
        assert!((m - 8.0 / g).abs() < 1e-6, "g {g}: {m}");
        assert!((e[0].critical_freq_hz.unwrap() - F_CRIT_HZ).abs() < 1e-6);
    }
}

#[test]
fn online_margin_tracks_the_model_within_fifteen_percent() {
    let est = estimator();
    for g in [2.0, 4.0, 6.0] {
        let s = closed_loop_samples(g, 60.0, 0.004);
        let e = est.estimate(&s, "collective").unwrap();
        let m = e.gain_margin.expect("a crossing in the band");
        let truth = 8.0 / g;
        eprintln!(
            "g {g}: online {m:.3} at {:.3} Hz (confidence {:.2}), model {truth:.3}",
            e.critical_freq_hz.unwrap(),
            e.confidence
        );
        assert!((m - truth).abs() / truth < 0.15, "g {g}: {m} vs {truth}");
        assert!((e.critical_freq_hz.unwrap() - F_CRIT_HZ).abs() < 0.3);
    }
}

#[test]
fn without_dither_there_is_nothing_to_estimate_from() {
    // theta = P a exactly: no instrument, the estimator must not invent a margin.
    let est = estimator();
    let s = closed_loop_samples(4.0, 20.0, 0.0);
    let e = est.estimate(&s, "collective").unwrap();
    assert_eq!(e.gain_margin, None);
}

#[test]
fn levels_and_message() {
    let lv = Levels::default();
    assert_eq!(lv.level(Some(3.0)), DiagnosticStatus::OK);
    assert_eq!(lv.level(Some(1.4)), DiagnosticStatus::WARN);
    assert_eq!(lv.level(Some(1.05)), DiagnosticStatus::ERROR);
    assert_eq!(lv.level(None), DiagnosticStatus::OK);
    let snap = snapshot(model(6.0));
    let m = message(Header::default(), &snap, &lv);
    assert_eq!(m.axis, vec!["collective".to_string()]);
    assert_eq!(m.method, vec!["model".to_string()]);
    assert_eq!(m.verdict, PaoMargin::VERDICT_STABLE);
    assert!(m.unstable_freq_hz.is_empty());
    assert_eq!(
        m.level,
        PaoMargin::LEVEL_WARN,
        "margin 8/6 = 1.33 is a warning"
    );
    let d = diagnostic_status("/biopilot/pilot", &snap, &lv);
    assert_eq!(d.level, DiagnosticStatus::WARN);
    assert!(
        d.message.starts_with("STABLE")
            && d.message.contains("1.333")
            && d.message.contains("approaching"),
        "{}",
        d.message
    );
    assert_eq!(d.values[0].key, "collective.model");
    assert!(d
        .values
        .iter()
        .any(|kv| kv.key == "verdict" && kv.value == "STABLE"));
    assert_eq!(
        diagnostic_status("n", &snapshot(model(7.5)), &lv).level,
        DiagnosticStatus::ERROR
    );
}

#[test]
fn past_the_critical_gearing_the_verdict_is_pao_and_the_level_error() {
    // Gain 10 > 8: the 3 Hz pair is unstable, created by the loop.
    let snap = snapshot(model(10.0));
    let lv = Levels::default();
    let m = message(Header::default(), &snap, &lv);
    assert_eq!(m.verdict, PaoMargin::VERDICT_UNSTABLE_PAO);
    assert_eq!(m.level, PaoMargin::LEVEL_ERROR);
    assert_eq!(m.unstable_freq_hz.len(), 1);
    assert!(m.unstable_growth_rate[0] > 0.0);
    assert_eq!(m.unstable_axis, vec!["collective".to_string()]);
    assert_eq!(m.unstable_pao, vec![true]);
    assert!(m.gain_margin[0] < 1.0 && (m.gain_margin[0] - 0.8).abs() < 1e-6);
    let d = diagnostic_status("n", &snap, &lv);
    assert!(d.message.starts_with("UNSTABLE_PAO"), "{}", d.message);
    // Even with generous margin levels the verdict keeps the level at ERROR.
    let lax = Levels {
        warn: 0.1,
        error: 0.05,
    };
    assert_eq!(
        message(Header::default(), &snap, &lax).level,
        PaoMargin::LEVEL_ERROR
    );
}

#[test]
fn online_estimate_says_what_it_can_see() {
    let est = estimator();
    let (lo, hi) = est.visible_band();
    assert!(
        lo > 0.4 && lo < 1.0 && hi > 19.0 && hi <= 20.0,
        "{lo}..{hi}"
    );
    let s = closed_loop_samples(4.0, 20.0, 0.004);
    let mut online = vec![est.estimate(&s, "collective").unwrap()];
    assert_eq!(online[0].band_hz, (lo, hi));
    // The model's critical crossing (3 Hz) is inside: no flag.
    let model_entries = model(4.0).entries;
    flag_outside_band(&mut online, &model_entries);
    assert!(!online[0].critical_outside_band);
    // A model crossing at 0.2 Hz would be invisible to this estimate: flagged.
    let low = vec![Entry {
        critical_freq_hz: Some(0.2),
        ..model_entries[0].clone()
    }];
    flag_outside_band(&mut online, &low);
    assert!(online[0].critical_outside_band);
    let snap = Snapshot {
        entries: online,
        verdict: None,
    };
    let m = message(Header::default(), &snap, &Levels::default());
    assert_eq!(m.verdict, PaoMargin::VERDICT_UNKNOWN);
    assert_eq!(m.critical_outside_band, vec![true]);
    assert_eq!((m.band_min_hz[0], m.band_max_hz[0]), (lo, hi));
}

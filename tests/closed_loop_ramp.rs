//! The gearing-ramp experiment in process (what the DDS ramp test will do): the collective
//! gearing is ramped slowly upward through its critical value with the hover hold on; the
//! loop stays bounded below the critical gearing and grows after it passes, at a time
//! consistent with the critical gearing of the linear analysis (`axis_margin`, computed
//! here from the library, not hard-coded). Also: without the hold the hover does not
//! survive long, with it it does (docs/closed_loop.md, "Long runs").
use std::f64::consts::PI;
use std::sync::OnceLock;

use biopilot::closed_loop::{
    self, axis_margin, default_pilot, GearingRamp, Hold, LoopSettings, Scenario, TimeHistory,
    TrimmedVehicle,
};
use biopilot::vehicle::{linearize, LinearizeOptions, Params};

/// Record every `EVERY` steps of 1 ms.
const EVERY: usize = 10;
const DT: f64 = 1e-3 * EVERY as f64;

fn vehicle() -> &'static TrimmedVehicle {
    static V: OnceLock<TrimmedVehicle> = OnceLock::new();
    V.get_or_init(|| TrimmedVehicle::new(Params::default(), 0.0).unwrap())
}

/// The ramp's vehicle: the default with the airframe's yaw inertia x 100 (`--izz-scale 100`),
/// which removes the yaw path and nothing the bounce needs (collective G* 2.06 against 2.26 at
/// 3.97 Hz, tests/puma_lag_yaw.rs). Why: with the yaw path the collective loop has a second,
/// slow crossing, the 0.3 Hz yaw-collective mode (collective -> rotor torque -> airframe yaw ->
/// seat sway -> the pilot's left hand; linear closed-loop pole unstable from a collective
/// gearing ~0.7, tests/puma_lag_yaw.rs, docs/closed_loop.md), which the hold does not cover
/// (no heading channel) and which diverges long before a ramp from 0.63 G* reaches the
/// bounce's G*. This test is about the bounce crossing, so it ramps the vehicle without it.
fn yaw_stiff_params() -> Params {
    let mut p = Params::default();
    p.airframe.izz *= 100.0;
    p
}

fn yaw_stiff() -> &'static TrimmedVehicle {
    static V: OnceLock<TrimmedVehicle> = OnceLock::new();
    V.get_or_init(|| TrimmedVehicle::new(yaw_stiff_params(), 0.0).unwrap())
}

/// No forced input: the loop is seeded by the rotor's N/rev vibration and the trim drift.
fn quiet() -> Scenario {
    Scenario::Bounce {
        amplitude: 0.0,
        start: 0.0,
        width: 0.1,
    }
}

fn run(g0: f64, ramp: GearingRamp, hold: bool, duration: f64) -> TimeHistory {
    run_on(vehicle(), g0, ramp, hold, duration)
}

fn run_on(
    v: &TrimmedVehicle,
    g0: f64,
    ramp: GearingRamp,
    hold: bool,
    duration: f64,
) -> TimeHistory {
    let st = LoopSettings {
        gearing: [g0, 0.0, 0.0, 0.0],
        ramp,
        hold: Hold {
            enable: hold,
            ..Hold::default()
        },
        ..Default::default()
    };
    closed_loop::run(v, &default_pilot().model, st, &quiet(), duration, EVERY).unwrap()
}

/// Amplitude of the seat acceleration channel `ch` in 0.75-1.5 f_star (the band of the
/// critical crossing: the 3.9 Hz bounce in heave since issue 14, the 1.04 Hz coupling in sway
/// before) over consecutive windows of `w` s: Hann-windowed DFT at the bins k / w, root of
/// the sum of squares. Returns (window centre, amplitude).
fn band_amplitude(h: &TimeHistory, w: f64, f_star: f64, ch: usize) -> Vec<(f64, f64)> {
    let n = (w / DT).round() as usize;
    let y: Vec<f64> = h.samples.iter().map(|s| s.y[ch]).collect();
    let mut out = vec![];
    for c in y.chunks_exact(n) {
        let mean = c.iter().sum::<f64>() / n as f64;
        let mut e = 0.0;
        for k in ((0.75 * f_star * w).ceil() as usize)..=((1.5 * f_star * w).floor() as usize) {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, v) in c.iter().enumerate() {
                let hann = 0.5 - 0.5 * (2.0 * PI * j as f64 / n as f64).cos();
                let a = 2.0 * PI * k as f64 * j as f64 / n as f64;
                re += (v - mean) * hann * a.cos();
                im -= (v - mean) * hann * a.sin();
            }
            e += re * re + im * im;
        }
        let t = h.samples[out.len() * n].t + 0.5 * w;
        out.push((t, e.sqrt() / n as f64));
    }
    out
}

#[test]
fn ramped_collective_gearing_stays_bounded_below_critical_and_grows_after() {
    // Critical collective gearing with the cyclic gearings 0 (as in the run), loop at a time.
    let opt = LinearizeOptions {
        azimuth_samples: 8,
        ..Default::default()
    };
    let v = linearize(&yaw_stiff().trim, &yaw_stiff_params(), &opt).unwrap();
    let p = default_pilot().model;
    let m = axis_margin(&v, &p, &[1.0, 0.0, 0.0, 0.0], "collective", (1.0, 20.0)).unwrap();
    let (g_star, f_star) = (m.critical_gearing.unwrap(), m.critical_freq_hz.unwrap());
    // Scaled with G* as first set up for G* = 0.316: start at 0.633 G*, 0.0158 G* per s.
    let (g0, rate, start) = (0.633 * g_star, 0.0158 * g_star, 5.0);
    let ramp = GearingRamp {
        rate: [rate, 0.0, 0.0, 0.0],
        start_s: start,
        max: 3.2 * g_star,
    };
    let ch = if f_star > 2.0 { 2 } else { 1 };
    let t_of = |g: f64| ramp.time_to_reach(&[g0, 0.0, 0.0, 0.0], 0, g).unwrap();
    let t_star = t_of(g_star);
    let h = run_on(yaw_stiff(), g0, ramp, true, t_star + 36.0);
    assert!(h.stopped.is_none(), "{:?}", h.stopped);
    let a = band_amplitude(&h, 4.0, f_star, ch);
    let line: Vec<String> = a.iter().map(|(t, v)| format!("{t:.0}:{v:.2e}")).collect();
    eprintln!(
        "G* {g_star:.4} at {f_star:.3} Hz, reached at t = {t_star:.1} s; channel {ch}, 0.75-1.5 f*: {}",
        line.join(" ")
    );
    // Below 0.9 G* (after the first windows of the start transient) the loop is bounded:
    // the amplitude does not grow from window to window.
    let below: Vec<f64> = a
        .iter()
        .filter(|(t, _)| *t > 8.0 && *t + 2.0 <= t_of(0.9 * g_star))
        .map(|x| x.1)
        .collect();
    assert!(below.len() >= 3, "{below:?}");
    // On the yaw-stiff vehicle the loop below critical decays from the start transient
    // (1.3e-3 m/s^2 in the first window) to the round-off floor (1e-9..3e-7 m/s^2 in this
    // band), where window-to-window ratios measure rounding, not growth: bounded means
    // staying three orders below the start, which a growing mode would not.
    assert!(
        below.iter().all(|v| *v <= 1e-3 * a[0].1),
        "{below:?} vs {}",
        a[0].1
    );
    // The amplitude turns from decay to growth where the gearing passes G* (4 s windows:
    // within 6 s, i.e. 0.03 of gearing), then grows by orders of magnitude.
    let (k_min, &(t_min, floor)) = a
        .iter()
        .enumerate()
        .min_by(|x, y| x.1 .1.total_cmp(&y.1 .1))
        .unwrap();
    let top = a.iter().map(|x| x.1).fold(0.0, f64::max);
    eprintln!(
        "minimum {floor:.2e} at t = {t_min:.0} s (G = {:.3}), peak {top:.2e}",
        g0 + rate * (t_min - start)
    );
    assert!(
        (t_min - t_star).abs() <= 6.0,
        "turn at {t_min} s, G* at {t_star} s"
    );
    // Just above G* the mode grows slowly from the round-off floor, where window-to-window
    // ratios measure rounding (seated pilot, 17 Dec 2026: 1.6e-9, 6.7e-9, 1.8e-9, 7.6e-9,
    // then 1.1e-6, 5.1e-4, ...): monotonic growth is asked for once the amplitude is out of
    // the floor (10x its minimum).
    let grown: Vec<f64> = a[k_min..]
        .iter()
        .map(|x| x.1)
        .skip_while(|v| *v < 10.0 * floor)
        .collect();
    assert!(grown.len() >= 3, "{grown:?}");
    assert!(grown.windows(2).all(|w| w[1] >= w[0]), "{grown:?}");
    assert!(
        top > 100.0 * floor,
        "grows after the crossing: {floor} -> {top}"
    );
    // Attitude held while bounded (the hold keeps the hover).
    let tilt = h
        .samples
        .iter()
        .filter(|s| s.t < t_star)
        .map(|s| s.roll.abs().max(s.pitch.abs()))
        .fold(0.0, f64::max);
    assert!(tilt < 0.02, "attitude {tilt} rad");
    // Crossing time: with G(t) linear, a growing mode has ln A = c + s (t - t0)^2 / 2, so the
    // local growth rate d ln A / dt is linear in t and vanishes at t0, where G(t0) is the
    // critical gearing of the nonlinear loop. Fit it on the windows of clear exponential
    // growth (amplitude above 3x the minimum, the seed level, and below 30 % of the peak).
    let pts: Vec<(f64, f64)> = a[k_min..]
        .windows(2)
        .filter(|w| w[0].1 > 3.0 * floor && w[1].1 < 0.3 * top)
        .map(|w| {
            (
                0.5 * (w[0].0 + w[1].0),
                (w[1].1 / w[0].1).ln() / (w[1].0 - w[0].0),
            )
        })
        .collect();
    assert!(pts.len() >= 3, "{pts:?}");
    let n = pts.len() as f64;
    let (mt, ms) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = pts.iter().map(|p| (p.0 - mt) * (p.1 - ms)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mt).powi(2)).sum::<f64>();
    let t0 = mt - ms / slope;
    let g_cross = g0 + rate * (t0 - start);
    eprintln!(
        "growth rate fit on {} windows: d(sigma)/dt {slope:.4} 1/s^2 ({:.2} 1/s per unit gearing), \
         zero at t = {t0:.1} s: G = {g_cross:.4} ({:+.1} % of G*)",
        pts.len(),
        slope / rate,
        100.0 * (g_cross / g_star - 1.0)
    );
    assert!(slope > 0.0);
    assert!(
        (g_cross / g_star - 1.0).abs() < 0.15,
        "crossing at G = {g_cross}, G* = {g_star}"
    );
}

#[test]
fn the_hold_keeps_the_hover_for_minutes_where_the_free_loop_drifts_away() {
    // Collective gearing 0.3, cyclic gearings 0: below every collective crossing (the 0.3 Hz
    // pilot-collective mode near 0.7, the bounce at 2.13; docs/closed_loop.md).
    let tilt = |h: &TimeHistory, t0: f64, t1: f64| {
        h.samples
            .iter()
            .filter(|s| s.t >= t0 && s.t < t1)
            .map(|s| s.roll.abs().max(s.pitch.abs()))
            .fold(0.0, f64::max)
    };
    let free = run(0.3, GearingRamp::default(), false, 120.0);
    let held = run(0.3, GearingRamp::default(), true, 240.0);
    let (f30, f120) = (tilt(&free, 0.0, 30.0), tilt(&free, 0.0, 120.0));
    let (h10, h240) = (tilt(&held, 0.0, 10.0), tilt(&held, 10.0, 240.0));
    eprintln!("max |roll|,|pitch|: free {f30:.4} rad by 30 s, {f120:.3} by 120 s; held {h10:.5} in the first 10 s, {h240:.5} over 10-240 s");
    // The hover oscillation grows without the hold (unstable, 0.058 Hz, doubling in ~11 s:
    // from 30 to 120 s it would grow ~300x if it stayed linear; it saturates near 0.6 rad) ...
    assert!(f120 > 0.2 && f120 > 5.0 * f30, "{f30} {f120}");
    // ... and stays within a fraction of a degree with it. The start from the trim (rotor
    // speed, drive and pilot states released together) rolls the aircraft by ~0.013 rad in
    // the first 4 s, faster than the hold's 0.1 Hz crossover can act; after that the hold
    // keeps both attitudes within 0.005 rad for minutes.
    assert!(
        held.stopped.is_none() && h10 < 0.02 && h240 < 0.005,
        "{h10} {h240}"
    );
}

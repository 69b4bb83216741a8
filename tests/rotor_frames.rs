//! Rotor frames of the collective-bounce limit cycle (paper Figure 7): the frames come from
//! the simulated limit cycle (an independent run of the same loop gives the same coning at
//! the frame instants), the drawn geometry reproduces the simulated flap, the cycle's
//! frequency is the linear analysis' critical frequency, and the SVG is written.
use std::sync::OnceLock;

use biopilot::closed_loop::rotor_frames::{capture, RotorFrames};
use biopilot::closed_loop::rotor_frames_plot::rotor_frames_svg;
use biopilot::closed_loop::{
    self, axis_margin, default_vehicle, LoopSettings, Scenario, TrimmedVehicle,
};
use biopilot::lti::StateSpace;
use biopilot::vehicle::Params;

fn vehicle() -> &'static TrimmedVehicle {
    static V: OnceLock<TrimmedVehicle> = OnceLock::new();
    V.get_or_init(|| TrimmedVehicle::new(Params::default(), 0.0).unwrap())
}

/// The Mayo 1989 pilot: its critical mode is the classic 3.5 Hz bounce, which grows into
/// the saturated limit cycle within a few seconds.
fn mayo() -> StateSpace {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/models/pilot-default-mayo1989.json"
    );
    biopilot::model_file::ModelFile::load(p).unwrap().model
}

struct Case {
    settings: LoopSettings,
    critical_hz: f64,
    frames: RotorFrames,
}

const DURATION: f64 = 6.0;

fn case() -> &'static Case {
    static C: OnceLock<Case> = OnceLock::new();
    C.get_or_init(|| {
        let v = default_vehicle().unwrap().model;
        let m = axis_margin(&v, &mayo(), &[1.0; 4], "collective", (1.0, 20.0)).unwrap();
        let settings = LoopSettings {
            gearing: [1.25 * m.critical_gearing.unwrap(), 0.0, 0.0, 0.0],
            ..Default::default()
        };
        let sc: Scenario = "bounce".parse().unwrap();
        let frames = capture(vehicle(), &mayo(), settings.clone(), &sc, DURATION, 5).unwrap();
        Case {
            settings,
            critical_hz: m.critical_freq_hz.unwrap(),
            frames,
        }
    })
}

#[test]
fn frames_are_instants_of_the_simulated_limit_cycle() {
    let c = case();
    let rf = &c.frames;
    let sc: Scenario = "bounce".parse().unwrap();
    let h = closed_loop::run(vehicle(), &mayo(), c.settings.clone(), &sc, DURATION, 1).unwrap();
    assert!(h.stopped.is_none());
    let at = |t: f64| {
        h.samples
            .iter()
            .find(|s| (s.t - t).abs() < 1e-9)
            .expect("a sample at the frame time")
    };
    for f in &rf.frames {
        let s = at(f.t);
        assert_eq!(s.coning, f.coning, "t = {}", f.t);
        assert_eq!(s.theta[0], f.theta_collective);
        let mean = f.blades.iter().map(|b| b.flap).sum::<f64>() / f.blades.len() as f64;
        assert!((mean - f.coning).abs() < 1e-12);
        assert!(f.t >= rf.cycle_start_s - 1e-3 && f.t <= rf.cycle_start_s + rf.period_s);
    }
    // The amplitude over the drawn cycle, from the independent run.
    let span: Vec<f64> = h
        .samples
        .iter()
        .filter(|s| s.t >= rf.cycle_start_s && s.t <= rf.cycle_start_s + rf.period_s)
        .map(|s| s.coning)
        .collect();
    let (lo, hi) = span
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, u), v| {
            (l.min(*v), u.max(*v))
        });
    eprintln!(
        "limit cycle {:.3} Hz (linear crossover {:.3} Hz), coning {:.2} +- {:.2} deg",
        1.0 / rf.period_s,
        c.critical_hz,
        rf.coning_mean.to_degrees(),
        rf.coning_amplitude.to_degrees()
    );
    assert!((0.5 * (hi - lo) - rf.coning_amplitude).abs() < 2e-3 * rf.coning_amplitude);
    // Above the critical gearing the limit cycle is bounded by the collective travel.
    assert!(rf.saturated);
    // Its frequency is the bounce mode's (saturation shifts it a little).
    assert!((1.0 / rf.period_s / c.critical_hz - 1.0).abs() < 0.15);
    // Five frames at equal phase: 1 ms apart from the ideal instants at most.
    for (j, f) in rf.frames.iter().enumerate() {
        let ideal = rf.cycle_start_s + j as f64 * rf.period_s / 5.0;
        assert!((f.t - ideal).abs() <= 1e-3 + 1e-9, "{} vs {ideal}", f.t);
    }
}

#[test]
fn drawn_blades_reproduce_the_simulated_flap_and_the_rotor_geometry() {
    let rf = &case().frames;
    let g = &rf.geometry;
    for f in &rf.frames {
        let mut drawn = 0.0;
        for b in &f.blades {
            assert_eq!(rf.exaggerated(b, 1.0), *b);
            let tip = g.tip(b);
            let up = tip[0] * g.k[0] + tip[1] * g.k[1] + tip[2] * g.k[2];
            drawn += (up / (g.radius - g.hinge_offset)).asin();
            // The tip is R from the hub centre only for zero flap and lag: check the
            // hinge-to-tip length instead.
            let h = g.hinge(b.azimuth);
            let l = ((tip[0] - h[0]).powi(2) + (tip[1] - h[1]).powi(2) + (tip[2] - h[2]).powi(2))
                .sqrt();
            assert!((l - (g.radius - g.hinge_offset)).abs() < 1e-9);
        }
        drawn /= f.blades.len() as f64;
        assert!((drawn - f.coning).abs() < 1e-9, "{drawn} vs {}", f.coning);
        // Exaggeration scales the perturbation about the cycle mean.
        let b = f.blades[0];
        let e = rf.exaggerated(&b, 3.0);
        assert!((e.flap - rf.coning_mean - 3.0 * (b.flap - rf.coning_mean)).abs() < 1e-12);
    }
}

#[test]
fn writes_an_svg_and_rejects_bad_requests() {
    let rf = &case().frames;
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("frames.svg");
    rotor_frames_svg(&p, rf, 1.0, "Rotor frames").unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.starts_with("<svg"), "{}", &text[..80]);
    assert!(text.trim_end().ends_with("</svg>"));
    assert!(text.contains("limit cycle") && text.contains("coning"));
    // One caption per frame, with the frame's time.
    for f in &rf.frames {
        assert!(text.contains(&format!("t {:.3} s", f.t)), "t {}", f.t);
    }
    let e = rotor_frames_svg(&dir.path().join("f.pdf"), rf, 1.0, "x").unwrap_err();
    assert!(e.to_string().contains(".svg"), "{e}");
    let e = rotor_frames_svg(&p, rf, f64::NAN, "x").unwrap_err();
    assert!(e.to_string().contains("exaggeration"), "{e}");
    let sc: Scenario = "bounce".parse().unwrap();
    let st = LoopSettings::default();
    let e = capture(vehicle(), &mayo(), st.clone(), &sc, 1.0, 1).unwrap_err();
    assert!(e.to_string().contains("frames"), "{e}");
    let e = capture(vehicle(), &mayo(), st, &sc, -1.0, 5).unwrap_err();
    assert!(e.to_string().contains("duration"), "{e}");
}

//! The online PAO margin on the real loop, without DDS: pilot_node's core (the embedded
//! default pilot, ZOH at 1 ms, with its probing dither) and puma_node's core (the nonlinear
//! Puma at hover, collective fed back with gearing G, cyclic not) stepped in lockstep
//! exactly as the two nodes do over DDS, the tap samples fed to the live monitor's
//! estimator, and the estimate compared with the model-based margin of the linearized
//! loop (`closed_loop::axis_margin`: critical gearing / G).
use biopilot::closed_loop::{axis_margin, default_pilot, default_vehicle};
use biopilot::lti::at_step;
use biopilot::pilot_node::app::PAO_BAND_HZ;
use biopilot::pilot_node::pao_live::{dither_band, estimators};
use biopilot::pilot_node::step::{CoreConfig as PilotConfig, PilotCore, Sample};
use biopilot::runtime::pao_tap::TapSample;
use biopilot::signal::pao_dither::Dither;
use biopilot::vehicle::core::{CoreConfig, InceptorSample, VehicleCore};
use biopilot::vehicle::excitation::Excitation;
use biopilot::vehicle::Params;

const DT: f64 = 1e-3;

/// `seconds` of the lockstep loop at collective gearing `g`; the tap samples.
fn lockstep(g: f64, seconds: f64, dither: &Dither) -> Vec<TapSample> {
    let pilot = default_pilot().model;
    let d = at_step::at_step(&pilot, DT).unwrap();
    let mut p = PilotCore::new(
        &d,
        PilotConfig {
            max_input: 200.0,
            output_limits: [0.5; 3],
            input_timeout_s: 0.1,
            input_decay_tau_s: 0.05,
        },
    )
    .unwrap();
    p.set_dither(dither.clone());
    let params = Params {
        gearing: [g, 0.0, 0.0, 0.0],
        ..Default::default()
    };
    let mut v = VehicleCore::new(CoreConfig {
        speed_kt: 0.0,
        params,
        dt: DT,
        max_input: 0.5,
        input_timeout_s: 0.1,
        input_decay_tau_s: 0.05,
        excitation: Excitation::default(),
    })
    .unwrap();
    let n = (seconds / DT) as usize;
    let mut out = Vec::with_capacity(n);
    let mut accel = v.output();
    for k in 0..n as i64 {
        p.accept(&Sample {
            stamp_ns: k,
            values: accel,
            received_mono_ns: 0,
        })
        .unwrap();
        let r = p.step(false);
        out.push(TapSample {
            accel: r.input,
            deflection: r.inceptors,
            dither: r.dither,
            stamp_ns: k,
        });
        v.accept(&InceptorSample {
            stamp_ns: k,
            values: r.inceptors,
            received_mono_ns: 0,
        })
        .unwrap();
        accel = v
            .step(false)
            .unwrap_or_else(|| panic!("vehicle stopped at {:?}", v.health()))
            .accel;
    }
    out
}

#[test]
fn online_collective_margin_tracks_the_linearized_loop_within_fifteen_percent() {
    let lin = axis_margin(
        &default_vehicle().unwrap().model,
        &default_pilot().model,
        &[1.0, 0.0, 0.0, 0.0],
        "collective",
        PAO_BAND_HZ,
    )
    .unwrap();
    let g_crit = lin.critical_gearing.expect("a collective crossover");
    let f_crit = lin.critical_freq_hz.unwrap();
    // The node's defaults: a 0.002 rad rms multisine of period 16.384 s (0.061 Hz
    // resolution: the 1 Hz lag-yaw crossing is sharp), 60 s of signal.
    let dither =
        Dither::multisine([0.002, 0.0, 0.0], 16_384, DT, dither_band(PAO_BAND_HZ)).unwrap();
    // The node's default pao.min_coherence (0.6, Tischler & Remple's gamma^2 criterion). At
    // 0.3 the estimate at 0.4 G* took a 0.61 Hz crossover of coherence 0.44 (margin 2.355,
    // wrong mode) for the 3.92 Hz bounce.
    let est = estimators(&dither, DT, PAO_BAND_HZ, 0.6);
    assert_eq!(est.len(), 1);
    for frac in [0.4, 0.7, 0.9] {
        let g = frac * g_crit;
        // The last 60 s of 70: the first seconds are the loop settling from rest.
        let s = lockstep(g, 70.0, &dither);
        let e = est[0].1.estimate(&s[10_000..], "collective").unwrap();
        let m = e.gain_margin.expect("an online crossover");
        let truth = g_crit / g;
        eprintln!(
            "G {g:.3} (critical {g_crit:.3} at {f_crit:.2} Hz): online margin {m:.3} at {:.2} Hz, \
             confidence {:.2}; model {truth:.3}",
            e.critical_freq_hz.unwrap(),
            e.confidence
        );
        // Issue 8 asks 15 %. With the periodic dither the estimate was within 1.3 % for the
        // issue-6 pilot (1 Hz crossing); for the seated pilot (bounce crossing near 3.9 Hz,
        // merge of issues 13-15) 4.1 %, 2.4 %, 2.1 % at 0.4, 0.7, 0.9 G*, coherence 0.97-1.00
        // (17 Dec 2026).
        assert!((m - truth).abs() / truth < 0.15, "G {g}: {m} vs {truth}");
        assert!((e.critical_freq_hz.unwrap() - f_crit).abs() < 0.25);
    }
}

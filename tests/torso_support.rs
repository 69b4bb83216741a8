//! Trunk support (`pilot::torso::support`, issue 13): the postural
//! stiffness calibrated against the measured seated modes, the cockpit seat
//! (backrest, lap belt, shoulder harness) and the seat configurations.
use biopilot::pilot::torso::support::postural::{
    calibrate_postural, calibration_model, measured_modes, PosturalSettings,
};
use biopilot::pilot::torso::support::{stored_postural, SeatParams};
use biopilot::pilot::torso::*;

/// (frequency [Hz], vertical effective mass [kg]) of the sagittal modes.
fn sagittal_modes(variant: Variant, seat: Seat) -> Vec<(f64, f64)> {
    let r = modes_on(variant, ArmMasses::Included, seat, 40).expect("modes");
    r.modes
        .iter()
        .filter(|m| m.plane == Plane::Sagittal)
        .map(|m| (m.frequency_hz, m.effective_mass_kg.z))
        .collect()
}

fn principal_vertical(m: &[(f64, f64)]) -> (f64, f64) {
    *m.iter().max_by(|a, b| a.1.total_cmp(&b.1)).expect("modes")
}

#[test]
fn seat_none_is_the_passive_torso() {
    // `--seat none` builds no element and gives the modes of `modes` (Tables 1-2
    // themselves are checked unchanged by tests/torso_calibration.rs).
    let (m, _) = calibrated_model(Variant::ThreeD, ArmMasses::Included).unwrap();
    assert!(support_for(&m, Seat::None).unwrap().elements.is_empty());
    for variant in [Variant::ThreeD, Variant::Sagittal] {
        let a = modes(variant, ArmMasses::Included, 12).unwrap();
        let b = modes_on(variant, ArmMasses::Included, Seat::None, 12).unwrap();
        for (x, y) in a.modes.iter().zip(&b.modes) {
            assert_eq!(x.frequency_hz, y.frequency_hz);
        }
    }
}

#[test]
fn upright_matches_the_measured_first_sagittal_mode() {
    let passive = sagittal_modes(Variant::Sagittal, Seat::None);
    let up = sagittal_modes(Variant::Sagittal, Seat::Upright);
    // The passive model rocks at ~0.29 Hz (paper Table 2); the measured mode is 1.10 Hz.
    assert!(passive[0].0 < 0.35, "passive first mode {}", passive[0].0);
    let f1 = up[0].0;
    assert!(
        (f1 / 1.10 - 1.0).abs() < 0.15,
        "upright first sagittal mode {f1} Hz, measured 1.10 Hz"
    );
    let (fv, mz) = principal_vertical(&up);
    assert!(
        (4.5..=5.5).contains(&fv),
        "upright principal vertical mode {fv} Hz ({mz} kg)"
    );
    // The 3D model's sagittal modes are the same (plane-symmetric body and support).
    let up3 = sagittal_modes(Variant::ThreeD, Seat::Upright);
    assert!((up3[0].0 / f1 - 1.0).abs() < 1e-6, "{} vs {f1}", up3[0].0);
}

#[test]
fn cockpit_has_no_sagittal_mode_below_upright() {
    let up = sagittal_modes(Variant::ThreeD, Seat::Upright);
    let ck = sagittal_modes(Variant::ThreeD, Seat::Cockpit);
    assert!(
        ck[0].0 >= up[0].0,
        "cockpit first sagittal {} Hz < upright {} Hz",
        ck[0].0,
        up[0].0
    );
    let (fv, mz) = principal_vertical(&ck);
    assert!(
        (4.5..=5.5).contains(&fv),
        "cockpit principal vertical mode {fv} Hz ({mz} kg)"
    );
    // The largest heave effective mass is still a large share of the body (not a local mode).
    assert!(mz > 20.0, "{mz} kg");
}

#[test]
fn stored_postural_calibration_is_reproduced_in_code() {
    let stored = stored_postural().unwrap();
    assert_eq!(stored.settings, PosturalSettings::default());
    let fresh = calibrate_postural(&stored.settings).unwrap();
    let (a, b) = (stored.params.stiffnesses(), fresh.params.stiffnesses());
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-3 * x.abs().max(1.0),
            "group {i}: stored {x} recomputed {y}"
        );
    }
    assert!((stored.params.damping_time_s / fresh.params.damping_time_s - 1.0).abs() < 1e-3);
    // Its targets are the measured column (shared/data/torso/modal_targets.csv).
    let t = measured_modes().unwrap();
    assert_eq!(t, vec![1.10, 2.20, 3.40, 4.90, 5.60, 8.10]);
    assert_eq!(stored.matches[0].measured_hz, 1.10);
}

#[test]
fn support_moves_with_the_seat_and_keeps_the_static_apparent_mass() {
    // Every element is relative (body-body or body-seat anchor), so at DC the
    // body follows the seat and the apparent mass is the body's mass.
    for seat in [Seat::Upright, Seat::Cockpit] {
        let frf = frf_on(Variant::ThreeD, ArmMasses::Included, seat, &[0.0, 1e-3]).unwrap();
        let (m, _) = calibrated_model(Variant::ThreeD, ArmMasses::Included).unwrap();
        for name in ["apparent_mass_z", "apparent_mass_x"] {
            let c = frf.curve(name).unwrap();
            assert!(
                (c.values[0].re / m.total_mass() - 1.0).abs() < 1e-6,
                "{seat} {name}: {:?}",
                c.values[0]
            );
        }
        let t = frf.curve("transmissibility_x").unwrap();
        assert!(
            (t.values[1].re - 1.0).abs() < 1e-4,
            "{seat}: {:?}",
            t.values[1]
        );
    }
}

#[test]
fn support_stiffness_is_symmetric_psd_and_adds_to_the_passive() {
    let (model, scales) = calibration_model().unwrap();
    let n = model.m_g.nrows();
    let s = support_for(&model, Seat::Cockpit).unwrap();
    assert!(s.elements.iter().any(|e| e.name.starts_with("backrest")));
    assert!(s.elements.iter().any(|e| e.name.starts_with("lap belt")));
    assert!(s
        .elements
        .iter()
        .any(|e| e.name.starts_with("shoulder harness")));
    let k = s.stiffness(n).unwrap();
    let (lam, _) = linalg::sym_eigen(&k).unwrap();
    assert!(linalg::asymmetry(&k) < 1e-12);
    let scale = lam.iter().fold(0.0f64, |a, l| a.max(l.abs()));
    assert!(lam.iter().all(|l| *l >= -1e-9 * scale), "{lam:?}");
    // More support, higher modes: cockpit >= upright >= none, mode by mode (Rayleigh).
    let f = |seat| {
        modal_analysis_on(&model, &scales, &support_for(&model, seat).unwrap())
            .unwrap()
            .frequencies_hz
    };
    let (f0, f1, f2) = (f(Seat::None), f(Seat::Upright), f(Seat::Cockpit));
    for (i, ((a, b), c)) in f0.iter().zip(&f1).zip(&f2).take(10).enumerate() {
        assert!(*b >= a * (1.0 - 1e-9) && *c >= b * (1.0 - 1e-9), "mode {i}");
    }
}

#[test]
fn bad_seat_data_is_a_named_error() {
    let good = include_str!("../data/cockpit/seat.csv");
    let p = SeatParams::parse(good).unwrap();
    assert_eq!(p.backrest_levels.len(), 4);
    for (from, to, field) in [
        (
            "backrest_k_normal,20000",
            "backrest_k_normal,-5",
            "backrest_k_normal",
        ),
        ("lap_belt_angle,45", "lap_belt_angle,120", "lap_belt_angle"),
        ("harness_k,5000", "harness_k,abc", "harness_k"),
        ("harness_level,T1,", "harness_lvl,T1,", "harness_level"),
    ] {
        assert!(good.contains(from), "{from}");
        let e = SeatParams::parse(&good.replace(from, to))
            .unwrap_err()
            .to_string();
        assert!(e.contains("seat.csv") && e.contains(field), "{e}");
    }
    // An unknown spine level is an error when the elements are built.
    let (model, _) = calibration_model().unwrap();
    let mut bad = SupportParams::stored().unwrap();
    bad.seat.backrest_levels = vec!["T99".into()];
    assert!(Support::build(&model, Seat::Cockpit, &bad).is_err());
    assert!("bogus".parse::<Seat>().is_err());
    assert_eq!("cockpit".parse::<Seat>().unwrap(), Seat::default());
}

#[test]
fn torso_mass_counts_each_body_once() {
    // Issue 13 item 3: V_S1 is carved out of the pelvis and was counted twice.
    let d = TorsoData::embedded().unwrap();
    let m = TorsoModel::new(ModelOptions {
        variant: Variant::ThreeD,
        arms: ArmMasses::Included,
        buttocks: true,
    })
    .unwrap();
    assert!(
        (d.total_mass() - m.total_mass()).abs() < 1e-9,
        "{}",
        d.total_mass()
    );
    assert!((d.total_mass() - 58.338).abs() < 1e-3);
    let zeta = d.buttocks_c / (2.0 * (d.buttocks_k * d.total_mass()).sqrt());
    assert!((m.default_damping_ratio - zeta).abs() < 1e-15);
    assert!(
        (m.default_damping_ratio - 0.374).abs() < 1e-3,
        "{}",
        m.default_damping_ratio
    );
}

#[test]
fn cli_selects_the_seat_and_rejects_a_bad_one() {
    let bin = env!("CARGO_BIN_EXE_biopilot");
    let out = std::process::Command::new(bin)
        .args([
            "torso",
            "modes",
            "--sagittal",
            "--seat",
            "upright",
            "--json",
            "-n",
            "3",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["seat"], "upright");
    let f1 = v["modes"][0]["frequency_hz"].as_f64().unwrap();
    assert!((f1 / 1.10 - 1.0).abs() < 0.15, "{f1}");
    let bad = std::process::Command::new(bin)
        .args(["bdft", "--seat", "sofa"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        !bad.status.success() && err.contains("--seat") && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn embedded_default_pilot_records_the_cockpit_seat() {
    let v: serde_json::Value =
        serde_json::from_str(include_str!("../models/pilot-default.json")).unwrap();
    assert_eq!(v["metadata"]["seat"], "cockpit");
    assert_eq!(v["metadata"]["task"], "PT");
}

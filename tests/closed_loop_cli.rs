//! The closed-loop commands: their JSON equals the library's answer, the CSV has the
//! documented columns, and bad input gets a clear error without a panic.
use assert_cmd::Command;
use biopilot::closed_loop::{
    axis_margin, default_pilot, default_vehicle, mimo, scenario::CSV_HEADER,
};
use serde_json::Value;

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::cargo_bin("biopilot")
        .unwrap()
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

/// The Mayo 1989 heave -> collective pilot (the embedded default before issue 6), kept for
/// comparison: its expectations hold for it, not for whatever the default is.
const MAYO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/models/pilot-default-mayo1989.json"
);

#[test]
fn margin_json_is_the_library_margin_of_the_default_models() {
    let (code, out, err) = run(&["margin", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let (veh, pil) = (default_vehicle().unwrap().model, default_pilot().model);
    let axes = v["axes"].as_array().unwrap();
    assert_eq!(axes.len(), pil.n_outputs());
    for (a, port) in axes.iter().zip(pil.outputs()) {
        let lib = axis_margin(&veh, &pil, &[1.0; 4], &port.name, (1.0, 20.0)).unwrap();
        assert_eq!(a["axis"], port.name.as_str());
        assert_eq!(a["critical_gearing"].as_f64(), lib.critical_gearing);
        assert_eq!(a["critical_freq_hz"].as_f64(), lib.critical_freq_hz);
    }
    let has_cyclic = mimo::CYCLIC.iter().all(|c| pil.output_index(c).is_ok());
    if has_cyclic {
        let lib = mimo::cyclic_margin(&veh, &pil, &[1.0; 4], (1.0, 20.0)).unwrap();
        assert_eq!(v["cyclic_mimo"]["gain_margin"].as_f64(), lib.gain_margin);
    } else {
        assert!(v["cyclic_mimo"].is_null());
    }
}

#[test]
fn margin_of_the_mayo_pilot_is_collective_only() {
    let (code, out, err) = run(&["margin", "--pilot", MAYO, "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let axes = v["axes"].as_array().unwrap();
    assert_eq!(axes.len(), 1);
    assert_eq!(axes[0]["axis"], "collective");
    assert!(v["cyclic_mimo"].is_null(), "no cyclic outputs");
}

/// Locus at the given gearings: damping > 0 below, < 0 above the critical gearing, and
/// continuous in frequency through the crossing.
fn check_locus_crosses(extra: &[&str], below: f64, above: f64, df_hz: f64) -> f64 {
    let gs = format!("{below},{above}");
    let mut args = vec!["bounce", "--gearing", gs.as_str(), "--json"];
    args.extend_from_slice(extra);
    let (code, out, err) = run(&args);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let l = v["locus"].as_array().unwrap();
    assert_eq!(l.len(), 2);
    assert!(l[0]["damping"].as_f64().unwrap() > 0.0, "{extra:?} {below}");
    assert!(l[1]["damping"].as_f64().unwrap() < 0.0, "{extra:?} {above}");
    let fc = v["margin"]["critical_freq_hz"].as_f64().unwrap();
    for p in l {
        assert!((p["freq_hz"].as_f64().unwrap() - fc).abs() < df_hz, "{p}");
    }
    v["margin"]["critical_gearing"].as_f64().unwrap()
}

#[test]
fn bounce_locus_reaches_zero_damping_at_the_critical_gearing() {
    // Whatever the default pilot: 10 % either side of the library's critical gearing.
    let lib = axis_margin(
        &default_vehicle().unwrap().model,
        &default_pilot().model,
        &[1.0; 4],
        "collective",
        (1.0, 20.0),
    )
    .unwrap();
    let (gc, fc) = (lib.critical_gearing.unwrap(), lib.critical_freq_hz.unwrap());
    let cli = check_locus_crosses(&[], 0.9 * gc, 1.1 * gc, 0.1 * fc);
    assert_eq!(cli, gc);
}

#[test]
fn mayo_pilot_bounce_is_stable_at_half_and_unstable_at_one_and_a_half_nominal() {
    // Mayo's pilot: the 3.5 Hz arm mode crosses near nominal gearing (docs/closed_loop.md).
    let gc = check_locus_crosses(&["--pilot", MAYO], 0.5, 1.5, 0.5);
    assert!(gc > 0.5 && gc < 1.5, "{gc}");
}

#[test]
fn bounce_sweep_from_zero_gearing_works() {
    // 0:3:7 used to fail on a rounding of the locus continuation to -5.6e-17.
    let (code, out, err) = run(&["bounce", "--gearing", "0:3:7", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let g: Vec<f64> = v["locus"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["gearing"].as_f64().unwrap())
        .collect();
    assert_eq!(g, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]);
}

#[test]
fn sim_writes_the_documented_csv() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("b.csv");
    let (code, _, err) = run(&[
        "sim",
        "--scenario",
        "bounce",
        "--gearing",
        "0,0.5",
        "--duration",
        "0.2",
        "--every",
        "10",
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), CSV_HEADER);
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 2 * 20, "two runs of 200 steps, every 10th");
    let ncol = CSV_HEADER.split(',').count();
    assert!(rows.iter().all(|r| r.split(',').count() == ncol));
}

#[test]
fn bad_input_is_a_clear_error() {
    for (args, needle) in [
        (
            vec!["sim", "--scenario", "loop-the-loop"],
            "unknown scenario",
        ),
        (vec!["bounce", "--gearing", "3:1:5"], "STOP > START"),
        (vec!["bounce", "--gearing=-1,2"], "gearing"),
        (
            vec!["margin", "--pilot", "/nonexistent.json"],
            "nonexistent",
        ),
        (vec!["sim", "--scenario", "bounce", "--dt", "0.01"], "step"),
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn bounce_branch_tracks_the_crossover_nearest_the_requested_frequency() {
    let lib = axis_margin(
        &default_vehicle().unwrap().model,
        &default_pilot().model,
        &[1.0; 4],
        "collective",
        (1.0, 20.0),
    )
    .unwrap();
    // The library's phase crossover in the band nearest 4 Hz, and its gearing.
    let (f, k) = lib
        .crossovers_hz
        .iter()
        .zip(&lib.crossover_gearings)
        .filter(|(f, _)| (1.0..=20.0).contains(*f))
        .min_by(|a, b| (a.0 - 4.0).abs().total_cmp(&(b.0 - 4.0).abs()))
        .map(|(f, k)| (*f, *k))
        .unwrap();
    let gs = format!("{},{}", 0.9 * k, 1.1 * k);
    let (code, out, err) = run(&["bounce", "--gearing", &gs, "--branch-hz", "4", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let b = &v["branch"];
    assert_eq!(b["critical_freq_hz"].as_f64(), Some(f));
    assert_eq!(b["critical_gearing"].as_f64(), Some(k));
    let l = b["locus"].as_array().unwrap();
    assert!(l[0]["damping"].as_f64().unwrap() > 0.0, "{}", l[0]);
    assert!(l[1]["damping"].as_f64().unwrap() < 0.0, "{}", l[1]);
}

#[test]
fn sim_collective_gearing_holds_the_collective_axis() {
    let (code, out, err) = run(&[
        "sim",
        "--scenario",
        "roll-doublet",
        "--gearing",
        "0.5,1",
        "--collective-gearing",
        "0",
        "--duration",
        "0.05",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let g: Vec<Vec<f64>> = v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| serde_json::from_value(r["gearing"].clone()).unwrap())
        .collect();
    assert_eq!(g, vec![vec![0.0, 0.5, 0.5, 0.5], vec![0.0, 1.0, 1.0, 1.0]]);
    let (code, _, err) = run(&["sim", "--scenario", "bounce", "--collective-gearing=-1"]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("collective-gearing") && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn sim_excitation_ramp_and_hold_options_work_and_bad_values_are_named() {
    let (code, out, err) = run(&[
        "sim",
        "--scenario",
        "bounce",
        "--excitation",
        "doublet:collective:0.01:0.2:0.4",
        "--collective-gearing",
        "0.2",
        "--gearing-ramp",
        "0.5:0.1:0.6",
        "--hold",
        "--duration",
        "0.5",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["scenario"], "excitation");
    let g: Vec<f64> = serde_json::from_value(v["runs"][0]["final_gearing"].clone()).unwrap();
    // Last step at t = 0.499 s: 0.2 + 0.5 (0.499 - 0.1), below the cap.
    assert!((g[0] - (0.2 + 0.5 * (0.499 - 0.1))).abs() < 1e-12, "{g:?}");
    assert_eq!(g[1..], [1.0, 1.0, 1.0]);
    for (args, want) in [
        (vec!["--excitation", "bogus"], "--excitation"),
        (
            vec!["--excitation", "chirp:collective:0.01:0:1"],
            "--excitation type",
        ),
        (
            vec!["--excitation", "step:throttle:0.01:0:1"],
            "--excitation channel",
        ),
        (vec!["--excitation", "step:collective:1:0:1"], "amplitude"),
        (vec!["--gearing-ramp=-1"], "gearing_ramp.collective"),
        (vec!["--gearing-ramp", "0.1:0:0.5"], "gearing_ramp.max"),
        (
            vec!["--gearing-ramp", "0.1", "--gearing-ramp-axis", "yaw"],
            "--gearing-ramp-axis",
        ),
        (vec!["--hold-gains", "1,2"], "--hold-gains"),
        (vec!["--hold", "--hold-gains", "5,0,0"], "hold.pitch_gain"),
    ] {
        let mut a = vec!["sim", "--scenario", "bounce", "--duration", "0.01"];
        a.extend(args.iter().copied());
        let (code, _, err) = run(&a);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(
            err.contains(want) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

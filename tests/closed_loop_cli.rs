//! The closed-loop commands: their JSON equals the library's answer, the CSV has the
//! documented columns, and bad input gets a clear error without a panic.
use assert_cmd::Command;
use biopilot::closed_loop::{axis_margin, default_pilot, default_vehicle, scenario::CSV_HEADER};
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

#[test]
fn margin_json_is_the_library_margin_of_the_default_models() {
    let (code, out, err) = run(&["margin", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let lib = axis_margin(
        &default_vehicle().unwrap().model,
        &default_pilot().model,
        &[1.0; 4],
        "collective",
        (1.0, 20.0),
    )
    .unwrap();
    let cli = v["axes"][0]["critical_gearing"].as_f64().unwrap();
    assert_eq!(cli, lib.critical_gearing.unwrap());
    assert!(
        v["cyclic_mimo"].is_null(),
        "the default pilot has no cyclic outputs"
    );
}

#[test]
fn bounce_locus_reaches_zero_damping_at_the_critical_gearing() {
    let (code, out, err) = run(&["bounce", "--gearing", "0.5,1.5", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let l = v["locus"].as_array().unwrap();
    assert_eq!(l.len(), 2);
    // Stable below, unstable above the critical gearing, continuous in frequency.
    assert!(l[0]["damping"].as_f64().unwrap() > 0.0);
    assert!(l[1]["damping"].as_f64().unwrap() < 0.0);
    let fc = v["margin"]["critical_freq_hz"].as_f64().unwrap();
    for p in l {
        assert!((p["freq_hz"].as_f64().unwrap() - fc).abs() < 0.5);
    }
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

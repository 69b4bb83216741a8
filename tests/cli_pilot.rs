//! CLI: `biopilot bdft --config full`, `biopilot build`, `biopilot sweep`.
use assert_cmd::Command;
use biopilot::lti::freq_response;
use biopilot::model_file::ModelFile;

fn bin() -> Command {
    Command::cargo_bin("biopilot").unwrap()
}

fn ok(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn bdft_full_has_all_channels_and_the_arms_only_beside_them() {
    let out = bin()
        .args([
            "bdft",
            "--config",
            "full",
            "--task",
            "FT",
            "--collective",
            "0.5",
            "--freqs",
            "0.5,2,5",
            "--json",
        ])
        .output()
        .unwrap();
    ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = v["responses"].as_array().unwrap();
    assert_eq!(r.len(), 18, "6 inputs x 3 outputs");
    assert_eq!(v["arms_only"].as_array().unwrap().len(), 9);
    assert!(r
        .iter()
        .any(|c| c["input"] == "ang_accel_y" && c["output"] == "cyclic_longitudinal"));
}

#[test]
fn build_writes_a_model_within_its_stated_error_on_every_channel() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("pilot.json");
    let out = bin()
        .args([
            "build",
            "--stature",
            "1.72",
            "--bmi",
            "24",
            "--task",
            "PT",
            "-o",
        ])
        .arg(&path)
        .arg("--json")
        .output()
        .unwrap();
    ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let err = v["max_relative_error"].as_f64().unwrap();
    assert!(err <= 0.01, "{err}");
    let mf = ModelFile::load(&path).unwrap();
    let md = &mf.metadata;
    assert_eq!(md["subject"]["stature_m"], 1.72);
    assert_eq!(md["task"], "PT");
    assert_eq!(md["order"].as_u64().unwrap() as usize, mf.model.n_states());
    assert_eq!(md["max_relative_error"].as_f64().unwrap(), err);
    assert!(md["source"]
        .as_str()
        .unwrap()
        .contains(env!("CARGO_PKG_VERSION")));
    // Independent of the stored numbers: the reduced model is a fraction of
    // the full order and its FRF is finite on the node's channels.
    assert!(mf.model.n_states() < v["full_order"].as_u64().unwrap() as usize / 3);
    let g = freq_response(&mf.model, &[0.1, 1.0, 15.0]).unwrap();
    assert!((0..3).all(|k| g.value(k, 0, 2).norm().is_finite()));
    assert_eq!(mf.model.n_inputs(), 6);
}

#[test]
fn build_rejects_a_bad_subject_with_a_clear_error() {
    let out = bin()
        .args(["build", "--stature", "3.5", "-o", "/tmp/never-written.json"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("stature"));
}

#[test]
fn sweep_writes_one_csv_row_per_case() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.csv");
    let out = bin()
        .args([
            "sweep",
            "--stature",
            "1.7,1.8",
            "--bmi",
            "25",
            "--sex",
            "male",
            "--jobs",
            "2",
            "-o",
        ])
        .arg(&path)
        .output()
        .unwrap();
    ok(&out);
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert!(lines[0].starts_with("case,sex,"));
    assert!(
        lines[1].ends_with(",\"\""),
        "no error in case 0: {}",
        lines[1]
    );
}

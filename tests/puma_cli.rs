//! `biopilot puma` commands: JSON trim, linearize to a loadable model file, bad input.
use assert_cmd::Command;
use biopilot::model_file::ModelFile;

#[test]
fn trim_json_and_linearize_file() {
    let out = Command::cargo_bin("biopilot")
        .unwrap()
        .args(["puma", "trim", "--speed", "0", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let w = v["weight_n"].as_f64().unwrap();
    let t = v["thrust_n"].as_f64().unwrap();
    assert!((t / w - 1.0).abs() < 0.02);
    assert!(v["residual_norm"].as_f64().unwrap() < 4e-3);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("puma.json");
    let st = Command::cargo_bin("biopilot")
        .unwrap()
        .args([
            "puma",
            "linearize",
            "--speed",
            "0",
            "--azimuth-samples",
            "4",
            "-o",
        ])
        .arg(&path)
        .output()
        .unwrap();
    assert!(st.status.success());
    let f = ModelFile::load(&path).unwrap();
    assert_eq!(f.model.inputs().len(), 4);
    assert!(f.model.output_index("accel_z").is_ok());
    assert!(f.model.input_index("pedals").is_ok());
}

#[test]
fn bad_speed_is_a_clear_error() {
    let out = Command::cargo_bin("biopilot")
        .unwrap()
        .args(["puma", "trim", "--speed", "500"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("speed"), "{err}");
}

#[test]
fn simulate_prints_the_kick_and_one_row_per_step_and_names_bad_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let inputs = dir.path().join("u.csv");
    std::fs::write(
        &inputs,
        "collective,cyclic_longitudinal,cyclic_lateral\n0.001,0,0\n0,0,0\n0,0.001,0\n",
    )
    .unwrap();
    let out = Command::cargo_bin("biopilot")
        .unwrap()
        .args([
            "puma",
            "simulate",
            "--steps",
            "3",
            "-p",
            "dt:=0.0005",
            "--inputs",
        ])
        .arg(&inputs)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 4, "{text}");
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 8);
        assert_eq!(r[0], k as f64);
        assert!((r[1] - k as f64 * 0.0005).abs() < 1e-15);
        assert!(r[2..].iter().all(|v| v.is_finite()));
    }
    for (args, needle) in [
        (vec!["-p", "excitation.type:=chirp"], "excitation.type"),
        (vec!["-p", "dt:=0.01"], "parameter dt"),
        (vec!["-p", "nonsense:=1"], "unknown parameter"),
    ] {
        let out = Command::cargo_bin("biopilot")
            .unwrap()
            .args(["puma", "simulate", "--steps", "1"])
            .args(&args)
            .output()
            .unwrap();
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn gearing_takes_one_comma_list_of_four() {
    let run = |g: &str| {
        Command::cargo_bin("biopilot")
            .unwrap()
            .args(["puma", "trim", "--speed", "0", "--json", "--gearing", g])
            .output()
            .unwrap()
    };
    let ok = run("1,1.5,1,1");
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let short = run("1,1");
    assert_eq!(short.status.code(), Some(1), "an error exit, not a panic");
    assert!(String::from_utf8_lossy(&short.stderr).contains("--gearing needs 4 values"));
}

#[test]
fn izz_scale_must_be_positive() {
    for bad in ["--izz-scale=0", "--izz-scale=-2", "--izz-scale=nan"] {
        let out = Command::cargo_bin("biopilot")
            .unwrap()
            .args(["puma", "trim", bad])
            .output()
            .unwrap();
        assert!(!out.status.success(), "{bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--izz-scale"), "{bad}: {err}");
    }
}

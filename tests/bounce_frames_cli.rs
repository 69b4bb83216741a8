//! `biopilot bounce --frames FILE.svg`: writes the limit-cycle rotor frames and reports
//! them in the JSON; bad requests are clear errors.
use assert_cmd::Command;

const MAYO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/models/pilot-default-mayo1989.json"
);

fn bounce(args: &[&str]) -> std::process::Output {
    Command::cargo_bin("biopilot")
        .unwrap()
        .arg("bounce")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn frames_svg_is_written_from_the_limit_cycle_above_the_critical_gearing() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("frames.svg");
    let s = svg.to_str().unwrap();
    let out = bounce(&[
        "--gearing",
        "1",
        "--pilot",
        MAYO,
        "--frames",
        s,
        "--frames-factor",
        "1.25",
        "--duration",
        "6",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f = &v["frames"];
    let gc = v["margin"]["critical_gearing"].as_f64().unwrap();
    let fc = v["margin"]["critical_freq_hz"].as_f64().unwrap();
    // Collective only, at 1.25 x the critical gearing the command itself reports.
    assert!((f["gearing"].as_f64().unwrap() / gc - 1.25).abs() < 1e-12);
    let period = f["period_s"].as_f64().unwrap();
    assert!(
        (1.0 / period / fc - 1.0).abs() < 0.15,
        "{period} s vs {fc} Hz"
    );
    assert!(f["saturated"].as_bool().unwrap());
    let frames = f["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 5);
    for fr in frames {
        let blades = fr["blades"].as_array().unwrap();
        assert_eq!(blades.len(), 4);
        let mean = blades
            .iter()
            .map(|b| b["flap"].as_f64().unwrap())
            .sum::<f64>()
            / 4.0;
        assert!((mean - fr["coning"].as_f64().unwrap()).abs() < 1e-12);
    }
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
}

#[test]
fn bad_frames_requests_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("f.svg");
    let s = svg.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--frames", s, "--frames-factor", "0.9"],
            "--frames-factor",
        ),
        (vec!["--frames", s, "--frames-count", "1"], "frames"),
        (vec!["--frames", "f.txt"], ".svg"),
    ] {
        let mut a = vec!["--gearing", "1", "--pilot", MAYO, "--duration", "1"];
        a.extend(args);
        let out = bounce(&a);
        assert!(!out.status.success(), "{a:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{a:?}: {err}");
    }
    assert!(!svg.exists());
}

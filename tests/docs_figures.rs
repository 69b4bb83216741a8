//! The figures the docs quote (`docs/figures.json`, written by
//! `cargo run --release --example docs_figures`) against a fresh run of the `biopilot` CLI:
//! the PAO verdict and critical gearings of the default pilot x hover Puma (`margin --json`)
//! and the passive torso's modes (`torso modes --json`). A change to the model that moves
//! them fails here until the figures are regenerated, so the docs cannot drift.
use std::process::Command;

use serde_json::Value;

fn figures() -> Value {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/figures.json");
    let text =
        std::fs::read_to_string(p).expect("docs/figures.json (run the docs_figures example)");
    serde_json::from_str(&text).expect("docs/figures.json is JSON")
}

fn cli(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_biopilot"))
        .args(args)
        .output()
        .expect("biopilot runs");
    assert!(
        out.status.success(),
        "biopilot {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("--json output")
}

/// `want` is rounded to `digits` decimals in the file.
fn close(got: f64, want: f64, digits: i32, what: &str) {
    let tol = 0.5 * 10f64.powi(-digits) + 1e-9 * want.abs();
    assert!(
        (got - want).abs() <= tol,
        "{what}: fresh run {got}, docs/figures.json {want}"
    );
}

#[test]
fn margin_figures_match_a_fresh_run() {
    let f = figures();
    let want = &f["margin_default"];
    let run = cli(&["margin", "--json"]);
    let an = &run["analysis"];
    assert_eq!(an["verdict"]["verdict"], want["verdict"], "verdict");
    let want_rays = want["rays"].as_array().expect("rays");
    assert!(!want_rays.is_empty());
    for w in want_rays {
        let name = w["ray"].as_str().unwrap();
        let r = an["rays"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["ray"] == name)
            .unwrap_or_else(|| panic!("ray {name} missing in the fresh run"));
        assert_eq!(r["stable"], w["stable"], "{name}: stable");
        match (
            w["critical_gearing"].as_f64(),
            r["critical_gearing"].as_f64(),
        ) {
            (Some(a), Some(b)) => close(b, a, 4, &format!("{name} critical gearing")),
            (None, None) => {}
            (a, b) => panic!("{name}: critical gearing {b:?} fresh, {a:?} in the docs"),
        }
        if let (Some(a), Some(b)) = (
            w["critical_freq_hz"].as_f64(),
            r["critical_freq_hz"].as_f64(),
        ) {
            close(b, a, 3, &format!("{name} critical frequency"));
        }
    }
}

#[test]
fn torso_figures_match_a_fresh_run() {
    let f = figures();
    let want = f["torso"]["passive_3d"].as_array().expect("passive_3d");
    assert_eq!(want.len(), 10);
    let run = cli(&["torso", "modes", "--json", "--seat", "none"]);
    let modes = run["modes"].as_array().expect("modes");
    for (w, m) in want.iter().zip(modes) {
        close(
            m["frequency_hz"].as_f64().unwrap(),
            w["freq_hz"].as_f64().unwrap(),
            4,
            &format!("torso mode {}", w["index"]),
        );
        // and the file still sits within 5 % of the paper's Table 2 (README, docs/torso.md)
        let (f_model, f_paper) = (
            w["freq_hz"].as_f64().unwrap(),
            w["paper_hz"].as_f64().unwrap(),
        );
        assert!(
            (f_model / f_paper - 1.0).abs() < 0.05,
            "mode {}: {f_model} vs paper {f_paper}",
            w["index"]
        );
    }
}

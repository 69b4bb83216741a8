//! The closed-loop commands: their JSON equals the library's answer, the CSV has the
//! documented columns, and bad input gets a clear error without a panic.
use assert_cmd::Command;
use biopilot::closed_loop::{
    analyze, default_pilot, default_vehicle, scenario::CSV_HEADER, AnalysisOptions, LoopModel,
    PaoAnalysis,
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

/// The library's fast-path analysis of the default models at gearing 1.
fn library_analysis() -> PaoAnalysis {
    let (veh, pil) = (default_vehicle().unwrap().model, default_pilot().model);
    let mut lm = LoopModel::new(&veh, &pil).unwrap();
    analyze(&mut lm, &[1.0; 4], &AnalysisOptions::default()).unwrap()
}

#[test]
fn margin_json_is_the_library_analysis_of_the_default_models() {
    let (code, out, err) = run(&["margin", "--json", "--fast"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let lib = library_analysis();
    let a = &v["analysis"];
    assert_eq!(a["verdict"]["verdict"], lib.verdict.verdict.as_str());
    assert_eq!(
        a["verdict"]["unstable_modes"].as_array().unwrap().len(),
        lib.verdict.unstable_modes.len()
    );
    let rays = a["rays"].as_array().unwrap();
    assert_eq!(rays.len(), lib.rays.len());
    let pil = default_pilot().model;
    for (port, r) in pil.outputs().iter().zip(rays) {
        assert_eq!(r["ray"], port.name.as_str(), "one ray per pilot axis first");
    }
    for (r, l) in rays.iter().zip(&lib.rays) {
        assert_eq!(r["ray"], l.ray.as_str());
        assert_eq!(r["critical_gearing"].as_f64(), l.critical_gearing);
        assert_eq!(r["critical_freq_hz"].as_f64(), l.critical_freq_hz);
        assert_eq!(r["gain_margin"].as_f64(), l.gain_margin);
        assert_eq!(r["stable"].as_bool(), Some(l.stable));
    }
    assert_eq!(a["band_hz"][1].as_f64(), Some(500.0));
}

#[test]
fn margin_prints_the_verdict_before_the_margins() {
    let (code, out, err) = run(&["margin", "--fast"]);
    assert_eq!(code, Some(0), "{err}");
    let verdict = out.find("verdict ").expect("a verdict line");
    let margins = out.find("margins:").expect("a margins section");
    assert!(verdict < margins, "{out}");
    let lib = library_analysis();
    assert!(out.contains(lib.verdict.verdict.as_str()), "{out}");
}

#[test]
fn margin_of_the_mayo_pilot_is_collective_only() {
    let (code, out, err) = run(&["margin", "--pilot", MAYO, "--json", "--fast"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let rays = v["analysis"]["rays"].as_array().unwrap();
    assert_eq!(rays.len(), 1, "one axis: no cyclic pair, no 'all' ray");
    assert_eq!(rays[0]["ray"], "collective");
}

#[test]
fn margin_population_runs_and_reports_its_envelope() {
    let (code, out, err) = run(&[
        "margin", "--sample", "3", "--seed", "2", "--fast", "--jobs", "2", "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let env = &v["envelope"];
    assert_eq!(env["members"], 3);
    assert_eq!(
        env["analysed"].as_u64().unwrap() + env["failed"].as_u64().unwrap(),
        3
    );
    let members = v["members"].as_array().unwrap();
    assert_eq!(members.len(), 3);
    let coll = env["rays"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["ray"] == "collective")
        .expect("a collective envelope");
    let g: Vec<f64> = coll["critical_gearings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // P5 <= P50 <= P95 within [min, max] of the members' own critical gearings.
    let p = |k: &str| coll[k].as_f64().unwrap();
    assert!(
        p("min") <= p("p5") && p("p5") <= p("p50") && p("p50") <= p("p95") && p("p95") <= p("max")
    );
    let mut own: Vec<f64> = members
        .iter()
        .filter_map(|m| {
            m["rays"]
                .as_array()?
                .iter()
                .find(|r| r["ray"] == "collective")?["critical_gearing"]
                .as_f64()
        })
        .collect();
    own.sort_by(f64::total_cmp);
    assert_eq!(g, own);
    // The unstable fraction is the members' own verdict on that ray.
    let unstable = members
        .iter()
        .filter(|m| {
            m["rays"].as_array().is_some_and(|rs| {
                rs.iter()
                    .any(|r| r["ray"] == "collective" && r["stable"] == false)
            })
        })
        .count() as f64;
    let n = env["analysed"].as_f64().unwrap();
    assert!((coll["fraction_unstable"].as_f64().unwrap() - unstable / n).abs() < 1e-12);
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
    let lib = library_analysis();
    let c = lib.ray("collective").unwrap();
    let (gc, fc) = (c.critical_gearing.unwrap(), c.critical_freq_hz.unwrap());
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
        (vec!["margin", "--plot", "x.svg"], "--sample"),
        (vec!["margin", "--dt", "0"], "--dt"),
        (vec!["margin", "--gearing", "1,nan,1,1"], "gearing"),
        (vec!["margin", "--sample", "0"], "--sample"),
        (vec!["margin", "--sample", "2", "--plot", "x.pdf"], ".svg"),
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn bounce_branch_tracks_the_crossover_nearest_the_requested_frequency() {
    let lib = library_analysis();
    // The library's destabilizing collective crossing nearest 4 Hz, and its gearing.
    let (f, k) = lib
        .ray("collective")
        .unwrap()
        .crossings
        .iter()
        .filter(|c| c.change > 0)
        .min_by(|a, b| (a.freq_hz - 4.0).abs().total_cmp(&(b.freq_hz - 4.0).abs()))
        .map(|c| (c.freq_hz, c.gearing))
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

/// Issue 15's reproducer: with the yaw inertia doubled the collective loop goes unstable
/// through a ~1 Hz crossing (lag-yaw coupling) below the old 1-20 Hz search band's lower
/// edge; main printed a gain margin of 2.24 there. The analysis must report that crossing,
/// call the loop unstable at gearing 1, and agree with the closed-loop eigenvalues either
/// side of the critical gearing.
#[test]
fn doubled_yaw_inertia_is_not_called_safe() {
    use biopilot::closed_loop::closed_loop;
    use biopilot::lti::poles;
    use biopilot::model_file::ModelFile;
    // Frozen models of that case (tests/data/issue15/README.md): today's pilot and vehicle no
    // longer have the crossing.
    let d = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/issue15/");
    let p = &format!("{d}puma_hover_izz2_constant_speed.json");
    let pilot = &format!("{d}pilot_issue6_passive_torso.json");
    let (code, out, err) = run(&["margin", "--pilot", pilot, "--vehicle", p, "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let a = &v["analysis"];
    let coll = a["rays"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["ray"] == "collective")
        .unwrap();
    let k = coll["critical_gearing"].as_f64().unwrap();
    let f = coll["critical_freq_hz"].as_f64().unwrap();
    assert!(
        (0.9..1.1).contains(&f),
        "critical frequency {f} Hz (issue: 0.985 Hz)"
    );
    assert!(k < 1.0, "critical gearing {k} (issue: 0.45)");
    assert!(coll["gain_margin"].as_f64().unwrap() < 1.0);
    assert_eq!(coll["stable"], false);
    assert_ne!(a["verdict"]["verdict"], "STABLE");
    assert!(
        a["verdict"]["unstable_modes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m["pao"] == true && (m["freq_hz"].as_f64().unwrap() - f).abs() < 0.1),
        "{}",
        a["verdict"]
    );
    // Eigenvalue truth: one more unstable pair just above the critical collective gearing
    // than just below it (other axes at 1), the new pair near f.
    let veh = ModelFile::load(p).unwrap().model;
    let pil = ModelFile::load(pilot).unwrap().model;
    let unstable = |g: f64| -> Vec<f64> {
        let cl = closed_loop(&veh, &pil, &[g, 1.0, 1.0, 1.0]).unwrap();
        poles(&cl)
            .unwrap()
            .iter()
            .filter(|q| q.re > 1e-9 * (1.0 + q.re.hypot(q.im)))
            .map(|q| q.im.abs() / (2.0 * std::f64::consts::PI))
            .collect()
    };
    let (below, above) = (unstable(0.98 * k), unstable(1.02 * k));
    assert_eq!(above.len(), below.len() + 2, "{below:?} -> {above:?}");
    assert!(above.iter().any(|x| (x - f).abs() < 0.02 * f), "{above:?}");
}

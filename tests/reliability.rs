//! Issue 17: hostile parameters, untrusted files, a closed stdout, non-finite FRFs. No DDS:
//! everything here runs the nodes' start-up (`setup`) or the CLI, never a participant.
//!
//! Some reproducers used to hang (a FIFO as a file) or take a minute (a quadratic check);
//! those run under a watchdog that fails the test instead of hanging CI. The bounds are
//! a hundred times the expected time: hang detectors, not performance checks (the
//! figures are in BENCHMARKS.md).
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use biopilot::model_file::ModelFile;
use biopilot::ros::params::Reliability;

fn argv(s: &str) -> Vec<String> {
    s.split_whitespace().map(str::to_string).collect()
}

/// Runs `f` on its own thread; panics if it has not finished after `secs`.
fn within<T: Send + 'static>(secs: u64, what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(secs))
        .unwrap_or_else(|_| panic!("{what}: not finished after {secs} s (blocked)"))
}

/// The values every parameter is driven with: 0, tiny, huge, negative, NaN, infinite,
/// wrong types (bool, string, array), an integer beyond i64.
const HOSTILE: [&str; 11] = [
    "0",
    "1e-300",
    "1e300",
    "-1",
    ".nan",
    "-.inf",
    "true",
    "x",
    "[1, 2]",
    "99999999999999999999",
    "''",
];

/// Parameters whose string value is a path the start-up writes to.
const WRITES: [&str; 1] = ["export_discrete_model"];

fn sweep<S>(
    who: &str,
    names: &[&'static str],
    setup: impl Fn(&[String]) -> Result<S, String> + std::panic::RefUnwindSafe,
) -> usize {
    let mut accepted = 0;
    for name in names {
        for v in HOSTILE {
            if WRITES.contains(name) && (v == "x" || v == "''") {
                continue;
            }
            let args = vec![
                "--ros-args".to_string(),
                "-p".to_string(),
                format!("{name}:={v}"),
            ];
            let r = std::panic::catch_unwind(|| setup(&args))
                .unwrap_or_else(|_| panic!("{who}: -p {name}:={v} panicked in start-up"));
            match r {
                Ok(_) => accepted += 1,
                Err(e) => assert!(
                    e.contains(&format!("parameter {name}")),
                    "{who}: -p {name}:={v}: the error does not name the parameter: {e}"
                ),
            }
        }
    }
    accepted
}

#[test]
fn every_pilot_node_parameter_survives_hostile_values() {
    // Issue 17, reproducer 4: diagnostics_period_s 1e300 / 1e-300 panicked (exit 101),
    // step_hz 1e-300 spun at 111 % CPU, diagnostics_period_s 1e-9 flooded 3600 msg/s.
    let names: Vec<&'static str> = biopilot::pilot_node::params::SPECS
        .iter()
        .map(|s| s.name)
        .collect();
    let accepted = sweep("pilot_node", &names, |a| {
        biopilot::pilot_node::app::setup(a).map(|_| ())
    });
    // Values that are in range (0 dither, 0 rt_priority, a topic named x, ...) start.
    assert!(accepted > 0 && accepted < names.len() * HOSTILE.len() / 2);
    for (arg, name) in [
        ("-p step_hz:=1e-300", "step_hz"),
        ("-p step_hz:=0.001", "step_hz"),
        ("-p diagnostics_period_s:=1e-9", "diagnostics_period_s"),
        ("-p diagnostics_period_s:=1e300", "diagnostics_period_s"),
    ] {
        let e = biopilot::pilot_node::app::setup(&argv(&format!("--ros-args {arg}"))).unwrap_err();
        assert!(e.contains(&format!("parameter {name}")), "{arg}: {e}");
    }
}

#[test]
fn pao_periods_are_checked_with_a_vehicle_model() {
    let vehicle = format!(
        "{}/data/puma/puma_hover_lti.json",
        env!("CARGO_MANIFEST_DIR")
    );
    for v in ["1e-300", "1e300", "0"] {
        let e = biopilot::pilot_node::app::setup(&argv(&format!(
            "--ros-args -p vehicle_model:={vehicle} -p pao.period_s:={v}"
        )))
        .unwrap_err();
        assert!(e.contains("parameter pao.period_s"), "{v}: {e}");
    }
}

#[test]
fn every_puma_node_parameter_survives_hostile_values() {
    use biopilot::puma_node::params as pp;
    let names: Vec<&'static str> = pp::SPECS.iter().map(|s| s.name).collect();
    // Validation for every value (the trim takes ~1 s, so the full start-up with its trim
    // runs below for the accepted timing values only).
    let accepted = sweep("puma_node", &names, |a| {
        let args = biopilot::ros::ros_args::parse(a, "puma").map_err(|e| e.to_string())?;
        pp::from_args(&args, "/biopilot/puma").map(|_| ())
    });
    assert!(accepted > 0);
    for arg in [
        "-p lockstep.kick_period_s:=0",
        "-p excitation.start_s:=0",
        "-p mode:=lockstep -p dt:=0.00005",
    ] {
        let s = biopilot::puma_node::app::setup(&argv(&format!("--ros-args {arg}")));
        assert!(s.is_ok(), "{arg}: {:?}", s.err());
    }
    for (arg, name) in [
        ("-p diagnostics_period_s:=1e300", "diagnostics_period_s"),
        ("-p diagnostics_period_s:=1e-300", "diagnostics_period_s"),
        (
            "-p lockstep.kick_period_s:=1e-300",
            "lockstep.kick_period_s",
        ),
        ("-p input.max_jump_s:=0.001", "input.max_jump_s"),
    ] {
        let args =
            biopilot::ros::ros_args::parse(&argv(&format!("--ros-args {arg}")), "puma").unwrap();
        let e = pp::from_args(&args, "/biopilot/puma").unwrap_err();
        assert!(e.contains(&format!("parameter {name}")), "{arg}: {e}");
    }
}

#[test]
fn lockstep_defaults_to_a_reliable_input_and_warns_when_best_effort() {
    // Issue 17, reproducer 2: best-effort lockstep lost 74 of 23000 samples silently.
    use biopilot::pilot_node::app::{describe, setup};
    let s = setup(&argv("--ros-args -p mode:=lockstep")).unwrap();
    assert_eq!(s.params.input_reliability, Reliability::Reliable);
    assert!(!describe(&s).join("\n").contains("best-effort input"));
    let s = setup(&argv(
        "--ros-args -p mode:=lockstep -p qos.input.reliability:=best_effort",
    ))
    .unwrap();
    let lines = describe(&s).join("\n");
    assert!(
        lines.contains("WARNING") && lines.contains("best-effort input"),
        "{lines}"
    );
    // Wall mode keeps the sensor-data choice.
    let s = setup(&[]).unwrap();
    assert_eq!(s.params.input_reliability, Reliability::BestEffort);
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn yaml_aliases_in_a_params_file_are_refused_even_under_another_node() {
    // Issue 17, reproducer 5: a 547-byte "billion laughs" file allocated ~4 GB in 5 s.
    // (One alias level shows the refusal; the unit test in params_yaml has the 547 bytes.)
    let dir = tempfile::tempdir().unwrap();
    let f = write(
        dir.path(),
        "p.yaml",
        "/other/node:\n  ros__parameters:\n    a: &a [lol, lol]\n    b: [*a, *a]\n",
    );
    let e = biopilot::pilot_node::app::setup(&argv(&format!(
        "--ros-args --params-file {}",
        f.display()
    )))
    .unwrap_err();
    assert!(e.contains("--params-file") && e.contains("aliases"), "{e}");
    let e = biopilot::pilot_node::app::setup(&argv("--ros-args -p dt:=*x")).unwrap_err();
    assert!(e.contains("parameter dt"), "{e}");
}

fn mkfifo(path: &Path) {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(path.as_os_str().as_bytes()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

#[test]
fn a_fifo_as_params_file_or_model_is_refused_without_blocking() {
    // Issue 17, reproducer 5: a FIFO blocked start-up forever, before signals were handled.
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo");
    mkfifo(&fifo);
    for arg in ["--params-file {}", "-p model:={}", "-p vehicle_model:={}"] {
        let a = argv(&format!(
            "--ros-args {}",
            arg.replace("{}", &fifo.display().to_string())
        ));
        let e = within(20, arg, move || biopilot::pilot_node::app::setup(&a)).unwrap_err();
        assert!(
            e.contains("FIFO") && e.contains("regular file"),
            "{arg}: {e}"
        );
    }
    let a = argv(&format!("--ros-args --params-file {}", fifo.display()));
    let e = within(20, "puma_node --params-file", move || {
        biopilot::puma_node::app::setup(&a).map(|_| ())
    })
    .unwrap_err();
    assert!(e.contains("FIFO"), "{e}");
    let e = ModelFile::load("/dev/zero").unwrap_err().to_string();
    assert!(e.contains("a device"), "{e}");
    let e = ModelFile::load(dir.path()).unwrap_err().to_string();
    assert!(e.contains("a directory"), "{e}");
}

#[test]
fn oversized_files_are_refused_with_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    // Sparse files: the size is what is checked, nothing is written to disk.
    let big = dir.path().join("big.json");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(300 << 20) // above the 256 MiB accepted (model_file::MAX_MODEL_FILE_BYTES)
        .unwrap();
    let e = ModelFile::load(&big).unwrap_err().to_string();
    assert!(e.contains("more than the"), "{e}");
    let p = dir.path().join("big.yaml");
    std::fs::File::create(&p)
        .unwrap()
        .set_len(2 << 20) // above the 1 MiB accepted (params_yaml::MAX_PARAMS_FILE_BYTES)
        .unwrap();
    let e = biopilot::pilot_node::app::setup(&argv(&format!(
        "--ros-args --params-file {}",
        p.display()
    )))
    .unwrap_err();
    assert!(e.contains("--params-file") && e.contains("bytes"), "{e}");
}

fn model_json(inputs: usize) -> String {
    let ports: Vec<String> = (0..inputs)
        .map(|i| format!("{{\"name\":\"u{i}\",\"unit\":\"-\"}}"))
        .collect();
    let row = vec!["0.5"; inputs].join(",");
    format!(
        "{{\"format\":\"biopilot-lti/1\",\"name\":\"wide\",\"description\":\"\",\
         \"sample_time\":null,\"inputs\":[{}],\"outputs\":[{{\"name\":\"y\",\"unit\":\"-\"}}],\
         \"a\":[[-1]],\"b\":[[{row}]],\"c\":[[1]],\"d\":[[{row}]]}}",
        ports.join(",")
    )
}

#[test]
fn a_model_with_100000_inputs_loads() {
    // Issue 17, reproducer 5: `biopilot model info` took 58 s (pairwise port-name check).
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "wide.json", &model_json(100_000));
    let m = within(60, "loading 100000 inputs", move || {
        ModelFile::load(&path).unwrap()
    });
    assert_eq!(m.model.n_inputs(), 100_000);
    // The check still finds a repeated name among them.
    let text = model_json(1000).replace("\"u999\"", "\"u3\"");
    let e = ModelFile::from_json_str(&text, "dup")
        .unwrap_err()
        .to_string();
    assert!(e.contains("'u3' appears more than once"), "{e}");
}

#[test]
fn duplicate_json_keys_are_refused_with_the_key_named() {
    // Issue 17, reproducer 5: the last of two "a" matrices won silently.
    let text = r#"{"format":"biopilot-lti/1","name":"m","description":"","sample_time":null,
        "inputs":[{"name":"accel_z","unit":"m/s^2"}],"outputs":[{"name":"collective","unit":"rad"}],
        "a":[[-1]],"b":[[1]],"c":[[1]],"d":[[0]],"a":[[-2]]}"#;
    let e = ModelFile::from_json_str(text, "m.json")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("duplicate key \"a\"") && e.contains("line 3"),
        "{e}"
    );
    // Also inside a nested object.
    let nested = text.replace(r#""a":[[-2]]"#, r#""metadata":{"x":1,"x":2}"#);
    let e = ModelFile::from_json_str(&nested, "m.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("duplicate key \"x\""), "{e}");
    assert!(ModelFile::from_json_str(&text.replace(r#","a":[[-2]]"#, ""), "m").is_ok());
}

#[test]
fn a_utf8_bom_is_accepted_and_utf16_is_named() {
    // Issue 17, reproducer 5: a UTF-8 BOM gave "expected value at line 1 column 1".
    let dir = tempfile::tempdir().unwrap();
    let text = model_json(1);
    let p = dir.path().join("bom.json");
    std::fs::write(&p, [&[0xef, 0xbb, 0xbf][..], text.as_bytes()].concat()).unwrap();
    assert_eq!(ModelFile::load(&p).unwrap().model.n_inputs(), 1);
    let utf16: Vec<u8> = [0xff, 0xfe]
        .into_iter()
        .chain(text.encode_utf16().flat_map(|u| u.to_le_bytes()))
        .collect();
    std::fs::write(&p, utf16).unwrap();
    let e = ModelFile::load(&p).unwrap_err().to_string();
    assert!(
        e.contains("UTF-16 LE") && e.contains("save it as UTF-8"),
        "{e}"
    );
    let y = dir.path().join("bom.yaml");
    std::fs::write(
        &y,
        "\u{feff}/**:\n  ros__parameters:\n    mode: lockstep\n".as_bytes(),
    )
    .unwrap();
    let s = biopilot::pilot_node::app::setup(&argv(&format!(
        "--ros-args --params-file {}",
        y.display()
    )))
    .unwrap();
    assert_eq!(s.params.mode, biopilot::runtime::mode::Mode::Lockstep);
}

fn biopilot_bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("biopilot")
}

#[test]
fn a_closed_stdout_ends_the_cli_like_cat() {
    // Issue 17, reproducer 6: `biopilot ... --json | head` panicked ("failed printing to
    // stdout: Broken pipe", exit 101). Now the conventional end: SIGPIPE, status 141.
    // 20000 frequencies print ~1 MB, far more than a pipe holds, so `head` closes it early.
    let dir = tempfile::tempdir().unwrap();
    let err = dir.path().join("stderr.txt");
    let model = format!("{}/models/mayo-1989-meso.json", env!("CARGO_MANIFEST_DIR"));
    let script = format!(
        "'{}' frf --model '{model}' --freqs 0.1:100:20000 --json 2>'{}' | head -c 100 >/dev/null; \
         echo \"status ${{PIPESTATUS[0]}}\"",
        biopilot_bin().display(),
        err.display()
    );
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg(script)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = std::fs::read_to_string(&err).unwrap();
    assert!(stdout.contains("status 141"), "{stdout} / {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn frf_refuses_a_non_finite_response() {
    // Issue 17, reproducer 8: `frf` printed NaN and exited 0 for an accepted model.
    let dir = tempfile::tempdir().unwrap();
    let m = write(
        dir.path(),
        "nan.json",
        r#"{"format":"biopilot-lti/1","name":"nan","description":"","sample_time":null,
        "inputs":[{"name":"u","unit":"-"}],"outputs":[{"name":"y","unit":"-"}],
        "a":[[-1,0],[0,-1]],"b":[[1e308],[1e308]],"c":[[1e308,-1e308]],"d":[[0]]}"#,
    );
    for json in [false, true] {
        let mut cmd = std::process::Command::new(biopilot_bin());
        cmd.args(["frf", "--model"])
            .arg(&m)
            .args(["--freqs", "1,2"]);
        if json {
            cmd.arg("--json");
        }
        let out = cmd.output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "exit 0: {stdout}");
        assert!(
            !stdout.contains("NaN") && !stdout.contains("null"),
            "{stdout}"
        );
        assert!(
            stderr.contains("not finite at 1 Hz") && stderr.contains("overflow"),
            "{stderr}"
        );
    }
}

#[test]
fn the_shipped_params_files_are_valid_and_keep_lockstep_reliable() {
    // The launch files pass these files before `-p mode:=lockstep`: a best_effort there
    // would undo the lockstep default.
    let dir = env!("CARGO_MANIFEST_DIR");
    for mode in ["wall", "lockstep"] {
        let s = biopilot::pilot_node::app::setup(&argv(&format!(
            "--ros-args --params-file {dir}/launch-configs/pilot_node.params.yaml -p mode:={mode}"
        )))
        .unwrap();
        let want = if mode == "wall" {
            Reliability::BestEffort
        } else {
            Reliability::Reliable
        };
        assert_eq!(s.params.input_reliability, want, "pilot_node {mode}");
        let a = biopilot::ros::ros_args::parse(
            &argv(&format!(
                "--ros-args --params-file {dir}/launch-configs/puma_node.params.yaml -p mode:={mode}"
            )),
            "puma",
        )
        .unwrap();
        let p = biopilot::puma_node::params::from_args(&a, "/biopilot/puma").unwrap();
        assert_eq!(p.input_reliability, want, "puma_node {mode}");
    }
}

#[test]
fn puma_node_input_has_the_same_time_line_checks() {
    use biopilot::signal::input_hold::{Reject, Stamped};
    let s = biopilot::puma_node::app::setup(&argv("--ros-args -p mode:=lockstep")).unwrap();
    let mut core = s.core;
    let at = |t: i64| Stamped {
        stamp_ns: t,
        values: [0.0; 3],
        received_mono_ns: 1,
    };
    let sec = 1_000_000_000i64;
    core.accept(&at(sec)).unwrap();
    assert!(core.step(false).is_some());
    assert_eq!(core.accept(&at(i32::MAX as i64 * sec)), Err(Reject::Future));
    core.accept(&at(sec + 1_000_000)).unwrap();
    assert!(core.step(false).is_some());
    // Three 1 ms steps missing from the lockstep sequence.
    core.accept(&at(sec + 5_000_000)).unwrap();
    let c = core.counters();
    assert_eq!((c.future, c.input_gaps, c.late), (1, 3, 0));
}

//! pilot_node start-up without DDS: argument/parameter/model errors name
//! their cause, the embedded model is the default, the discretized model is
//! exported on request, and remaps reach the topic names.
use biopilot::lti::{Port, StateSpace, TimeDomain};
use biopilot::model_file::ModelFile;
use biopilot::pilot_node::app::{describe, setup};
use biopilot::runtime::mode::Mode;
use faer::Mat;

fn argv(s: &str) -> Vec<String> {
    s.split_whitespace().map(str::to_string).collect()
}

fn save_model(dir: &std::path::Path, input: &str, domain: TimeDomain) -> String {
    let sys = StateSpace::new(
        Mat::from_fn(1, 1, |_, _| -2.0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::zeros(1, 1),
        vec![Port::new(input, "m/s^2")],
        vec![Port::new("cyclic_lateral", "rad")],
        domain,
    )
    .unwrap();
    let path = dir.join(format!("{input}.json"));
    ModelFile::new("test", "first order", sys)
        .save(&path)
        .unwrap();
    path.display().to_string()
}

#[test]
fn defaults_run_the_embedded_model_in_wall_mode() {
    let s = setup(&[]).unwrap();
    assert_eq!(s.model.name, "pilot-full-PT-50");
    assert_eq!(s.params.mode, Mode::Wall);
    assert_eq!(s.fq_name(), "/pilot");
    assert_eq!(s.input_topic, "/cockpit/accel");
    assert_eq!(s.output_topic, "/pilot/inceptors");
    assert_eq!(s.diagnostics_topic, "/diagnostics");
    let lines = describe(&s).join("\n");
    // The full-pilot default drives all three inceptors.
    assert!(!lines.contains("not a model output"), "{lines}");
    // The embedded model's eigenbasis is well conditioned: the O(n) kernel.
    assert!(lines.contains("step kernel: modal"), "{lines}");
}

#[test]
fn errors_name_the_parameter() {
    let e = setup(&argv("--ros-args -p step_hz:=-1")).unwrap_err();
    assert!(e.contains("parameter step_hz"), "{e}");
    let e = setup(&argv("--ros-args -p model:=/no/such/file.json")).unwrap_err();
    assert!(e.contains("parameter model"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let bad = save_model(dir.path(), "pedal_force", TimeDomain::Continuous);
    let e = setup(&argv(&format!("--ros-args -p model:={bad}"))).unwrap_err();
    assert!(
        e.contains("parameter model") && e.contains("pedal_force"),
        "{e}"
    );
    let disc = save_model(dir.path(), "accel_y", TimeDomain::Discrete { dt: 0.002 });
    let e = setup(&argv(&format!("--ros-args -p model:={disc}"))).unwrap_err();
    assert!(e.contains("0.002"), "{e}");
    let e = setup(&argv("--ros-args --params-file /no/such.yaml")).unwrap_err();
    assert!(e.contains("--params-file"), "{e}");
}

#[test]
fn user_model_is_discretized_and_exported() {
    let dir = tempfile::tempdir().unwrap();
    let m = save_model(dir.path(), "ang_accel_x", TimeDomain::Continuous);
    let out = dir.path().join("d.json");
    let s = setup(&argv(&format!(
        "--ros-args -p model:={m} -p mode:=lockstep -p dt:=0.01 -p export_discrete_model:={}",
        out.display()
    )))
    .unwrap();
    assert_eq!(s.core.output_bound(), [false, false, true]);
    let d = ModelFile::load(&out).unwrap();
    assert_eq!(d.model.sample_time(), Some(0.01));
    // x' = -2x + u under ZOH: a_d = e^{-0.02}, b_d = (1 - e^{-0.02})/2.
    assert!((d.model.a()[(0, 0)] - (-0.02f64).exp()).abs() < 1e-14);
    assert!((d.model.b()[(0, 0)] - (1.0 - (-0.02f64).exp()) / 2.0).abs() < 1e-14);
}

#[test]
fn remaps_and_names_reach_the_topics() {
    let s = setup(&argv(
        "--ros-args -r __ns:=/sim -r __node:=left -r cockpit/accel:=seat_accel -p output_topic:=~/out",
    ))
    .unwrap();
    assert_eq!(s.fq_name(), "/sim/left");
    assert_eq!(s.input_topic, "/sim/seat_accel");
    assert_eq!(s.output_topic, "/sim/left/out");
    // An absolute rule matches only the absolute name, as in rcl.
    let s = setup(&argv("--ros-args -r __ns:=/sim -r /cockpit/accel:=/x")).unwrap();
    assert_eq!(s.input_topic, "/sim/cockpit/accel");
}

#[test]
fn the_default_topics_move_with_the_namespace_but_diagnostics_do_not() {
    // Issue 18: a pilot and a co-pilot side by side need only a namespace each.
    for (ns, node) in [("/left", "pilot"), ("/sim/copilot", "pilot")] {
        let s = setup(&argv(&format!("--ros-args -r __ns:={ns}"))).unwrap();
        assert_eq!(s.fq_name(), format!("{ns}/{node}"));
        assert_eq!(s.input_topic, format!("{ns}/cockpit/accel"));
        assert_eq!(s.output_topic, format!("{ns}/pilot/inceptors"));
        assert_eq!(s.pao_topic, format!("{ns}/pilot/pao_margin"));
        assert_eq!(s.diagnostics_topic, "/diagnostics");
    }
    // Absolute names given as parameters stay where they are.
    let s = setup(&argv(
        "--ros-args -r __ns:=/left -p input_topic:=/cockpit/accel",
    ))
    .unwrap();
    assert_eq!(s.input_topic, "/cockpit/accel");
}

#[test]
fn bad_input_adapter_parameters_are_refused_by_name() {
    for (arg, name) in [
        ("input.frame:=ned", "input.frame"),
        ("input.frame:=1", "input.frame"),
        ("input.linear.units:=furlongs", "input.linear.units"),
        ("input.angular.units:=imperial", "input.angular.units"),
        ("input.linear.kind:=kinematic", "input.linear.kind"),
        ("input.trim.method:=guess", "input.trim.method"),
        ("input.trim.washout_hz:=100.0", "input.trim.washout_hz"),
        ("input.trim.capture_s:=-1.0", "input.trim.capture_s"),
    ] {
        let e = setup(&argv(&format!("--ros-args -p {arg}"))).unwrap_err();
        assert!(e.starts_with(&format!("parameter {name}: ")), "{arg}: {e}");
    }
    // JSBSim's convention is accepted and reported at start-up.
    let s = setup(&argv(
        "--ros-args -p input.frame:=frd -p input.linear.units:=imperial -p input.linear.kind:=total",
    ))
    .unwrap();
    let lines = describe(&s).join("\n");
    assert!(
        lines.contains("axes frd") && lines.contains("ft/s^2") && lines.contains("first sample"),
        "{lines}"
    );
}

#[test]
fn params_file_applies_before_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("p.yaml");
    std::fs::write(
        &f,
        "/**/pilot:\n  ros__parameters:\n    mode: lockstep\n    dt: 0.005\n    limits:\n      collective: 0.2\n",
    )
    .unwrap();
    let s = setup(&argv(&format!(
        "--ros-args --params-file {} -p dt:=0.002",
        f.display()
    )))
    .unwrap();
    assert_eq!(s.params.mode, Mode::Lockstep);
    assert_eq!(s.params.dt, 0.002);
    assert_eq!(s.params.output_limits[0], 0.2);
}

#[test]
fn vehicle_model_gives_the_model_based_pao_margin() {
    use biopilot::closed_loop::{
        analyze, default_pilot, default_vehicle, AnalysisOptions, LoopModel,
    };
    let s = setup(&[]).unwrap();
    assert!(s.pao_model.is_none(), "no vehicle model: no PAO margin");
    assert!(s.pao_online.is_none(), "online margin off by default");
    let path = format!(
        "{}/data/puma/puma_hover_lti.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let s = setup(&argv(&format!(
        "--ros-args -p vehicle_model:={path} -p pao.gearing:=0.5"
    )))
    .unwrap();
    assert_eq!(s.pao_topic, "/pilot/pao_margin");
    let step_s = s.params.step_s();
    let r = s.pao_model.unwrap().1;
    // The library's analysis of the same loop at the same gearing and step: one entry per
    // ray but "all" (each pilot axis, then both cyclics together), the same verdict.
    let mut lm = LoopModel::new(&default_vehicle().unwrap().model, &default_pilot().model).unwrap();
    let opts = AnalysisOptions {
        step_s,
        ..AnalysisOptions::default()
    };
    let lib = analyze(&mut lm, &[0.5; 4], &opts).unwrap();
    let rays: Vec<_> = lib.rays.iter().filter(|r| r.ray != "all").collect();
    assert_eq!(r.entries.len(), rays.len());
    assert_eq!(r.verdict.verdict, lib.verdict.verdict);
    for (e, l) in r.entries.iter().zip(&rays) {
        assert_eq!((e.axis.as_str(), e.method), (l.ray.as_str(), "model"));
        assert_eq!(e.gain_margin, l.gain_margin, "{}", e.axis);
        assert_eq!(e.band_hz, (0.0, 0.5 / step_s));
    }
    assert_eq!(r.entries[0].axis, "collective");
    // Gain margin = critical gearing / current gearing.
    let m = r.entries[0].gain_margin.unwrap();
    assert!((m * 0.5 - rays[0].critical_gearing.unwrap()).abs() < 1e-12);
    let err = setup(&argv("--ros-args -p vehicle_model:=/no/such/puma.json")).unwrap_err();
    assert!(err.contains("parameter vehicle_model"), "{err}");
}

#[test]
fn online_pao_margin_dithers_every_driven_axis_and_names_bad_settings() {
    let s = setup(&argv(
        "--ros-args -p pao.online:=true -p pao.dither.cyclic_lateral:=0.0",
    ))
    .unwrap();
    let o = s.pao_online.as_ref().expect("online estimators");
    let axes: Vec<&str> = o.estimators.iter().map(|(a, _)| *a).collect();
    assert_eq!(axes, ["collective", "cyclic_longitudinal"]);
    // 60 s window and 16.384 s segments at the 1 kHz default step.
    assert_eq!(o.window_samples, 60_000);
    assert_eq!(o.estimators[0].1.segment, 16_384);
    assert!(biopilot::pilot_node::app::describe(&s)
        .iter()
        .any(|l| l.contains("online on collective cyclic_longitudinal")));
    for (args, name) in [
        (
            "-p pao.online:=true -p pao.dither.collective:=0.0 -p pao.dither.cyclic_longitudinal:=0.0 -p pao.dither.cyclic_lateral:=0.0",
            "pao.online",
        ),
        ("-p pao.window_s:=20.0", "pao.window_s"),
        ("-p pao.warn:=1.0 -p pao.error:=1.2", "pao.error"),
        ("-p gearing_topic:=bad^topic", "gearing_topic"),
    ] {
        let e = setup(&argv(&format!("--ros-args {args}"))).unwrap_err();
        assert!(e.contains(name), "{args}: {e}");
    }
}

//! Recording without DDS (issue 19): messages logged through `ros::media` come back from
//! the MCAP file equal, in order, with rosbag2's schema names and QoS metadata; and
//! `biopilot sim --mcap` records the run it prints.
use biopilot::ros::mcap_read::{read_topic, topics};
use biopilot::ros::media::{Media, MediaConfig, Tap};
use biopilot::ros::messages::{AccelStamped, Header, InceptorDeflection, Time};
use biopilot::ros::named_messages::{Gearing, PaoMarginAxes};
use biopilot::ros::params::Reliability;
use biopilot::ros::qos;

fn accel(k: i64) -> AccelStamped {
    let mut a = AccelStamped {
        header: Header {
            stamp: Time::from_nanos(1_000_000 * k),
            frame_id: "cockpit".into(),
        },
        ..Default::default()
    };
    a.accel.linear.z = (k as f64 * 0.1).sin();
    a.accel.angular.x = -1e-300 * k as f64;
    a
}

#[test]
fn logged_messages_come_back_from_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let media = Media::start(&MediaConfig {
        record: path.display().to_string(),
        node: "/test/node".into(),
        ..Default::default()
    })
    .unwrap();
    let q = qos::profile(Reliability::BestEffort, 10);
    let ta = Tap::new::<AccelStamped>(&media, "/cockpit/accel", &q).unwrap();
    let tg = Tap::new::<Gearing>(&media, "/vehicle/gearing_axes", &q).unwrap();
    let tp = Tap::new::<PaoMarginAxes>(&media, "/pilot/pao_margin_axes", &q).unwrap();
    for k in 0..3000 {
        ta.log_wait(k as u64 * 1000, &accel(k)).unwrap();
    }
    let g = Gearing::from_array(Header::default(), [0.4, 1.0, 1.0, 1.0]);
    tg.log_wait(5, &g).unwrap();
    tp.log_wait(6, &PaoMarginAxes::default()).unwrap();
    assert_eq!(
        media.finish().unwrap().unwrap(),
        format!("recorded 3002 messages on 3 topics to {}", path.display())
    );
    let data = std::fs::read(&path).unwrap();
    assert_eq!(
        topics(&data).unwrap(),
        vec![
            (
                "/cockpit/accel".to_string(),
                "geometry_msgs/msg/AccelStamped".to_string()
            ),
            (
                "/pilot/pao_margin_axes".to_string(),
                "biopilot_msgs/msg/PaoMarginAxes".to_string()
            ),
            (
                "/vehicle/gearing_axes".to_string(),
                "biopilot_msgs/msg/Gearing".to_string()
            ),
        ]
    );
    let back = read_topic::<AccelStamped>(&data, "/cockpit/accel").unwrap();
    assert_eq!(back.len(), 3000);
    for (k, r) in back.iter().enumerate() {
        assert_eq!(r.msg, accel(k as i64));
        assert_eq!(r.log_time_ns, k as u64 * 1000);
    }
    assert_eq!(
        read_topic::<Gearing>(&data, "/vehicle/gearing_axes").unwrap()[0].msg,
        g
    );
    let p = read_topic::<PaoMarginAxes>(&data, "/pilot/pao_margin_axes").unwrap();
    assert!(!p[0].msg.collective_model.valid && p[0].msg.collective_model.gain_margin.is_nan());
    // Reading a topic as the wrong type is a named error, not garbage.
    let e = read_topic::<InceptorDeflection>(&data, "/cockpit/accel").unwrap_err();
    assert!(
        e.contains("/cockpit/accel") && e.contains("AccelStamped"),
        "{e}"
    );
    // The channel metadata is rosbag2's QoS YAML.
    let summary = mcap::Summary::read(&data).unwrap().unwrap();
    let c = summary
        .channels
        .values()
        .find(|c| c.topic == "/cockpit/accel")
        .unwrap();
    assert!(c.metadata["offered_qos_profiles"].contains("reliability: best_effort"));
    assert_eq!(c.message_encoding, "cdr");
}

#[test]
fn a_recording_that_cannot_be_created_is_a_named_error() {
    let e = Media::start(&MediaConfig {
        record: "/nonexistent-dir/x.mcap".into(),
        ..Default::default()
    })
    .unwrap_err();
    assert!(
        e.contains("parameter record") && e.contains("/nonexistent-dir/x.mcap"),
        "{e}"
    );
    // Off: everything is a no-op.
    let off = Media::off();
    let t = Tap::new::<AccelStamped>(&off, "/x", &qos::diagnostics()).unwrap();
    t.log(&accel(1));
    assert_eq!(off.counts().logged, 0);
    assert!(off.finish().is_none());
}

#[test]
fn sim_mcap_records_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sim.mcap");
    let out = assert_cmd::Command::cargo_bin("biopilot")
        .unwrap()
        .args([
            "sim",
            "--scenario",
            "bounce",
            "--duration",
            "0.3",
            "--json",
            "--mcap",
        ])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let run = &j["runs"][0];
    let data = std::fs::read(&path).unwrap();
    let acc = read_topic::<AccelStamped>(&data, "/cockpit/accel").unwrap();
    let inc = read_topic::<InceptorDeflection>(&data, "/pilot/inceptors").unwrap();
    assert_eq!(acc.len() as u64, run["samples"].as_u64().unwrap());
    assert_eq!(inc.len(), acc.len());
    // The file holds the printed run: its peaks are the summary's, exactly.
    let peak_z = acc
        .iter()
        .map(|r| r.msg.accel.linear.z.abs())
        .fold(0.0, f64::max);
    assert_eq!(peak_z, run["max_abs_accel_z"].as_f64().unwrap());
    let peak_c = inc
        .iter()
        .map(|r| r.msg.collective.abs())
        .fold(0.0, f64::max);
    assert_eq!(peak_c, run["max_abs_theta_collective"].as_f64().unwrap());
    // Simulation time: 1 ms apart, stamps equal log times.
    assert!(acc
        .windows(2)
        .all(|w| w[1].log_time_ns - w[0].log_time_ns == 1_000_000));
    assert!(acc
        .iter()
        .all(|r| r.msg.header.stamp.to_nanos() as u64 == r.log_time_ns));
    let g = read_topic::<Gearing>(&data, "/vehicle/gearing_axes").unwrap();
    assert_eq!(g.len(), 1, "a fixed gearing is written once");
    // More than one gearing: refused with the reason.
    let out = assert_cmd::Command::cargo_bin("biopilot")
        .unwrap()
        .args([
            "sim",
            "--scenario",
            "bounce",
            "--duration",
            "0.1",
            "--gearing",
            "0.5,1",
            "--json",
            "--mcap",
        ])
        .arg(dir.path().join("two.mcap"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("one run"));
}

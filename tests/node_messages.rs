//! The Rust wire types match the .msg definitions field for field: each value
//! is CDR-serialized exactly as the node sends it, then decoded by a small
//! CDR reader driven only by the parsed .msg file (msg/biopilot_msgs for ours,
//! tests/data/ros_msgs for upstream ones). The decoded names and values must
//! equal the Rust struct's (via serde_json), and nothing may be left over.
use std::path::PathBuf;

use biopilot::ros::messages::*;
use rustdds::cdr_encoding;
use serde::Serialize;
use serde_json::{json, Map, Value};

fn msg_file(pkg: &str, name: &str) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    if pkg == "biopilot_msgs" {
        root.join("msg/biopilot_msgs/msg")
            .join(format!("{name}.msg"))
    } else {
        root.join("tests/data/ros_msgs")
            .join(pkg)
            .join(format!("{name}.msg"))
    }
}

/// (type, name) pairs; constants and comments skipped.
fn parse_msg(pkg: &str, name: &str) -> Vec<(String, String)> {
    let path = msg_file(pkg, name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| !l.is_empty() && !l.contains('='))
        .map(|l| {
            let mut it = l.split_whitespace();
            (
                it.next().unwrap().to_string(),
                it.next().unwrap().to_string(),
            )
        })
        .collect()
}

struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn align(&mut self, n: usize) {
        self.pos = self.pos.div_ceil(n) * n;
    }
    fn take(&mut self, n: usize) -> &[u8] {
        self.align(n.min(8));
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        s
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take(4).try_into().unwrap())
    }
    fn string(&mut self) -> String {
        let len = self.u32() as usize;
        let bytes = &self.buf[self.pos..self.pos + len];
        self.pos += len;
        assert_eq!(bytes.last(), Some(&0), "CDR strings end with NUL");
        String::from_utf8(bytes[..len - 1].to_vec()).unwrap()
    }

    fn value(&mut self, pkg: &str, ty: &str) -> Value {
        if let Some(elem) = ty.strip_suffix("[]") {
            let n = self.u32();
            return Value::Array((0..n).map(|_| self.value(pkg, elem)).collect());
        }
        match ty {
            "int32" => json!(i32::from_le_bytes(self.take(4).try_into().unwrap())),
            "uint32" => json!(self.u32()),
            "uint64" => json!(u64::from_le_bytes(self.take(8).try_into().unwrap())),
            "float64" => json!(f64::from_le_bytes(self.take(8).try_into().unwrap())),
            "byte" | "uint8" => json!(self.take(1)[0]),
            "bool" => json!(self.take(1)[0] != 0),
            "string" => json!(self.string()),
            nested => {
                let (p, n) = nested.split_once('/').unwrap_or((pkg, nested));
                let mut obj = Map::new();
                for (fty, fname) in parse_msg(p, n) {
                    obj.insert(fname, self.value(p, &fty));
                }
                Value::Object(obj)
            }
        }
    }
}

fn check<T: Serialize + RosType>(value: &T) {
    let bytes = cdr_encoding::to_vec::<T, byteorder::LittleEndian>(value).unwrap();
    let mut r = Reader {
        buf: &bytes,
        pos: 0,
    };
    let decoded = r.value(T::PACKAGE, T::NAME);
    assert_eq!(
        r.pos,
        bytes.len(),
        "{}: bytes left over",
        T::ros_type_name()
    );
    assert_eq!(
        decoded,
        serde_json::to_value(value).unwrap(),
        "{}",
        T::ros_type_name()
    );
    assert_eq!(
        T::dds_type_name(),
        format!("{}::msg::dds_::{}_", T::PACKAGE, T::NAME)
    );
    assert!(msg_file(T::PACKAGE, T::NAME).exists());
}

fn time() -> Time {
    Time {
        sec: -7,
        nanosec: 123_456_789,
    }
}

fn header() -> Header {
    Header {
        stamp: time(),
        frame_id: "seat".into(),
    }
}

#[test]
fn inceptor_deflection_matches_msg() {
    check(&InceptorDeflection {
        header: Header {
            stamp: time(),
            frame_id: "pilot-default-mayo1989".into(),
        },
        collective: 0.125,
        cyclic_longitudinal: -0.25,
        cyclic_lateral: 0.5,
        input_stamp: Time { sec: 3, nanosec: 4 },
        step: u64::MAX - 5,
    });
}

#[test]
fn clock_matches_msg() {
    check(&Clock {
        clock: Time {
            sec: 1_234_567,
            nanosec: 890_000_001,
        },
    });
}

#[test]
fn pao_margin_matches_msg() {
    check(&PaoMargin {
        header: header(),
        verdict: PaoMargin::VERDICT_UNSTABLE_PAO,
        level: PaoMargin::LEVEL_ERROR,
        unstable_freq_hz: vec![0.0625, 1.1875],
        unstable_growth_rate: vec![0.0625, 1.0625],
        unstable_axis: vec!["collective".into(), "cyclic_lateral".into()],
        unstable_pao: vec![false, true],
        axis: vec!["collective".into(), "cyclic".into()],
        method: vec!["model".into(), "online".into()],
        gain_margin: vec![1.75, 3.5],
        critical_freq_hz: vec![3.25, 2.5],
        phase_margin_deg: vec![42.0, -7.5],
        confidence: vec![1.0, 0.875],
        band_min_hz: vec![0.0, 0.5],
        band_max_hz: vec![500.0, 20.0],
        critical_outside_band: vec![false, true],
    });
}

/// Constants `uint8 NAME = value` of a .msg file.
fn msg_constants(pkg: &str, name: &str) -> Vec<(String, u8)> {
    let path = msg_file(pkg, name);
    let text = std::fs::read_to_string(&path).unwrap();
    text.lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| l.contains('='))
        .map(|l| {
            let (lhs, rhs) = l.split_once('=').unwrap();
            let mut it = lhs.split_whitespace();
            assert_eq!(it.next(), Some("uint8"), "{l}");
            (it.next().unwrap().to_string(), rhs.trim().parse().unwrap())
        })
        .collect()
}

#[test]
fn pao_margin_constants_match_msg() {
    let want = [
        ("VERDICT_UNKNOWN", PaoMargin::VERDICT_UNKNOWN),
        ("VERDICT_STABLE", PaoMargin::VERDICT_STABLE),
        (
            "VERDICT_UNSTABLE_VEHICLE",
            PaoMargin::VERDICT_UNSTABLE_VEHICLE,
        ),
        ("VERDICT_UNSTABLE_PAO", PaoMargin::VERDICT_UNSTABLE_PAO),
        ("LEVEL_OK", PaoMargin::LEVEL_OK),
        ("LEVEL_WARN", PaoMargin::LEVEL_WARN),
        ("LEVEL_ERROR", PaoMargin::LEVEL_ERROR),
    ];
    let got = msg_constants("biopilot_msgs", "PaoMargin");
    assert_eq!(got.len(), want.len(), "{got:?}");
    for (name, v) in want {
        assert!(
            got.contains(&(name.to_string(), v)),
            "{name} = {v} not in {got:?}"
        );
    }
    // The levels are diagnostic_msgs/DiagnosticStatus's.
    assert_eq!(PaoMargin::LEVEL_WARN, DiagnosticStatus::WARN);
    assert_eq!(PaoMargin::LEVEL_ERROR, DiagnosticStatus::ERROR);
}

#[test]
fn accel_stamped_matches_msg() {
    check(&AccelStamped {
        header: Header {
            stamp: time(),
            frame_id: "odd".into(),
        },
        accel: Accel {
            linear: Vector3 {
                x: 1.0,
                y: 2.0,
                z: 3.0,
            },
            angular: Vector3 {
                x: 4.0,
                y: 5.0,
                z: 6.0,
            },
        },
    });
    check(&header());
}

#[test]
fn diagnostic_array_matches_msg() {
    let kv = |k: &str, v: &str| KeyValue {
        key: k.into(),
        value: v.into(),
    };
    check(&DiagnosticArray {
        header: header(),
        status: vec![
            DiagnosticStatus {
                level: DiagnosticStatus::WARN,
                name: "pilot_node: /biopilot/pilot".into(),
                message: "x".into(),
                hardware_id: "biopilot".into(),
                values: vec![kv("a", "1"), kv("bb", "22")],
            },
            DiagnosticStatus {
                level: DiagnosticStatus::STALE,
                ..Default::default()
            },
        ],
    });
}

#[test]
fn diagnostic_levels_match_msg_constants() {
    let text = std::fs::read_to_string(msg_file("diagnostic_msgs", "DiagnosticStatus")).unwrap();
    for (name, v) in [
        ("OK", DiagnosticStatus::OK),
        ("WARN", DiagnosticStatus::WARN),
        ("ERROR", DiagnosticStatus::ERROR),
        ("STALE", DiagnosticStatus::STALE),
    ] {
        assert!(text.contains(&format!("byte {name}={v}")), "{name}");
    }
}

#[test]
fn float64_multi_array_matches_msg() {
    // puma_node's /vehicle/gearing message, as it sends it.
    check(&biopilot::puma_node::io::gearing_message([
        0.3, 1.0, 1.25, 0.0,
    ]));
    check(&Float64MultiArray::default());
}

#[test]
fn named_gearing_and_margin_match_msg() {
    use biopilot::ros::named_messages::{Gearing, PaoAxisMargin, PaoMarginAxes};
    check(&Gearing {
        header: header(),
        collective: 0.4,
        cyclic_longitudinal: 1.0,
        cyclic_lateral: 1.5,
        pedals: 2.0,
    });
    let e = |g: f64| PaoAxisMargin {
        valid: true,
        gain_margin: g,
        critical_freq_hz: 1.04,
        phase_margin_deg: 12.5,
        confidence: 0.9,
        level: 1,
    };
    check(&PaoMarginAxes {
        header: header(),
        collective_model: e(2.5),
        collective_online: e(2.4),
        cyclic_longitudinal_model: e(3.0),
        cyclic_longitudinal_online: e(3.1),
        cyclic_lateral_model: e(4.0),
        cyclic_lateral_online: e(4.1),
        cyclic_model: e(2.0),
        level: 1,
    });
}

#[test]
fn rosout_log_matches_msg() {
    check(&biopilot::ros::ros_log::RosLog {
        stamp: time(),
        level: 30,
        name: "biopilot.pilot".into(),
        msg: "topic /cockpit/accel: incompatible QoS".into(),
        file: "src/ros/peer_check.rs".into(),
        function: String::new(),
        line: 42,
    });
}

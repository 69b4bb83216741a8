//! Every parser of input that reaches the nodes or the CLI from outside, as one entry point
//! each taking raw bytes: a model file, a parameter file, a `--ros-args` command line, a
//! DDS payload of each message the nodes subscribe to. None may panic, hang or allocate
//! without bound on any input (issue 17). The fuzz targets (`fuzz/`, cargo-fuzz) and their
//! proptest twin in `cargo test` (`tests/fuzz_entry_points.rs`) drive exactly these.
use std::sync::OnceLock;

use crate::model_file::{decode_text, ModelFile};
use crate::pilot_node::step::{CoreConfig, PilotCore};
use crate::ros::messages::{
    decode_payload, AccelStamped, Empty, Float64MultiArray, InceptorDeflection,
};
use crate::signal::input_hold::{InputHold, Stamped, Timeline};

/// A `biopilot-lti/1` file's bytes: decoded, validated; a small valid model is then
/// discretized at 1 ms and bound to the node's channels, as `pilot_node` would. Returns
/// whether the file was a valid model (for the seed checks).
pub fn model_file(bytes: &[u8]) -> bool {
    let Ok(text) = decode_text(bytes.to_vec()) else {
        return false;
    };
    let Ok(m) = ModelFile::from_json_str(&text, "fuzz") else {
        return false;
    };
    // Larger models only cost time: the numerics are tested elsewhere.
    if m.model.n_states() <= 24 && m.model.n_inputs() <= 12 && m.model.n_outputs() <= 12 {
        if let Ok(d) = crate::lti::at_step::at_step(&m.model, 1e-3) {
            if let Ok(mut core) = PilotCore::new(&d, core_config()) {
                core.accept(&Stamped {
                    stamp_ns: 1,
                    values: [1.0; 6],
                    received_mono_ns: 0,
                })
                .ok();
                for _ in 0..4 {
                    let r = core.step(true);
                    assert!(r.inceptors.iter().all(|v| v.is_finite()));
                }
            }
        }
    }
    true
}

/// A `--params-file`'s bytes, for `pilot_node` and `puma_node`: parsed, merged, validated.
/// Returns whether the parameters were valid for either node.
pub fn params_yaml(bytes: &[u8]) -> bool {
    let Ok(text) = decode_text(bytes.to_vec()) else {
        return false;
    };
    let mut valid = false;
    for (node, specs) in [
        ("/pilot", crate::pilot_node::params::SPECS),
        ("/puma", crate::puma_node::params::SPECS),
    ] {
        if let Ok(p) = crate::ros::params_yaml::parse(&text, node) {
            valid |= validate(specs, &[p], &[]);
        }
    }
    valid
}

/// A command line: the bytes split at NUL into arguments, parsed as `--ros-args`, the `-p`
/// values validated for both nodes (files named are not read). Returns whether the
/// command line parsed.
pub fn ros_args(bytes: &[u8]) -> bool {
    let argv: Vec<String> = bytes
        .split(|b| *b == 0)
        .map(|a| String::from_utf8_lossy(a).into_owned())
        .collect();
    let Ok(a) = crate::ros::ros_args::parse(&argv, "pilot") else {
        return false;
    };
    validate(crate::pilot_node::params::SPECS, &[], &a.params);
    validate(crate::puma_node::params::SPECS, &[], &a.params);
    let _ = crate::ros::ros_args::resolve_topic("in", "/ns", "pilot", &a.remaps);
    true
}

fn validate(
    specs: &[crate::pilot_node::params::ParamSpec],
    files: &[Vec<(String, ros2_client::ParameterValue)>],
    overrides: &[(String, ros2_client::ParameterValue)],
) -> bool {
    let Ok(v) = crate::pilot_node::params::merge_specs(specs, files, overrides) else {
        return false;
    };
    if std::ptr::eq(specs, crate::pilot_node::params::SPECS) {
        crate::pilot_node::params::validate(&v).is_ok()
    } else {
        crate::puma_node::params::validate(&v).is_ok()
    }
}

/// A stream of DDS payloads: the first byte picks the subscription (0 accel, 1 inceptors,
/// 2 gearing, 3 reset), then payloads follow, each as a 2-byte little-endian length and the
/// bytes. Every decoded sample goes through the hand-over to a core exactly as received:
/// the stamp and values of an `AccelStamped` into `pilot_node`'s core (default model,
/// lockstep time line with gap counting), of an `InceptorDeflection` into `puma_node`'s
/// input hold; a reset message is a reset request in the same stream. Returns how many
/// payloads decoded.
pub fn cdr_input(bytes: &[u8]) -> usize {
    let Some((&kind, mut rest)) = bytes.split_first() else {
        return 0;
    };
    let mut decoded = 0;
    let mut pilot = pilot_core().clone();
    let mut hold3 = InputHold::<3>::new(0.5, 1e-3, 0.1, 0.05)
        .and_then(|h| h.with_timeline(lockstep_timeline()))
        .expect("valid settings");
    while rest.len() >= 2 {
        let n = u16::from_le_bytes([rest[0], rest[1]]) as usize;
        let end = (2 + n).min(rest.len());
        let payload = &rest[2..end];
        rest = &rest[end..];
        match kind % 4 {
            0 => {
                if let Ok(m) = decode_payload::<AccelStamped>(payload) {
                    decoded += 1;
                    let (stamp_ns, values) = crate::pilot_node::io::accel_sample(&m);
                    if pilot
                        .accept(&Stamped {
                            stamp_ns,
                            values,
                            received_mono_ns: 1,
                        })
                        .is_ok()
                    {
                        let r = pilot.step(false);
                        assert!(r.inceptors.iter().all(|v| v.is_finite()));
                    }
                }
            }
            1 => {
                if let Ok(m) = decode_payload::<InceptorDeflection>(payload) {
                    decoded += 1;
                    let s = Stamped {
                        stamp_ns: m.header.stamp.to_nanos(),
                        values: [m.collective, m.cyclic_longitudinal, m.cyclic_lateral],
                        received_mono_ns: 1,
                    };
                    if hold3.accept(&s).is_ok() {
                        assert!(hold3.take(false).values.iter().all(|v| v.is_finite()));
                    }
                }
            }
            2 => {
                if let Ok(m) = decode_payload::<Float64MultiArray>(payload) {
                    decoded += 1;
                    let _ = crate::pilot_node::pao_live::PaoState::default().offer_gearing(&m);
                }
            }
            _ => {
                if decode_payload::<Empty>(payload).is_ok() {
                    decoded += 1;
                    let _ = pilot.accept(&Stamped::reset_request(1));
                }
            }
        }
    }
    decoded
}

fn core_config() -> CoreConfig {
    CoreConfig {
        max_input: 100.0,
        output_limits: [0.35; 3],
        input_timeout_s: 0.1,
        input_decay_tau_s: 0.05,
    }
}

fn lockstep_timeline() -> Timeline {
    Timeline {
        expected_step_ns: 1_000_000,
        ..Timeline::default()
    }
}

/// `pilot_node`'s core on the embedded default model at 1 ms, built once.
fn pilot_core() -> &'static PilotCore {
    static CORE: OnceLock<PilotCore> = OnceLock::new();
    CORE.get_or_init(|| {
        let m = crate::pilot::default_model::load();
        let d = crate::lti::at_step::at_step(&m.model, 1e-3).expect("default model");
        PilotCore::new(&d, core_config())
            .and_then(|c| c.with_timeline(lockstep_timeline()))
            .expect("default core")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_entry_points_take_valid_and_empty_input() {
        assert!(model_file(include_bytes!("../models/mayo-1989-meso.json")));
        assert!(!model_file(b""));
        assert!(params_yaml(include_bytes!(
            "../launch-configs/pilot_node.params.yaml"
        )));
        assert!(!params_yaml(b"\xff"));
        assert!(ros_args(b"--ros-args\0-p\0mode:=lockstep\0-r\0__ns:=/sim"));
        assert_eq!(cdr_input(&[]), 0);
        // Two accel samples 1 ms apart (XCDR1 little endian), then a reset.
        let mut stream = vec![0u8];
        for k in 0..2u32 {
            let msg = AccelStamped {
                header: crate::ros::messages::Header {
                    stamp: crate::ros::messages::Time {
                        sec: 1,
                        nanosec: k * 1_000_000,
                    },
                    frame_id: "x".into(),
                },
                ..Default::default()
            };
            let mut p = vec![0x00, 0x01, 0x00, 0x00];
            p.extend(rustdds::cdr_encoding::to_vec::<_, byteorder::LittleEndian>(&msg).unwrap());
            assert!(decode_payload::<AccelStamped>(&p).is_ok());
            stream.extend((p.len() as u16).to_le_bytes());
            stream.extend(p);
        }
        assert_eq!(cdr_input(&stream), 2);
    }
}

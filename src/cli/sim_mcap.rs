//! `biopilot sim --mcap FILE`: the coupled run as the DDS pair would have put it on the
//! wire (issue 19): seat accelerations as `puma_node` publishes them, the pilot's inceptor
//! rotations as `pilot_node` does, the gearing on both gearing topics. Stamps and log times
//! are simulation time (ns from 0), so a recording of `biopilot sim` and one of the DDS
//! pair line up sample for sample.
use std::path::Path;

use anyhow::{anyhow, Result};
use biopilot::closed_loop::TimeHistory;
use biopilot::puma_node::io::{gearing_changed, gearing_message};
use biopilot::ros::media::{Media, MediaConfig, Tap};
use biopilot::ros::messages::{
    Accel, AccelStamped, Float64MultiArray, Header, InceptorDeflection, Time, Vector3,
};
use biopilot::ros::named_messages::Gearing;
use biopilot::ros::params::Reliability;
use biopilot::ros::qos;

/// Writes the run; returns the number of messages.
pub fn write(path: &Path, run: &TimeHistory, pilot: &str, every: usize) -> Result<u64> {
    let media = Media::start(&MediaConfig {
        record: path.display().to_string(),
        node: "biopilot sim".into(),
        ..Default::default()
    })
    .map_err(|e| anyhow!("--mcap: {e}"))?;
    let q = qos::profile(Reliability::Reliable, 10);
    let tap = |topic: &str| -> Result<Tap> {
        match topic {
            "/cockpit/accel" => Tap::new::<AccelStamped>(&media, topic, &q),
            "/pilot/inceptors" => Tap::new::<InceptorDeflection>(&media, topic, &q),
            "/vehicle/gearing" => Tap::new::<Float64MultiArray>(&media, topic, &q),
            _ => Tap::new::<Gearing>(&media, topic, &q),
        }
        .map_err(|e| anyhow!("--mcap: {e}"))
    };
    let (accel, inceptors, gearing, gearing_axes) = (
        tap("/cockpit/accel")?,
        tap("/pilot/inceptors")?,
        tap("/vehicle/gearing")?,
        tap("/vehicle/gearing_axes")?,
    );
    let mut last_gearing = None;
    let err = |e: String| anyhow!("--mcap: {e}");
    for (k, s) in run.samples.iter().enumerate() {
        let ns = (s.t * 1e9).round().max(0.0) as u64;
        let stamp = Time::from_nanos(ns as i64);
        let y = s.y;
        accel
            .log_wait(
                ns,
                &AccelStamped {
                    header: Header {
                        stamp,
                        frame_id: "pilot_seat".into(),
                    },
                    accel: Accel {
                        linear: Vector3 {
                            x: y[0],
                            y: y[1],
                            z: y[2],
                        },
                        angular: Vector3 {
                            x: y[3],
                            y: y[4],
                            z: y[5],
                        },
                    },
                },
            )
            .map_err(err)?;
        inceptors
            .log_wait(
                ns,
                &InceptorDeflection {
                    header: Header {
                        stamp,
                        frame_id: pilot.to_string(),
                    },
                    collective: s.theta[0],
                    cyclic_longitudinal: s.theta[1],
                    cyclic_lateral: s.theta[2],
                    input_stamp: stamp,
                    step: (k * every.max(1)) as u64,
                },
            )
            .map_err(err)?;
        if gearing_changed(last_gearing, s.gearing) {
            last_gearing = Some(s.gearing);
            gearing
                .log_wait(ns, &gearing_message(s.gearing))
                .map_err(err)?;
            gearing_axes
                .log_wait(
                    ns,
                    &Gearing::from_array(
                        Header {
                            stamp,
                            frame_id: "pilot_seat".into(),
                        },
                        s.gearing,
                    ),
                )
                .map_err(err)?;
        }
    }
    let n = media.counts().logged;
    match media.finish() {
        Some(Ok(_)) | None => Ok(n),
        Some(Err(e)) => Err(anyhow!("--mcap: {e}")),
    }
}

//! DDS I/O of `puma_node` on tokio: the input task hands inceptor samples to
//! the step thread, the output task publishes the step records as
//! AccelStamped, and the diagnostics. Nothing here runs on the step thread.
use std::sync::atomic::Ordering::Relaxed;
use std::sync::Arc;
use std::time::Duration;

use futures::StreamExt;
use ros2_client::{Node, Publisher, Subscription};
use rtrb::{Consumer, Producer};
use tokio::sync::watch;

use super::diagnostics::{PumaDiagnostics, Snapshot};
use super::note;
use super::step_loop::{AccelRecord, PumaStats};
use crate::ros::handover::{async_wake, hand_over, InputCounters};
use crate::ros::media::Tap;
use crate::ros::messages::{
    Accel, AccelStamped, DiagnosticArray, Float64MultiArray, Header, InceptorDeflection,
    MultiArrayDimension, MultiArrayLayout, Time, Vector3,
};
use crate::ros::named_messages::Gearing;
use crate::ros::sim_clock::StampClock;
use crate::runtime::mode::Mode;
use crate::runtime::thread::EventFd;
use crate::runtime::timing;
use crate::vehicle::core::InceptorSample;

/// Receives InceptorDeflection and pushes samples into the input ring. In
/// lockstep the step thread is unparked after each push.
pub async fn input_task(
    sub: &Subscription<InceptorDeflection>,
    mut ring: Producer<InceptorSample>,
    stats: Arc<PumaStats>,
    step_thread: std::thread::Thread,
    mode: Mode,
    media: Tap,
    mut stop: watch::Receiver<bool>,
) {
    let mut stream = std::pin::pin!(sub.async_stream());
    let mut counters = InputCounters::default();
    let inceptors = |m: &InceptorDeflection| {
        let values = [m.collective, m.cyclic_longitudinal, m.cyclic_lateral];
        (m.header.stamp.to_nanos(), values)
    };
    loop {
        tokio::select! {
            item = stream.next() => {
                let Some(item) = item else { return };
                if let Ok((m, _)) = &item {
                    media.log(m);
                }
                let pushed = hand_over(item, inceptors, &mut ring, &stats.counts, &mut counters);
                if pushed && mode == Mode::Lockstep {
                    step_thread.unpark();
                }
            }
            _ = stop.changed() => return,
        }
    }
}

/// Recording / live view of `puma_node`'s topics (issue 19).
#[derive(Debug, Clone, Default)]
pub struct MediaTaps {
    pub input: Tap,
    pub output: Tap,
    pub diagnostics: Tap,
    pub gearing: Tap,
    pub gearing_axes: Tap,
}

/// Everything the output task needs.
pub struct OutputTask<'a> {
    pub node: &'a Node,
    pub accel: &'a Publisher<AccelStamped>,
    pub diagnostics: &'a Publisher<DiagnosticArray>,
    /// `/vehicle/gearing` (docs/puma_node.md).
    pub gearing: &'a Publisher<Float64MultiArray>,
    /// `/vehicle/gearing_axes`: the same gearing with named fields.
    pub gearing_axes: &'a Publisher<Gearing>,
    pub taps: MediaTaps,
    pub ring: Consumer<AccelRecord>,
    pub wake: EventFd,
    pub stats: Arc<PumaStats>,
    pub diag: PumaDiagnostics,
    pub period: Duration,
    pub frame_id: String,
    pub sim_stamps: bool,
    /// ROS time (`/clock` with use_sim_time, `ros::sim_clock`).
    pub clock: StampClock,
}

fn message(rec: &AccelRecord, stamp: Time, frame_id: &str) -> AccelStamped {
    let a = rec.accel;
    AccelStamped {
        header: Header {
            stamp,
            frame_id: frame_id.to_string(),
        },
        accel: Accel {
            linear: Vector3 {
                x: a[0],
                y: a[1],
                z: a[2],
            },
            angular: Vector3 {
                x: a[3],
                y: a[4],
                z: a[5],
            },
        },
    }
}

/// Publish the gearing when some axis moved by more than this since the last message.
pub const GEARING_CHANGE: f64 = 1e-3;

/// Label of the one dimension of `/vehicle/gearing`: the order of `data`.
pub use crate::ros::messages::GEARING_LABEL;

/// The `/vehicle/gearing` message.
pub fn gearing_message(g: [f64; 4]) -> Float64MultiArray {
    Float64MultiArray {
        layout: MultiArrayLayout {
            dim: vec![MultiArrayDimension {
                label: GEARING_LABEL.into(),
                size: 4,
                stride: 4,
            }],
            data_offset: 0,
        },
        data: g.to_vec(),
    }
}

/// True when `g` is to be published after `last` (none yet, or moved > GEARING_CHANGE).
pub fn gearing_changed(last: Option<[f64; 4]>, g: [f64; 4]) -> bool {
    last.is_none_or(|l| l.iter().zip(g).any(|(a, b)| (a - b).abs() > GEARING_CHANGE))
}

impl OutputTask<'_> {
    /// Publishes the gearing on both topics (positional and named); returns the errors.
    async fn publish_gearing(&self, g: [f64; 4], stamp: Time) -> u64 {
        let arr = gearing_message(g);
        let named = Gearing::from_array(
            Header {
                stamp,
                frame_id: self.frame_id.clone(),
            },
            g,
        );
        self.taps.gearing.log(&arr);
        self.taps.gearing_axes.log(&named);
        let mut errors = 0;
        if self.gearing.async_publish(arr).await.is_err() {
            errors += 1;
        }
        if self.gearing_axes.async_publish(named).await.is_err() {
            errors += 1;
        }
        errors
    }

    /// Runs until `stop` changes; returns the diagnostics for the summary.
    pub async fn run(mut self, mut stop: watch::Receiver<bool>) -> (PumaDiagnostics, Snapshot) {
        let wake = match async_wake(&self.wake, "puma_node") {
            Ok(w) => w,
            Err(e) => {
                note(&e);
                return (self.diag, Snapshot::default());
            }
        };
        let mut tick = tokio::time::interval(self.period);
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        tick.tick().await;
        let mut publish_errors = 0u64;
        let mut stop_reported = false;
        let mut gearing_sent: Option<[f64; 4]> = None;
        let mut gearing_now: Option<([f64; 4], Time)> = None;
        loop {
            tokio::select! {
                guard = wake.readable() => {
                    let Ok(mut guard) = guard else { break };
                    guard.get_inner().drain();
                    guard.clear_ready();
                    while let Ok(rec) = self.ring.pop() {
                        self.diag.record_step(&rec);
                        let stamp = if self.sim_stamps {
                            Time::from_nanos(self.clock.now_ns())
                        } else {
                            Time::from_nanos(rec.stamp_ns)
                        };
                        let msg = message(&rec, stamp, &self.frame_id);
                        self.taps.output.log(&msg);
                        if self.accel.async_publish(msg).await.is_err() {
                            publish_errors += 1;
                        }
                        self.diag.record_publish(&rec, timing::monotonic_ns());
                        gearing_now = Some((rec.gearing, stamp));
                        if gearing_changed(gearing_sent, rec.gearing) {
                            gearing_sent = Some(rec.gearing);
                            publish_errors += self.publish_gearing(rec.gearing, stamp).await;
                        }
                    }
                    if !stop_reported && self.stats.stopped.load(Relaxed) {
                        stop_reported = true;
                        let why = self.stats.stop_reason.get().map(String::as_str).unwrap_or("?");
                        note(&format!("puma_node: ERROR: {why}"));
                        // Say so at once rather than at the next period.
                        let snap = Snapshot::read(&self.stats, publish_errors);
                        let stamp = Time::from_nanos(self.clock.now_ns());
                        let arr = self.diag.status(snap, Some(why), stamp);
                        self.taps.diagnostics.log(&arr);
                        if self.diagnostics.async_publish(arr).await.is_err() {
                            publish_errors += 1;
                        }
                    }
                }
                _ = tick.tick() => {
                    let snap = Snapshot::read(&self.stats, publish_errors);
                    let why = self.stats.stop_reason.get().map(String::as_str);
                    let stamp = Time::from_nanos(self.clock.now_ns());
                    let mut arr = self.diag.status(snap, why, stamp);
                    if let Some(first) = arr.status.first_mut() {
                        first.values.extend(crate::ros::media::diagnostic_values(self.taps.diagnostics.media()));
                    }
                    self.taps.diagnostics.log(&arr);
                    if self.diagnostics.async_publish(arr).await.is_err() {
                        publish_errors += 1;
                    }
                    if let Some((g, gstamp)) = gearing_now {
                        gearing_sent = Some(g);
                        publish_errors += self.publish_gearing(g, gstamp).await;
                    }
                }
                _ = stop.changed() => break,
            }
        }
        let snap = Snapshot::read(&self.stats, publish_errors);
        (self.diag, snap)
    }
}

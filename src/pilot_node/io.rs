//! DDS I/O on tokio (wall mode): the input task hands samples to the step
//! thread, the output task publishes the step records and the diagnostics.
//! Nothing here runs on the step thread. Lockstep reuses both halves without
//! a step thread: see `lockstep_io`.
use std::sync::Arc;
use std::time::Duration;

use futures::StreamExt;
use ros2_client::{Node, Publisher, Subscription};
use rtrb::{Consumer, Producer};
use tokio::sync::watch;

use super::diagnostics::{Diagnostics, Snapshot};
use super::pao_live::PaoState;
use super::runtime_params::SharedLevels;
use super::step::Sample;
use super::step_loop::{EventFd, SharedStats, StepRecord};
pub use crate::ros::handover::{async_wake, hand_over, InputCounters};
use crate::ros::loop_telemetry::LoopStats;
use crate::ros::media::Tap;
use crate::ros::messages::{
    AccelStamped, DiagnosticArray, Empty, Header, InceptorDeflection, Time,
};
use crate::ros::note;
use crate::ros::sim_clock::StampClock;
use crate::runtime::timing;

/// The stamp and channels of an acceleration message.
pub fn accel_sample(msg: &AccelStamped) -> (i64, [f64; 6]) {
    (msg.header.stamp.to_nanos(), msg.channels())
}

/// Pushes a reset request (`std_msgs/Empty` on `reset_topic`) into the input ring, in
/// order with the samples this task handed over before it (`input_hold::RESET_STAMP`).
/// A message that failed to deserialize is counted and ignored.
pub fn hand_over_reset<M, I, E>(
    item: Result<(M, I), E>,
    ring: &mut Producer<Sample>,
    stats: &LoopStats,
    counters: &mut InputCounters,
) -> bool {
    hand_over(
        item,
        |_| (crate::signal::input_hold::RESET_STAMP, [0.0; 6]),
        ring,
        stats,
        counters,
    )
}

/// Wall mode: receives AccelStamped (and reset requests) and pushes samples into the input
/// ring for the step thread, which takes them at its next deadline.
pub async fn input_task(
    sub: &Subscription<AccelStamped>,
    reset: &Subscription<Empty>,
    mut ring: Producer<Sample>,
    stats: Arc<SharedStats>,
    media: Tap,
    mut stop: watch::Receiver<bool>,
) {
    let mut stream = std::pin::pin!(sub.async_stream());
    let mut resets = std::pin::pin!(reset.async_stream());
    let mut counters = InputCounters::default();
    let mut resets_open = true;
    loop {
        tokio::select! {
            item = stream.next() => {
                let Some(item) = item else { return };
                if let Ok((m, _)) = &item {
                    media.log(m);
                }
                hand_over(item, accel_sample, &mut ring, &stats.counts, &mut counters);
            }
            item = resets.next(), if resets_open => match item {
                Some(item) => {
                    hand_over_reset(item, &mut ring, &stats.counts, &mut counters);
                }
                None => resets_open = false,
            },
            _ = stop.changed() => return,
        }
    }
}

/// Everything the output task needs.
pub struct OutputTask<'a> {
    pub node: &'a Node,
    pub inceptors: &'a Publisher<InceptorDeflection>,
    pub diagnostics: &'a Publisher<DiagnosticArray>,
    pub ring: Consumer<StepRecord>,
    pub wake: EventFd,
    pub stats: Arc<SharedStats>,
    pub diag: Diagnostics,
    pub period: Duration,
    pub frame_id: String,
    /// ROS time for the diagnostics stamps (`/clock` with use_sim_time; the step records
    /// carry their own stamps).
    pub clock: StampClock,
    /// The PAO margins' status, appended to every diagnostics array (issue 8): the
    /// monitor's state, the node's name, the thresholds (settable at run time).
    pub pao_status: Option<(Arc<PaoState>, String, Arc<SharedLevels>)>,
    /// Recording / live view of the input (lockstep), output and diagnostics topics.
    pub media_in: Tap,
    pub media_out: Tap,
    pub media_diag: Tap,
}

impl OutputTask<'_> {
    /// The diagnostics timer, its immediate first tick consumed.
    pub async fn diagnostics_interval(&self) -> tokio::time::Interval {
        let mut tick = tokio::time::interval(self.period);
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        tick.tick().await;
        tick
    }

    /// Publishes every queued step record, in order.
    pub async fn publish_records(&mut self, publish_errors: &mut u64) {
        while let Ok(rec) = self.ring.pop() {
            self.diag.record_step(&rec);
            let stamp = Time::from_nanos(rec.stamp_ns);
            let msg = InceptorDeflection {
                header: Header {
                    stamp,
                    frame_id: self.frame_id.clone(),
                },
                collective: rec.inceptors[0],
                cyclic_longitudinal: rec.inceptors[1],
                cyclic_lateral: rec.inceptors[2],
                input_stamp: Time::from_nanos(rec.input_stamp_ns),
                step: rec.step,
            };
            self.media_out.log(&msg);
            if self.inceptors.async_publish(msg).await.is_err() {
                *publish_errors += 1;
            }
            self.diag.record_publish(&rec, timing::monotonic_ns());
        }
    }

    /// Publishes one DiagnosticArray from the current counters.
    pub async fn publish_diagnostics(&mut self, publish_errors: &mut u64) {
        let snap = Snapshot::read(&self.stats, *publish_errors);
        let stamp = Time::from_nanos(self.clock.now_ns());
        let mut arr = self.diag.status(snap, stamp);
        if let Some((state, name, levels)) = &self.pao_status {
            arr.status
                .push(state.diagnostic_status(name, &levels.get()));
        }
        if let Some(first) = arr.status.first_mut() {
            first.values.extend(crate::ros::media::diagnostic_values(
                self.media_diag.media(),
            ));
        }
        self.media_diag.log(&arr);
        if self.diagnostics.async_publish(arr).await.is_err() {
            *publish_errors += 1;
        }
    }

    /// Wall mode: runs until `stop` changes, woken by the step thread's
    /// eventfd; returns the diagnostics for the summary.
    pub async fn run(mut self, mut stop: watch::Receiver<bool>) -> (Diagnostics, Snapshot) {
        let wake = match async_wake(&self.wake, "pilot_node") {
            Ok(w) => w,
            Err(e) => {
                note!("{e}");
                return (self.diag, Snapshot::default());
            }
        };
        let mut tick = self.diagnostics_interval().await;
        let mut publish_errors = 0u64;
        loop {
            tokio::select! {
                guard = wake.readable() => {
                    let Ok(mut guard) = guard else { break };
                    guard.get_inner().drain();
                    guard.clear_ready();
                    self.publish_records(&mut publish_errors).await;
                }
                _ = tick.tick() => self.publish_diagnostics(&mut publish_errors).await,
                _ = stop.changed() => break,
            }
        }
        let snap = Snapshot::read(&self.stats, publish_errors);
        (self.diag, snap)
    }
}

//! DDS I/O on tokio: the input task hands samples to the step thread, the
//! output task publishes the step records and the diagnostics. Nothing here
//! runs on the step thread.
use std::sync::atomic::Ordering::Relaxed;
use std::sync::Arc;
use std::time::Duration;

use futures::StreamExt;
use ros2_client::{Node, Publisher, Subscription};
use rtrb::{Consumer, Producer};
use tokio::io::unix::AsyncFd;
use tokio::sync::watch;

use super::diagnostics::{Diagnostics, Snapshot};
use super::messages::{
    AccelStamped, DiagnosticArray, DiagnosticStatus, Header, InceptorDeflection, Time,
};
use super::params::Mode;
use super::step::Sample;
use super::step_loop::{EventFd, SharedStats, StepRecord};
use super::timing;

/// Receives AccelStamped and pushes samples into the input ring. In lockstep
/// the step thread is unparked after each push.
pub async fn input_task(
    sub: &Subscription<AccelStamped>,
    mut ring: Producer<Sample>,
    stats: Arc<SharedStats>,
    step_thread: std::thread::Thread,
    mode: Mode,
    mut stop: watch::Receiver<bool>,
) {
    let mut stream = std::pin::pin!(sub.async_stream());
    let mut dropped = 0u64;
    let mut decode_errors = 0u64;
    loop {
        tokio::select! {
            item = stream.next() => {
                let Some(item) = item else { return };
                match item {
                    Ok((msg, _info)) => {
                        let s = Sample {
                            stamp_ns: msg.header.stamp.to_nanos(),
                            values: msg.channels(),
                            received_mono_ns: timing::monotonic_ns(),
                        };
                        if ring.push(s).is_err() {
                            dropped += 1;
                            stats.input_dropped.store(dropped, Relaxed);
                        }
                        if mode == Mode::Lockstep {
                            step_thread.unpark();
                        }
                    }
                    Err(_) => {
                        decode_errors += 1;
                        stats.decode_errors.store(decode_errors, Relaxed);
                    }
                }
            }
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
    /// Wall mode with use_sim_time: stamp outputs with ROS (sim) time.
    pub sim_stamps: bool,
    /// Statuses appended to every diagnostics array (the PAO margin, issue 8).
    pub extra_status: Vec<DiagnosticStatus>,
}

impl OutputTask<'_> {
    /// Runs until `stop` changes; returns the diagnostics for the summary.
    pub async fn run(mut self, mut stop: watch::Receiver<bool>) -> (Diagnostics, Snapshot) {
        let fd = match self.wake.try_clone() {
            Ok(fd) => fd,
            Err(e) => {
                note!("pilot_node: cannot duplicate the step eventfd: {e}");
                return (self.diag, Snapshot::default());
            }
        };
        // SAFETY: the AsyncFd owns the descriptor (OwnedFd inside EventFd), so
        // it stays open for as long as it is registered.
        let wake = match unsafe { AsyncFd::register(fd) } {
            Ok(w) => w,
            Err(e) => {
                note!("pilot_node: cannot poll the step eventfd: {e}");
                return (self.diag, Snapshot::default());
            }
        };
        let mut tick = tokio::time::interval(self.period);
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        tick.tick().await;
        let mut publish_errors = 0u64;
        loop {
            tokio::select! {
                guard = wake.readable() => {
                    let Ok(mut guard) = guard else { break };
                    guard.get_inner().drain();
                    guard.clear_ready();
                    while let Ok(rec) = self.ring.pop() {
                        self.diag.record_step(&rec);
                        let stamp = if self.sim_stamps {
                            Time::from_nanos(self.node.time_now().to_nanos())
                        } else {
                            Time::from_nanos(rec.stamp_ns)
                        };
                        let msg = InceptorDeflection {
                            header: Header { stamp, frame_id: self.frame_id.clone() },
                            collective: rec.inceptors[0],
                            cyclic_longitudinal: rec.inceptors[1],
                            cyclic_lateral: rec.inceptors[2],
                            input_stamp: Time::from_nanos(rec.input_stamp_ns),
                            step: rec.step,
                        };
                        if self.inceptors.async_publish(msg).await.is_err() {
                            publish_errors += 1;
                        }
                        self.diag.record_publish(&rec, timing::monotonic_ns());
                    }
                }
                _ = tick.tick() => {
                    let snap = Snapshot::read(&self.stats, publish_errors);
                    let stamp = Time::from_nanos(self.node.time_now().to_nanos());
                    let mut arr = self.diag.status(snap, stamp);
                    arr.status.extend(self.extra_status.iter().cloned());
                    if self.diagnostics.async_publish(arr).await.is_err() {
                        publish_errors += 1;
                    }
                }
                _ = stop.changed() => break,
            }
        }
        let snap = Snapshot::read(&self.stats, publish_errors);
        (self.diag, snap)
    }
}

//! Lockstep on the I/O thread: each received sample goes through the same
//! hand-over and [`StepLoop::lockstep_iteration`] as in wall mode, but the
//! step runs inline on the tokio task that received it, and the record is
//! published right after, with no thread hop.
//!
//! Why no step thread here: the step thread exists for the wall loop, whose
//! absolute deadlines must not wait for an allocating, possibly blocking DDS
//! publish. Lockstep has no deadline (the input drives time), so the thread
//! bought nothing but two cross-thread wake-ups per sample (DDS task → step
//! thread, step thread → publisher), which dominated the sample→publish p99
//! on a loaded VM (BENCHMARKS.md). The step itself is unchanged and still
//! allocation-free (tests/node_step_noalloc.rs); only where it runs changed.
//! The cost: while a reliable output writer blocks in `async_publish`, no new
//! sample is read, so they wait in the DDS reader's history (keep-last depth
//! `qos.input.depth`) instead of the input ring.
use futures::StreamExt;
use ros2_client::Subscription;
use rtrb::Producer;
use tokio::sync::watch;

use super::diagnostics::{Diagnostics, Snapshot};
use super::io::{accel_sample, hand_over, hand_over_reset, InputCounters, OutputTask};
use super::step::Sample;
use super::step_loop::StepLoop;
use crate::ros::messages::{AccelStamped, Empty};

/// Runs until `stop` changes; returns the diagnostics for the summary.
pub async fn lockstep_task(
    sub: &Subscription<AccelStamped>,
    reset: &Subscription<Empty>,
    mut ring: Producer<Sample>,
    mut step: StepLoop,
    mut out: OutputTask<'_>,
    mut stop: watch::Receiver<bool>,
) -> (Diagnostics, Snapshot) {
    let mut stream = std::pin::pin!(sub.async_stream());
    let mut resets = std::pin::pin!(reset.async_stream());
    let mut counters = InputCounters::default();
    let mut tick = out.diagnostics_interval().await;
    let mut publish_errors = 0u64;
    let mut input_open = true;
    let mut resets_open = true;
    loop {
        tokio::select! {
            item = stream.next(), if input_open => {
                let Some(item) = item else {
                    // As in wall mode: no more input, keep the diagnostics.
                    input_open = false;
                    continue;
                };
                if let Ok((m, _)) = &item {
                    out.media_in.log(m);
                }
                hand_over(
                    item,
                    accel_sample,
                    &mut ring,
                    &step.stats.counts,
                    &mut counters,
                );
                step.lockstep_iteration();
                out.publish_records(&mut publish_errors).await;
            }
            item = resets.next(), if resets_open => {
                let Some(item) = item else {
                    resets_open = false;
                    continue;
                };
                // Applied in order with the samples; a sample of the new time line that
                // raced the request is stepped on now (input_hold).
                hand_over_reset(item, &mut ring, &step.stats.counts, &mut counters);
                step.lockstep_iteration();
                out.publish_records(&mut publish_errors).await;
            }
            _ = tick.tick() => out.publish_diagnostics(&mut publish_errors).await,
            _ = stop.changed() => break,
        }
    }
    let snap = Snapshot::read(&step.stats, publish_errors);
    (out.diag, snap)
}

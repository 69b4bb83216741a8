//! The hand-over from a DDS subscription to a step loop both nodes share: each received
//! message becomes a stamped sample in the wait-free input ring (losses and decode errors
//! counted), and the step's eventfd is registered with tokio for the output task.
use std::sync::atomic::Ordering::Relaxed;

use rtrb::Producer;
use tokio::io::unix::AsyncFd;

use crate::ros::loop_telemetry::LoopStats;
use crate::runtime::thread::EventFd;
use crate::runtime::timing;
use crate::signal::input_hold::Stamped;

/// Input-side counters of a DDS input task (mirrored into its [`LoopStats`]).
#[derive(Debug, Default)]
pub struct InputCounters {
    dropped: u64,
    decode_errors: u64,
}

/// Turns one received message into a [`Stamped`] sample (`sample` gives its stamp and
/// channels; the arrival time is added) and pushes it into the input ring; a full ring or a
/// message that failed to deserialize is counted. Both nodes' input tasks and the inline
/// lockstep step use it, so acceptance is identical everywhere. Returns true if pushed.
pub fn hand_over<M, I, E, const N: usize>(
    item: Result<(M, I), E>,
    sample: impl FnOnce(&M) -> (i64, [f64; N]),
    ring: &mut Producer<Stamped<N>>,
    stats: &LoopStats,
    counters: &mut InputCounters,
) -> bool {
    match item {
        Ok((msg, _info)) => {
            let (stamp_ns, values) = sample(&msg);
            let s = Stamped {
                stamp_ns,
                values,
                received_mono_ns: timing::monotonic_ns(),
            };
            if ring.push(s).is_err() {
                counters.dropped += 1;
                stats.input_dropped.store(counters.dropped, Relaxed);
                return false;
            }
            true
        }
        Err(_) => {
            counters.decode_errors += 1;
            stats.decode_errors.store(counters.decode_errors, Relaxed);
            false
        }
    }
}

/// The step's eventfd registered with tokio, for an output task to await
/// (`who` names the node in the error).
pub fn async_wake(wake: &EventFd, who: &str) -> Result<AsyncFd<EventFd>, String> {
    let fd = wake
        .try_clone()
        .map_err(|e| format!("{who}: cannot duplicate the step eventfd: {e}"))?;
    // SAFETY: the AsyncFd owns the descriptor (OwnedFd inside EventFd), so
    // it stays open for as long as it is registered.
    unsafe { AsyncFd::register(fd) }
        .map_err(|e| format!("{who}: cannot poll the step eventfd: {e}"))
}

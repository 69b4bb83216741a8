//! The step: drains the input ring into [`PilotCore`], steps it, and pushes
//! one [`StepRecord`] per step into the output ring for the DDS publisher
//! task, which it wakes through an eventfd. In wall mode this runs on the
//! dedicated step thread; in lockstep, inline on the I/O task (`lockstep_io`).
//!
//! Everything here after start-up is wait-free and allocation-free: rtrb
//! push/pop, relaxed atomic stores, one `write(2)` on the eventfd. Publishing
//! (which allocates, and may block on a reliable writer) happens only on the
//! tokio side.
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering::Relaxed};
use std::sync::Arc;

use rtrb::{Consumer, Producer};

use super::runtime_params::SharedLimits;
use super::step::{Counters, PilotCore, Sample, StepResult};
use crate::ros::loop_telemetry::{LoopStats, StepTiming};
use crate::ros::sim_clock::StampClock;
use crate::runtime::pao_tap::{TapSample, TapWriter};
pub use crate::runtime::thread::{configure_thread, EventFd};
use crate::runtime::timing;

/// What one step produced, for the publisher and the diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord {
    pub step: u64,
    /// header.stamp: wall = ROS time at wake-up (CLOCK_REALTIME, or `/clock` with
    /// `use_sim_time`); lockstep = the input stamp.
    pub stamp_ns: i64,
    pub input_stamp_ns: i64,
    pub inceptors: [f64; 3],
    pub timing: StepTiming,
    pub input_age_s: f64,
    pub timed_out: bool,
}

/// Counters shared with the I/O side: the loop's (`loop_telemetry`), and the output's,
/// which only this node has. Only the step writes the core's copies.
#[derive(Debug, Default)]
pub struct SharedStats {
    pub counts: LoopStats,
    pub clamped: AtomicU64,
    pub nonfinite_output: AtomicU64,
}

impl SharedStats {
    fn store_core(&self, c: &Counters, steps: u64) {
        self.counts.store_hold(&c.input, steps);
        self.clamped.store(c.clamped, Relaxed);
        self.nonfinite_output.store(c.nonfinite_output, Relaxed);
    }
}

/// The step thread's state.
pub struct StepLoop {
    pub core: PilotCore,
    pub input: Consumer<Sample>,
    pub output: Producer<StepRecord>,
    pub stats: Arc<SharedStats>,
    /// Signalled after each step; only the wall publisher polls it.
    pub wake_publisher: EventFd,
    /// The PAO monitor's tap (online margin on): one sample per step, wait-free.
    pub tap: Option<TapWriter>,
    /// Output limits changed at run time (`ros2 param set limits.*`), read each step.
    pub limits: Option<Arc<SharedLimits>>,
    limits_seen: u64,
    output_dropped: u64,
}

impl StepLoop {
    pub fn new(
        core: PilotCore,
        input: Consumer<Sample>,
        output: Producer<StepRecord>,
        stats: Arc<SharedStats>,
        wake_publisher: EventFd,
    ) -> Self {
        StepLoop {
            core,
            input,
            output,
            stats,
            wake_publisher,
            tap: None,
            limits: None,
            limits_seen: 0,
            output_dropped: 0,
        }
    }

    /// Takes run-time output limits before a step: one atomic load when unchanged.
    fn follow_limits(&mut self) {
        if let Some(l) = &self.limits {
            if let Some(new) = l.changed(&mut self.limits_seen) {
                self.core.set_output_limits(new);
            }
        }
    }

    fn tap(&self, r: &StepResult) {
        if let Some(tap) = &self.tap {
            tap.push(&TapSample {
                accel: r.input,
                deflection: r.inceptors,
                dither: r.dither,
                stamp_ns: r.input_stamp_ns,
            });
        }
    }

    fn emit(&mut self, rec: StepRecord) {
        if self.output.push(rec).is_err() {
            self.output_dropped += 1;
            self.stats
                .counts
                .output_dropped
                .store(self.output_dropped, Relaxed);
        }
        self.stats
            .store_core(&self.core.counters(), self.core.steps());
        self.wake_publisher.signal();
    }

    /// One wall-mode period: take every queued sample (newest wins), step
    /// once on the held input, emit. `deadline_ns` and `wake_ns` are
    /// CLOCK_MONOTONIC; `stamp_ns` is the step's header stamp.
    pub fn wall_iteration(&mut self, deadline_ns: u64, wake_ns: u64, stamp_ns: i64) {
        while let Ok(s) = self.input.pop() {
            let _ = self.core.accept(&s);
        }
        self.follow_limits();
        let r = self.core.step(true);
        self.tap(&r);
        let done = timing::monotonic_ns();
        self.emit(StepRecord {
            step: self.core.steps(),
            stamp_ns,
            input_stamp_ns: r.input_stamp_ns,
            inceptors: r.inceptors,
            timing: StepTiming {
                fresh_received_mono_ns: r.fresh_received_mono_ns,
                started_mono_ns: wake_ns,
                step_ns: done.saturating_sub(wake_ns),
                lateness_ns: wake_ns.saturating_sub(deadline_ns),
            },
            input_age_s: r.input_age_s,
            timed_out: r.timed_out,
        });
    }

    /// Lockstep: one step per accepted sample, stamped with its stamp (a reset request
    /// steps only when it replays a sample, stamped with that sample's stamp).
    /// Returns how many steps were taken.
    pub fn lockstep_iteration(&mut self) -> usize {
        let mut steps = 0;
        while let Ok(s) = self.input.pop() {
            let t0 = timing::monotonic_ns();
            if self.core.accept(&s).is_err() {
                self.stats
                    .store_core(&self.core.counters(), self.core.steps());
                continue;
            }
            self.follow_limits();
            let r = self.core.step(false);
            self.tap(&r);
            let done = timing::monotonic_ns();
            self.emit(StepRecord {
                step: self.core.steps(),
                stamp_ns: r.input_stamp_ns,
                input_stamp_ns: r.input_stamp_ns,
                inceptors: r.inceptors,
                timing: StepTiming {
                    fresh_received_mono_ns: r.fresh_received_mono_ns,
                    started_mono_ns: t0,
                    step_ns: done.saturating_sub(t0),
                    lateness_ns: 0,
                },
                input_age_s: 0.0,
                timed_out: false,
            });
            steps += 1;
        }
        steps
    }

    /// The wall loop, until `stop` is set. (Lockstep has no step thread:
    /// `lockstep_io` calls [`Self::lockstep_iteration`] on the I/O task.)
    /// Each step is stamped with `clock` at wake-up (ROS time: CLOCK_REALTIME, or the last
    /// `/clock` value with `use_sim_time`).
    pub fn run_wall(mut self, period_ns: u64, stop: Arc<AtomicBool>, clock: StampClock) {
        let stats = self.stats.clone();
        timing::run_fixed_rate(
            period_ns,
            &stop,
            &stats.counts.overruns,
            |deadline, wake| {
                self.wall_iteration(deadline, wake, clock.now_ns());
                true
            },
        );
    }
}

//! The step thread of `puma_node`: drains the inceptor ring into
//! [`VehicleCore`], steps it, and pushes one [`AccelRecord`] per step into the
//! output ring for the DDS publisher task, which it wakes through an eventfd.
//! Same structure and guarantees as `pilot_node::step_loop` (wait-free rings,
//! relaxed atomics, no allocation after start-up, no publishing here), reusing
//! its eventfd, thread configuration and deadline schedule.
//!
//! Lockstep start: `pilot_node` and `puma_node` both step on the other's
//! output, so one must go first. `puma_node` does: right after start-up it
//! publishes the accelerations of the initial trim state (step 0, stamped with
//! the wall clock at start) and repeats that same record (same stamp) every
//! `lockstep.kick_period_s` until the first inceptor sample is accepted, so
//! it does not matter which node starts or discovers the other first; the
//! repeats carry the same stamp, so `pilot_node` steps on one of them and
//! rejects the others as duplicates. Each accepted sample stamped t then steps
//! the vehicle from t to t + dt, and the output is stamped t + dt (the time of
//! the state it describes); stamps therefore advance by dt per round trip.
use std::sync::atomic::{AtomicBool, Ordering::Relaxed};
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use rtrb::{Consumer, Producer};

use crate::ros::loop_telemetry::{LoopStats, StepTiming};
use crate::runtime::mode::Mode;
use crate::runtime::thread::EventFd;
use crate::runtime::timing;
use crate::vehicle::core::{Health, InceptorSample, VehicleCore};

/// What one step produced, for the publisher and the diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelRecord {
    /// Vehicle steps taken (0 = the initial state).
    pub step: u64,
    /// header.stamp: wall = CLOCK_REALTIME at wake-up; lockstep = input stamp + dt.
    pub stamp_ns: i64,
    pub input_stamp_ns: i64,
    /// REP 103 seat specific force and angular acceleration, minus trim.
    pub accel: [f64; 6],
    /// Simulation time of the state, s.
    pub sim_time_s: f64,
    pub timing: StepTiming,
    pub input_age_s: f64,
    pub timed_out: bool,
    /// Gearing the step used (collective, cyclic_longitudinal, cyclic_lateral, pedals).
    pub gearing: [f64; 4],
}

/// Counters shared with the I/O side: the loop's (`loop_telemetry`) and the vehicle's health.
#[derive(Debug, Default)]
pub struct PumaStats {
    pub counts: LoopStats,
    /// Set once when the vehicle stops (diverged or out of envelope).
    pub stopped: AtomicBool,
    pub stop_reason: OnceLock<String>,
}

/// The step thread's state.
pub struct PumaLoop {
    pub core: VehicleCore,
    pub input: Consumer<InceptorSample>,
    pub output: Producer<AccelRecord>,
    pub stats: Arc<PumaStats>,
    pub wake_publisher: EventFd,
    output_dropped: u64,
}

impl PumaLoop {
    pub fn new(
        core: VehicleCore,
        input: Consumer<InceptorSample>,
        output: Producer<AccelRecord>,
        stats: Arc<PumaStats>,
        wake_publisher: EventFd,
    ) -> Self {
        PumaLoop {
            core,
            input,
            output,
            stats,
            wake_publisher,
            output_dropped: 0,
        }
    }

    fn store_counters(&self) {
        self.stats
            .counts
            .store_hold(self.core.counters(), self.core.steps());
    }

    fn emit(&mut self, rec: AccelRecord) {
        if self.output.push(rec).is_err() {
            self.output_dropped += 1;
            self.stats
                .counts
                .output_dropped
                .store(self.output_dropped, Relaxed);
        }
        self.store_counters();
        self.wake_publisher.signal();
    }

    /// Records the stop once (allocates the reason's copy: happens once).
    fn note_stop(&mut self) {
        if let Health::Stopped { reason, t } = self.core.health() {
            if !self.stats.stopped.load(Relaxed) {
                let _ = self
                    .stats
                    .stop_reason
                    .set(format!("{reason} (t = {t:.3} s); vehicle stopped"));
                self.stats.stopped.store(true, Relaxed);
                self.store_counters();
                self.wake_publisher.signal();
            }
        }
    }

    /// The record of the current state without stepping (lockstep kick).
    pub fn initial_record(&self, stamp_ns: i64) -> AccelRecord {
        AccelRecord {
            step: self.core.steps(),
            stamp_ns,
            input_stamp_ns: 0,
            accel: self.core.output(),
            sim_time_s: self.core.time(),
            timing: StepTiming {
                started_mono_ns: timing::monotonic_ns(),
                ..Default::default()
            },
            input_age_s: f64::INFINITY,
            timed_out: false,
            gearing: self.core.gearing(),
        }
    }

    /// One wall-mode period: take every queued sample (newest wins), step
    /// once, emit. Returns false once the vehicle has stopped.
    pub fn wall_iteration(&mut self, deadline_ns: u64, wake_ns: u64, stamp_ns: i64) -> bool {
        while let Ok(s) = self.input.pop() {
            let _ = self.core.accept(&s);
        }
        let Some(r) = self.core.step(true) else {
            self.note_stop();
            return false;
        };
        let done = timing::monotonic_ns();
        self.emit(AccelRecord {
            step: self.core.steps(),
            stamp_ns,
            input_stamp_ns: r.input_stamp_ns,
            accel: r.accel,
            sim_time_s: r.t,
            timing: StepTiming {
                fresh_received_mono_ns: r.fresh_received_mono_ns,
                started_mono_ns: wake_ns,
                step_ns: done.saturating_sub(wake_ns),
                lateness_ns: wake_ns.saturating_sub(deadline_ns),
            },
            input_age_s: r.input_age_s,
            timed_out: r.timed_out,
            gearing: self.core.gearing(),
        });
        true
    }

    /// Lockstep: one step per accepted sample, stamped with its stamp + dt.
    /// Returns how many steps were taken.
    pub fn lockstep_iteration(&mut self) -> usize {
        let dt_ns = (self.core.dt() * 1e9).round() as i64;
        let mut steps = 0;
        while let Ok(s) = self.input.pop() {
            let t0 = timing::monotonic_ns();
            if self.core.accept(&s).is_err() {
                self.store_counters();
                continue;
            }
            let Some(r) = self.core.step(false) else {
                self.note_stop();
                return steps;
            };
            let done = timing::monotonic_ns();
            self.emit(AccelRecord {
                step: self.core.steps(),
                stamp_ns: s.stamp_ns.saturating_add(dt_ns),
                input_stamp_ns: s.stamp_ns,
                accel: r.accel,
                sim_time_s: r.t,
                timing: StepTiming {
                    fresh_received_mono_ns: r.fresh_received_mono_ns,
                    started_mono_ns: t0,
                    step_ns: done.saturating_sub(t0),
                    lateness_ns: 0,
                },
                input_age_s: 0.0,
                timed_out: false,
                gearing: self.core.gearing(),
            });
            steps += 1;
        }
        steps
    }

    /// Runs until `stop` is set. `kick_period_s` as in the module doc.
    pub fn run(mut self, mode: Mode, period_ns: u64, kick_period_s: f64, stop: Arc<AtomicBool>) {
        match mode {
            Mode::Wall => {
                let stats = self.stats.clone();
                timing::run_fixed_rate(period_ns, &stop, &stats.counts.overruns, |d, w| {
                    self.wall_iteration(d, w, timing::realtime_ns())
                });
            }
            Mode::Lockstep => {
                let kick = self.initial_record(timing::realtime_ns());
                self.emit(kick);
                let kick_ns = (kick_period_s * 1e9) as u64;
                let mut last_kick = timing::monotonic_ns();
                while !stop.load(Relaxed) && !self.stats.stopped.load(Relaxed) {
                    if self.lockstep_iteration() == 0 {
                        let waiting = self.core.counters().accepted == 0;
                        if waiting && kick_ns > 0 && timing::monotonic_ns() - last_kick >= kick_ns {
                            self.emit(kick);
                            last_kick = timing::monotonic_ns();
                        }
                        // The DDS task unparks us after each push.
                        std::thread::park_timeout(Duration::from_millis(20));
                    }
                }
            }
        }
        // Stopped vehicle: idle until shutdown (diagnostics keep reporting).
        while !stop.load(Relaxed) {
            std::thread::park_timeout(Duration::from_millis(100));
        }
    }
}

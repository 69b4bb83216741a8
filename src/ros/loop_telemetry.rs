//! Telemetry both real-time nodes share (`pilot_node`, `puma_node`): the counters of a step
//! loop as atomics (the step writes its own, the DDS tasks theirs), a snapshot of them, the
//! latency histograms, and the `/diagnostics` key values and warnings that follow from them.
//! Each node's diagnostics add only what is its own (model, vehicle health, clamping).
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

use hdrhistogram::Histogram;

use super::messages::KeyValue;
use crate::runtime::mode::Mode;
use crate::signal::input_hold::HoldCounters;

/// Counters of one step loop. The step writes the hold's counters, `steps`, `overruns` and
/// `output_dropped`; the DDS input task writes `input_dropped` and `decode_errors`.
#[derive(Debug, Default)]
pub struct LoopStats {
    pub accepted: AtomicU64,
    pub nonfinite: AtomicU64,
    pub over_limit: AtomicU64,
    pub duplicate: AtomicU64,
    pub late: AtomicU64,
    pub future: AtomicU64,
    pub superseded: AtomicU64,
    pub time_resets: AtomicU64,
    pub reset_requests: AtomicU64,
    pub input_gaps: AtomicU64,
    pub steps: AtomicU64,
    pub overruns: AtomicU64,
    /// Step records lost because the output ring was full (publisher stalled).
    pub output_dropped: AtomicU64,
    /// Samples lost because the input ring was full.
    pub input_dropped: AtomicU64,
    /// Messages that failed to deserialize.
    pub decode_errors: AtomicU64,
}

impl LoopStats {
    /// Publishes the hold's counters and the step count (relaxed stores: wait-free).
    pub fn store_hold(&self, c: &HoldCounters, steps: u64) {
        self.accepted.store(c.accepted, Relaxed);
        self.nonfinite.store(c.nonfinite, Relaxed);
        self.over_limit.store(c.over_limit, Relaxed);
        self.duplicate.store(c.duplicate, Relaxed);
        self.late.store(c.late, Relaxed);
        self.future.store(c.future, Relaxed);
        self.superseded.store(c.superseded, Relaxed);
        self.time_resets.store(c.time_resets, Relaxed);
        self.reset_requests.store(c.reset_requests, Relaxed);
        self.input_gaps.store(c.input_gaps, Relaxed);
        self.steps.store(steps, Relaxed);
    }
}

/// [`LoopStats`] at one instant, plus the output task's publish errors.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoopSnapshot {
    pub steps: u64,
    pub accepted: u64,
    pub nonfinite: u64,
    pub over_limit: u64,
    pub duplicate: u64,
    pub late: u64,
    pub future: u64,
    pub superseded: u64,
    pub time_resets: u64,
    pub reset_requests: u64,
    pub input_gaps: u64,
    pub overruns: u64,
    pub input_dropped: u64,
    pub output_dropped: u64,
    pub decode_errors: u64,
    pub publish_errors: u64,
}

impl LoopSnapshot {
    pub fn read(s: &LoopStats, publish_errors: u64) -> Self {
        LoopSnapshot {
            steps: s.steps.load(Relaxed),
            accepted: s.accepted.load(Relaxed),
            nonfinite: s.nonfinite.load(Relaxed),
            over_limit: s.over_limit.load(Relaxed),
            duplicate: s.duplicate.load(Relaxed),
            late: s.late.load(Relaxed),
            future: s.future.load(Relaxed),
            superseded: s.superseded.load(Relaxed),
            time_resets: s.time_resets.load(Relaxed),
            reset_requests: s.reset_requests.load(Relaxed),
            input_gaps: s.input_gaps.load(Relaxed),
            overruns: s.overruns.load(Relaxed),
            input_dropped: s.input_dropped.load(Relaxed),
            output_dropped: s.output_dropped.load(Relaxed),
            decode_errors: s.decode_errors.load(Relaxed),
            publish_errors,
        }
    }

    pub fn rejected(&self) -> u64 {
        self.nonfinite + self.over_limit + self.duplicate + self.late + self.future
    }

    /// The WARN reasons of the period from `prev` to `self`: rejected samples, overruns,
    /// dropped or undecodable messages, samples missing from a lockstep stamp sequence, a
    /// time-line reset.
    pub fn warnings(&self, prev: &Self) -> Vec<String> {
        let d = |a: u64, b: u64| a.saturating_sub(b);
        let mut warn = Vec::new();
        let rejected = d(self.rejected(), prev.rejected());
        if rejected > 0 {
            warn.push(format!("{rejected} samples rejected"));
        }
        let overruns = d(self.overruns, prev.overruns);
        if overruns > 0 {
            warn.push(format!("{overruns} overruns"));
        }
        let dropped = d(self.input_dropped, prev.input_dropped)
            + d(self.output_dropped, prev.output_dropped)
            + d(self.decode_errors, prev.decode_errors)
            + d(self.publish_errors, prev.publish_errors);
        if dropped > 0 {
            warn.push(format!("{dropped} messages dropped or undecodable"));
        }
        let gaps = d(self.input_gaps, prev.input_gaps);
        if gaps > 0 {
            warn.push(format!(
                "{gaps} samples missing from the input stamp sequence (lost upstream)"
            ));
        }
        let resets = d(self.time_resets, prev.time_resets);
        if resets > 0 {
            warn.push(format!(
                "input time line reset {resets} time(s) (stamps jumped; model state reset)"
            ));
        }
        let requests = d(self.reset_requests, prev.reset_requests);
        if requests > 0 {
            warn.push(format!("{requests} reset request(s) applied"));
        }
        warn
    }

    /// The counters as `/diagnostics` key values (totals since start).
    pub fn key_values(&self) -> Vec<KeyValue> {
        [
            ("overruns", self.overruns),
            ("samples_accepted", self.accepted),
            ("invalid_nonfinite", self.nonfinite),
            ("invalid_over_limit", self.over_limit),
            ("duplicate", self.duplicate),
            ("late", self.late),
            ("future", self.future),
            ("superseded", self.superseded),
            ("input_gaps", self.input_gaps),
            ("time_resets", self.time_resets),
            ("reset_requests", self.reset_requests),
            ("input_dropped", self.input_dropped),
            ("decode_errors", self.decode_errors),
            ("output_dropped", self.output_dropped),
            ("publish_errors", self.publish_errors),
        ]
        .into_iter()
        .map(|(k, v)| kv(k, v.to_string()))
        .collect()
    }

    /// The counters for the one-line summary at shutdown.
    pub fn summary(&self) -> String {
        format!(
            "overruns {} | accepted {} rejected {} (nonfinite {} over_limit {} duplicate {} \
             late {} future {}) superseded {} input_gaps {} time_resets {} reset_requests {} \
             input_dropped {} output_dropped {}",
            self.overruns,
            self.accepted,
            self.rejected(),
            self.nonfinite,
            self.over_limit,
            self.duplicate,
            self.late,
            self.future,
            self.superseded,
            self.input_gaps,
            self.time_resets,
            self.reset_requests,
            self.input_dropped,
            self.output_dropped,
        )
    }
}

pub fn kv(key: &str, value: String) -> KeyValue {
    KeyValue {
        key: key.into(),
        value,
    }
}

/// The timing of one step, carried in each node's step record.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepTiming {
    /// Receive time of the sample if this step is the first to use it, else 0.
    pub fresh_received_mono_ns: u64,
    /// CLOCK_MONOTONIC at the start of the step.
    pub started_mono_ns: u64,
    /// Time the step (validation + model) took.
    pub step_ns: u64,
    /// Wake-up lateness against the deadline (wall), 0 in lockstep.
    pub lateness_ns: u64,
}

/// Histograms of ns values, 1 ns .. 100 s, 3 significant digits.
#[derive(Debug, Clone)]
pub struct Latencies {
    pub step: Histogram<u64>,
    pub lateness: Histogram<u64>,
    /// Sample arrival to the return of its publish. In wall mode this includes
    /// the wait for the next step (up to one period).
    pub sample_to_publish: Histogram<u64>,
    /// Step start to the return of its publish.
    pub step_to_publish: Histogram<u64>,
}

fn rec(h: &mut Histogram<u64>, ns: u64) {
    h.saturating_record(ns.max(1));
}

fn us(h: &Histogram<u64>, q: f64) -> String {
    if h.is_empty() {
        "n/a".into()
    } else {
        format!("{:.1}", h.value_at_quantile(q) as f64 / 1000.0)
    }
}

fn us_max(h: &Histogram<u64>) -> String {
    if h.is_empty() {
        "n/a".into()
    } else {
        format!("{:.1}", h.max() as f64 / 1000.0)
    }
}

impl Latencies {
    pub fn new() -> Self {
        let h = || Histogram::new_with_bounds(1, 100_000_000_000, 3).expect("valid bounds");
        Latencies {
            step: h(),
            lateness: h(),
            sample_to_publish: h(),
            step_to_publish: h(),
        }
    }

    pub fn reset(&mut self) {
        self.step.reset();
        self.lateness.reset();
        self.sample_to_publish.reset();
        self.step_to_publish.reset();
    }

    /// A step taken (lateness only means something on the wall clock).
    pub fn record_step(&mut self, mode: Mode, t: &StepTiming) {
        rec(&mut self.step, t.step_ns);
        if mode == Mode::Wall {
            rec(&mut self.lateness, t.lateness_ns);
        }
    }

    /// The publish of that step's output returned at `now_ns`.
    pub fn record_publish(&mut self, t: &StepTiming, now_ns: u64) {
        rec(
            &mut self.step_to_publish,
            now_ns.saturating_sub(t.started_mono_ns),
        );
        if t.fresh_received_mono_ns != 0 {
            rec(
                &mut self.sample_to_publish,
                now_ns.saturating_sub(t.fresh_received_mono_ns),
            );
        }
    }

    /// Percentiles of the period as `/diagnostics` key values, µs.
    pub fn key_values(&self) -> Vec<KeyValue> {
        vec![
            kv("step_time_us_p50", us(&self.step, 0.5)),
            kv("step_time_us_p99", us(&self.step, 0.99)),
            kv("step_time_us_max", us_max(&self.step)),
            kv("lateness_us_p50", us(&self.lateness, 0.5)),
            kv("lateness_us_p99", us(&self.lateness, 0.99)),
            kv("lateness_us_max", us_max(&self.lateness)),
            kv("sample_to_publish_us_p50", us(&self.sample_to_publish, 0.5)),
            kv(
                "sample_to_publish_us_p99",
                us(&self.sample_to_publish, 0.99),
            ),
            kv("step_to_publish_us_p50", us(&self.step_to_publish, 0.5)),
            kv("step_to_publish_us_p99", us(&self.step_to_publish, 0.99)),
        ]
    }

    /// Percentiles since start for the one-line summary at shutdown, µs.
    pub fn summary(&self) -> String {
        let three = |h: &Histogram<u64>| {
            format!("p50 {} p99 {} max {}", us(h, 0.5), us(h, 0.99), us_max(h))
        };
        format!(
            "step_us {} | lateness_us {} | sample_to_publish_us {} | step_to_publish_us {}",
            three(&self.step),
            three(&self.lateness),
            three(&self.sample_to_publish),
            three(&self.step_to_publish),
        )
    }
}

impl Default for Latencies {
    fn default() -> Self {
        Self::new()
    }
}

/// Latencies of the current period and since start, fed together.
#[derive(Debug, Clone, Default)]
pub struct LatencyPair {
    pub window: Latencies,
    pub total: Latencies,
}

impl LatencyPair {
    pub fn record_step(&mut self, mode: Mode, t: &StepTiming) {
        self.window.record_step(mode, t);
        self.total.record_step(mode, t);
    }

    pub fn record_publish(&mut self, t: &StepTiming, now_ns: u64) {
        self.window.record_publish(t, now_ns);
        self.total.record_publish(t, now_ns);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_count_only_the_period() {
        let prev = LoopSnapshot {
            nonfinite: 2,
            overruns: 5,
            input_dropped: 1,
            ..Default::default()
        };
        assert!(prev.warnings(&prev).is_empty());
        let now = LoopSnapshot {
            nonfinite: 3,
            late: 1,
            overruns: 6,
            input_dropped: 1,
            publish_errors: 2,
            ..prev
        };
        assert_eq!(
            now.warnings(&prev),
            vec![
                "2 samples rejected".to_string(),
                "1 overruns".into(),
                "2 messages dropped or undecodable".into()
            ]
        );
    }

    #[test]
    fn lateness_only_recorded_on_the_wall_clock() {
        let t = StepTiming {
            fresh_received_mono_ns: 100,
            started_mono_ns: 1_000,
            step_ns: 2_000,
            lateness_ns: 3_000,
        };
        let mut l = LatencyPair::default();
        l.record_step(Mode::Lockstep, &t);
        assert!(l.window.lateness.is_empty());
        l.record_step(Mode::Wall, &t);
        assert_eq!(l.total.lateness.len(), 1);
        l.record_publish(&t, 11_000);
        // Exact to the histogram's resolution (3 significant digits).
        let h = &l.window.step_to_publish;
        assert_eq!(h.max(), h.highest_equivalent(10_000));
        let h = &l.window.sample_to_publish;
        assert_eq!(h.max(), h.highest_equivalent(10_900));
        // A step that used no fresh sample has no sample-to-publish latency.
        l.record_publish(
            &StepTiming {
                fresh_received_mono_ns: 0,
                ..t
            },
            11_000,
        );
        assert_eq!(l.total.sample_to_publish.len(), 1);
    }
}

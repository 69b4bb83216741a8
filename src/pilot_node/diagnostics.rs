//! `/diagnostics` content: latency percentiles over the last period, counters
//! since start, and a level a ROS user expects (diagnostic_updater style):
//! OK when the node steps on fresh, valid input; WARN on rejected or dropped
//! samples, overruns, input timeout or no input yet; ERROR when the model
//! produced a non-finite output or the step thread stopped stepping. What
//! `puma_node` shares (counters, histograms, their keys) is in `loop_telemetry`.
use std::sync::atomic::Ordering::Relaxed;

use super::params::Mode;
use super::step_loop::{SharedStats, StepRecord};
use crate::ros::loop_telemetry::{kv, LatencyPair, LoopSnapshot};
use crate::ros::messages::{DiagnosticArray, DiagnosticStatus, Header, Time};

/// Counter values at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Snapshot {
    pub counts: LoopSnapshot,
    pub clamped: u64,
    pub nonfinite_output: u64,
}

impl Snapshot {
    pub fn read(s: &SharedStats, publish_errors: u64) -> Self {
        Snapshot {
            counts: LoopSnapshot::read(&s.counts, publish_errors),
            clamped: s.clamped.load(Relaxed),
            nonfinite_output: s.nonfinite_output.load(Relaxed),
        }
    }
}

/// Aggregates step records between diagnostics messages.
pub struct Diagnostics {
    pub name: String,
    pub mode: Mode,
    pub model_name: String,
    pub step_s: f64,
    pub outputs_bound: [bool; 3],
    pub latency: LatencyPair,
    last: Snapshot,
    last_record: Option<StepRecord>,
}

impl Diagnostics {
    pub fn new(
        name: String,
        mode: Mode,
        model_name: String,
        step_s: f64,
        outputs_bound: [bool; 3],
    ) -> Self {
        Diagnostics {
            name,
            mode,
            model_name,
            step_s,
            outputs_bound,
            latency: LatencyPair::default(),
            last: Snapshot::default(),
            last_record: None,
        }
    }

    pub fn record_step(&mut self, r: &StepRecord) {
        self.latency.record_step(self.mode, &r.timing);
        self.last_record = Some(*r);
    }

    /// After a publish returned at `now_ns`.
    pub fn record_publish(&mut self, r: &StepRecord, now_ns: u64) {
        self.latency.record_publish(&r.timing, now_ns);
    }

    /// Level and message for the period that ends with `now`.
    pub fn level(&self, now: &Snapshot) -> (u8, String) {
        let prev = &self.last;
        if now.nonfinite_output > prev.nonfinite_output {
            return (
                DiagnosticStatus::ERROR,
                "model output not finite: state reset (unstable model?)".into(),
            );
        }
        if self.mode == Mode::Wall && now.counts.steps == prev.counts.steps {
            return (
                DiagnosticStatus::ERROR,
                "step thread is not stepping".into(),
            );
        }
        let mut warn = Vec::new();
        if now.counts.accepted == 0 {
            warn.push("no valid input yet".to_string());
        } else if self.last_record.is_some_and(|r| r.timed_out) {
            warn.push("input timed out: decaying to zero".into());
        }
        warn.extend(now.counts.warnings(&prev.counts));
        if warn.is_empty() {
            (DiagnosticStatus::OK, "stepping".into())
        } else {
            (DiagnosticStatus::WARN, warn.join("; "))
        }
    }

    /// Builds the message and starts a new period.
    pub fn status(&mut self, now: Snapshot, stamp: Time) -> DiagnosticArray {
        let (level, message) = self.level(&now);
        let age = self
            .last_record
            .map(|r| r.input_age_s)
            .filter(|a| a.is_finite())
            .map(|a| format!("{a:.4}"))
            .unwrap_or_else(|| "n/a".into());
        let bound: Vec<&str> = super::step::INCEPTOR_OUTPUTS
            .iter()
            .zip(self.outputs_bound)
            .filter(|(_, b)| *b)
            .map(|(n, _)| *n)
            .collect();
        let mut values = vec![
            kv("mode", self.mode.as_str().into()),
            kv("model", self.model_name.clone()),
            kv("step_s", format!("{}", self.step_s)),
            kv("outputs_bound", bound.join(" ")),
            kv("steps", now.counts.steps.to_string()),
            kv("input_age_s", age),
        ];
        values.extend(self.latency.window.key_values());
        values.extend(now.counts.key_values());
        values.extend([
            kv("output_clamped", now.clamped.to_string()),
            kv("output_nonfinite", now.nonfinite_output.to_string()),
        ]);
        self.last = now;
        self.latency.window.reset();
        DiagnosticArray {
            header: Header {
                stamp,
                frame_id: String::new(),
            },
            status: vec![DiagnosticStatus {
                level,
                name: format!("pilot_node: {}", self.name),
                message,
                hardware_id: "biopilot".into(),
                values,
            }],
        }
    }

    /// One line of totals since start (printed at shutdown).
    pub fn summary(&self, now: &Snapshot) -> String {
        format!(
            "steps {} | {} | {} | clamped {} nonfinite_output {}",
            now.counts.steps,
            self.latency.total.summary(),
            now.counts.summary(),
            now.clamped,
            now.nonfinite_output,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::loop_telemetry::StepTiming;

    fn diag(mode: Mode) -> Diagnostics {
        Diagnostics::new(
            "/pilot".into(),
            mode,
            "m".into(),
            0.001,
            [true, false, false],
        )
    }

    fn value<'a>(a: &'a DiagnosticArray, key: &str) -> &'a str {
        &a.status[0]
            .values
            .iter()
            .find(|kv| kv.key == key)
            .unwrap()
            .value
    }

    #[test]
    fn levels_follow_events() {
        let mut d = diag(Mode::Wall);
        let mut s = Snapshot::default();
        s.counts.steps = 1000;
        assert_eq!(d.level(&s).0, DiagnosticStatus::WARN, "no input yet");
        s.counts.accepted = 100;
        assert_eq!(d.level(&s).0, DiagnosticStatus::OK);
        d.status(s, Time::default());
        s.counts.steps += 1000;
        s.counts.late += 2;
        let (lvl, msg) = d.level(&s);
        assert_eq!(lvl, DiagnosticStatus::WARN);
        assert!(msg.contains("2 samples rejected"), "{msg}");
        d.status(s, Time::default());
        // Same steps count: the step thread stalled.
        assert_eq!(d.level(&s).0, DiagnosticStatus::ERROR);
        s.counts.steps += 10;
        s.nonfinite_output += 1;
        assert_eq!(d.level(&s).0, DiagnosticStatus::ERROR);
    }

    #[test]
    fn status_carries_counters_and_percentiles() {
        let mut d = diag(Mode::Wall);
        for k in 1..=100u64 {
            d.record_step(&StepRecord {
                step: k,
                stamp_ns: 0,
                input_stamp_ns: 0,
                inceptors: [0.0; 3],
                timing: StepTiming {
                    step_ns: k * 1000,
                    lateness_ns: 5000,
                    ..Default::default()
                },
                input_age_s: 0.002,
                timed_out: false,
            });
        }
        let mut s = Snapshot::default();
        s.counts.steps = 100;
        s.counts.accepted = 7;
        s.counts.nonfinite = 3;
        let a = d.status(s, Time::default());
        assert_eq!(value(&a, "invalid_nonfinite"), "3");
        assert_eq!(value(&a, "samples_accepted"), "7");
        assert_eq!(value(&a, "step_time_us_p50"), "50.0");
        assert_eq!(value(&a, "step_time_us_max"), "100.0");
        assert_eq!(value(&a, "lateness_us_p99"), "5.0");
        assert_eq!(value(&a, "outputs_bound"), "collective");
        assert_eq!(value(&a, "input_age_s"), "0.0020");
        // The window restarts.
        let a = d.status(s, Time::default());
        assert_eq!(value(&a, "step_time_us_p50"), "n/a");
    }
}

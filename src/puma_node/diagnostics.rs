//! `/diagnostics` of `puma_node`, in the style of `pilot_node`'s (the counters,
//! histograms and their keys are shared, `ros::loop_telemetry`): latency
//! percentiles over the last period, counters since start, and a level: ERROR
//! when the vehicle stopped (diverged or left the envelope) or the wall-mode
//! step thread is not stepping; WARN on rejected or dropped samples, overruns,
//! input timeout or no input yet; OK otherwise.
use std::sync::atomic::Ordering::Relaxed;

use super::step_loop::{AccelRecord, PumaStats};
use crate::ros::loop_telemetry::{kv, LatencyPair, LoopSnapshot};
use crate::ros::messages::{DiagnosticArray, DiagnosticStatus, Header, Time};
use crate::runtime::mode::Mode;

/// Counter values at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Snapshot {
    pub counts: LoopSnapshot,
    pub stopped: bool,
}

impl Snapshot {
    pub fn read(s: &PumaStats, publish_errors: u64) -> Self {
        Snapshot {
            counts: LoopSnapshot::read(&s.counts, publish_errors),
            stopped: s.stopped.load(Relaxed),
        }
    }
}

/// Aggregates step records between diagnostics messages.
pub struct PumaDiagnostics {
    pub name: String,
    pub mode: Mode,
    /// Fixed key-value pairs describing the configuration (speed, SCAS, ...).
    pub config: Vec<(String, String)>,
    pub latency: LatencyPair,
    last: Snapshot,
    last_record: Option<AccelRecord>,
    /// Largest |seat specific force| perturbation this period, m/s^2.
    peak_accel: f64,
}

impl PumaDiagnostics {
    pub fn new(name: String, mode: Mode, config: Vec<(String, String)>) -> Self {
        PumaDiagnostics {
            name,
            mode,
            config,
            latency: LatencyPair::default(),
            last: Snapshot::default(),
            last_record: None,
            peak_accel: 0.0,
        }
    }

    pub fn record_step(&mut self, r: &AccelRecord) {
        self.latency.record_step(self.mode, &r.timing);
        let [x, y, z, ..] = r.accel;
        self.peak_accel = self.peak_accel.max((x * x + y * y + z * z).sqrt());
        self.last_record = Some(*r);
    }

    pub fn record_publish(&mut self, r: &AccelRecord, now_ns: u64) {
        self.latency.record_publish(&r.timing, now_ns);
    }

    /// Level and message for the period that ends with `now`.
    pub fn level(&self, now: &Snapshot, stop_reason: Option<&str>) -> (u8, String) {
        let prev = &self.last;
        if now.stopped {
            return (
                DiagnosticStatus::ERROR,
                stop_reason.unwrap_or("vehicle stopped").to_string(),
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
            warn.push(if self.mode == Mode::Lockstep {
                "no valid input yet: waiting for the first inceptor sample".to_string()
            } else {
                "no valid input yet: flying on trim controls".to_string()
            });
        } else if self.last_record.is_some_and(|r| r.timed_out) {
            warn.push("input timed out: decaying to trim".into());
        }
        warn.extend(now.counts.warnings(&prev.counts));
        if warn.is_empty() {
            (DiagnosticStatus::OK, "stepping".into())
        } else {
            (DiagnosticStatus::WARN, warn.join("; "))
        }
    }

    /// Builds the message and starts a new period.
    pub fn status(
        &mut self,
        now: Snapshot,
        stop_reason: Option<&str>,
        stamp: Time,
    ) -> DiagnosticArray {
        let (level, message) = self.level(&now, stop_reason);
        let age = self
            .last_record
            .map(|r| r.input_age_s)
            .filter(|a| a.is_finite())
            .map(|a| format!("{a:.4}"))
            .unwrap_or_else(|| "n/a".into());
        let sim_t = self
            .last_record
            .map(|r| format!("{:.3}", r.sim_time_s))
            .unwrap_or_else(|| "n/a".into());
        // The current (possibly ramped) gearing, from the last step of the period.
        let gearing_now = self
            .last_record
            .map(|r| format!("{:?}", r.gearing))
            .unwrap_or_else(|| "n/a".into());
        let mut values = vec![kv("mode", self.mode.as_str().into())];
        values.extend(self.config.iter().map(|(k, v)| kv(k, v.clone())));
        values.extend([
            kv("vehicle", if now.stopped { "stopped" } else { "ok" }.into()),
            kv("steps", now.counts.steps.to_string()),
            kv("sim_time_s", sim_t),
            kv("gearing_now", gearing_now),
            kv("seat_accel_peak_m_s2", format!("{:.4}", self.peak_accel)),
            kv("input_age_s", age),
        ]);
        values.extend(self.latency.window.key_values());
        values.extend(now.counts.key_values());
        self.last = now;
        self.latency.window.reset();
        self.peak_accel = 0.0;
        DiagnosticArray {
            header: Header {
                stamp,
                frame_id: String::new(),
            },
            status: vec![DiagnosticStatus {
                level,
                name: format!("puma_node: {}", self.name),
                message,
                hardware_id: "biopilot".into(),
                values,
            }],
        }
    }

    /// One line of totals since start (printed at shutdown).
    pub fn summary(&self, now: &Snapshot) -> String {
        format!(
            "steps {} | {} | {}{}",
            now.counts.steps,
            self.latency.total.summary(),
            now.counts.summary(),
            if now.stopped {
                " | vehicle STOPPED"
            } else {
                ""
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::loop_telemetry::StepTiming;

    fn record(step_ns: u64) -> AccelRecord {
        AccelRecord {
            step: 1,
            stamp_ns: 0,
            input_stamp_ns: 0,
            accel: [0.0, 3.0, 4.0, 0.0, 0.0, 0.0],
            sim_time_s: 0.001,
            timing: StepTiming {
                step_ns,
                lateness_ns: 2000,
                ..Default::default()
            },
            input_age_s: 0.003,
            timed_out: false,
            gearing: [1.0; 4],
        }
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
        let mut d = PumaDiagnostics::new("/puma".into(), Mode::Wall, vec![]);
        let mut s = Snapshot::default();
        s.counts.steps = 1000;
        assert_eq!(d.level(&s, None).0, DiagnosticStatus::WARN, "no input yet");
        s.counts.accepted = 10;
        assert_eq!(d.level(&s, None).0, DiagnosticStatus::OK);
        d.status(s, None, Time::default());
        s.counts.steps += 1000;
        s.counts.over_limit += 2;
        let (lvl, msg) = d.level(&s, None);
        assert_eq!(lvl, DiagnosticStatus::WARN);
        assert!(msg.contains("2 samples rejected"), "{msg}");
        d.status(s, None, Time::default());
        assert_eq!(d.level(&s, None).0, DiagnosticStatus::ERROR, "stalled");
        s.counts.steps += 5;
        s.stopped = true;
        let (lvl, msg) = d.level(&s, Some("vehicle diverged: x"));
        assert_eq!(lvl, DiagnosticStatus::ERROR);
        assert_eq!(msg, "vehicle diverged: x");
    }

    #[test]
    fn status_carries_counters_config_and_percentiles() {
        let cfg = vec![("speed_kt".to_string(), "0".to_string())];
        let mut d = PumaDiagnostics::new("/puma".into(), Mode::Wall, cfg);
        for k in 1..=100u64 {
            d.record_step(&record(k * 1000));
        }
        let mut s = Snapshot::default();
        s.counts.steps = 100;
        s.counts.accepted = 7;
        s.counts.late = 3;
        let a = d.status(s, None, Time::default());
        assert_eq!(value(&a, "speed_kt"), "0");
        assert_eq!(value(&a, "late"), "3");
        assert_eq!(value(&a, "step_time_us_p50"), "50.0");
        assert_eq!(value(&a, "lateness_us_p99"), "2.0");
        assert_eq!(value(&a, "seat_accel_peak_m_s2"), "5.0000");
        assert_eq!(value(&a, "vehicle"), "ok");
        let a = d.status(s, None, Time::default());
        assert_eq!(value(&a, "step_time_us_p50"), "n/a", "the window restarts");
    }
}

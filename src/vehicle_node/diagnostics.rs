//! `/diagnostics` of `puma_node`, in the style of `pilot_node`'s
//! (`node::diagnostics`, whose histograms it reuses): latency percentiles
//! over the last period, counters since start, and a level: ERROR when the
//! vehicle stopped (diverged or left the envelope) or the wall-mode step
//! thread is not stepping; WARN on rejected or dropped samples, overruns,
//! input timeout or no input yet; OK otherwise.
use std::sync::atomic::Ordering::Relaxed;

use hdrhistogram::Histogram;

use super::step_loop::{AccelRecord, PumaStats};
use crate::node::diagnostics::Latencies;
use crate::node::messages::{DiagnosticArray, DiagnosticStatus, Header, KeyValue, Time};
use crate::node::params::Mode;

/// Counter values at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Snapshot {
    pub steps: u64,
    pub accepted: u64,
    pub nonfinite: u64,
    pub over_limit: u64,
    pub duplicate: u64,
    pub late: u64,
    pub superseded: u64,
    pub overruns: u64,
    pub input_dropped: u64,
    pub output_dropped: u64,
    pub decode_errors: u64,
    pub publish_errors: u64,
    pub stopped: bool,
}

impl Snapshot {
    pub fn read(s: &PumaStats, publish_errors: u64) -> Self {
        Snapshot {
            steps: s.steps.load(Relaxed),
            accepted: s.accepted.load(Relaxed),
            nonfinite: s.nonfinite.load(Relaxed),
            over_limit: s.over_limit.load(Relaxed),
            duplicate: s.duplicate.load(Relaxed),
            late: s.late.load(Relaxed),
            superseded: s.superseded.load(Relaxed),
            overruns: s.overruns.load(Relaxed),
            input_dropped: s.input_dropped.load(Relaxed),
            output_dropped: s.output_dropped.load(Relaxed),
            decode_errors: s.decode_errors.load(Relaxed),
            publish_errors,
            stopped: s.stopped.load(Relaxed),
        }
    }

    pub fn rejected(&self) -> u64 {
        self.nonfinite + self.over_limit + self.duplicate + self.late
    }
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

/// Aggregates step records between diagnostics messages.
pub struct PumaDiagnostics {
    pub name: String,
    pub mode: Mode,
    /// Fixed key-value pairs describing the configuration (speed, SCAS, ...).
    pub config: Vec<(String, String)>,
    pub window: Latencies,
    pub total: Latencies,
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
            window: Latencies::new(),
            total: Latencies::new(),
            last: Snapshot::default(),
            last_record: None,
            peak_accel: 0.0,
        }
    }

    pub fn record_step(&mut self, r: &AccelRecord) {
        for l in [&mut self.window, &mut self.total] {
            rec(&mut l.step, r.step_ns);
            if self.mode == Mode::Wall {
                rec(&mut l.lateness, r.lateness_ns);
            }
        }
        let [x, y, z, ..] = r.accel;
        self.peak_accel = self.peak_accel.max((x * x + y * y + z * z).sqrt());
        self.last_record = Some(*r);
    }

    pub fn record_publish(&mut self, r: &AccelRecord, now_ns: u64) {
        for l in [&mut self.window, &mut self.total] {
            rec(
                &mut l.step_to_publish,
                now_ns.saturating_sub(r.started_mono_ns),
            );
            if r.fresh_received_mono_ns != 0 {
                rec(
                    &mut l.sample_to_publish,
                    now_ns.saturating_sub(r.fresh_received_mono_ns),
                );
            }
        }
    }

    /// Level and message for the period that ends with `now`.
    pub fn level(&self, now: &Snapshot, stop_reason: Option<&str>) -> (u8, String) {
        let d = |a: u64, b: u64| a.saturating_sub(b);
        let prev = &self.last;
        if now.stopped {
            return (
                DiagnosticStatus::ERROR,
                stop_reason.unwrap_or("vehicle stopped").to_string(),
            );
        }
        if self.mode == Mode::Wall && now.steps == prev.steps {
            return (
                DiagnosticStatus::ERROR,
                "step thread is not stepping".into(),
            );
        }
        let mut warn = Vec::new();
        if now.accepted == 0 {
            warn.push(if self.mode == Mode::Lockstep {
                "no valid input yet: waiting for the first inceptor sample".to_string()
            } else {
                "no valid input yet: flying on trim controls".to_string()
            });
        } else if self.last_record.is_some_and(|r| r.timed_out) {
            warn.push("input timed out: decaying to trim".into());
        }
        let rejected = d(now.rejected(), prev.rejected());
        if rejected > 0 {
            warn.push(format!("{rejected} samples rejected"));
        }
        let overruns = d(now.overruns, prev.overruns);
        if overruns > 0 {
            warn.push(format!("{overruns} overruns"));
        }
        let dropped = d(now.input_dropped, prev.input_dropped)
            + d(now.output_dropped, prev.output_dropped)
            + d(now.decode_errors, prev.decode_errors)
            + d(now.publish_errors, prev.publish_errors);
        if dropped > 0 {
            warn.push(format!("{dropped} messages dropped or undecodable"));
        }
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
        let kv = |k: &str, v: String| KeyValue {
            key: k.into(),
            value: v,
        };
        let w = &self.window;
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
            kv("steps", now.steps.to_string()),
            kv("sim_time_s", sim_t),
            kv("gearing_now", gearing_now),
            kv("seat_accel_peak_m_s2", format!("{:.4}", self.peak_accel)),
            kv("step_time_us_p50", us(&w.step, 0.5)),
            kv("step_time_us_p99", us(&w.step, 0.99)),
            kv("step_time_us_max", us_max(&w.step)),
            kv("lateness_us_p50", us(&w.lateness, 0.5)),
            kv("lateness_us_p99", us(&w.lateness, 0.99)),
            kv("lateness_us_max", us_max(&w.lateness)),
            kv("sample_to_publish_us_p50", us(&w.sample_to_publish, 0.5)),
            kv("sample_to_publish_us_p99", us(&w.sample_to_publish, 0.99)),
            kv("step_to_publish_us_p50", us(&w.step_to_publish, 0.5)),
            kv("step_to_publish_us_p99", us(&w.step_to_publish, 0.99)),
            kv("overruns", now.overruns.to_string()),
            kv("input_age_s", age),
            kv("samples_accepted", now.accepted.to_string()),
            kv("invalid_nonfinite", now.nonfinite.to_string()),
            kv("invalid_over_limit", now.over_limit.to_string()),
            kv("duplicate", now.duplicate.to_string()),
            kv("late", now.late.to_string()),
            kv("superseded", now.superseded.to_string()),
            kv("input_dropped", now.input_dropped.to_string()),
            kv("decode_errors", now.decode_errors.to_string()),
            kv("output_dropped", now.output_dropped.to_string()),
            kv("publish_errors", now.publish_errors.to_string()),
        ]);
        self.last = now;
        self.window = Latencies::new();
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
        let t = &self.total;
        format!(
            "steps {} | step_us p50 {} p99 {} max {} | lateness_us p50 {} p99 {} max {} | \
             overruns {} | accepted {} rejected {} (nonfinite {} over_limit {} duplicate {} \
             late {}) superseded {} input_dropped {} output_dropped {}{}",
            now.steps,
            us(&t.step, 0.5),
            us(&t.step, 0.99),
            us_max(&t.step),
            us(&t.lateness, 0.5),
            us(&t.lateness, 0.99),
            us_max(&t.lateness),
            now.overruns,
            now.accepted,
            now.rejected(),
            now.nonfinite,
            now.over_limit,
            now.duplicate,
            now.late,
            now.superseded,
            now.input_dropped,
            now.output_dropped,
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

    fn record(step_ns: u64) -> AccelRecord {
        AccelRecord {
            step: 1,
            stamp_ns: 0,
            input_stamp_ns: 0,
            accel: [0.0, 3.0, 4.0, 0.0, 0.0, 0.0],
            sim_time_s: 0.001,
            fresh_received_mono_ns: 0,
            started_mono_ns: 0,
            step_ns,
            lateness_ns: 2000,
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
        let mut d = PumaDiagnostics::new("/biopilot/puma".into(), Mode::Wall, vec![]);
        let mut s = Snapshot {
            steps: 1000,
            ..Default::default()
        };
        assert_eq!(d.level(&s, None).0, DiagnosticStatus::WARN, "no input yet");
        s.accepted = 10;
        assert_eq!(d.level(&s, None).0, DiagnosticStatus::OK);
        d.status(s, None, Time::default());
        s.steps += 1000;
        s.over_limit += 2;
        let (lvl, msg) = d.level(&s, None);
        assert_eq!(lvl, DiagnosticStatus::WARN);
        assert!(msg.contains("2 samples rejected"), "{msg}");
        d.status(s, None, Time::default());
        assert_eq!(d.level(&s, None).0, DiagnosticStatus::ERROR, "stalled");
        s.steps += 5;
        s.stopped = true;
        let (lvl, msg) = d.level(&s, Some("vehicle diverged: x"));
        assert_eq!(lvl, DiagnosticStatus::ERROR);
        assert_eq!(msg, "vehicle diverged: x");
    }

    #[test]
    fn status_carries_counters_config_and_percentiles() {
        let cfg = vec![("speed_kt".to_string(), "0".to_string())];
        let mut d = PumaDiagnostics::new("/biopilot/puma".into(), Mode::Wall, cfg);
        for k in 1..=100u64 {
            d.record_step(&record(k * 1000));
        }
        let s = Snapshot {
            steps: 100,
            accepted: 7,
            late: 3,
            ..Default::default()
        };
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

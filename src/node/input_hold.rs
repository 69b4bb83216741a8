//! The input side shared by both real-time cores (`pilot_node`'s `PilotCore`, `puma_node`'s
//! `VehicleCore`): validation of a stamped sample, a hold of the last valid one, and its
//! exponential decay after a timeout (wall mode).
//!
//! Allocation-free: everything is a fixed-size array. Only the step (thread or I/O task)
//! owns an `InputHold`; its counters are plain integers that the step loops publish copies of.

/// One stamped sample of `N` channels as handed from a DDS task to the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stamped<const N: usize> {
    /// `header.stamp` of the message, ns since the epoch of its clock.
    pub stamp_ns: i64,
    pub values: [f64; N],
    /// CLOCK_MONOTONIC time at which the DDS task received it, ns.
    pub received_mono_ns: u64,
}

/// Why a sample was rejected. Each reason has its own counter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reject {
    /// A NaN or infinite channel.
    NonFinite,
    /// A channel whose magnitude exceeds the hold's `max_input`.
    OverLimit,
    /// The same stamp as the last accepted sample.
    Duplicate,
    /// A stamp older than the last accepted sample (out of order / stale).
    Late,
}

/// Acceptance and rejection counters of one hold.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct HoldCounters {
    pub accepted: u64,
    pub nonfinite: u64,
    pub over_limit: u64,
    pub duplicate: u64,
    pub late: u64,
    /// Valid samples replaced by a newer one before any step used them (bursts, wall mode).
    pub superseded: u64,
}

impl HoldCounters {
    pub fn rejected(&self) -> u64 {
        self.nonfinite + self.over_limit + self.duplicate + self.late
    }
}

/// What a step uses from the hold: the (possibly decayed) input and its provenance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldInput<const N: usize> {
    /// The held sample times the decay gain; zeros before the first sample.
    pub values: [f64; N],
    /// Stamp of the sample (0 if none yet).
    pub stamp_ns: i64,
    /// Receive time of that sample if this is the first step to use it, else 0.
    pub fresh_received_mono_ns: u64,
    /// Seconds since the last valid sample was accepted, in step time (infinite if none).
    pub age_s: f64,
    /// True while the held input is decaying after a timeout.
    pub timed_out: bool,
}

/// Validation + hold + timeout decay of `N` channels.
#[derive(Debug, Clone)]
pub struct InputHold<const N: usize> {
    max_input: f64,
    dt: f64,
    held: [f64; N],
    stamp_ns: i64,
    received_mono_ns: u64,
    fresh: bool,
    have_sample: bool,
    /// Steps since the last accepted sample (integer: no drift in the timeout test).
    since_sample_steps: u64,
    timeout_steps: u64,
    decay_factor: f64,
    decay_gain: f64,
    counters: HoldCounters,
}

impl<const N: usize> InputHold<N> {
    /// `max_input`: rejection limit on every channel's magnitude; `dt`: the step; after
    /// `timeout_s` without a valid sample the held input decays with time constant
    /// `decay_tau_s` (when the step asks for it). All must be positive and finite; the
    /// error names the offending setting.
    pub fn new(max_input: f64, dt: f64, timeout_s: f64, decay_tau_s: f64) -> Result<Self, String> {
        for (name, v) in [
            ("max_input", max_input),
            ("dt", dt),
            ("input_timeout_s", timeout_s),
            ("input_decay_tau_s", decay_tau_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be positive and finite, got {v}"));
            }
        }
        Ok(InputHold {
            max_input,
            dt,
            held: [0.0; N],
            stamp_ns: 0,
            received_mono_ns: 0,
            fresh: false,
            have_sample: false,
            since_sample_steps: 0,
            timeout_steps: (timeout_s / dt).round().max(1.0) as u64,
            decay_factor: (-dt / decay_tau_s).exp(),
            decay_gain: 1.0,
            counters: HoldCounters::default(),
        })
    }

    pub fn counters(&self) -> &HoldCounters {
        &self.counters
    }

    pub fn has_sample(&self) -> bool {
        self.have_sample
    }

    /// Validates a sample; a valid one replaces the held input. Rejected samples are
    /// counted and change nothing else.
    pub fn accept(&mut self, s: &Stamped<N>) -> Result<(), Reject> {
        let verdict = self.check(s);
        let c = &mut self.counters;
        match verdict {
            Err(Reject::NonFinite) => c.nonfinite += 1,
            Err(Reject::OverLimit) => c.over_limit += 1,
            Err(Reject::Duplicate) => c.duplicate += 1,
            Err(Reject::Late) => c.late += 1,
            Ok(()) => {
                if self.fresh {
                    c.superseded += 1;
                }
                c.accepted += 1;
                self.held = s.values;
                self.stamp_ns = s.stamp_ns;
                self.received_mono_ns = s.received_mono_ns;
                self.fresh = true;
                self.have_sample = true;
                self.since_sample_steps = 0;
                self.decay_gain = 1.0;
            }
        }
        verdict
    }

    fn check(&self, s: &Stamped<N>) -> Result<(), Reject> {
        // Non-finite first: a NaN must be counted as such even beside a huge value.
        if s.values.iter().any(|v| !v.is_finite()) {
            return Err(Reject::NonFinite);
        }
        if s.values.iter().any(|v| v.abs() > self.max_input) {
            return Err(Reject::OverLimit);
        }
        if self.have_sample {
            if s.stamp_ns == self.stamp_ns {
                return Err(Reject::Duplicate);
            }
            if s.stamp_ns < self.stamp_ns {
                return Err(Reject::Late);
            }
        }
        Ok(())
    }

    /// The input of one step, and the step's bookkeeping (call once per step). With `decay`
    /// (wall mode) the input is held and, after the timeout, decays exponentially to zero;
    /// lockstep steps once per accepted sample and passes false.
    pub fn take(&mut self, decay: bool) -> HeldInput<N> {
        let timed_out = decay && self.have_sample && self.since_sample_steps > self.timeout_steps;
        if timed_out {
            self.decay_gain *= self.decay_factor;
        }
        let gain = if self.have_sample {
            self.decay_gain
        } else {
            0.0
        };
        let fresh_received_mono_ns = if self.fresh { self.received_mono_ns } else { 0 };
        self.fresh = false;
        let age_s = self.age_s();
        if self.have_sample {
            self.since_sample_steps = self.since_sample_steps.saturating_add(1);
        }
        HeldInput {
            values: self.held.map(|v| v * gain),
            stamp_ns: self.stamp_ns,
            fresh_received_mono_ns,
            age_s,
            timed_out,
        }
    }

    /// Seconds since the last valid sample, in step time (infinite before the first).
    pub fn age_s(&self) -> f64 {
        if self.have_sample {
            self.since_sample_steps as f64 * self.dt
        } else {
            f64::INFINITY
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hold() -> InputHold<2> {
        // 1 ms step, limit 10, timeout 3 steps, decay tau 2 ms.
        InputHold::new(10.0, 1e-3, 3e-3, 2e-3).unwrap()
    }

    fn s(stamp_ns: i64, a: f64, b: f64) -> Stamped<2> {
        Stamped {
            stamp_ns,
            values: [a, b],
            received_mono_ns: 7,
        }
    }

    #[test]
    fn rejects_are_counted_and_change_nothing() {
        let mut h = hold();
        assert_eq!(h.accept(&s(10, 1.0, 2.0)), Ok(()));
        assert_eq!(h.accept(&s(11, f64::NAN, 1e9)), Err(Reject::NonFinite));
        assert_eq!(h.accept(&s(12, 11.0, 0.0)), Err(Reject::OverLimit));
        assert_eq!(h.accept(&s(10, 3.0, 3.0)), Err(Reject::Duplicate));
        assert_eq!(h.accept(&s(9, 3.0, 3.0)), Err(Reject::Late));
        let c = *h.counters();
        assert_eq!(
            (c.accepted, c.nonfinite, c.over_limit, c.duplicate, c.late),
            (1, 1, 1, 1, 1)
        );
        assert_eq!(c.rejected(), 4);
        let u = h.take(false);
        assert_eq!(
            (u.values, u.stamp_ns, u.fresh_received_mono_ns),
            ([1.0, 2.0], 10, 7)
        );
        // Only the first step after a sample sees it fresh.
        assert_eq!(h.take(false).fresh_received_mono_ns, 0);
    }

    #[test]
    fn superseded_counts_samples_no_step_used() {
        let mut h = hold();
        h.accept(&s(1, 1.0, 1.0)).unwrap();
        h.accept(&s(2, 2.0, 2.0)).unwrap();
        assert_eq!(h.counters().superseded, 1);
        h.take(true);
        h.accept(&s(3, 3.0, 3.0)).unwrap();
        assert_eq!(h.counters().superseded, 1);
    }

    #[test]
    fn zero_before_first_sample_then_decays_after_timeout_only_in_wall_mode() {
        let mut h = hold();
        let u = h.take(true);
        assert_eq!(u.values, [0.0, 0.0]);
        assert!(u.age_s.is_infinite());
        h.accept(&s(1, 4.0, -4.0)).unwrap();
        // Steps with age 0, 1, 2, 3 ms hold; the step after the 3-step timeout decays by
        // exp(-dt/tau) per step.
        let mut lock = h.clone();
        for k in 0..4 {
            let u = h.take(true);
            assert_eq!(u.values, [4.0, -4.0], "step {k}");
            assert!((u.age_s - k as f64 * 1e-3).abs() < 1e-15);
            assert!(!u.timed_out);
        }
        let f = (-0.5f64).exp();
        for k in 1..=3 {
            let u = h.take(true);
            assert!(u.timed_out);
            assert!((u.values[0] - 4.0 * f.powi(k)).abs() < 1e-12);
        }
        // Lockstep (no decay) holds forever.
        for _ in 0..10 {
            assert_eq!(lock.take(false).values, [4.0, -4.0]);
        }
        // A new sample restores the full gain.
        h.accept(&s(2, 1.0, 1.0)).unwrap();
        assert_eq!(h.take(true).values, [1.0, 1.0]);
    }

    #[test]
    fn bad_settings_are_named() {
        let e = InputHold::<3>::new(1.0, 1e-3, 0.0, 1.0).unwrap_err();
        assert!(e.contains("input_timeout_s"), "{e}");
        let e = InputHold::<3>::new(f64::NAN, 1e-3, 1.0, 1.0).unwrap_err();
        assert!(e.contains("max_input"), "{e}");
    }
}

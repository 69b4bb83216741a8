//! The input side shared by both real-time cores (`pilot_node`'s `PilotCore`, `puma_node`'s
//! `VehicleCore`): validation of a stamped sample, a hold of the last valid one, and its
//! exponential decay after a timeout (wall mode).
//!
//! The hold also guards the samples' time line (issue 17). The reference is the stamp of
//! the last accepted sample. A sample older than the reference is `late`, one more than
//! [`Timeline::max_jump_ns`] ahead of it is `future`: neither becomes the reference, so one
//! stray sample cannot disable the node. Such a sample starts a *candidate* time line; when
//! [`Timeline::rearm_samples`] consecutive samples continue it consistently (each newer than
//! the one before by at most `max_jump_ns`), the time line really changed (a simulator
//! reset sends time backwards) and the hold re-arms on it: the newest of them becomes the
//! reference and the held input, `time_resets` counts it, and the core resets its model
//! state ([`InputHold::epoch`] changes). An explicit reset ([`RESET_STAMP`] in the stream)
//! clears the reference at once; if the sample just before it was a rejected candidate
//! (the reset request overtook nothing but raced the first sample of the new time line on
//! another topic), that sample is taken as the first of the new line.
//! In lockstep the hold also counts gaps in the stamp sequence against the expected step
//! (`input_gaps`): lost samples are never silent.
//!
//! Allocation-free: everything is a fixed-size array. Only the step (thread or I/O task)
//! owns an `InputHold`; its counters are plain integers that the step loops publish copies of.

/// The stamp of a reset request in the input stream: no message can carry it
/// (`builtin_interfaces/Time` with an i32 `sec` spans about ±2.1e18 ns), so the DDS tasks
/// use it to put an explicit reset in order with the samples they hand over.
pub const RESET_STAMP: i64 = i64::MIN;

/// One stamped sample of `N` channels as handed from a DDS task to the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stamped<const N: usize> {
    /// `header.stamp` of the message, ns since the epoch of its clock.
    pub stamp_ns: i64,
    pub values: [f64; N],
    /// CLOCK_MONOTONIC time at which the DDS task received it, ns.
    pub received_mono_ns: u64,
}

impl<const N: usize> Stamped<N> {
    /// A reset request (see [`RESET_STAMP`]), received at `received_mono_ns`.
    pub fn reset_request(received_mono_ns: u64) -> Self {
        Stamped {
            stamp_ns: RESET_STAMP,
            values: [0.0; N],
            received_mono_ns,
        }
    }

    pub fn is_reset_request(&self) -> bool {
        self.stamp_ns == RESET_STAMP
    }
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
    /// A stamp older than the last accepted sample (out of order / stale / a time line
    /// going backwards that has not re-armed yet).
    Late,
    /// A stamp more than `max_jump_ns` ahead of the last accepted sample.
    Future,
    /// Not a rejection: an explicit reset request was applied and there is no sample to
    /// step on (counted in `reset_requests`).
    ResetApplied,
}

/// How the hold judges the stamps' time line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Timeline {
    /// A sample stamped more than this after the reference is `future`, ns (> 0).
    pub max_jump_ns: i64,
    /// Consecutive consistent samples on a new time line that re-arm the hold (>= 2, so that
    /// a single stray sample never becomes the reference).
    pub rearm_samples: u32,
    /// Lockstep: the expected stamp increment, ns, for counting `input_gaps`; 0 = off.
    pub expected_step_ns: i64,
}

impl Default for Timeline {
    fn default() -> Self {
        Timeline {
            max_jump_ns: 1_000_000_000,
            rearm_samples: 3,
            expected_step_ns: 0,
        }
    }
}

impl Timeline {
    /// Checks the settings; the error names the parameter.
    pub fn validate(&self) -> Result<(), String> {
        if self.max_jump_ns <= 0 {
            return Err(format!(
                "input.max_jump_s must be positive, got {} ns",
                self.max_jump_ns
            ));
        }
        if !(2..=10_000).contains(&self.rearm_samples) {
            return Err(format!(
                "input.rearm_samples must be 2..=10000, got {}",
                self.rearm_samples
            ));
        }
        if self.expected_step_ns < 0 {
            return Err(format!(
                "expected step must be >= 0, got {} ns",
                self.expected_step_ns
            ));
        }
        Ok(())
    }
}

/// Acceptance and rejection counters of one hold.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct HoldCounters {
    pub accepted: u64,
    pub nonfinite: u64,
    pub over_limit: u64,
    pub duplicate: u64,
    pub late: u64,
    /// Samples stamped beyond `max_jump_ns` ahead of the reference.
    pub future: u64,
    /// Valid samples replaced by a newer one before any step used them (bursts, wall mode).
    pub superseded: u64,
    /// Re-arms on a new time line (after `rearm_samples` consistent samples).
    pub time_resets: u64,
    /// Explicit reset requests applied.
    pub reset_requests: u64,
    /// Lockstep: samples missing from the stamp sequence (expected step), i.e. lost upstream.
    pub input_gaps: u64,
}

impl HoldCounters {
    pub fn rejected(&self) -> u64 {
        self.nonfinite + self.over_limit + self.duplicate + self.late + self.future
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

/// A rejected sample that may start a new time line.
#[derive(Debug, Clone, Copy)]
struct Candidate<const N: usize> {
    /// The newest sample of the candidate line.
    last: Stamped<N>,
    /// Consecutive consistent samples on it so far.
    count: u32,
    /// Why `last` was rejected (to take it back if a reset request replays it).
    reason: Reject,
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
    timeline: Timeline,
    candidate: Option<Candidate<N>>,
    /// True when the newest sample offered became (or extended) the candidate.
    newest_is_candidate: bool,
    /// Increments on every re-arm and reset: the core resets its model state when it changes.
    epoch: u64,
    counters: HoldCounters,
}

impl<const N: usize> InputHold<N> {
    /// `max_input`: rejection limit on every channel's magnitude; `dt`: the step; after
    /// `timeout_s` without a valid sample the held input decays with time constant
    /// `decay_tau_s` (when the step asks for it). All must be positive and finite; the
    /// error names the offending setting. The time line checks start at
    /// [`Timeline::default`] (see [`Self::with_timeline`]).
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
            // Saturating float-to-int casts: a timeout of 1e300 s is "never".
            timeout_steps: (timeout_s / dt).round().max(1.0) as u64,
            decay_factor: (-dt / decay_tau_s).exp(),
            decay_gain: 1.0,
            timeline: Timeline::default(),
            candidate: None,
            newest_is_candidate: false,
            epoch: 0,
            counters: HoldCounters::default(),
        })
    }

    /// Replaces the time line settings (checked: the error names the parameter).
    pub fn with_timeline(mut self, t: Timeline) -> Result<Self, String> {
        t.validate()?;
        self.timeline = t;
        Ok(self)
    }

    pub fn timeline(&self) -> &Timeline {
        &self.timeline
    }

    pub fn counters(&self) -> &HoldCounters {
        &self.counters
    }

    pub fn has_sample(&self) -> bool {
        self.have_sample
    }

    /// Changes on every re-arm on a new time line and every explicit reset.
    pub fn epoch(&self) -> u64 {
        self.epoch
    }

    /// Validates a sample; a valid one replaces the held input. Rejected samples are
    /// counted and change nothing else (but may start a candidate time line, see the module
    /// doc). A [`Stamped::reset_request`] resets the hold.
    pub fn accept(&mut self, s: &Stamped<N>) -> Result<(), Reject> {
        if s.is_reset_request() {
            return self.reset_request();
        }
        self.newest_is_candidate = false;
        let verdict = self.check(s);
        let c = &mut self.counters;
        match verdict {
            Err(Reject::NonFinite) => c.nonfinite += 1,
            Err(Reject::OverLimit) => c.over_limit += 1,
            Err(Reject::Duplicate) => c.duplicate += 1,
            Err(Reject::Late) => c.late += 1,
            Err(Reject::Future) => c.future += 1,
            Err(Reject::ResetApplied) => {}
            Ok(()) => self.take_sample(s),
        }
        verdict
    }

    fn take_sample(&mut self, s: &Stamped<N>) {
        let c = &mut self.counters;
        let step = self.timeline.expected_step_ns;
        if step > 0 && self.have_sample && s.stamp_ns > self.stamp_ns {
            // Missing samples between the reference and this one (half a step of slack
            // for the rounding of stamps computed as k * dt).
            let steps = (s.stamp_ns.saturating_sub(self.stamp_ns) as f64 / step as f64).round();
            if steps >= 2.0 {
                c.input_gaps = c.input_gaps.saturating_add(steps as u64 - 1);
            }
        }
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
        self.candidate = None;
    }

    fn check(&mut self, s: &Stamped<N>) -> Result<(), Reject> {
        // Non-finite first: a NaN must be counted as such even beside a huge value.
        if s.values.iter().any(|v| !v.is_finite()) {
            return Err(Reject::NonFinite);
        }
        if s.values.iter().any(|v| v.abs() > self.max_input) {
            return Err(Reject::OverLimit);
        }
        if !self.have_sample {
            return Ok(());
        }
        let ahead = s.stamp_ns.saturating_sub(self.stamp_ns);
        if ahead == 0 {
            return Err(Reject::Duplicate);
        }
        if ahead > 0 && ahead <= self.timeline.max_jump_ns {
            return Ok(());
        }
        let reason = if ahead < 0 {
            Reject::Late
        } else {
            Reject::Future
        };
        // Off the reference's time line: does it continue the candidate line?
        let max_jump = self.timeline.max_jump_ns;
        let continues = self.candidate.as_ref().map(|c| {
            let d = s.stamp_ns.saturating_sub(c.last.stamp_ns);
            (d, d > 0 && d <= max_jump)
        });
        match continues {
            Some((0, _)) => return Err(Reject::Duplicate),
            Some((_, true)) => {
                let cand = self.candidate.as_mut().expect("checked above");
                cand.count += 1;
                cand.last = *s;
                cand.reason = reason;
                self.newest_is_candidate = true;
                if cand.count >= self.timeline.rearm_samples {
                    // The time line changed: re-arm on it (the caller counts the sample
                    // as accepted; the core resets its model state on the new epoch).
                    self.rearm();
                    self.counters.time_resets += 1;
                    return Ok(());
                }
            }
            _ => {
                self.candidate = Some(Candidate {
                    last: *s,
                    count: 1,
                    reason,
                });
                self.newest_is_candidate = true;
            }
        }
        Err(reason)
    }

    /// Replaces the values of the held sample (stamp and counters unchanged): the pilot
    /// core's input adapter re-maps the first sample of a new time line under a fresh trim.
    /// Does nothing before the first sample.
    pub fn replace_held(&mut self, values: [f64; N]) {
        if self.have_sample {
            self.held = values;
        }
    }

    /// Forgets the reference and the held input (a new time line starts).
    fn rearm(&mut self) {
        self.have_sample = false;
        self.held = [0.0; N];
        self.stamp_ns = 0;
        self.fresh = false;
        self.since_sample_steps = 0;
        self.decay_gain = 1.0;
        self.candidate = None;
        self.newest_is_candidate = false;
        self.epoch += 1;
    }

    /// An explicit reset: forgets the reference and the held input. If the newest sample
    /// seen was a rejected candidate (the first sample of the new time line raced the
    /// request), it is taken back from its rejection count and accepted: `Ok` then means
    /// "step on it". Otherwise `Err(ResetApplied)`: nothing to step on.
    fn reset_request(&mut self) -> Result<(), Reject> {
        let replay = self.candidate.filter(|_| self.newest_is_candidate);
        self.rearm();
        self.counters.reset_requests += 1;
        match replay {
            Some(c) => {
                let n = match c.reason {
                    Reject::Late => &mut self.counters.late,
                    _ => &mut self.counters.future,
                };
                *n = n.saturating_sub(1);
                self.take_sample(&c.last);
                Ok(())
            }
            None => Err(Reject::ResetApplied),
        }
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

    fn timeline_hold(max_jump_ns: i64, rearm: u32, step: i64) -> InputHold<2> {
        hold()
            .with_timeline(Timeline {
                max_jump_ns,
                rearm_samples: rearm,
                expected_step_ns: step,
            })
            .unwrap()
    }

    #[test]
    fn a_far_future_sample_never_becomes_the_reference() {
        // Issue 17, reproducer 1: one sample stamped sec = 2^31-1 used to make every later
        // valid sample `late` until restart.
        let mut h = timeline_hold(1_000, 3, 0);
        h.accept(&s(1_000, 1.0, 1.0)).unwrap();
        let far = (i32::MAX as i64) * 1_000_000_000;
        assert_eq!(h.accept(&s(far, 2.0, 2.0)), Err(Reject::Future));
        for k in 1..=100 {
            assert_eq!(h.accept(&s(1_000 + k, 3.0, 3.0)), Ok(()), "sample {k}");
        }
        let c = *h.counters();
        assert_eq!(
            (c.accepted, c.future, c.late, c.time_resets),
            (101, 1, 0, 0)
        );
        assert_eq!(h.take(false).stamp_ns, 1_100);
        assert_eq!(c.rejected(), 1);
    }

    #[test]
    fn a_backwards_time_line_re_arms_after_consistent_samples() {
        // A simulator reset: stamps start again at 1 s after 10 s.
        let sec = 1_000_000_000;
        let mut h = timeline_hold(sec, 3, 0);
        h.accept(&s(10 * sec, 1.0, 1.0)).unwrap();
        let e0 = h.epoch();
        assert_eq!(h.accept(&s(sec, 2.0, 2.0)), Err(Reject::Late));
        assert_eq!(h.accept(&s(sec + 1_000_000, 2.0, 2.0)), Err(Reject::Late));
        assert_eq!(h.epoch(), e0, "not re-armed before rearm_samples");
        assert_eq!(h.accept(&s(sec + 2_000_000, 4.0, 5.0)), Ok(()));
        assert_ne!(h.epoch(), e0, "re-armed: the core resets its state");
        let c = *h.counters();
        assert_eq!((c.accepted, c.late, c.time_resets), (2, 2, 1));
        let u = h.take(false);
        assert_eq!((u.values, u.stamp_ns), ([4.0, 5.0], sec + 2_000_000));
        assert_eq!(h.accept(&s(sec + 3_000_000, 1.0, 1.0)), Ok(()));
        assert_eq!(h.counters().time_resets, 1);
    }

    #[test]
    fn an_inconsistent_candidate_starts_over_and_the_old_line_continues() {
        let mut h = timeline_hold(100, 3, 0);
        h.accept(&s(10_000, 1.0, 1.0)).unwrap();
        assert_eq!(h.accept(&s(50, 1.0, 1.0)), Err(Reject::Late));
        // 5000 is too far ahead of the candidate: a new candidate, not its continuation.
        assert_eq!(h.accept(&s(5_000, 1.0, 1.0)), Err(Reject::Late));
        assert_eq!(h.accept(&s(5_050, 1.0, 1.0)), Err(Reject::Late));
        // The reference line continues: the candidate is dropped.
        assert_eq!(h.accept(&s(10_001, 1.0, 1.0)), Ok(()));
        assert_eq!(h.accept(&s(5_100, 1.0, 1.0)), Err(Reject::Late));
        assert_eq!(h.counters().time_resets, 0);
        // A repeat of the candidate's stamp is a duplicate, not a continuation.
        assert_eq!(h.accept(&s(5_100, 1.0, 1.0)), Err(Reject::Duplicate));
    }

    #[test]
    fn a_reset_request_clears_the_reference_and_replays_a_racing_first_sample() {
        let mut h = timeline_hold(1_000, 3, 0);
        h.accept(&s(10_000, 1.0, 1.0)).unwrap();
        // Without a pending candidate: nothing to step on; the next sample is the reference.
        assert_eq!(
            h.accept(&Stamped::reset_request(0)),
            Err(Reject::ResetApplied)
        );
        assert!(!h.has_sample());
        assert_eq!(h.take(true).values, [0.0, 0.0]);
        assert_eq!(h.accept(&s(5, 2.0, 2.0)), Ok(()));
        // The first sample of a new line arrives before the request (another topic).
        assert_eq!(h.accept(&s(3, 7.0, 8.0)), Err(Reject::Late));
        let e = h.epoch();
        assert_eq!(h.accept(&Stamped::reset_request(0)), Ok(()));
        assert_ne!(h.epoch(), e);
        let c = *h.counters();
        assert_eq!((c.accepted, c.late, c.reset_requests), (3, 0, 2));
        let u = h.take(false);
        assert_eq!((u.values, u.stamp_ns), ([7.0, 8.0], 3));
        // Only the newest sample is replayed: a garbage sample after it cancels that.
        h.accept(&s(1, 1.0, 1.0)).unwrap_err();
        h.accept(&s(2, f64::NAN, 1.0)).unwrap_err();
        assert_eq!(
            h.accept(&Stamped::reset_request(0)),
            Err(Reject::ResetApplied)
        );
    }

    #[test]
    fn lockstep_counts_missing_samples_as_gaps() {
        let mut h = timeline_hold(1_000, 3, 10);
        for stamp in [100, 110, 140, 150, 151, 200] {
            h.accept(&s(stamp, 0.0, 0.0)).unwrap();
        }
        // 110 -> 140 misses 120 and 130; 151 is within half a step of 150's successor
        // slot (no gap); 151 -> 200 misses 4 (rounded 4.9 steps).
        assert_eq!(h.counters().input_gaps, 2 + 4);
        // Off in wall mode (expected step 0).
        let mut w = timeline_hold(1_000, 3, 0);
        for stamp in [100, 110, 140] {
            w.accept(&s(stamp, 0.0, 0.0)).unwrap();
        }
        assert_eq!(w.counters().input_gaps, 0);
    }

    #[test]
    fn bad_timeline_settings_are_named() {
        let t = Timeline::default();
        let e = hold()
            .with_timeline(Timeline {
                max_jump_ns: 0,
                ..t
            })
            .unwrap_err();
        assert!(e.contains("input.max_jump_s"), "{e}");
        let e = hold()
            .with_timeline(Timeline {
                rearm_samples: 1,
                ..t
            })
            .unwrap_err();
        assert!(e.contains("input.rearm_samples"), "{e}");
    }
}

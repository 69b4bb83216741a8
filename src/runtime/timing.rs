//! Clocks and the fixed-step deadline schedule of `wall` mode.
//!
//! Deadlines are absolute (CLOCK_MONOTONIC, `clock_nanosleep` with
//! TIMER_ABSTIME), so sleep jitter does not accumulate. When a step finishes
//! after the next deadline, the missed periods are skipped and counted as
//! overruns and the schedule stays on its original grid, as ros2_control's
//! `ros2_control_node` does: late steps are not replayed in a burst.

/// CLOCK_MONOTONIC in ns (vDSO: no system call, no allocation).
pub fn monotonic_ns() -> u64 {
    clock_ns(libc::CLOCK_MONOTONIC) as u64
}

/// CLOCK_REALTIME in ns since the Unix epoch (for message stamps).
pub fn realtime_ns() -> i64 {
    clock_ns(libc::CLOCK_REALTIME)
}

fn clock_ns(clock: libc::clockid_t) -> i64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: ts is a valid, writable timespec; both clocks always exist on Linux.
    unsafe { libc::clock_gettime(clock, &mut ts) };
    ts.tv_sec * 1_000_000_000 + ts.tv_nsec
}

/// Sleeps until CLOCK_MONOTONIC reaches `deadline_ns` (retries on EINTR).
pub fn sleep_until(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: ts is a valid timespec; remain may be null with TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if rc != libc::EINTR {
            return;
        }
    }
}

/// The fixed grid of step deadlines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    period_ns: u64,
    next_ns: u64,
}

impl Schedule {
    /// First deadline one period after `start_ns`.
    pub fn new(start_ns: u64, period_ns: u64) -> Self {
        assert!(period_ns > 0, "period must be positive");
        Schedule {
            period_ns,
            next_ns: start_ns + period_ns,
        }
    }

    pub fn next_deadline(&self) -> u64 {
        self.next_ns
    }

    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Called after a step finished at `now_ns`: moves to the next deadline
    /// still in the future and returns how many deadlines were skipped
    /// (overruns; 0 when the step finished in time).
    pub fn advance(&mut self, now_ns: u64) -> u64 {
        self.next_ns += self.period_ns;
        if now_ns < self.next_ns {
            return 0;
        }
        let missed = (now_ns - self.next_ns) / self.period_ns + 1;
        self.next_ns += missed * self.period_ns;
        missed
    }
}

/// The fixed-rate loop both nodes' step threads run: sleep to each deadline, call
/// `iteration(deadline_ns, wake_ns)` (CLOCK_MONOTONIC), count missed periods into
/// `overruns`. Ends when `stop` is set or `iteration` returns false. Allocation-free.
pub fn run_fixed_rate(
    period_ns: u64,
    stop: &std::sync::atomic::AtomicBool,
    overruns: &std::sync::atomic::AtomicU64,
    mut iteration: impl FnMut(u64, u64) -> bool,
) {
    use std::sync::atomic::Ordering::Relaxed;
    let mut sched = Schedule::new(monotonic_ns(), period_ns);
    while !stop.load(Relaxed) {
        let deadline = sched.next_deadline();
        sleep_until(deadline);
        if !iteration(deadline, monotonic_ns()) {
            break;
        }
        let missed = sched.advance(monotonic_ns());
        if missed > 0 {
            // Only the step thread writes this counter.
            overruns.fetch_add(missed, Relaxed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_time_steps_follow_the_grid() {
        let mut s = Schedule::new(1_000, 100);
        assert_eq!(s.next_deadline(), 1_100);
        assert_eq!(s.advance(1_150), 0);
        assert_eq!(s.next_deadline(), 1_200);
        assert_eq!(s.advance(1_299), 0);
        assert_eq!(s.next_deadline(), 1_300);
    }

    #[test]
    fn overruns_skip_missed_deadlines_and_stay_on_grid() {
        let mut s = Schedule::new(0, 100);
        // Step for deadline 100 ends at 350: deadlines 200 and 300 are missed.
        assert_eq!(s.advance(350), 2);
        assert_eq!(s.next_deadline(), 400);
        // Ending exactly on a deadline misses it.
        assert_eq!(s.advance(500), 1);
        assert_eq!(s.next_deadline(), 600);
    }

    #[test]
    fn clocks_advance() {
        let a = monotonic_ns();
        sleep_until(a + 1_000_000);
        assert!(monotonic_ns() >= a + 1_000_000);
        assert!(realtime_ns() > 1_600_000_000_000_000_000);
    }
}

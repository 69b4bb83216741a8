//! ROS time from `/clock` for `use_sim_time` (issue 18).
//!
//! ros2-client 0.12.1 keeps its own simulated time, but its spinner subscribes `/clock` as
//! `builtin_interfaces/msg/Time` (`Spinner::spin`, `src/node.rs`), while every ROS 2 clock
//! source (Gazebo, `ros2 bag play --clock`, rclcpp's `TimeSource`) publishes
//! `rosgraph_msgs/msg/Clock`. A DDS implementation that matches by type name (Cyclone, Fast
//! DDS) never pairs that reader with a real `/clock` writer, so `Node::time_now()` stays at
//! zero. The workaround: the node subscribes `/clock` itself with the right type and keeps
//! the time in one atomic, which the wall step thread reads at each wake-up (lock-free,
//! allocation-free) and the I/O side reads for diagnostics and PAO stamps. The upstream fix
//! offer is in docs/pilot_node.md ("Simulation time").
//!
//! As in rclcpp, ROS time under `use_sim_time` is the last `/clock` value received (0
//! before the first), it is not interpolated between messages, and it may jump backwards
//! (a simulator reset).
use std::sync::atomic::{AtomicI64, AtomicU64, Ordering::Relaxed};
use std::sync::Arc;

use futures::StreamExt;
use ros2_client::Subscription;
use tokio::sync::watch;

use super::messages::Clock;
use crate::runtime::timing;

/// The clock topic (absolute: it is one per ROS graph, namespaces do not move it).
pub const CLOCK_TOPIC: &str = "/clock";

/// The last `/clock` time received, and counters.
#[derive(Debug, Default)]
pub struct SimClock {
    now_ns: AtomicI64,
    received: AtomicU64,
    rejected: AtomicU64,
    backwards: AtomicU64,
}

impl SimClock {
    /// ROS time in ns: the last valid `/clock` message, 0 before the first.
    #[inline]
    pub fn now_ns(&self) -> i64 {
        self.now_ns.load(Relaxed)
    }

    /// Takes a `/clock` message. One with `nanosec` ≥ 1e9 is not a valid time: counted
    /// and ignored. A time before the current one is taken (a simulator reset) and counted.
    pub fn offer(&self, msg: &Clock) -> bool {
        if msg.clock.nanosec >= 1_000_000_000 {
            self.rejected.fetch_add(1, Relaxed);
            return false;
        }
        let t = msg.clock.to_nanos();
        if self.received.load(Relaxed) > 0 && t < self.now_ns() {
            self.backwards.fetch_add(1, Relaxed);
        }
        self.now_ns.store(t, Relaxed);
        self.received.fetch_add(1, Relaxed);
        true
    }

    /// Valid `/clock` messages received.
    pub fn received(&self) -> u64 {
        self.received.load(Relaxed)
    }

    /// Invalid `/clock` messages (and ones that failed to deserialize).
    pub fn rejected(&self) -> u64 {
        self.rejected.load(Relaxed)
    }

    /// Times that went backwards.
    pub fn backwards(&self) -> u64 {
        self.backwards.load(Relaxed)
    }
}

/// Where an output's header stamp comes from (wall mode; lockstep stamps with the input).
#[derive(Debug, Clone, Default)]
pub enum StampClock {
    /// CLOCK_REALTIME (ROS time without `use_sim_time`).
    #[default]
    Realtime,
    /// The last `/clock` time (`use_sim_time`).
    Sim(Arc<SimClock>),
}

impl StampClock {
    /// The clock for `use_sim_time`: a new [`SimClock`] if on.
    pub fn new(use_sim_time: bool) -> Self {
        if use_sim_time {
            StampClock::Sim(Arc::new(SimClock::default()))
        } else {
            StampClock::Realtime
        }
    }

    /// ROS time now, ns (one atomic load or one vDSO call: fine on the step thread).
    #[inline]
    pub fn now_ns(&self) -> i64 {
        match self {
            StampClock::Realtime => timing::realtime_ns(),
            StampClock::Sim(c) => c.now_ns(),
        }
    }

    pub fn sim(&self) -> Option<&Arc<SimClock>> {
        match self {
            StampClock::Sim(c) => Some(c),
            StampClock::Realtime => None,
        }
    }
}

/// Follows `/clock` into `clock` until `stop` changes.
pub async fn clock_task(
    sub: &Subscription<Clock>,
    clock: Arc<SimClock>,
    mut stop: watch::Receiver<bool>,
) {
    let mut stream = std::pin::pin!(sub.async_stream());
    loop {
        tokio::select! {
            item = stream.next() => match item {
                Some(Ok((msg, _))) => {
                    clock.offer(&msg);
                }
                Some(Err(_)) => {
                    clock.rejected.fetch_add(1, Relaxed);
                }
                None => return,
            },
            _ = stop.changed() => return,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::messages::Time;

    fn clock(sec: i32, nanosec: u32) -> Clock {
        Clock {
            clock: Time { sec, nanosec },
        }
    }

    #[test]
    fn last_valid_clock_wins_and_bad_ones_are_counted() {
        let c = Arc::new(SimClock::default());
        let s = StampClock::Sim(c.clone());
        assert_eq!(s.now_ns(), 0, "0 before the first /clock, as rclcpp");
        assert!(c.offer(&clock(10, 5)));
        assert_eq!(s.now_ns(), 10_000_000_005);
        assert!(!c.offer(&clock(11, 1_000_000_000)));
        assert_eq!((s.now_ns(), c.rejected()), (10_000_000_005, 1));
        // A reset: time goes back, taken and counted.
        assert!(c.offer(&clock(2, 0)));
        assert_eq!(
            (s.now_ns(), c.backwards(), c.received()),
            (2_000_000_000, 1, 2)
        );
    }

    #[test]
    fn realtime_is_the_default() {
        let s = StampClock::new(false);
        assert!(s.sim().is_none());
        assert!(s.now_ns() > 1_600_000_000_000_000_000);
        assert!(StampClock::new(true).sim().is_some());
    }
}

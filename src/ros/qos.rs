//! QoS of the node's topics.
//!
//! Input: best effort, keep-last (the ROS sensor-data choice: a late
//! acceleration sample is worthless, and a best-effort reader matches both
//! best-effort and reliable writers). `reliable` is selectable, e.g. for
//! lockstep where every sample should step the model; a reliable reader does
//! NOT match a best-effort writer.
//! Output: reliable keep-last, so that a reliable subscriber (rclpy default)
//! matches; a best-effort output would not match a reliable reader.
//! Diagnostics: reliable keep-last 10, like ROS's diagnostic_updater.
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::QosProfile;
use std::time::Duration;

use crate::ros::params::Reliability;

pub fn profile(rel: Reliability, depth: usize) -> QosProfile {
    let base = QosProfile::subscription_default()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth });
    match rel {
        Reliability::BestEffort => base.reliability_best_effort(),
        // A publish on a full reliable window waits at most 5 ms, then the
        // sample is counted as dropped: a slow subscriber must not stall the
        // publisher task (it never stalls the step thread, which does not publish).
        Reliability::Reliable => {
            base.reliability_reliable(WhenFull::Wait(Duration::from_millis(5)))
        }
    }
}

pub fn diagnostics() -> QosProfile {
    profile(Reliability::Reliable, 10)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ros2_client::qos::Reliability as R;

    #[test]
    fn profiles_follow_the_choice() {
        let p = profile(Reliability::BestEffort, 5);
        assert_eq!(p.reliability, R::BestEffort);
        assert_eq!(p.history, History::KeepLast { depth: 5 });
        let p = profile(Reliability::Reliable, 10);
        assert!(matches!(p.reliability, R::Reliable { .. }));
        assert_eq!(p.durability, Durability::Volatile);
    }
}

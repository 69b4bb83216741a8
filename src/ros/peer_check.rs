//! Reports peers that cannot talk to this node (issue 19): a remote publisher or subscriber
//! on one of the node's topics whose QoS is incompatible (DDS request/offer rules) or whose
//! type is a different one. DDS silently never matches such endpoints, which shows up as
//! "no data" with no hint why; here each one gets a WARN naming the topic and the policy
//! (once per remote endpoint and problem), on the console and `/rosout`.
//!
//! How: RustDDS reports incompatible QoS through the participant's status channel, which
//! ros2-client's spinner consumes and drops (0.12.1 maps only matched/lost events), and it
//! has no notion of a type mismatch at all. So this module reads the discovery database
//! (`DomainParticipant::discovered_writers/readers`) every [`PERIOD`] and applies RustDDS's
//! own compatibility check (`QosPolicies::compliance_failure_wrt`, DDS 1.4 §2.2.3) to each
//! remote endpoint on one of our topics.
use std::collections::BTreeSet;
use std::time::Duration;

use ros2_client::QosProfile;
use rustdds::qos::QosPolicyId;
use rustdds::{DomainParticipant, QosPolicies, RTPSEntity, GUID};
use tokio::sync::watch;

/// Scan period: a new peer is reported within about discovery time + this.
pub const PERIOD: Duration = Duration::from_millis(250);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// This node subscribes: remote writers offer, we request.
    Subscription,
    /// This node publishes: we offer, remote readers request.
    Publication,
}

/// One of this node's endpoints.
#[derive(Debug, Clone)]
pub struct LocalEndpoint {
    /// ROS name, e.g. `/cockpit/accel`.
    pub topic: String,
    /// DDS type name, e.g. `geometry_msgs::msg::dds_::AccelStamped_`.
    pub dds_type: String,
    pub direction: Direction,
    pub qos: QosProfile,
}

impl LocalEndpoint {
    pub fn new<M: super::messages::RosType>(
        topic: &str,
        direction: Direction,
        qos: &QosProfile,
    ) -> Self {
        LocalEndpoint {
            topic: topic.to_string(),
            dds_type: M::dds_type_name(),
            direction,
            qos: qos.clone(),
        }
    }
    fn dds_topic(&self) -> String {
        format!("rt/{}", self.topic.trim_start_matches('/'))
    }
}

/// A remote endpoint as discovery describes it.
#[derive(Debug, Clone)]
pub struct Remote {
    pub guid: GUID,
    pub dds_topic: String,
    pub dds_type: String,
    pub qos: QosPolicies,
}

fn policy_name(p: QosPolicyId) -> &'static str {
    match p {
        QosPolicyId::Durability => "DURABILITY",
        QosPolicyId::Presentation => "PRESENTATION",
        QosPolicyId::Deadline => "DEADLINE",
        QosPolicyId::LatencyBudget => "LATENCY_BUDGET",
        QosPolicyId::Ownership => "OWNERSHIP",
        QosPolicyId::Liveliness => "LIVELINESS",
        QosPolicyId::TimeBasedFilter => "TIME_BASED_FILTER",
        QosPolicyId::Reliability => "RELIABILITY",
        QosPolicyId::DestinationOrder => "DESTINATION_ORDER",
        QosPolicyId::History => "HISTORY",
        QosPolicyId::ResourceLimits => "RESOURCE_LIMITS",
        QosPolicyId::Lifespan => "LIFESPAN",
        QosPolicyId::Representation => "DATA_REPRESENTATION",
        #[allow(unreachable_patterns)]
        _ => "(another policy)",
    }
}

/// The value of the commonly mismatched policies, for the message.
fn describe(p: QosPolicyId, q: &QosPolicies) -> &'static str {
    match p {
        QosPolicyId::Reliability => {
            if q.is_reliable() {
                "reliable"
            } else {
                "best_effort"
            }
        }
        QosPolicyId::Durability => {
            if q.is_volatile() {
                "volatile"
            } else {
                "transient_local or stronger"
            }
        }
        _ => "",
    }
}

/// The problem between `local` and `remote`, if any, as the WARN text.
pub fn problem(local: &LocalEndpoint, remote: &Remote) -> Option<String> {
    if remote.dds_topic != local.dds_topic() {
        return None;
    }
    let (what, verb) = match local.direction {
        Direction::Subscription => ("remote publisher", "subscription"),
        Direction::Publication => ("remote subscription", "publisher"),
    };
    let who = format!("{what} {:?}", remote.guid);
    if remote.dds_type != local.dds_type {
        return Some(format!(
            "topic {}: type mismatch with {who}: it uses {}, this node's {verb} {}; they will not be matched",
            local.topic, remote.dds_type, local.dds_type
        ));
    }
    let ours: QosPolicies = (&local.qos).into();
    let (offered, requested) = match local.direction {
        Direction::Subscription => (&remote.qos, &ours),
        Direction::Publication => (&ours, &remote.qos),
    };
    let p = offered.compliance_failure_wrt(requested)?;
    let (o, r) = (describe(p, offered), describe(p, requested));
    let values = if o.is_empty() {
        String::new()
    } else {
        format!(" (offered {o}, requested {r})")
    };
    Some(format!(
        "topic {}: incompatible QoS with {who}: policy {}{values}; they will not be matched",
        local.topic,
        policy_name(p)
    ))
}

/// The scanner of one node.
pub struct PeerCheck {
    dp: DomainParticipant,
    locals: Vec<LocalEndpoint>,
    reported: BTreeSet<(GUID, String)>,
}

impl PeerCheck {
    pub fn new(dp: DomainParticipant, locals: Vec<LocalEndpoint>) -> PeerCheck {
        PeerCheck {
            dp,
            locals,
            reported: BTreeSet::new(),
        }
    }

    fn remotes(&self, direction: Direction) -> Vec<Remote> {
        let own = self.dp.guid().prefix;
        let all: Vec<Remote> = match direction {
            // Our subscriptions meet remote writers.
            Direction::Subscription => self
                .dp
                .discovered_writers()
                .into_iter()
                .map(|w| Remote {
                    guid: w.publication_topic_data.key,
                    dds_topic: w.publication_topic_data.topic_name.clone(),
                    dds_type: w.publication_topic_data.type_name.clone(),
                    qos: w.publication_topic_data.qos(),
                })
                .collect(),
            Direction::Publication => self
                .dp
                .discovered_readers()
                .into_iter()
                .map(|r| Remote {
                    guid: r.subscription_topic_data.key(),
                    dds_topic: r.subscription_topic_data.topic_name().clone(),
                    dds_type: r.subscription_topic_data.type_name().clone(),
                    qos: r.subscription_topic_data.qos(),
                })
                .collect(),
        };
        all.into_iter().filter(|r| r.guid.prefix != own).collect()
    }

    /// Problems not reported before.
    pub fn scan(&mut self) -> Vec<String> {
        let mut out = Vec::new();
        for dir in [Direction::Subscription, Direction::Publication] {
            let remotes = self.remotes(dir);
            for local in self.locals.iter().filter(|l| l.direction == dir) {
                for r in &remotes {
                    if let Some(p) = problem(local, r) {
                        if self.reported.insert((r.guid, local.topic.clone())) {
                            out.push(p);
                        }
                    }
                }
            }
        }
        out
    }

    /// Scans every [`PERIOD`] until `stop` changes; each new problem is a WARN.
    pub async fn run(mut self, mut stop: watch::Receiver<bool>) {
        let mut tick = tokio::time::interval(PERIOD);
        loop {
            tokio::select! {
                _ = tick.tick() => {
                    for p in self.scan() {
                        log::warn!(target: "biopilot::qos", "{p}");
                    }
                }
                _ = stop.changed() => return,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::messages::AccelStamped;
    use crate::ros::params::Reliability as R;
    use crate::ros::qos::profile;

    fn remote(ty: &str, q: &QosProfile) -> Remote {
        Remote {
            guid: GUID::from_bytes([1; 16]),
            dds_topic: "rt/cockpit/accel".into(),
            dds_type: ty.into(),
            qos: q.into(),
        }
    }

    #[test]
    fn a_best_effort_publisher_to_a_reliable_subscription_is_reported() {
        let local = LocalEndpoint::new::<AccelStamped>(
            "/cockpit/accel",
            Direction::Subscription,
            &profile(R::Reliable, 10),
        );
        let ty = "geometry_msgs::msg::dds_::AccelStamped_";
        let p = problem(&local, &remote(ty, &profile(R::BestEffort, 10))).unwrap();
        assert!(
            p.contains("/cockpit/accel") && p.contains("RELIABILITY"),
            "{p}"
        );
        assert!(p.contains("offered best_effort, requested reliable"), "{p}");
        // The other way round is fine (a best-effort reader takes a reliable writer).
        let local_be = LocalEndpoint {
            qos: profile(R::BestEffort, 10),
            ..local.clone()
        };
        assert_eq!(
            problem(&local_be, &remote(ty, &profile(R::Reliable, 10))),
            None
        );
        // Another topic: not ours to judge.
        let mut other = remote(ty, &profile(R::BestEffort, 10));
        other.dds_topic = "rt/other".into();
        assert_eq!(problem(&local, &other), None);
    }

    #[test]
    fn a_different_type_is_reported() {
        let local = LocalEndpoint::new::<AccelStamped>(
            "/cockpit/accel",
            Direction::Subscription,
            &profile(R::BestEffort, 10),
        );
        let p = problem(
            &local,
            &remote("std_msgs::msg::dds_::Float64_", &profile(R::Reliable, 10)),
        )
        .unwrap();
        assert!(
            p.contains("type mismatch") && p.contains("std_msgs::msg::dds_::Float64_"),
            "{p}"
        );
    }
}

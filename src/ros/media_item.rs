//! What `media` hands its worker thread and both sinks (`mcap_record`, `live_view`) take:
//! a channel's description and the items on the queue.

/// A topic's description, as both sinks need it.
#[derive(Debug, Clone)]
pub struct ChannelInfo {
    pub topic: String,
    /// `pkg/msg/Name`.
    pub type_name: String,
    /// The `ros2msg` schema text.
    pub schema: String,
    /// rosbag2's channel metadata (`offered_qos_profiles`).
    pub metadata: std::collections::BTreeMap<String, String>,
}

/// What the media thread receives: a channel to register, or one message on it.
pub(super) enum Item {
    Channel(u16, Box<ChannelInfo>),
    Message {
        chan: u16,
        log_time_ns: u64,
        publish_time_ns: u64,
        data: Vec<u8>,
    },
}

//! The ROS 2 plumbing both nodes share (`pilot_node`, `puma_node`): the command line
//! (`ros_args`), parameters (`params`, `params_yaml`, `param_server`, `param_table`), QoS
//! (`qos`), wire types (`messages`, `named_messages`, `ros_schemas`), DDS start-up and
//! shutdown (`dds_setup`, `crash_notice`, `security`), the hand-over from a subscription to
//! a step loop (`handover`), ROS time (`sim_clock`), diagnostics helpers (`loop_telemetry`,
//! `margin_levels`), logging (`ros_log`), the peer check and services (`peer_check`,
//! `node_services`), recording and live view (`media`, `mcap_record`, `mcap_read`,
//! `live_view`), start-up report pieces (`startup`). Nothing here knows either node.

/// Writes a line to stderr, ignoring failures (a closed stderr must not
/// panic the node, as `eprintln!` would).
macro_rules! note {
    ($($arg:tt)*) => {{
        // stderr as before, and /rosout at INFO once the node's logger runs (ros_log).
        $crate::ros::ros_log::note_line(&format!($($arg)*));
    }};
}
/// For the nodes: `use crate::ros::note;`.
pub(crate) use note;

pub mod crash_notice;
pub mod dds_setup;
pub mod handover;
pub mod live_view;
pub mod loop_telemetry;
pub mod margin_levels;
pub mod mcap_read;
pub mod mcap_record;
pub mod media;
pub mod media_item;
pub mod messages;
pub mod named_messages;
pub mod node_services;
pub mod param_server;
pub mod param_table;
pub mod params;
pub mod params_yaml;
pub mod peer_check;
pub mod qos;
pub mod ros_args;
pub mod ros_log;
pub mod ros_schemas;
pub mod security;
pub mod sim_clock;
pub mod startup;

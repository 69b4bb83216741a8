//! `pilot_node`: the real-time ROS 2 node that turns cockpit acceleration into
//! involuntary inceptor deflections. See docs/pilot_node.md.
//!
//! Concerns, one module each: command line and parameters (`ros_args`,
//! `params_yaml`, `params`), wire types (`messages`), QoS (`qos`), the pure
//! real-time core (`step`), the step thread and its clock (`timing`,
//! `step_loop`), DDS I/O tasks (`io`), diagnostics (`diagnostics`), start-up
//! (`app`).
/// Writes a line to stderr, ignoring failures (a closed stderr must not
/// panic the node, as `eprintln!` would).
macro_rules! note {
    ($($arg:tt)*) => {{
        // stderr as before, and /rosout at INFO once the node's logger runs (ros_log).
        $crate::node::ros_log::note_line(&format!($($arg)*));
    }};
}

pub mod app;
pub mod crash_notice;
pub mod dds_setup;
pub mod default_model;
pub mod diagnostics;
pub mod discretize_model;
pub mod input_adapter;
pub mod input_hold;
pub mod io;
pub mod live_view;
pub mod lockstep_io;
pub mod loop_telemetry;
pub mod mcap_read;
pub mod mcap_record;
pub mod media;
pub mod messages;
pub mod modal_form;
pub mod named_messages;
pub mod node_services;
pub mod pao_dither;
pub mod pao_live;
pub mod pao_monitor;
pub mod pao_tap;
pub mod param_server;
pub mod param_table;
pub mod params;
pub mod params_yaml;
pub mod peer_check;
pub mod qos;
pub mod ros_args;
pub mod ros_log;
pub mod ros_schemas;
pub mod runtime_params;
pub mod security;
pub mod sim_clock;
pub mod step;
pub mod step_kernel;
pub mod step_loop;
pub mod timing;
pub mod untrusted;

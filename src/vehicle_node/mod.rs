//! `puma_node`: the nonlinear SA330 Puma (`crate::vehicle`) as a real-time
//! ROS 2 node: pilot inceptors in, pilot-seat accelerations out, so that
//! `pilot_node` and `puma_node` close the rotorcraft-pilot loop between them.
//! See docs/puma_node.md.
//!
//! Concerns, one module each: parameters (`params`, on the shared
//! `node::params` machinery), test inputs (`excitation`), the DDS-free
//! real-time core (`core`), the step thread (`step_loop`), DDS I/O (`io`),
//! diagnostics (`diagnostics`), start-up (`app`). Command line, parameter
//! files, QoS, wire types, clocks and the eventfd come from `crate::node`.
pub mod app;
pub mod core;
pub mod diagnostics;
pub mod excitation;
pub mod io;
pub mod param_table;
pub mod params;
pub mod step_loop;

/// Writes a line to stderr, ignoring failures (a closed stderr must not
/// panic the node, as `eprintln!` would).
pub(crate) fn note(line: &str) {
    // stderr as before, and /rosout at INFO once the node's logger runs.
    crate::node::ros_log::note_line(line);
}

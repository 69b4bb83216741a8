//! `puma_node`: the nonlinear SA330 Puma (`crate::vehicle`) as a real-time
//! ROS 2 node: pilot inceptors in, pilot-seat accelerations out, so that
//! `pilot_node` and `puma_node` close the rotorcraft-pilot loop between them.
//! See docs/puma_node.md.
//!
//! Only what is this node's own, one module each: parameters (`params`, on the shared
//! `ros::params` machinery; `param_table` for `ros2 param`), the step thread
//! (`step_loop`), DDS I/O (`io`), diagnostics (`diagnostics`), start-up (`app`). The
//! DDS-free real-time core and the test inputs are physics (`vehicle::core`,
//! `vehicle::excitation`); command line, parameter files, QoS, wire types and DDS start-up
//! come from `crate::ros`, clocks and the eventfd from `crate::runtime`.
pub mod app;
pub mod diagnostics;
pub mod io;
pub mod param_table;
pub mod params;
pub mod step_loop;

/// Writes a line to stderr, ignoring failures (a closed stderr must not
/// panic the node, as `eprintln!` would).
pub(crate) fn note(line: &str) {
    // stderr as before, and /rosout at INFO once the node's logger runs.
    crate::ros::ros_log::note_line(line);
}

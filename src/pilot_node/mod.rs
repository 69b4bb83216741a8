//! `pilot_node`: the real-time ROS 2 node that turns cockpit acceleration into
//! involuntary inceptor deflections. See docs/pilot_node.md.
//!
//! Only what is this node's own, one module each: its parameters (`params`, on the shared
//! `ros::params` machinery) and the ones `ros2 param set` may change (`runtime_params`),
//! the simulator conventions at its input (`input_adapter`), its real-time core (`step`),
//! the step loop (`step_loop`), DDS I/O tasks (`io`, `lockstep_io`), diagnostics
//! (`diagnostics`), the live PAO margins (`pao_monitor`, `pao_live`), start-up (`app`).
//! Command line, parameter files, QoS, wire types, DDS start-up, media and logging come
//! from `crate::ros`; clocks, the tap and the eventfd from `crate::runtime`; the model
//! kernels from `crate::lti`. See ARCHITECTURE.md.
pub mod app;
pub mod diagnostics;
pub mod input_adapter;
pub mod io;
pub mod lockstep_io;
pub mod pao_live;
pub mod pao_monitor;
pub mod params;
pub mod runtime_params;
pub mod step;
pub mod step_loop;

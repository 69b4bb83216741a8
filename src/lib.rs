//! biopilot: biodynamic pilot models and real-time ROS 2 nodes for
//! rotorcraft-pilot coupling studies. See ARCHITECTURE.md for the map.
//!
//! Layers, lowest first; each imports only below itself (checked by `tests/layering.rs`):
//! physics (`lti`, `signal`, `model_file`, `plot`, `pilot`, `vehicle`, `closed_loop`),
//! `runtime`, `ros`, the nodes (`pilot_node`, `puma_node`), entry points (`untrusted`, the
//! binaries, the CLI).
pub mod closed_loop;
pub mod lti;
pub mod model_file;
pub mod pilot;
pub mod pilot_node;
pub mod plot;
pub mod puma_node;
pub mod ros;
pub mod runtime;
pub mod signal;
pub mod untrusted;
pub mod vehicle;

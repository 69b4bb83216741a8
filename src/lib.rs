//! biopilot: biodynamic pilot models and real-time ROS 2 nodes for
//! rotorcraft-pilot coupling studies. See ARCHITECTURE.md for the map.
pub mod closed_loop;
pub mod lti;
pub mod model_file;
pub mod node;
pub mod pilot;
pub mod plot;
pub mod vehicle;
pub mod vehicle_node;

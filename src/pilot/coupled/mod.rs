//! The complete pilot (issue 6; paper sec. 2.1-2.3, Figure 6): the torso's
//! Craig–Bampton model on the seat, both arms attached at the shoulders, the
//! inceptors fixed to the cockpit. Inputs: seat (= cockpit) accelerations
//! `accel_{x,y,z}` [m/s²] and `ang_accel_{x,y,z}` [rad/s²] (REP 103, about
//! the seat reference point); outputs `collective`, `cyclic_longitudinal`,
//! `cyclic_lateral` [rad]. See docs/pilot.md.
pub mod assembly;
pub mod build;
pub mod coupling;
pub mod error;
pub mod subject;
pub mod sweep;

pub use assembly::{pilot_model, FullPilot, PilotOptions};
pub use build::{build_reduced, BuildOptions, BuiltModel, ChannelError};
pub use coupling::Coupling;
pub use error::{CoupledError, Result};
pub use subject::{config_for_subject, scaled_torso_data, torso_for_subject, SubjectScales};

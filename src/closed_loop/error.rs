//! Errors of the coupled pilot-vehicle analysis and simulation.
use std::fmt;

#[derive(Debug)]
pub enum ClosedLoopError {
    /// A pilot port that is no vehicle port, or a missing channel.
    Ports(String),
    /// A model that cannot be used (discretization, dimensions).
    Model(String),
    /// A bad argument (gearing, step, duration, limits).
    Input(String),
    Lti(crate::lti::LtiError),
    Vehicle(crate::vehicle::VehicleError),
}

impl fmt::Display for ClosedLoopError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ClosedLoopError::Ports(s) => write!(f, "port mismatch: {s}"),
            ClosedLoopError::Model(s) => write!(f, "model: {s}"),
            ClosedLoopError::Input(s) => write!(f, "invalid input: {s}"),
            ClosedLoopError::Lti(e) => write!(f, "{e}"),
            ClosedLoopError::Vehicle(e) => write!(f, "vehicle: {e}"),
        }
    }
}

impl std::error::Error for ClosedLoopError {}

impl From<crate::lti::LtiError> for ClosedLoopError {
    fn from(e: crate::lti::LtiError) -> Self {
        ClosedLoopError::Lti(e)
    }
}
impl From<crate::vehicle::VehicleError> for ClosedLoopError {
    fn from(e: crate::vehicle::VehicleError) -> Self {
        ClosedLoopError::Vehicle(e)
    }
}

pub type Result<T> = std::result::Result<T, ClosedLoopError>;

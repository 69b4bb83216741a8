//! Errors of the coupled pilot: from the torso, the arms, or the LTI layer.
use crate::lti::LtiError;
use crate::pilot::arms::ArmsError;
use crate::pilot::torso::TorsoError;

#[derive(Debug, thiserror::Error)]
pub enum CoupledError {
    #[error("torso: {0}")]
    Torso(#[from] TorsoError),
    #[error("arms: {0}")]
    Arms(#[from] ArmsError),
    #[error(transparent)]
    Lti(#[from] LtiError),
    #[error("{0}")]
    Model(String),
}

impl From<String> for CoupledError {
    fn from(s: String) -> Self {
        CoupledError::Model(s)
    }
}

pub type Result<T> = std::result::Result<T, CoupledError>;

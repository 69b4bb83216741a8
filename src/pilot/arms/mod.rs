//! Arms holding inceptors: closure equations and posture, static
//! optimization of activations, linearization, and the arms-only BDFT.
pub mod bdft;
pub mod box_qp;
pub mod closure;
pub mod design;
pub mod linearize;
pub mod shoulder;
pub mod simulate;
pub mod statics;

pub use bdft::{
    activation_report, bdft_arms, limb_model, limb_state_space, ActivationReport, ArmsConfig,
    ArmsError, LimbModel,
};
pub use shoulder::{shoulder_model, ShoulderLimb};

//! Pilot torso (paper sec. 2.1): a linear 3D lumped-parameter model of the
//! head, spine, torso, viscera and pelvis on the seat, after Kitazaki &
//! Griffin (1997) with the paper's changes (no intervertebral shear beam,
//! 3D inertias, coronal and torsional springs). See docs/torso.md.
pub mod api;
pub mod assembly;
pub mod bodies;
pub mod calibrate;
pub mod cms;
pub mod csv;
pub mod data;
pub mod elements;
pub mod error;
pub mod figure;
pub mod geometry;
pub mod linalg;
pub mod modal;
pub mod params;
pub mod response;
pub mod support;
pub mod system;

pub use api::{
    calibrated_model, coupling_model, coupling_model_on, frf, frf_on, modes, modes_on, support_for,
    CMS_CUTOFF_HZ,
};
pub use assembly::{ModelOptions, TorsoModel, Variant};
pub use bodies::ArmMasses;
pub use calibrate::{calibrate, CalibrationResult, CalibrationSettings};
pub use cms::{craig_bampton, craig_bampton_on, CmsModel};
pub use data::TorsoData;
pub use error::{Result, TorsoError};
pub use modal::{
    modal_analysis, modal_analysis_on, modal_report, modal_report_on, ModalAnalysis, ModalReport,
};
pub use params::{Group, Plane, Scales};
pub use response::{torso_frf, TorsoFrf};
pub use support::{Seat, Support, SupportParams};
pub use system::{seated_system, seated_system_on};

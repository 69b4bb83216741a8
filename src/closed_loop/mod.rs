//! Closed pilot-vehicle loop (issue 8; paper sections 2.4-2.5 and 3.3): the pilot model
//! (any `biopilot-lti/1` file: cockpit accelerations -> inceptor rotations) coupled with the
//! SA330 Puma, in time (nonlinear vehicle, `sim`, `scenario`) and linearized (`linear`:
//! closed loop, loop-at-a-time margins, root locus; `mimo`: characteristic loci of the
//! cyclic pair; issue 15: `loop_model`, `verdict`, `pao_analysis`: the verdict from the
//! closed-loop eigenvalues and every crossing over the whole band, Nyquist count checked by
//! eigenvalue continuation; `population`: the same over a sampled pilot population). See
//! docs/closed_loop.md.
pub mod error;
pub mod linear;
pub mod loop_model;
pub mod mimo;
pub mod pao_analysis;
pub mod pilot;
pub mod population;
pub mod population_plot;
pub mod rotor_frames;
pub mod rotor_frames_plot;
pub mod scenario;
pub mod sim;
pub mod verdict;

/// The gearing ramp and the hover hold act on the vehicle's inputs, so they live with the
/// vehicle's stepping core (`vehicle::core`); re-exported here where the loop uses them.
pub use crate::vehicle::gearing_ramp::GearingRamp;
pub use crate::vehicle::hold::Hold;
pub use error::{ClosedLoopError, Result};
pub use linear::{
    axis_loop, axis_margin, closed_loop, track_mode, AxisMargin, Gearing, LocusPoint,
};
pub use loop_model::{LoopModel, Ray};
pub use pao_analysis::{analyze, AnalysisOptions, PaoAnalysis, RayMargin};
pub use pilot::{DiscretePilot, VEHICLE_INPUTS, VEHICLE_OUTPUTS};
pub use scenario::{run, to_csv, Scenario, TimeHistory};
pub use sim::{ClosedLoop, LoopSettings, Sample, TrimmedVehicle, DEFAULT_TRAVEL};
pub use verdict::{Verdict, VerdictKind};

/// The embedded hover linearization of the Puma (`data/puma/puma_hover_lti.json`, gearing 1,
/// SCAS on), used when no vehicle file is given.
pub const DEFAULT_VEHICLE_JSON: &str = include_str!("../../data/puma/puma_hover_lti.json");
pub const DEFAULT_VEHICLE_PATH: &str = "data/puma/puma_hover_lti.json";

/// The default vehicle model, parsed.
pub fn default_vehicle() -> Result<crate::model_file::ModelFile> {
    crate::model_file::ModelFile::from_json_str(DEFAULT_VEHICLE_JSON, DEFAULT_VEHICLE_PATH)
        .map_err(|e| ClosedLoopError::Model(e.to_string()))
}

/// The default pilot: the model `pilot_node` embeds (follows it when it is replaced).
pub fn default_pilot() -> crate::model_file::ModelFile {
    crate::pilot::default_model::load()
}

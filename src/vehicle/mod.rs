//! Nonlinear SA330 Puma vehicle model (issues 7, 14): rigid + elastic airframe,
//! articulated 4-blade rotor with blade-element aerodynamics, unsteady lift and
//! dynamic inflow, the rotor speed as a degree of freedom on an elastic drive train
//! with engines and governor, tail rotor geared to it, fuselage and empennage,
//! servos, SCAS, controls; trim, linearization and quasi-static derivatives.
//! See docs/puma.md.
pub mod airfoil;
pub mod airframe;
pub mod controls;
pub mod core;
pub mod derivatives;
pub mod dynamics;
pub mod error;
pub mod excitation;
pub mod fuselage;
pub mod gearing_ramp;
pub mod hold;
pub mod inflow;
pub mod integrator;
pub mod layout;
pub mod linearize;
pub mod mbc;
pub mod params;
pub mod rotor;
pub mod scas;
pub mod servo;
pub mod tail_rotor;
pub mod trim;
pub mod unsteady;

pub use controls::{Inceptors, Swashplate};
pub use derivatives::{derivatives, derivatives_of, Derivatives};
pub use dynamics::{Model, Outputs};
pub use error::{Result, VehicleError};
pub use integrator::Rk4;
pub use linearize::{linearize, model_file, LinearizeOptions};
pub use params::{InflowModel, Params, RotationSense};
pub use trim::{
    flight_123_target, quasi_static_accelerations, research_puma, rotor_trim, trim, trim_with,
    RotorTrim, RotorTrimTarget, Trim, TrimOptions,
};

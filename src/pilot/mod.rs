//! Biomechanical pilot model components (paper sec. 2): torso, upper limbs,
//! muscles, inceptors.
pub mod arm;
pub mod arms;
pub mod coupled;
pub mod default_model;
pub mod inceptor;
pub mod muscle;
pub mod torso;

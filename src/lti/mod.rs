//! Linear time-invariant systems: models, analysis, discretization,
//! interconnection and reduction. Dense linear algebra on faer.
pub mod at_step;
pub mod balanced;
mod dense;
pub mod discretize;
pub mod eig;
pub mod error;
pub mod expm;
pub mod freq_response;
pub mod hessenberg;
pub mod interconnect;
pub mod lyapunov;
mod margin_grid;
pub mod margins;
pub mod modal;
pub mod modal_form;
pub mod nyquist;
pub mod pole_residue;
pub mod poles;
pub mod port;
pub mod reduce;
pub mod root_locus;
pub mod second_order;
pub mod small_complex;
pub mod split;
pub mod state_space;
pub mod step_kernel;

pub use balanced::{balanced_truncation, balanced_truncation_split};
pub use discretize::{discretize, Discretization};
pub use error::{LtiError, Result};
pub use expm::expm;
pub use freq_response::{
    channels, dc_gain, freq_response, ChannelResponse, FrequencyResponse, FrfEvaluator,
};
pub use interconnect::{connect, feedback, parallel, series, FeedbackSign, SeriesOutputs};
pub use lyapunov::{lyapunov, psd_factor};
pub use margin_grid::model_loop_margins;
pub use margins::{loop_margins, LoopMargins, LoopSign, MarginGrid};
pub use modal::{modal_truncation, modal_truncation_with, StaticCorrection};
pub use poles::{is_stable, poles, Pole};
pub use port::Port;
pub use reduce::{
    gramian_factors, hankel_singular_values, OrderSelection, Reduction, ReductionMethod,
    ReductionSummary,
};
pub use second_order::{from_second_order, Kinematic, SecondOrderOutput};
pub use split::{stable_unstable_split, AdditiveSplit};
pub use state_space::{StateSpace, TimeDomain};

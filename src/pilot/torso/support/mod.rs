//! Trunk support: what holds the seated torso up besides the buttocks.
//!
//! The paper's torso (Tables 1-2) is passive: nothing resists the fore-aft
//! rocking of the upper body, whose first sagittal mode is 0.27-0.29 Hz,
//! while seated people (Kitazaki & Griffin 1997, experiment column) have
//! 1.10 Hz. Two components are added, each a set of linear spring-dashpot
//! elements on scalar strains of the torso (like `elements.rs`):
//! - [`postural`]: the trunk's own active stiffness and damping (muscle
//!   tone) as sagittal-bending springs at the thoracic and lumbar joints,
//!   calibrated in code against the measured sagittal modes
//!   (`data/torso/postural.json`);
//! - [`seat`]: the cockpit seat, backrest contact (fore-aft and vertical
//!   over the lower thoracic and lumbar levels), lap belt and shoulder
//!   harness (`data/cockpit/seat.csv`, stated assumptions).
//!
//! [`Seat`] selects the configuration: `none` is the paper's passive model
//! (Tables 1-2 unchanged), `upright` adds postural stiffness only (the
//! measurement condition: upright, flat seat, no backrest), `cockpit` adds
//! the backrest and harness to it (the default).
//!
//! Every element is a relative strain between body points or between a
//! body point and the seat (the seat node carries backrest and harness
//! anchors rigidly), so a rigid motion with the seat strains none of them
//! and the seat influence R stays a rigid motion. Damping is explicit
//! (c per element) and added to the passive model's modal damping, which
//! is left as it is.
pub mod element;
pub mod postural;
pub mod seat;

use super::assembly::TorsoModel;
use super::error::{Result, TorsoError};

pub use postural::{
    calibrate_postural, stored_postural, PosturalCalibration, PosturalParams, PosturalSettings,
};
pub use seat::SeatParams;

pub(crate) use element::RawElement;
pub use element::{Seat, Support, SupportElement, SupportKind};

/// Everything the support elements read: the calibrated postural stiffness
/// and the cockpit seat's stated assumptions.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportParams {
    pub postural: PosturalParams,
    pub seat: SeatParams,
}

impl SupportParams {
    /// The committed `data/torso/postural.json` and `data/cockpit/seat.csv`.
    pub fn stored() -> Result<Self> {
        Ok(SupportParams {
            postural: stored_postural()?.params,
            seat: SeatParams::embedded()?,
        })
    }

    /// Similarity scaling for another subject (`pilot::coupled::subject`):
    /// lengths × `length` (x, z) and `width` (y), contact and strap springs
    /// like the buttocks (× mass/length², dampers × mass/length, same time
    /// constants), postural rotational springs like the passive bending
    /// springs (× mass²/length³).
    pub fn scaled(&self, length: f64, mass: f64, width: f64) -> Self {
        let k_axial = mass / (length * length);
        let mut s = self.clone();
        s.postural.thoracic_k *= k_axial * mass / length;
        s.postural.lumbar_k *= k_axial * mass / length;
        s.postural.hip_k *= k_axial * mass / length;
        s.seat = self.seat.scaled(length, width, k_axial);
        s
    }
}

impl Support {
    /// The elements of `seat` on `model` (elements outside the model's
    /// variant, e.g. lateral harness terms in the sagittal variant, are left out).
    pub fn build(model: &TorsoModel, seat: Seat, params: &SupportParams) -> Result<Self> {
        let mut raw = Vec::new();
        if seat != Seat::None {
            raw.extend(postural::elements(model, &params.postural)?);
        }
        if seat == Seat::Cockpit {
            raw.extend(seat::elements(model, &params.seat)?);
        }
        let mut elements = Vec::new();
        for e in raw {
            if !(e.k.is_finite() && e.k >= 0.0 && e.c.is_finite() && e.c >= 0.0) {
                return Err(TorsoError::Parameter(format!(
                    "support element {}: stiffness {} and damping {} must be finite and >= 0",
                    e.name, e.k, e.c
                )));
            }
            if let Some(row) = model.generalized_row(&e.terms)? {
                elements.push(SupportElement {
                    name: e.name,
                    kind: e.kind,
                    k: e.k,
                    c: e.c,
                    row,
                });
            }
        }
        Ok(Support { seat, elements })
    }
}

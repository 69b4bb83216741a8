//! The support's data: which seat configuration (`Seat`), the spring-dashpot elements on
//! generalized coordinates (`SupportElement`, `Support`) and their stiffness and damping
//! matrices. What builds them from a torso model is `support::postural`, `support::seat`
//! and `Support::build` (in `support`).
use faer::Mat;
use serde::{Deserialize, Serialize};

use crate::pilot::torso::error::{Result, TorsoError};

/// Which trunk support the seated torso has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Seat {
    /// The paper's passive torso: buttocks only (Tables 1-2).
    None,
    /// Postural (muscle) stiffness and damping of the trunk, flat seat,
    /// no backrest: Kitazaki & Griffin's measurement condition.
    Upright,
    /// Upright plus backrest contact, lap belt and shoulder harness.
    #[default]
    Cockpit,
}

impl Seat {
    pub const ALL: [Seat; 3] = [Seat::None, Seat::Upright, Seat::Cockpit];

    pub fn name(self) -> &'static str {
        match self {
            Seat::None => "none",
            Seat::Upright => "upright",
            Seat::Cockpit => "cockpit",
        }
    }
}

impl std::fmt::Display for Seat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Seat {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "none" => Ok(Seat::None),
            "upright" => Ok(Seat::Upright),
            "cockpit" => Ok(Seat::Cockpit),
            _ => Err(format!(
                "unknown seat '{s}': expected none, upright or cockpit"
            )),
        }
    }
}

/// What a support element represents.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SupportKind {
    /// Active trunk stiffness about a thoracic or lumbar joint.
    Postural,
    /// Backrest contact at a lumbar or lower thoracic level.
    Backrest,
    LapBelt,
    ShoulderHarness,
}

/// One spring-dashpot on a scalar strain ε = row · q (generalized coordinates).
#[derive(Debug, Clone)]
pub struct SupportElement {
    pub name: String,
    pub kind: SupportKind,
    /// Stiffness [N/m or N·m/rad] and damping [N·s/m or N·m·s/rad].
    pub k: f64,
    pub c: f64,
    pub row: Vec<f64>,
}

/// The support elements of one seat configuration on one torso model.
#[derive(Debug, Clone)]
pub struct Support {
    pub seat: Seat,
    pub elements: Vec<SupportElement>,
}

impl Support {
    /// No support: the passive torso.
    pub fn none() -> Self {
        Support {
            seat: Seat::None,
            elements: Vec::new(),
        }
    }

    fn assemble(&self, n: usize, coef: impl Fn(&SupportElement) -> f64) -> Result<Mat<f64>> {
        let mut m = Mat::<f64>::zeros(n, n);
        for e in &self.elements {
            if e.row.len() != n {
                return Err(TorsoError::Parameter(format!(
                    "support element {} has {} coordinates, the model {n}",
                    e.name,
                    e.row.len()
                )));
            }
            let v = coef(e);
            if v == 0.0 {
                continue;
            }
            let nz: Vec<(usize, f64)> = e
                .row
                .iter()
                .enumerate()
                .filter(|(_, r)| **r != 0.0)
                .map(|(i, r)| (i, *r))
                .collect();
            for (i, ri) in &nz {
                for (j, rj) in &nz {
                    m[(*i, *j)] += v * ri * rj;
                }
            }
        }
        Ok(m)
    }

    /// Stiffness over the `n` generalized coordinates: Σ k rowᵀ row.
    pub fn stiffness(&self, n: usize) -> Result<Mat<f64>> {
        self.assemble(n, |e| e.k)
    }

    /// Damping over the `n` generalized coordinates: Σ c rowᵀ row.
    pub fn damping(&self, n: usize) -> Result<Mat<f64>> {
        self.assemble(n, |e| e.c)
    }
}

/// An element before it is mapped onto a model's coordinates.
pub(crate) struct RawElement {
    pub name: String,
    pub kind: SupportKind,
    pub k: f64,
    pub c: f64,
    pub terms: Vec<(usize, f64)>,
}

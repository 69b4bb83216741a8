//! Model-order reduction: shared types (order selection, result with error
//! bound), controllability/observability Gramians and Hankel singular values.
//! The algorithms live in `balanced.rs` (balanced truncation) and `modal.rs`
//! (modal truncation).
use std::fmt;

use faer::Mat;
use serde::Serialize;

use super::error::{LtiError, Result};
use super::lyapunov::{lyapunov_prechecked, psd_factor};
use super::poles::{is_stable, poles, stability_abscissa};
use super::port::Port;
use super::state_space::StateSpace;

/// How the reduced order is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum OrderSelection {
    /// Keep exactly this many states (modal truncation may round up by one
    /// to keep a complex pair together; the result says so in `notes`).
    Order(usize),
    /// Keep the smallest order whose a-priori H∞ error bound is ≤ this.
    /// Balanced truncation: 2·Σ of the discarded Hankel singular values.
    /// Modal truncation: the per-mode bound documented in `modal.rs`
    /// (reported as `Reduction::error_bound`).
    Tolerance(f64),
}

/// Which algorithm produced a [`Reduction`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReductionMethod {
    /// Square-root balanced truncation (D kept).
    BalancedTruncation,
    /// Balanced truncation of the stable part; `unstable_states` states
    /// (poles with Re λ ≥ -α) kept exactly.
    BalancedTruncationSplit { unstable_states: usize },
    /// Modal truncation keeping the slowest modes; `dc_matched` when the
    /// discarded modes' static gain was added to D.
    ModalTruncation { dc_matched: bool },
}

impl fmt::Display for ReductionMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReductionMethod::BalancedTruncation => f.write_str("balanced truncation"),
            ReductionMethod::BalancedTruncationSplit { unstable_states } => write!(
                f,
                "balanced truncation of the stable part ({unstable_states} unstable states kept)"
            ),
            ReductionMethod::ModalTruncation { dc_matched: true } => {
                f.write_str("modal truncation (DC gain matched)")
            }
            ReductionMethod::ModalTruncation { dc_matched: false } => {
                f.write_str("modal truncation")
            }
        }
    }
}

/// A reduced model with the data needed to judge it.
#[derive(Debug, Clone)]
pub struct Reduction {
    /// The reduced model: same ports and time domain, states `x0..`.
    pub model: StateSpace,
    /// Its number of states.
    pub order: usize,
    /// States of the model that was reduced.
    pub original_order: usize,
    pub method: ReductionMethod,
    /// Hankel singular values of the original model, non-increasing (empty
    /// when they could not be computed, e.g. an unstable model in modal truncation).
    pub hankel_singular_values: Vec<f64>,
    /// A-priori bound on sup_ω σ_max(G(jω) - G_r(jω)); `None` when no
    /// bound is available (a discarded mode is not stable).
    pub error_bound: Option<f64>,
    /// Decisions the caller should know about (order rounded up or capped).
    pub notes: Vec<String>,
}

/// Serializable digest of a [`Reduction`] (everything but the model matrices).
#[derive(Debug, Clone, Serialize)]
pub struct ReductionSummary {
    pub method: ReductionMethod,
    pub original_order: usize,
    pub order: usize,
    pub hankel_singular_values: Vec<f64>,
    pub error_bound: Option<f64>,
    pub inputs: Vec<Port>,
    pub outputs: Vec<Port>,
    pub notes: Vec<String>,
}

impl Reduction {
    pub fn summary(&self) -> ReductionSummary {
        ReductionSummary {
            method: self.method,
            original_order: self.original_order,
            order: self.order,
            hankel_singular_values: self.hankel_singular_values.clone(),
            error_bound: self.error_bound,
            inputs: self.model.inputs().to_vec(),
            outputs: self.model.outputs().to_vec(),
            notes: self.notes.clone(),
        }
    }
}

/// Errors unless `sys` is continuous.
pub(crate) fn require_continuous(sys: &StateSpace, what: &str) -> Result<()> {
    if sys.is_continuous() {
        Ok(())
    } else {
        Err(LtiError::TimeDomain(format!(
            "{what} is implemented for continuous models only"
        )))
    }
}

/// Errors with [`LtiError::Unstable`] unless every pole has Re < 0.
pub(crate) fn require_stable(sys: &StateSpace, what: &str) -> Result<()> {
    if is_stable(sys)? {
        return Ok(());
    }
    let p = poles(sys)?;
    Err(LtiError::Unstable(format!(
        "{what} needs an asymptotically stable model; the largest pole real part is {:.6e}",
        stability_abscissa(sys, &p)
    )))
}

/// Checks a tolerance argument.
pub(crate) fn check_tolerance(tol: f64) -> Result<()> {
    if tol.is_finite() && tol >= 0.0 {
        Ok(())
    } else {
        Err(LtiError::InvalidArgument(format!(
            "reduction tolerance must be finite and ≥ 0, got {tol}"
        )))
    }
}

/// Square-root factors (Lc, Lo) of the Gramians of a stable continuous model:
/// P = Lc Lcᵀ with A P + P Aᵀ + B Bᵀ = 0, Q = Lo Loᵀ with Aᵀ Q + Q A + Cᵀ C = 0.
pub fn gramian_factors(sys: &StateSpace) -> Result<(Mat<f64>, Mat<f64>)> {
    require_continuous(sys, "Gramian computation")?;
    require_stable(sys, "Gramian computation")?;
    let (a, b, c) = (sys.a(), sys.b(), sys.c());
    let at = a.transpose().to_owned();
    // Stability was checked above; B Bᵀ and Cᵀ C are symmetric by construction.
    let p = lyapunov_prechecked(a, &(b * b.transpose()))?;
    let q = lyapunov_prechecked(&at, &(c.transpose() * c))?;
    Ok((psd_factor(&p)?, psd_factor(&q)?))
}

/// Hankel singular values σ_i = √λ_i(PQ), non-increasing, as the singular
/// values of Loᵀ Lc (Laub, Heath, Paige & Ward, IEEE TAC 32(2), 1987).
/// Stable continuous models only.
pub fn hankel_singular_values(sys: &StateSpace) -> Result<Vec<f64>> {
    let (lc, lo) = gramian_factors(sys)?;
    singular_values(&(lo.transpose() * &lc))
}

pub(crate) fn singular_values(m: &Mat<f64>) -> Result<Vec<f64>> {
    if m.nrows() == 0 || m.ncols() == 0 {
        return Ok(Vec::new());
    }
    let s = m
        .singular_values()
        .map_err(|e| LtiError::Numerical(format!("SVD: {e:?}")))?;
    Ok(s)
}

/// Names `x0..x{n-1}` for the states of a reduced model.
pub(crate) fn reduced_state_names(n: usize) -> Vec<String> {
    (0..n).map(|i| format!("x{i}")).collect()
}

/// 2·Σ_{i ≥ r} σ_i: the balanced-truncation H∞ bound for keeping r states
/// (Enns 1984; Glover 1984).
pub(crate) fn tail_bound(hsv: &[f64], r: usize) -> f64 {
    2.0 * hsv.iter().skip(r).sum::<f64>()
}

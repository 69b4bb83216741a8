//! Stability margins of a SISO loop L(jω), from frequency-response samples or a model.
//!
//! # Conventions
//! - `LoopSign::Negative` (default): the loop closes as 1 + L = 0 (u = r - L y). The critical
//!   point is L = -1.
//! - `LoopSign::Positive`: the loop closes as 1 - L = 0 (u = r + L y), the usual way of
//!   writing a pilot-vehicle / biodynamic-feedthrough loop; the critical point is L = +1.
//!   Internally the margins are those of L' = -L in the negative convention, so every
//!   statement below holds with L replaced by L'.
//! - Phase crossover: ∠L' ≡ -180° (mod 360°). Gain margin there: GM = 1/|L'| (> 1 means the
//!   gain may grow by that factor). A sample exactly at f = 0 with L' real negative is a phase
//!   crossover at 0 Hz (a closed-loop real pole passing through s = 0, or z = 1).
//! - Gain crossover: |L'| = 1. Phase margin there: PM = 180° + ∠L', wrapped to (-180°, 180°].
//! - Every crossover found is reported. `gain_margin` is the one nearest 0 dB (smallest
//!   |20 log10 GM|) and `phase_margin_deg` the one smallest in absolute value (the MATLAB
//!   `margin` choice); `critical_gain` is k* = min GM, the smallest k > 0 for which
//!   1 + k L'(jω) = 0 on the imaginary axis: starting from an open-loop-stable loop at k = 0,
//!   the gain at which the closed loop first reaches the stability boundary, at
//!   `critical_freq_hz`.
//! - `delay_margin_s`: the smallest extra pure delay that brings a gain crossover onto the
//!   critical point, min over crossovers of (PM mod 360°)/(360° f). Meaningful only when the
//!   nominal closed loop is stable.
//! - A margin that does not exist (no crossover of that kind: infinite margin) is `None`
//!   (JSON null); no field is ever NaN or infinite.
//!
//! # Sampled path and its assumption
//! [`loop_margins`] finds crossovers between consecutive samples (strictly increasing
//! frequencies) and interpolates linearly in log-frequency (phase unwrapped, log-magnitude).
//! It assumes the samples are dense enough that the phase moves less than 180° between
//! neighbours. [`super::margin_grid::model_loop_margins`] builds such a grid from the model and then refines each
//! crossover on the model itself (see `margin_grid`).
use faer::c64;
use serde::{Deserialize, Serialize};

use super::error::{LtiError, Result};
use super::freq_response::unwrapped_phase_deg;

/// How the loop is closed: 1 + L = 0 (`Negative`) or 1 - L = 0 (`Positive`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoopSign {
    #[default]
    Negative,
    Positive,
}

impl LoopSign {
    /// L' = factor · L is the loop in the negative-feedback convention.
    pub(crate) fn factor(self) -> f64 {
        match self {
            LoopSign::Negative => 1.0,
            LoopSign::Positive => -1.0,
        }
    }
}

/// Margins of one loop; see the module documentation for every definition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopMargins {
    pub convention: LoopSign,
    /// 1/|L'| at the phase crossover nearest 0 dB; `None` without phase crossover.
    pub gain_margin: Option<f64>,
    pub gain_margin_db: Option<f64>,
    pub gain_margin_freq_hz: Option<f64>,
    /// 180° + ∠L' at the gain crossover with the smallest |PM|; `None` without gain crossover.
    pub phase_margin_deg: Option<f64>,
    pub phase_margin_freq_hz: Option<f64>,
    /// Smallest added delay, s, that destabilises (see module doc).
    pub delay_margin_s: Option<f64>,
    /// k* = min over phase crossovers of 1/|L'|.
    pub critical_gain: Option<f64>,
    pub critical_freq_hz: Option<f64>,
    /// Every phase crossover, ascending, with its gain margin 1/|L'| in `gain_margins`.
    pub phase_crossover_hz: Vec<f64>,
    pub gain_margins: Vec<f64>,
    /// Every gain crossover, ascending, with its phase margin in `phase_margins_deg`.
    pub gain_crossover_hz: Vec<f64>,
    pub phase_margins_deg: Vec<f64>,
}

/// A crossover: frequency, |L'| and ∠L' (degrees) there.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Crossing {
    pub f_hz: f64,
    pub magnitude: f64,
    pub phase_deg: f64,
}

/// Which condition a bracket is about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Kind {
    /// |L'| = 1.
    Gain,
    /// ∠L' = target (an odd multiple of 180°).
    Phase { target_deg: f64 },
}

/// A crossover located between samples `lo` and `hi` (`lo == hi`: exactly at a sample),
/// with its interpolated estimate.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bracket {
    pub kind: Kind,
    pub lo: usize,
    pub hi: usize,
    pub estimate: Crossing,
}

/// Values this close to a crossing condition count as on it (degrees, and natural log of
/// |L'|): absorbs the round-off in e.g. arg of a real negative L(0).
const PHASE_SNAP_DEG: f64 = 1e-9;
const LOG_MAG_SNAP: f64 = 1e-12;

/// Margins from samples of L at `freqs_hz` (strictly increasing, finite, ≥ 0, at least 2).
pub fn loop_margins(freqs_hz: &[f64], l: &[c64], sign: LoopSign) -> Result<LoopMargins> {
    check_samples(freqs_hz, l)?;
    let lp: Vec<c64> = l.iter().map(|v| v * sign.factor()).collect();
    let brackets = find_brackets(freqs_hz, &lp);
    let crossings: Vec<(Kind, Crossing)> = brackets.iter().map(|b| (b.kind, b.estimate)).collect();
    Ok(summarize(sign, &crossings))
}

/// Frequency grid for [`super::margin_grid::model_loop_margins`]. Unset ends are chosen from the poles and
/// extended until the response is asymptotic (power law) with no crossover beyond.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginGrid {
    pub f_min_hz: Option<f64>,
    /// For a discrete model at most the Nyquist frequency (the default end).
    pub f_max_hz: Option<f64>,
    pub points_per_decade: usize,
}

impl Default for MarginGrid {
    fn default() -> Self {
        MarginGrid {
            f_min_hz: None,
            f_max_hz: None,
            points_per_decade: 200,
        }
    }
}

fn check_samples(freqs_hz: &[f64], l: &[c64]) -> Result<()> {
    if freqs_hz.len() != l.len() {
        return Err(LtiError::Dimension {
            what: "loop samples".into(),
            expected: format!("{} values (one per frequency)", freqs_hz.len()),
            found: format!("{} values", l.len()),
        });
    }
    if freqs_hz.len() < 2 {
        return Err(LtiError::InvalidArgument(
            "margins need at least two frequency samples".into(),
        ));
    }
    for (k, &f) in freqs_hz.iter().enumerate() {
        if !f.is_finite() || f < 0.0 {
            return Err(LtiError::InvalidArgument(format!(
                "frequency {k} is {f}: frequencies must be finite and non-negative"
            )));
        }
        if k > 0 && f <= freqs_hz[k - 1] {
            return Err(LtiError::InvalidArgument(format!(
                "frequencies must be strictly increasing: f[{k}] = {f} after f[{}] = {}",
                k - 1,
                freqs_hz[k - 1]
            )));
        }
        if !(l[k].re.is_finite() && l[k].im.is_finite()) {
            return Err(LtiError::NonFinite {
                what: "loop samples".into(),
                row: k,
                col: 0,
            });
        }
    }
    Ok(())
}

/// Wraps an angle in degrees to (-180, 180].
pub(crate) fn wrap180(x: f64) -> f64 {
    x - 360.0 * ((x - 180.0) / 360.0).ceil()
}

/// Interpolates between two frequencies: in log f when both are positive.
fn lerp_freq(f0: f64, f1: f64, t: f64) -> f64 {
    if f0 > 0.0 {
        (f0.ln() + t * (f1.ln() - f0.ln())).exp()
    } else {
        f0 + t * (f1 - f0)
    }
}

fn lerp_mag(m0: f64, m1: f64, t: f64) -> f64 {
    if m0 > 0.0 && m1 > 0.0 {
        (m0.ln() + t * (m1.ln() - m0.ln())).exp()
    } else {
        m0 + t * (m1 - m0)
    }
}

/// Every crossover of L' (negative convention) between or at the samples, by frequency.
pub(crate) fn find_brackets(freqs: &[f64], lp: &[c64]) -> Vec<Bracket> {
    let n = freqs.len();
    let mag: Vec<f64> = lp.iter().map(|v| v.norm()).collect();
    let mut phase = unwrapped_phase_deg(lp);
    // Snap phases lying on a -180° line onto it exactly.
    let on_line: Vec<bool> = phase
        .iter()
        .zip(&mag)
        .map(|(p, &m)| m > 0.0 && wrap180(p + 180.0).abs() <= PHASE_SNAP_DEG)
        .collect();
    for k in 0..n {
        if on_line[k] {
            phase[k] -= wrap180(phase[k] + 180.0);
        }
    }
    let mut g: Vec<f64> = mag.iter().map(|m| m.ln()).collect();
    for v in &mut g {
        if v.abs() <= LOG_MAG_SNAP {
            *v = 0.0;
        }
    }
    let at = |k: usize, kind: Kind| Bracket {
        kind,
        lo: k,
        hi: k,
        estimate: Crossing {
            f_hz: freqs[k],
            magnitude: mag[k],
            phase_deg: phase[k],
        },
    };
    let mut out = Vec::new();
    for k in 0..n {
        // Exactly-on samples; a run of them (constant phase or gain) counts once.
        if on_line[k] && (k == 0 || !on_line[k - 1]) {
            out.push(at(
                k,
                Kind::Phase {
                    target_deg: phase[k],
                },
            ));
        }
        if g[k] == 0.0 && (k == 0 || g[k - 1] != 0.0) {
            out.push(at(k, Kind::Gain));
        }
        if k + 1 == n {
            break;
        }
        let interval = |t: f64, kind: Kind| Bracket {
            kind,
            lo: k,
            hi: k + 1,
            estimate: Crossing {
                f_hz: lerp_freq(freqs[k], freqs[k + 1], t),
                magnitude: lerp_mag(mag[k], mag[k + 1], t),
                phase_deg: phase[k] + t * (phase[k + 1] - phase[k]),
            },
        };
        // Gain crossing strictly inside the interval.
        if g[k] * g[k + 1] < 0.0 {
            let t = if g[k].is_finite() && g[k + 1].is_finite() {
                g[k] / (g[k] - g[k + 1])
            } else {
                (1.0 - mag[k]) / (mag[k + 1] - mag[k])
            };
            let mut b = interval(t, Kind::Gain);
            b.estimate.magnitude = 1.0;
            out.push(b);
        }
        // Phase lines -180 + 360 j strictly between the two (snapped) phases.
        if mag[k] > 0.0 && mag[k + 1] > 0.0 {
            let (p0, p1) = (phase[k], phase[k + 1]);
            let (lo, hi) = (p0.min(p1), p0.max(p1));
            let j0 = ((lo + 180.0) / 360.0).floor() as i64 + 1;
            let j1 = ((hi + 180.0) / 360.0).ceil() as i64 - 1;
            for j in j0..=j1 {
                let c = -180.0 + 360.0 * j as f64;
                let t = (c - p0) / (p1 - p0);
                let mut b = interval(t, Kind::Phase { target_deg: c });
                b.estimate.phase_deg = c;
                out.push(b);
            }
        }
    }
    out.sort_by(|a, b| a.estimate.f_hz.total_cmp(&b.estimate.f_hz));
    out
}

/// Builds the report from crossovers of L' (negative convention).
pub(crate) fn summarize(sign: LoopSign, crossings: &[(Kind, Crossing)]) -> LoopMargins {
    let mut phase_x: Vec<(f64, f64)> = Vec::new(); // (f, GM)
    let mut gain_x: Vec<(f64, f64)> = Vec::new(); // (f, PM)
    for (kind, c) in crossings {
        match kind {
            // |L'| = 0 at a "phase crossover" means no finite gain reaches -1: skip it.
            Kind::Phase { .. } => {
                let gm = 1.0 / c.magnitude;
                if gm.is_finite() && gm > 0.0 {
                    phase_x.push((c.f_hz, gm));
                }
            }
            Kind::Gain => gain_x.push((c.f_hz, wrap180(180.0 + c.phase_deg))),
        }
    }
    phase_x.sort_by(|a, b| a.0.total_cmp(&b.0));
    gain_x.sort_by(|a, b| a.0.total_cmp(&b.0));
    let nearest_0db = phase_x
        .iter()
        .min_by(|a, b| a.1.ln().abs().total_cmp(&b.1.ln().abs()));
    let critical = phase_x.iter().min_by(|a, b| a.1.total_cmp(&b.1));
    let smallest_pm = gain_x.iter().min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
    let delay = gain_x
        .iter()
        .filter(|(f, _)| *f > 0.0)
        .map(|(f, pm)| pm.rem_euclid(360.0) / (360.0 * f))
        .min_by(f64::total_cmp);
    LoopMargins {
        convention: sign,
        gain_margin: nearest_0db.map(|x| x.1),
        gain_margin_db: nearest_0db.map(|x| 20.0 * x.1.log10()),
        gain_margin_freq_hz: nearest_0db.map(|x| x.0),
        phase_margin_deg: smallest_pm.map(|x| x.1),
        phase_margin_freq_hz: smallest_pm.map(|x| x.0),
        delay_margin_s: delay,
        critical_gain: critical.map(|x| x.1),
        critical_freq_hz: critical.map(|x| x.0),
        phase_crossover_hz: phase_x.iter().map(|x| x.0).collect(),
        gain_margins: phase_x.iter().map(|x| x.1).collect(),
        gain_crossover_hz: gain_x.iter().map(|x| x.0).collect(),
        phase_margins_deg: gain_x.iter().map(|x| x.1).collect(),
    }
}

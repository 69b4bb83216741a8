//! The reduced-order pilot model that `pilot_node` runs: the full linear
//! pilot reduced by balanced truncation to the smallest order whose FRF stays
//! within a relative error of the full model's on every channel.
//!
//! Error of a channel (output i, input j) over the band F:
//!   e_ij = max_{f∈F} |G_ij(f) − Gr_ij(f)| / max_{f∈F} |G_ij(f)|,
//! i.e. the error relative to the channel's own peak in the band. A pointwise
//! relative error |G − Gr|/|G| is not used because several cross channels
//! pass through (near-)zeros where it is meaningless; the peak-normalised
//! form still bounds every channel separately (a small channel is held to
//! its own scale, not to the largest channel's).
//!
//! The balanced realization is computed once (square-root method,
//! `lti::balanced_truncation` at the numerical minimal order); truncating it
//! to its leading r states is the order-r balanced truncation.
use faer::Mat;
use serde::Serialize;
use serde_json::json;

use super::assembly::{pilot_model, FullPilot, PilotOptions};
use super::error::{CoupledError, Result};
use crate::lti::{
    balanced_truncation, balanced_truncation_split, freq_response, FrequencyResponse, LtiError,
    OrderSelection, StateSpace, TimeDomain,
};
use crate::model_file::ModelFile;
use crate::pilot::arms::ArmsConfig;

/// Band and tolerance of the order selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuildOptions {
    pub pilot: PilotOptions,
    /// Relative FRF error allowed on every channel (0.01 = 1 %).
    pub tolerance: f64,
    pub band_hz: (f64, f64),
    /// Log-spaced frequencies in the band at which the error is evaluated.
    pub n_freqs: usize,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            pilot: PilotOptions::default(),
            tolerance: 0.01,
            band_hz: (0.1, 15.0),
            n_freqs: 300,
        }
    }
}

/// Error of one channel (definition in the module docs).
#[derive(Debug, Clone, Serialize)]
pub struct ChannelError {
    pub output: String,
    pub input: String,
    pub relative_error: f64,
    pub peak_magnitude: f64,
}

/// The reduced model with its provenance.
#[derive(Debug, Clone)]
pub struct BuiltModel {
    pub file: ModelFile,
    pub full: FullPilot,
    pub order: usize,
    pub channel_errors: Vec<ChannelError>,
    pub max_error: f64,
}

/// Log-spaced frequencies over `band` (n ≥ 2).
pub fn band_frequencies(band: (f64, f64), n: usize) -> Result<Vec<f64>> {
    let (lo, hi) = band;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo && n >= 2) {
        return Err(CoupledError::Model(format!(
            "error band must satisfy 0 < lo < hi with >= 2 points, got {lo}-{hi} Hz, {n}"
        )));
    }
    let r = (hi / lo).ln();
    Ok((0..n)
        .map(|k| lo * (r * k as f64 / (n - 1) as f64).exp())
        .collect())
}

/// Per-channel peak-normalised errors of `gr` against `g`.
pub fn channel_errors(
    sys: &StateSpace,
    g: &FrequencyResponse,
    gr: &FrequencyResponse,
    nf: usize,
) -> Vec<ChannelError> {
    let mut out = Vec::new();
    for (j, inp) in sys.inputs().iter().enumerate() {
        for (i, o) in sys.outputs().iter().enumerate() {
            let peak = (0..nf).map(|k| g.value(k, i, j).norm()).fold(0.0, f64::max);
            let diff = (0..nf)
                .map(|k| (g.value(k, i, j) - gr.value(k, i, j)).norm())
                .fold(0.0, f64::max);
            out.push(ChannelError {
                output: o.name.clone(),
                input: inp.name.clone(),
                relative_error: if peak > 0.0 { diff / peak } else { diff },
                peak_magnitude: peak,
            });
        }
    }
    out
}

/// Leading r states of a balanced realization.
fn truncate(bal: &StateSpace, r: usize) -> Result<StateSpace> {
    let (a, b, c) = (bal.a(), bal.b(), bal.c());
    Ok(StateSpace::new(
        Mat::from_fn(r, r, |i, j| a[(i, j)]),
        Mat::from_fn(r, b.ncols(), |i, j| b[(i, j)]),
        Mat::from_fn(c.nrows(), r, |i, j| c[(i, j)]),
        bal.d().clone(),
        bal.inputs().to_vec(),
        bal.outputs().to_vec(),
        TimeDomain::Continuous,
    )?
    .with_state_names((1..=r).map(|k| format!("xb{k}")).collect())?)
}

/// Builds, reduces and describes the pilot model; `progress` receives one
/// line per stage.
pub fn build_reduced(
    opts: &BuildOptions,
    cfg: &ArmsConfig,
    progress: &mut dyn FnMut(&str),
) -> Result<BuiltModel> {
    if !(opts.tolerance.is_finite() && opts.tolerance > 0.0) {
        return Err(CoupledError::Model(format!(
            "tolerance must be > 0, got {}",
            opts.tolerance
        )));
    }
    let freqs = band_frequencies(opts.band_hz, opts.n_freqs)?;
    progress("assembling torso CMS and both arms (static optimization, linearization)");
    let full = pilot_model(&opts.pilot, cfg)?;
    let n = full.ss.n_states();
    progress(&format!("full linear model: {n} states; balancing"));
    let bal = match balanced_truncation(&full.ss, OrderSelection::Tolerance(0.0)) {
        Ok(r) => r,
        Err(LtiError::Unstable(_)) => {
            balanced_truncation_split(&full.ss, OrderSelection::Tolerance(0.0))?
        }
        Err(e) => return Err(e.into()),
    };
    let g = freq_response(&full.ss, &freqs)?;
    let mut chosen = None;
    for r in 1..=bal.order {
        let red = truncate(&bal.model, r)?;
        let gr = freq_response(&red, &freqs)?;
        let errs = channel_errors(&full.ss, &g, &gr, freqs.len());
        let worst = errs.iter().map(|e| e.relative_error).fold(0.0, f64::max);
        if worst <= opts.tolerance {
            progress(&format!(
                "order {r}: worst channel error {:.3} % <= {:.3} %",
                100.0 * worst,
                100.0 * opts.tolerance
            ));
            chosen = Some((r, red, errs, worst));
            break;
        }
    }
    let (order, model, errs, worst) = chosen.ok_or_else(|| {
        CoupledError::Model(format!(
            "no balanced truncation up to order {} meets {} % on every channel",
            bal.order,
            100.0 * opts.tolerance
        ))
    })?;
    let p = &opts.pilot;
    let s = &cfg.subject;
    let name = format!("pilot-full-{}-{:.0}", p.task.name(), p.collective * 100.0);
    let mut file = ModelFile::new(
        &name,
        format!(
            "Reduced full pilot (torso CMS + both arms, {:?} coupling, seat {}; task {}, collective {:.0} %): \
             seat accelerations (REP 103, m/s^2 and rad/s^2 about the seat reference point, \
             perturbation from trim) to collective, cyclic_longitudinal, cyclic_lateral lever \
             rotations relative to the cockpit [rad]. Balanced truncation {n} -> {order} states.",
            p.coupling,
            p.seat,
            p.task.name(),
            p.collective * 100.0
        ),
        model,
    );
    file.metadata = json!({
        "subject": {
            "age_years": s.age_years,
            "sex": if s.male { "male" } else { "female" },
            "stature_m": s.stature_m,
            "bmi": s.bmi,
            "body_mass_kg": s.body_mass(),
        },
        "task": p.task.name(),
        "collective": p.collective,
        "coupling": p.coupling,
        "seat": p.seat,
        "source": format!("biopilot {} (pilot::coupled::build)", env!("CARGO_PKG_VERSION")),
        "full_order": n,
        "order": order,
        "reduction": bal.method.to_string(),
        "hankel_singular_values": bal.hankel_singular_values,
        "error_definition": "per channel: max_f |G - Gr| / max_f |G| over log-spaced band frequencies",
        "error_band_hz": [opts.band_hz.0, opts.band_hz.1],
        "error_frequencies": opts.n_freqs,
        "tolerance": opts.tolerance,
        "max_relative_error": worst,
        "channel_errors": errs,
    });
    Ok(BuiltModel {
        file,
        full,
        order,
        channel_errors: errs,
        max_error: worst,
    })
}

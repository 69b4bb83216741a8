//! PAO-margin monitor (issue 8): margins of the pilot-vehicle loop computed off the step
//! thread, as `biopilot_msgs/PaoMargin` entries and a diagnostic level.
//!
//! (a) From a vehicle model: `model_entries` runs `closed_loop::axis_margin` (loop at a
//!     time) and, when the pilot has both cyclic outputs, the characteristic-loci MIMO margin;
//!     confidence 1.
//! (b) Online, from the node's own signals (`OnlineEstimator`). Closed-loop identifiability
//!     forbids the naive estimate: in the loop the published deflection is theta = P a, a
//!     deterministic function of the measured acceleration, so the cross-spectral estimate of
//!     a/theta returns 1/P whatever the vehicle. The estimator therefore uses the node's
//!     probing dither r (a small known pseudo-random signal added to the output, recorded in
//!     the tap) as the instrument: with theta' = theta_p + r the published output and
//!     theta_p = P a the pilot part, theta_p = L theta' where L = P V G is the loop seen from
//!     the node's output, and r is uncorrelated with every other disturbance, so
//!     L(f) = S_{r theta_p}(f) / S_{r theta'}(f) (Welch, Hann windows, 50 % overlap). The
//!     margin is 1/L where L crosses the positive real axis (positive feedback, critical
//!     point +1) in the band, and its confidence the coherence of r with theta' there. The
//!     current gearing is inside L, so the estimate is critical gearing / current gearing
//!     directly, whatever the vehicle's gearing.
use std::f64::consts::PI;

use faer::c64;

use crate::closed_loop::{axis_margin, mimo, Gearing};
use crate::lti::StateSpace;

use super::messages::{DiagnosticStatus, Header, KeyValue, PaoMargin};
use super::pao_tap::TapSample;

/// One margin estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    pub axis: String,
    pub method: &'static str,
    pub gain_margin: Option<f64>,
    pub critical_freq_hz: Option<f64>,
    pub phase_margin_deg: Option<f64>,
    pub confidence: f64,
}

/// Diagnostic thresholds on the gain margin: WARN at or below `warn`, ERROR at or below
/// `error` (ASSUMED defaults 1.5 and 1.1: 3.5 dB and 0.8 dB of gearing left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    pub warn: f64,
    pub error: f64,
}

impl Default for Levels {
    fn default() -> Self {
        Levels {
            warn: 1.5,
            error: 1.1,
        }
    }
}

impl Levels {
    pub fn level(&self, margin: Option<f64>) -> u8 {
        match margin {
            Some(m) if m <= self.error => DiagnosticStatus::ERROR,
            Some(m) if m <= self.warn => DiagnosticStatus::WARN,
            _ => DiagnosticStatus::OK,
        }
    }
}

/// The message for `entries` (NaN marks a missing value, as the .msg documents).
pub fn message(header: Header, entries: &[Entry], levels: &Levels) -> PaoMargin {
    let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    PaoMargin {
        header,
        axis: entries.iter().map(|e| e.axis.clone()).collect(),
        method: entries.iter().map(|e| e.method.to_string()).collect(),
        gain_margin: entries.iter().map(|e| nan(e.gain_margin)).collect(),
        critical_freq_hz: entries.iter().map(|e| nan(e.critical_freq_hz)).collect(),
        phase_margin_deg: entries.iter().map(|e| nan(e.phase_margin_deg)).collect(),
        confidence: entries.iter().map(|e| e.confidence).collect(),
        level: entries
            .iter()
            .map(|e| levels.level(e.gain_margin))
            .max()
            .unwrap_or(DiagnosticStatus::OK),
    }
}

/// The `/diagnostics` status of the margins: the worst level, the smallest margin in the
/// message, one key per entry.
pub fn diagnostic_status(node: &str, entries: &[Entry], levels: &Levels) -> DiagnosticStatus {
    let level = entries
        .iter()
        .map(|e| levels.level(e.gain_margin))
        .max()
        .unwrap_or(DiagnosticStatus::OK);
    let worst = entries
        .iter()
        .filter_map(|e| e.gain_margin.map(|m| (m, e)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let message = match worst {
        Some((m, e)) => format!(
            "PAO gain margin {m:.3} ({} {}, {} Hz){}",
            e.axis,
            e.method,
            e.critical_freq_hz.map_or("?".into(), |f| format!("{f:.2}")),
            match level {
                DiagnosticStatus::ERROR => ": at the stability boundary",
                DiagnosticStatus::WARN => ": approaching the stability boundary",
                _ => "",
            }
        ),
        None => "no PAO crossover in the band (infinite margin)".into(),
    };
    DiagnosticStatus {
        level,
        name: format!("{node}: pao_margin"),
        message,
        hardware_id: "biopilot".into(),
        values: entries
            .iter()
            .map(|e| KeyValue {
                key: format!("{}.{}", e.axis, e.method),
                value: e.gain_margin.map_or("none".into(), |m| format!("{m}")),
            })
            .collect(),
    }
}

/// (a): model-based margins of every pilot axis, and the cyclic MIMO margin.
pub fn model_entries(
    vehicle: &StateSpace,
    pilot: &StateSpace,
    gearing: &Gearing,
    band_hz: (f64, f64),
) -> crate::closed_loop::Result<Vec<Entry>> {
    let mut out = Vec::new();
    for p in pilot.outputs() {
        let m = axis_margin(vehicle, pilot, gearing, &p.name, band_hz)?;
        out.push(Entry {
            axis: p.name.clone(),
            method: "model",
            gain_margin: m.gain_margin,
            critical_freq_hz: m.critical_freq_hz,
            phase_margin_deg: m.phase_margin_deg,
            confidence: 1.0,
        });
    }
    if mimo::CYCLIC.iter().all(|c| pilot.output_index(c).is_ok()) {
        let m = mimo::cyclic_margin(vehicle, pilot, gearing, band_hz)?;
        out.push(Entry {
            axis: "cyclic".into(),
            method: "model",
            gain_margin: m.gain_margin,
            critical_freq_hz: m.critical_freq_hz,
            phase_margin_deg: m.phase_margin_deg,
            confidence: 1.0,
        });
    }
    Ok(out)
}

/// The data window of each segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectralWindow {
    /// For a broadband, non-periodic dither.
    Hann,
    /// For a dither whose period is the segment (`pao_dither`): no leakage at its bins.
    Rect,
}

/// (b): the instrument-variable spectral estimate of one axis's loop.
#[derive(Debug, Clone)]
pub struct OnlineEstimator {
    /// Output channel (0 collective, 1 cyclic_longitudinal, 2 cyclic_lateral).
    pub channel: usize,
    pub dt: f64,
    /// Welch segment length (samples); resolution 1/(segment dt).
    pub segment: usize,
    pub band_hz: (f64, f64),
    /// Minimum coherence of r with theta' at the crossing for a usable estimate.
    pub min_coherence: f64,
    pub window: SpectralWindow,
    /// The DFT bins (of one segment) to read, ascending: those the dither excites. Empty:
    /// every bin in `band_hz`.
    pub bins: Vec<usize>,
}

impl OnlineEstimator {
    /// Loop estimate L(f) and the coherence of r with theta' on the DFT bins in the band.
    pub fn loop_estimate(&self, s: &[TapSample]) -> Option<(Vec<f64>, Vec<c64>, Vec<f64>)> {
        let n = self.segment;
        if n < 16 || s.len() < n {
            return None;
        }
        let df = 1.0 / (n as f64 * self.dt);
        let ks: Vec<usize> = if self.bins.is_empty() {
            let k0 = (self.band_hz.0 / df).floor().max(1.0) as usize;
            let k1 = ((self.band_hz.1 / df).ceil() as usize).min(n / 2 - 1);
            (k0..=k1).collect()
        } else {
            self.bins.iter().copied().filter(|&k| k < n / 2).collect()
        };
        if ks.len() < 2 {
            return None;
        }
        let w: Vec<f64> = match self.window {
            SpectralWindow::Hann => (0..n)
                .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos())
                .collect(),
            SpectralWindow::Rect => vec![1.0; n],
        };
        let nb = ks.len();
        let (mut s_rp, mut s_ro) = (vec![c64::new(0.0, 0.0); nb], vec![c64::new(0.0, 0.0); nb]);
        let (mut s_rr, mut s_oo) = (vec![0.0; nb], vec![0.0; nb]);
        let c = self.channel;
        // One FFT per signal and segment (O(n log n)): the estimate runs on the monitor
        // thread every second over up to minutes of 1 kHz signal.
        let fft = rustfft::FftPlanner::<f64>::new().plan_fft_forward(n);
        let zero = c64::new(0.0, 0.0);
        let (mut r, mut o, mut p) = (vec![zero; n], vec![zero; n], vec![zero; n]);
        let mut scratch = vec![zero; fft.get_inplace_scratch_len()];
        // Segments end at the newest sample and step back by half a segment, so the
        // estimate always includes the latest data.
        let mut end = s.len();
        while end >= n {
            let seg = &s[end - n..end];
            for (i, x) in seg.iter().enumerate() {
                r[i] = c64::new(w[i] * x.dither[c], 0.0);
                o[i] = c64::new(w[i] * x.deflection[c], 0.0);
                p[i] = c64::new(w[i] * (x.deflection[c] - x.dither[c]), 0.0);
            }
            for buf in [&mut r, &mut o, &mut p] {
                fft.process_with_scratch(buf, &mut scratch);
            }
            for (b, &k) in ks.iter().enumerate() {
                s_rp[b] += r[k].conj() * p[k];
                s_ro[b] += r[k].conj() * o[k];
                s_rr[b] += r[k].norm_sqr();
                s_oo[b] += o[k].norm_sqr();
            }
            end -= n / 2;
        }
        let f: Vec<f64> = ks.iter().map(|&k| k as f64 * df).collect();
        let l: Vec<c64> = s_rp.iter().zip(&s_ro).map(|(a, b)| a / b).collect();
        let coh: Vec<f64> = (0..nb)
            .map(|b| s_ro[b].norm_sqr() / (s_rr[b] * s_oo[b]).max(f64::MIN_POSITIVE))
            .collect();
        Some((f, l, coh))
    }

    /// The margin: 1/L at the positive-real-axis crossing nearest +1 (smallest 1/L) in the
    /// band, the coherence there as confidence; `None` until enough data.
    pub fn estimate(&self, s: &[TapSample], axis: &str) -> Option<Entry> {
        let (f, l, coh) = self.loop_estimate(s)?;
        let mut best: Option<(f64, f64, f64)> = None;
        for k in 1..f.len() {
            let (a, b) = (l[k - 1], l[k]);
            if a.im.signum() != b.im.signum() {
                let t = a.im / (a.im - b.im);
                let re = a.re + t * (b.re - a.re);
                let c = coh[k - 1].min(coh[k]);
                let fc = f[k - 1] + t * (f[k] - f[k - 1]);
                // The dither reaches below the band so that a crossing at its edge is seen;
                // crossings outside the band are not reported (as the model-based margin).
                let in_band = (self.band_hz.0..=self.band_hz.1).contains(&fc);
                if re > 0.0
                    && in_band
                    && c >= self.min_coherence
                    && best.is_none_or(|(g, _, _)| 1.0 / re < g)
                {
                    best = Some((1.0 / re, fc, c));
                }
            }
        }
        let min_coh = coh.iter().cloned().fold(1.0, f64::min);
        Some(Entry {
            axis: axis.to_string(),
            method: "online",
            gain_margin: best.map(|b| b.0),
            critical_freq_hz: best.map(|b| b.1),
            phase_margin_deg: None,
            confidence: best.map(|b| b.2).unwrap_or(min_coh),
        })
    }
}

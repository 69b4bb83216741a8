//! The live PAO-margin monitor of `pilot_node` (issue 8): a thread of its own, off the
//! step, that keeps the margins current and hands them to the publisher.
//!
//! - Model-based (`pao_monitor::ModelMargins`, prepared once at start-up), from the vehicle
//!   linearization given as `vehicle_model`, at the vehicle's current gearing: `pao.gearing`
//!   until a valid message on `gearing_topic` says otherwise; the verdict and the margins
//!   are recomputed whenever the gearing changes (~25 ms of CPU for the default pilot x
//!   hover Puma, BENCHMARKS.md).
//! - Online (`pao_monitor::OnlineEstimator`), from the last `pao.window_s` of the step's tap
//!   (the probing dither, the published deflection): one estimate per dithered axis,
//!   refreshed every `update_period`, with the band it sees, flagged when the model-based
//!   critical frequency of its axis lies outside that band.
//!
//! The step only pushes into the wait-free tap; everything that allocates or takes a lock
//! (the estimate, the mutex the publisher reads) happens here or on the tokio side.
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering::Relaxed};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::closed_loop::Gearing;

pub use super::pao_monitor::ModelMargins;
use super::pao_monitor::{
    diagnostic_status, flag_outside_band, Entry, Levels, ModelResult, OnlineEstimator, Snapshot,
    SpectralWindow,
};
use super::step::INCEPTOR_OUTPUTS;
use crate::ros::messages::{DiagnosticStatus, Float64MultiArray, KeyValue, GEARING_LABEL};
use crate::runtime::pao_tap::{TapReader, TapSample};
use crate::signal::pao_dither::Dither;

/// Largest gearing accepted from the gearing topic (relative to the vehicle's nominal).
pub const MAX_GEARING: f64 = 100.0;

/// The online half: the estimator of each dithered axis, and how much signal to keep.
#[derive(Debug)]
pub struct OnlineMargins {
    /// (axis name, estimator) for every axis with a non-zero dither.
    pub estimators: Vec<(&'static str, OnlineEstimator)>,
    pub window_samples: usize,
}

/// What the monitor publishes and what it is told, shared with the tokio side.
#[derive(Debug, Default)]
pub struct PaoState {
    snapshot: Mutex<Snapshot>,
    /// The gearing the model-based entries use.
    gearing: Mutex<Option<Gearing>>,
    gearing_changed: AtomicBool,
    pub gearing_received: AtomicU64,
    pub gearing_rejected: AtomicU64,
    pub window_samples: AtomicU64,
    pub tap_lost: AtomicU64,
    /// Model recomputes that failed (the last result, with its gearing, is kept).
    pub model_failures: AtomicU64,
    /// Input stamp of the newest sample in the online estimate (0: none yet), ns.
    pub newest_stamp_ns: std::sync::atomic::AtomicI64,
}

impl PaoState {
    /// The current verdict and entries (model first, then online).
    pub fn snapshot(&self) -> Snapshot {
        self.snapshot.lock().map(|e| e.clone()).unwrap_or_default()
    }

    /// The current entries.
    pub fn entries(&self) -> Vec<Entry> {
        self.snapshot().entries
    }

    fn set_snapshot(&self, s: Snapshot) {
        if let Ok(mut g) = self.snapshot.lock() {
            *g = s;
        }
    }

    pub fn gearing(&self) -> Option<Gearing> {
        self.gearing.lock().ok().and_then(|g| *g)
    }

    /// A gearing message: accepted when it has the four entries in order (label empty or
    /// [`GEARING_LABEL`]), each finite and in 0..=[`MAX_GEARING`]; else counted and dropped.
    pub fn offer_gearing(&self, msg: &Float64MultiArray) -> Result<Gearing, String> {
        let g = parse_gearing(msg);
        match &g {
            Ok(v) => {
                self.gearing_received.fetch_add(1, Relaxed);
                if let Ok(mut cur) = self.gearing.lock() {
                    if cur.is_none_or(|c| c != *v) {
                        *cur = Some(*v);
                        self.gearing_changed.store(true, Relaxed);
                    }
                }
            }
            Err(_) => {
                self.gearing_rejected.fetch_add(1, Relaxed);
            }
        }
        g
    }

    /// The `/diagnostics` status of the margins, with the monitor's own counters.
    pub fn diagnostic_status(&self, node: &str, levels: &Levels) -> DiagnosticStatus {
        let mut s = diagnostic_status(node, &self.snapshot(), levels);
        let kv = |k: &str, v: String| KeyValue {
            key: k.into(),
            value: v,
        };
        s.values.extend([
            kv(
                "gearing",
                self.gearing().map_or("n/a".into(), |g| format!("{g:?}")),
            ),
            kv(
                "gearing_received",
                self.gearing_received.load(Relaxed).to_string(),
            ),
            kv(
                "gearing_rejected",
                self.gearing_rejected.load(Relaxed).to_string(),
            ),
            kv(
                "online_window_samples",
                self.window_samples.load(Relaxed).to_string(),
            ),
            kv("tap_lost", self.tap_lost.load(Relaxed).to_string()),
            kv(
                "model_failures",
                self.model_failures.load(Relaxed).to_string(),
            ),
        ]);
        s
    }
}

fn parse_gearing(msg: &Float64MultiArray) -> Result<Gearing, String> {
    if let Some(d) = msg.layout.dim.first() {
        if !d.label.is_empty() && d.label != GEARING_LABEL {
            return Err(format!(
                "gearing label \"{}\" is not \"{GEARING_LABEL}\"",
                d.label
            ));
        }
    }
    let d = &msg.data[msg.layout.data_offset.min(msg.data.len() as u32) as usize..];
    if d.len() != 4 {
        return Err(format!(
            "gearing needs 4 entries ({GEARING_LABEL}), got {}",
            d.len()
        ));
    }
    if let Some(x) = d
        .iter()
        .find(|x| !(x.is_finite() && (0.0..=MAX_GEARING).contains(*x)))
    {
        return Err(format!("gearing {x} is not in 0..={MAX_GEARING}"));
    }
    Ok([d[0], d[1], d[2], d[3]])
}

/// The monitor thread's state.
pub struct Monitor {
    pub state: Arc<PaoState>,
    pub model: Option<ModelMargins>,
    pub online: Option<(OnlineMargins, TapReader)>,
    pub update_period: Duration,
    model_result: Option<ModelResult>,
    window: VecDeque<TapSample>,
    scratch: Vec<TapSample>,
}

impl Monitor {
    /// `initial` is the model result at the start-up gearing `gearing` (computed, and
    /// validated, at start-up).
    pub fn new(
        state: Arc<PaoState>,
        model: Option<ModelMargins>,
        online: Option<(OnlineMargins, TapReader)>,
        initial: Option<ModelResult>,
        gearing: Option<Gearing>,
        update_period: Duration,
    ) -> Self {
        if let Ok(mut g) = state.gearing.lock() {
            *g = gearing;
        }
        let cap = online.as_ref().map_or(0, |(o, _)| o.window_samples);
        let m = Monitor {
            state,
            model,
            online,
            update_period,
            model_result: initial,
            window: VecDeque::with_capacity(cap),
            scratch: Vec::new(),
        };
        m.publish(Vec::new());
        m
    }

    fn publish(&self, mut online: Vec<Entry>) {
        let (mut all, verdict) = match &self.model_result {
            Some(r) => (r.entries.clone(), Some(r.verdict.clone())),
            None => (Vec::new(), None),
        };
        flag_outside_band(&mut online, &all);
        all.extend(online);
        self.state.set_snapshot(Snapshot {
            entries: all,
            verdict,
        });
    }

    /// One update: follow the gearing, take the new tap samples, re-estimate.
    pub fn update(&mut self) {
        if self.state.gearing_changed.swap(false, Relaxed) {
            if let (Some(m), Some(g)) = (&mut self.model, self.state.gearing()) {
                // A gearing that makes the analysis fail keeps the last result, whose
                // gearing the status reports; the failure is counted, never a wrong number.
                match m.compute(&g) {
                    Ok(r) => self.model_result = Some(r),
                    Err(_) => {
                        self.state.model_failures.fetch_add(1, Relaxed);
                    }
                }
            }
        }
        let mut online_entries = Vec::new();
        if let Some((o, reader)) = &mut self.online {
            self.scratch.clear();
            reader.drain(&mut self.scratch);
            self.state.tap_lost.store(reader.lost(), Relaxed);
            for s in self.scratch.drain(..) {
                if self.window.len() == o.window_samples {
                    self.window.pop_front();
                }
                self.window.push_back(s);
            }
            self.state
                .window_samples
                .store(self.window.len() as u64, Relaxed);
            if let Some(last) = self.window.back() {
                self.state.newest_stamp_ns.store(last.stamp_ns, Relaxed);
            }
            let w = self.window.make_contiguous();
            for (axis, est) in &o.estimators {
                online_entries.push(est.estimate(w, axis).unwrap_or_else(|| Entry {
                    axis: axis.to_string(),
                    method: "online",
                    gain_margin: None,
                    critical_freq_hz: None,
                    phase_margin_deg: None,
                    confidence: 0.0,
                    band_hz: est.visible_band(),
                    critical_outside_band: false,
                }));
            }
        }
        self.publish(online_entries);
    }

    /// Runs until `stop`.
    pub fn run(mut self, stop: Arc<AtomicBool>) {
        while !stop.load(Relaxed) {
            std::thread::park_timeout(self.update_period);
            self.update();
        }
    }
}

/// The band the dither excites for margins in `band_hz`: from half its lower edge, so that
/// a crossing at the edge has an excited bin on either side.
pub fn dither_band(band_hz: (f64, f64)) -> (f64, f64) {
    (0.5 * band_hz.0, band_hz.1)
}

/// The estimators for the axes `dither` excites: rectangular segments of one dither period,
/// read at that axis's bins.
pub fn estimators(
    dither: &Dither,
    dt: f64,
    band_hz: (f64, f64),
    min_coherence: f64,
) -> Vec<(&'static str, OnlineEstimator)> {
    INCEPTOR_OUTPUTS
        .iter()
        .enumerate()
        .filter(|(k, _)| dither.rms()[*k] > 0.0)
        .map(|(k, axis)| {
            (
                *axis,
                OnlineEstimator {
                    channel: k,
                    dt,
                    segment: dither.period_steps(),
                    band_hz,
                    min_coherence,
                    window: SpectralWindow::Rect,
                    bins: dither.bins(k).to_vec(),
                },
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::messages::{MultiArrayDimension, MultiArrayLayout};

    fn msg(label: &str, data: Vec<f64>) -> Float64MultiArray {
        Float64MultiArray {
            layout: MultiArrayLayout {
                dim: vec![MultiArrayDimension {
                    label: label.into(),
                    size: data.len() as u32,
                    stride: data.len() as u32,
                }],
                data_offset: 0,
            },
            data,
        }
    }

    #[test]
    fn gearing_messages_are_validated_and_counted() {
        let st = PaoState::default();
        assert_eq!(
            st.offer_gearing(&msg(GEARING_LABEL, vec![0.5, 0.0, 0.0, 1.0])),
            Ok([0.5, 0.0, 0.0, 1.0])
        );
        assert!(st.gearing_changed.load(Relaxed));
        assert_eq!(st.gearing(), Some([0.5, 0.0, 0.0, 1.0]));
        for bad in [
            msg("yaw,pitch", vec![1.0; 4]),
            msg("", vec![1.0; 3]),
            msg("", vec![1.0, f64::NAN, 1.0, 1.0]),
            msg("", vec![1.0, -0.1, 1.0, 1.0]),
            msg("", vec![1.0, 1e3, 1.0, 1.0]),
        ] {
            assert!(st.offer_gearing(&bad).is_err(), "{bad:?}");
        }
        assert_eq!(st.gearing_rejected.load(Relaxed), 5);
        assert_eq!(st.gearing_received.load(Relaxed), 1);
        // A rejected message changes nothing.
        assert_eq!(st.gearing(), Some([0.5, 0.0, 0.0, 1.0]));
        // An unlabelled array is accepted.
        assert!(st.offer_gearing(&msg("", vec![1.0; 4])).is_ok());
    }
}

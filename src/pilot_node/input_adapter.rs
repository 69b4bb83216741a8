//! Simulator conventions at the node's input (issue 18): what a flight simulator sends is
//! mapped, before validation and hold, onto what the pilot model takes — the seat's
//! specific-force perturbation (m/s^2) and angular-acceleration perturbation (rad/s^2) in
//! REP 103 body axes (x forward, y left, z up).
//!
//! Three independent choices, as parameters (`input.*`, docs/pilot_node.md "Simulator
//! conventions"):
//! - **axes**: `flu` (REP 103) or `frd` (aerospace body axes, x forward, y right, z down:
//!   JSBSim, most flight simulators). FRD → FLU is the 180° rotation about x, (x, −y, −z),
//!   for the linear and the angular vector alike (a proper rotation maps axial vectors the
//!   same way).
//! - **units**: linear `si` (m/s^2) or `imperial` (ft/s^2, × 0.3048 exactly); angular `si`
//!   (rad/s^2) or `deg` (deg/s^2, × π/180).
//! - **kind**, for linear and angular separately: `perturbation` (already the perturbation
//!   from trim: used as is) or `total` (the total specific force, gravity and trim
//!   included, as an accelerometer or JSBSim's `accelerations/a-pilot-*` reads it; or the
//!   total angular acceleration). The trim is removed by one of two documented methods:
//!   - `capture`: the trim is the mean of the samples in the first `input.trim.capture_s`
//!     seconds after engage (the first sample when 0); during that window the running
//!     mean so far is removed, after it the captured trim is fixed.
//!   - `washout`: a first-order washout s/(s + ω_c), ω_c = 2π `input.trim.washout_hz`,
//!     sampled exactly for a held (ZOH) input on the samples' own stamps and started at
//!     the first sample (so its output starts at 0). It also removes slow manoeuvres;
//!     its phase lead at f is atan(f_c/f) (2.9° at 1 Hz for the default 0.05 Hz).
//!
//! Rejected samples must not move the trim estimate, so the adapter works in two phases:
//! [`InputAdapter::adapt`] maps a sample without changing any state; the core calls
//! [`InputAdapter::commit`] only for a sample the hold accepted. A simulator reset (a new
//! time line) calls [`InputAdapter::reset`]: the trim is captured again.
//!
//! Real-time safe: fixed-size arrays, no allocation, no lock (`tests/node_step_noalloc.rs`).
use std::collections::BTreeMap;

use ros2_client::ParameterValue;

use crate::ros::params::{number, perr, string, ParamError};

/// Feet to metres (exact, international foot).
pub const FT_TO_M: f64 = 0.3048;

/// Body axes of the incoming vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// REP 103: x forward, y left, z up.
    Flu,
    /// Aerospace: x forward, y right, z down.
    Frd,
}

/// Units of the linear channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinearUnits {
    /// m/s^2.
    Si,
    /// ft/s^2.
    Imperial,
}

/// Units of the angular channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AngularUnits {
    /// rad/s^2.
    Si,
    /// deg/s^2.
    Deg,
}

/// What a group of channels carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The perturbation from trim: used as is.
    Perturbation,
    /// The total value (for linear: specific force with gravity and trim): trim removed.
    Total,
}

/// How the trim of `total` channels is removed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrimMethod {
    /// Mean over the first `window_s` seconds after engage (the first sample when 0).
    Capture { window_s: f64 },
    /// First-order washout with this corner frequency, Hz.
    Washout { corner_hz: f64 },
}

/// The adapter's settings (parameters `input.*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdapterConfig {
    pub frame: Frame,
    pub linear_units: LinearUnits,
    pub angular_units: AngularUnits,
    pub linear_kind: Kind,
    pub angular_kind: Kind,
    pub trim: TrimMethod,
}

impl Default for AdapterConfig {
    /// The node's own convention: REP 103, SI, perturbations (the adapter is the identity).
    fn default() -> Self {
        AdapterConfig {
            frame: Frame::Flu,
            linear_units: LinearUnits::Si,
            angular_units: AngularUnits::Si,
            linear_kind: Kind::Perturbation,
            angular_kind: Kind::Perturbation,
            trim: TrimMethod::Capture { window_s: 0.0 },
        }
    }
}

impl AdapterConfig {
    /// True when the adapter changes nothing.
    pub fn is_identity(&self) -> bool {
        self.frame == Frame::Flu
            && self.linear_units == LinearUnits::Si
            && self.angular_units == AngularUnits::Si
            && self.linear_kind == Kind::Perturbation
            && self.angular_kind == Kind::Perturbation
    }

    /// One line for the start-up report.
    pub fn describe(&self) -> String {
        let lin = match self.linear_units {
            LinearUnits::Si => "m/s^2",
            LinearUnits::Imperial => "ft/s^2",
        };
        let ang = match self.angular_units {
            AngularUnits::Si => "rad/s^2",
            AngularUnits::Deg => "deg/s^2",
        };
        let kind = |k: Kind| match k {
            Kind::Perturbation => "perturbation",
            Kind::Total => "total",
        };
        let frame = match self.frame {
            Frame::Flu => "flu (REP 103)",
            Frame::Frd => "frd (x forward, y right, z down)",
        };
        let mut s = format!(
            "input adapter: axes {frame}, linear {} in {lin}, angular {} in {ang}",
            kind(self.linear_kind),
            kind(self.angular_kind)
        );
        if self.linear_kind == Kind::Total || self.angular_kind == Kind::Total {
            s += &match self.trim {
                TrimMethod::Capture { window_s: 0.0 } => {
                    "; trim captured from the first sample".to_string()
                }
                TrimMethod::Capture { window_s } => {
                    format!("; trim captured as the mean of the first {window_s} s")
                }
                TrimMethod::Washout { corner_hz } => {
                    format!("; trim removed by a first-order washout at {corner_hz} Hz")
                }
            };
        }
        s + " -> REP 103 SI perturbation"
    }
}

fn choice<T: Copy>(
    v: &BTreeMap<String, ParameterValue>,
    name: &str,
    options: &[(&str, T)],
) -> Result<T, ParamError> {
    let s = string(v, name)?;
    options
        .iter()
        .find(|(k, _)| *k == s)
        .map(|(_, t)| *t)
        .ok_or_else(|| {
            let names: Vec<&str> = options.iter().map(|(k, _)| *k).collect();
            perr(
                name,
                format!("expected one of {}, got \"{s}\"", names.join(" | ")),
            )
        })
}

/// Default of `input.trim.washout_hz`, Hz (the parameter table `pilot_node::params::SPECS`
/// declares it with this value).
pub const DEFAULT_WASHOUT_HZ: f64 = 0.05;

/// Validates the `input.*` parameters; the error names the parameter at fault.
pub fn config_from_params(
    v: &BTreeMap<String, ParameterValue>,
) -> Result<AdapterConfig, ParamError> {
    let frame = choice(
        v,
        "input.frame",
        &[("flu", Frame::Flu), ("frd", Frame::Frd)],
    )?;
    let linear_units = choice(
        v,
        "input.linear.units",
        &[("si", LinearUnits::Si), ("imperial", LinearUnits::Imperial)],
    )?;
    let angular_units = choice(
        v,
        "input.angular.units",
        &[("si", AngularUnits::Si), ("deg", AngularUnits::Deg)],
    )?;
    let kinds = [("perturbation", Kind::Perturbation), ("total", Kind::Total)];
    let linear_kind = choice(v, "input.linear.kind", &kinds)?;
    let angular_kind = choice(v, "input.angular.kind", &kinds)?;
    let capture_s = number(v, "input.trim.capture_s")?;
    if !(0.0..=60.0).contains(&capture_s) {
        return Err(perr(
            "input.trim.capture_s",
            format!("must be in 0..=60 s, got {capture_s}"),
        ));
    }
    let washout_hz = number(v, "input.trim.washout_hz")?;
    if !(0.001..=2.0).contains(&washout_hz) {
        return Err(perr(
            "input.trim.washout_hz",
            format!("must be in 0.001..=2 Hz (below the pilot model's band), got {washout_hz}"),
        ));
    }
    let trim = choice(
        v,
        "input.trim.method",
        &[
            (
                "capture",
                TrimMethod::Capture {
                    window_s: capture_s,
                },
            ),
            (
                "washout",
                TrimMethod::Washout {
                    corner_hz: washout_hz,
                },
            ),
        ],
    )?;
    Ok(AdapterConfig {
        frame,
        linear_units,
        angular_units,
        linear_kind,
        angular_kind,
        trim,
    })
}

/// The `input.*` parameter values of `c`, as the node declares them (read-only after start).
pub fn declared(c: &AdapterConfig) -> Vec<(&'static str, ParameterValue)> {
    use ParameterValue as V;
    let s = |x: &str| V::String(x.into());
    let kind = |k: Kind| match k {
        Kind::Perturbation => s("perturbation"),
        Kind::Total => s("total"),
    };
    let (method, capture_s, washout_hz) = match c.trim {
        TrimMethod::Capture { window_s } => ("capture", window_s, None),
        TrimMethod::Washout { corner_hz } => ("washout", 0.0, Some(corner_hz)),
    };
    let mut v = vec![
        (
            "input.frame",
            s(match c.frame {
                Frame::Flu => "flu",
                Frame::Frd => "frd",
            }),
        ),
        (
            "input.linear.units",
            s(match c.linear_units {
                LinearUnits::Si => "si",
                LinearUnits::Imperial => "imperial",
            }),
        ),
        (
            "input.angular.units",
            s(match c.angular_units {
                AngularUnits::Si => "si",
                AngularUnits::Deg => "deg",
            }),
        ),
        ("input.linear.kind", kind(c.linear_kind)),
        ("input.angular.kind", kind(c.angular_kind)),
        ("input.trim.method", s(method)),
        ("input.trim.capture_s", V::Double(capture_s)),
    ];
    // Both trim settings are always declared (the parameter table re-validates the whole
    // set on every `ros2 param set`); the unused one keeps its default.
    let hz = washout_hz.unwrap_or(DEFAULT_WASHOUT_HZ);
    v.push(("input.trim.washout_hz", V::Double(hz)));
    v
}

/// The trim estimate's state.
#[derive(Debug, Clone, Copy, PartialEq)]
enum TrimState {
    /// Capture: mean of the samples so far; frozen once the window is over.
    Capture {
        window_ns: i64,
        first_stamp_ns: i64,
        count: u64,
        mean: [f64; 6],
        frozen: bool,
    },
    /// Washout: the low-passed input z (y = u − z), the last input and its stamp.
    Washout {
        omega: f64,
        z: [f64; 6],
        last_u: [f64; 6],
        last_stamp_ns: i64,
    },
}

/// Maps simulator samples onto the model's input convention; see the module doc.
#[derive(Debug, Clone)]
pub struct InputAdapter {
    cfg: AdapterConfig,
    /// Per channel: sign of the axis map times the unit factor.
    scale: [f64; 6],
    /// Per channel: true when the channel is `total` (trim removed).
    total: [bool; 6],
    /// No sample committed since engage or the last reset.
    fresh: bool,
    trim: TrimState,
    /// The last sample `adapt` mapped (stamp, REP 103 SI values) and the trim state it
    /// computed, for `commit` and `restart_on_pending`.
    pending: Option<(i64, [f64; 6], TrimState)>,
}

impl Default for InputAdapter {
    fn default() -> Self {
        Self::new(AdapterConfig::default())
    }
}

impl InputAdapter {
    /// The adapter for `cfg` (validated by [`config_from_params`]).
    pub fn new(cfg: AdapterConfig) -> Self {
        let axis = match cfg.frame {
            Frame::Flu => [1.0, 1.0, 1.0],
            Frame::Frd => [1.0, -1.0, -1.0],
        };
        let lin = match cfg.linear_units {
            LinearUnits::Si => 1.0,
            LinearUnits::Imperial => FT_TO_M,
        };
        let ang = match cfg.angular_units {
            AngularUnits::Si => 1.0,
            AngularUnits::Deg => std::f64::consts::PI / 180.0,
        };
        let mut scale = [0.0; 6];
        for k in 0..3 {
            scale[k] = axis[k] * lin;
            scale[k + 3] = axis[k] * ang;
        }
        let lt = cfg.linear_kind == Kind::Total;
        let at = cfg.angular_kind == Kind::Total;
        let mut a = InputAdapter {
            cfg,
            scale,
            total: [lt, lt, lt, at, at, at],
            fresh: true,
            trim: TrimState::Capture {
                window_ns: 0,
                first_stamp_ns: 0,
                count: 0,
                mean: [0.0; 6],
                frozen: false,
            },
            pending: None,
        };
        a.reset();
        a
    }

    pub fn config(&self) -> &AdapterConfig {
        &self.cfg
    }

    /// Forgets the trim (engage again: a simulator reset, a new time line).
    pub fn reset(&mut self) {
        self.fresh = true;
        self.pending = None;
        self.trim = match self.cfg.trim {
            TrimMethod::Capture { window_s } => TrimState::Capture {
                window_ns: (window_s * 1e9).round() as i64,
                first_stamp_ns: 0,
                count: 0,
                mean: [0.0; 6],
                frozen: false,
            },
            TrimMethod::Washout { corner_hz } => TrimState::Washout {
                omega: 2.0 * std::f64::consts::PI * corner_hz,
                z: [0.0; 6],
                last_u: [0.0; 6],
                last_stamp_ns: 0,
            },
        };
    }

    /// Axes and units only: the sample in REP 103 SI, trim still in.
    #[inline]
    pub fn to_rep103_si(&self, raw: &[f64; 6]) -> [f64; 6] {
        let mut u = [0.0; 6];
        for ((o, r), s) in u.iter_mut().zip(raw).zip(&self.scale) {
            *o = r * s;
        }
        u
    }

    /// The model input for a sample stamped `stamp_ns` (REP 103 SI perturbation). Changes
    /// nothing but the pending state [`Self::commit`] applies: call `commit` when the sample
    /// was accepted. A non-finite channel is passed through (the hold rejects it).
    pub fn adapt(&mut self, stamp_ns: i64, raw: &[f64; 6]) -> [f64; 6] {
        let u = self.to_rep103_si(raw);
        self.pending = None;
        if !self.total.iter().any(|t| *t) || u.iter().any(|x| !x.is_finite()) {
            return u;
        }
        self.remove_trim(stamp_ns, u)
    }

    /// The trim removal of `adapt` on REP 103 SI values `u`.
    fn remove_trim(&mut self, stamp_ns: i64, u: [f64; 6]) -> [f64; 6] {
        let next = self.next_trim(stamp_ns, &u);
        let trim = match &next {
            TrimState::Capture { mean, .. } => *mean,
            TrimState::Washout { z, .. } => *z,
        };
        self.pending = Some((stamp_ns, u, next));
        let mut y = u;
        for ((yi, ti), is_total) in y.iter_mut().zip(trim).zip(self.total) {
            if is_total {
                *yi -= ti;
            }
        }
        y
    }

    /// The trim state after a sample `u` at `stamp_ns`.
    fn next_trim(&self, stamp_ns: i64, u: &[f64; 6]) -> TrimState {
        let mut next = self.trim;
        match &mut next {
            TrimState::Capture {
                window_ns,
                first_stamp_ns,
                count,
                mean,
                frozen,
            } => {
                if self.fresh {
                    *first_stamp_ns = stamp_ns;
                    *count = 1;
                    *mean = *u;
                    *frozen = *window_ns == 0;
                } else if !*frozen {
                    if stamp_ns.saturating_sub(*first_stamp_ns) >= *window_ns {
                        *frozen = true;
                    } else {
                        *count += 1;
                        let n = *count as f64;
                        for (m, x) in mean.iter_mut().zip(u) {
                            *m += (x - *m) / n;
                        }
                    }
                }
            }
            TrimState::Washout {
                omega,
                z,
                last_u,
                last_stamp_ns,
            } => {
                if self.fresh {
                    *z = *u;
                } else {
                    // Exact for the previous sample held over the interval:
                    // z(t_k) = z_{k-1} + (1 − e^{−ω Δt}) (u_{k-1} − z_{k-1}).
                    let dt = (stamp_ns.saturating_sub(*last_stamp_ns)).max(0) as f64 * 1e-9;
                    let alpha = -(-*omega * dt).exp_m1();
                    for (zi, ui) in z.iter_mut().zip(last_u.iter()) {
                        *zi += alpha * (ui - *zi);
                    }
                }
                *last_u = *u;
                *last_stamp_ns = stamp_ns;
            }
        }
        next
    }

    /// Applies the trim update of the last [`Self::adapt`] if it was for `stamp_ns` (the
    /// sample was accepted).
    pub fn commit(&mut self, stamp_ns: i64) {
        if let Some((s, _, next)) = self.pending.take() {
            if s == stamp_ns {
                self.trim = next;
                self.fresh = false;
            }
        }
    }

    /// A new time line starts at the last sample [`Self::adapt`] mapped (the hold re-armed on
    /// it, or replayed it after a reset request): forgets the trim, engages again on that
    /// sample and commits it. Returns its model input under the new trim (0 on the `total`
    /// channels), or None if no sample is pending.
    pub fn restart_on_pending(&mut self) -> Option<[f64; 6]> {
        let (stamp, u, _) = self.pending?;
        self.reset();
        let y = self.remove_trim(stamp, u);
        self.commit(stamp);
        Some(y)
    }

    /// The current trim estimate in REP 103 SI (zeros before the first sample, and on
    /// `perturbation` channels).
    pub fn trim(&self) -> [f64; 6] {
        let t = match &self.trim {
            TrimState::Capture { mean, .. } => *mean,
            TrimState::Washout { z, .. } => *z,
        };
        let mut out = [0.0; 6];
        if !self.fresh {
            for ((o, ti), is_total) in out.iter_mut().zip(t).zip(self.total) {
                if is_total {
                    *o = ti;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(frame: Frame, lu: LinearUnits, au: AngularUnits) -> AdapterConfig {
        AdapterConfig {
            frame,
            linear_units: lu,
            angular_units: au,
            ..AdapterConfig::default()
        }
    }

    fn total(trim: TrimMethod) -> AdapterConfig {
        AdapterConfig {
            linear_kind: Kind::Total,
            angular_kind: Kind::Total,
            trim,
            ..AdapterConfig::default()
        }
    }

    const RAW: [f64; 6] = [1.5, -2.0, 3.25, 0.1, -0.2, 0.3];

    #[test]
    fn default_is_the_identity_bit_for_bit() {
        let mut a = InputAdapter::default();
        assert!(a.config().is_identity());
        for k in 0..5 {
            let raw = RAW.map(|x| x * (k as f64 + 0.37));
            assert_eq!(a.adapt(k, &raw), raw);
            a.commit(k);
        }
    }

    #[test]
    fn frd_to_flu_flips_y_and_z_of_both_vectors() {
        let mut a = InputAdapter::new(cfg(Frame::Frd, LinearUnits::Si, AngularUnits::Si));
        // A seat in level hover reads +g up: FRD z = -g, REP 103 z = +g.
        let y = a.adapt(1, &[0.5, 0.25, -9.80665, 0.1, 0.2, 0.3]);
        assert_eq!(y, [0.5, -0.25, 9.80665, 0.1, -0.2, -0.3]);
        // Right roll acceleration (FRD p > 0) is about +x in both; right yaw (FRD r > 0)
        // is nose right = negative about REP 103 z (up).
        assert_eq!(y[3], 0.1);
        assert!(y[5] < 0.0);
    }

    #[test]
    fn imperial_and_degrees_convert_exactly() {
        let mut a = InputAdapter::new(cfg(Frame::Flu, LinearUnits::Imperial, AngularUnits::Deg));
        let y = a.adapt(
            1,
            &[
                32.174_048_556_430_45,
                1.0,
                -10.0,
                180.0,
                90.0,
                -57.29577951308232,
            ],
        );
        assert!((y[0] - 9.80665).abs() < 1e-14, "{}", y[0]);
        assert_eq!(y[1], 0.3048);
        assert_eq!(y[2], -3.048);
        assert!((y[3] - std::f64::consts::PI).abs() < 1e-15);
        assert!((y[4] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((y[5] + 1.0).abs() < 1e-15);
        // JSBSim's native convention at once: FRD and ft/s^2.
        let mut j = InputAdapter::new(cfg(Frame::Frd, LinearUnits::Imperial, AngularUnits::Si));
        let y = j.adapt(1, &[1.0, 2.0, -32.174_048_556_430_45, 0.01, 0.02, 0.03]);
        assert_eq!(y[0], 0.3048);
        assert_eq!(y[1], -0.6096);
        assert!((y[2] - 9.80665).abs() < 1e-14);
        assert_eq!(&y[3..], &[0.01, -0.02, -0.03]);
    }

    #[test]
    fn perturbation_kind_keeps_the_trim_total_kind_removes_it() {
        // Linear total, angular perturbation: only the linear trim goes.
        let mut c = total(TrimMethod::Capture { window_s: 0.0 });
        c.angular_kind = Kind::Perturbation;
        let mut a = InputAdapter::new(c);
        let trim = [0.3, -0.1, 9.81, 0.5, 0.5, 0.5];
        assert_eq!(a.adapt(10, &trim), [0.0, 0.0, 0.0, 0.5, 0.5, 0.5]);
        a.commit(10);
        let y = a.adapt(20, &[0.4, -0.1, 10.81, 0.0, 0.0, 0.0]);
        assert!((y[0] - 0.1).abs() < 1e-15 && y[1] == 0.0 && (y[2] - 1.0).abs() < 1e-14);
        assert_eq!(&y[3..], &[0.0, 0.0, 0.0]);
        // The first sample is the trim (window 0), before and after the next commit.
        assert_eq!(a.trim(), [0.3, -0.1, 9.81, 0.0, 0.0, 0.0]);
        a.commit(20);
        assert_eq!(a.trim(), [0.3, -0.1, 9.81, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn capture_window_takes_the_mean_then_freezes() {
        // 10 ms window, samples every 2 ms: stamps 0..8 ms are in it (5 samples).
        let mut a = InputAdapter::new(total(TrimMethod::Capture { window_s: 0.01 }));
        let vals = [1.0, 3.0, 2.0, 6.0, 3.0];
        let mut running = 0.0;
        for (k, v) in vals.iter().enumerate() {
            let y = a.adapt(2_000_000 * k as i64, &[*v; 6]);
            running += v;
            let mean = running / (k + 1) as f64;
            assert!((y[2] - (v - mean)).abs() < 1e-15, "sample {k}");
            a.commit(2_000_000 * k as i64);
        }
        // Window over: trim = mean(1, 3, 2, 6, 3) = 3, fixed from now on.
        for k in 5..20 {
            let y = a.adapt(2_000_000 * k, &[10.0; 6]);
            assert_eq!(y, [7.0; 6]);
            a.commit(2_000_000 * k);
        }
        assert_eq!(a.trim(), [3.0; 6]);
    }

    #[test]
    fn uncommitted_samples_do_not_move_the_trim_and_reset_recaptures() {
        let mut a = InputAdapter::new(total(TrimMethod::Capture { window_s: 0.0 }));
        // A rejected first sample (never committed) is not the trim.
        let _ = a.adapt(1, &[100.0; 6]);
        assert_eq!(a.adapt(2, &[5.0; 6]), [0.0; 6]);
        a.commit(2);
        // A commit for another stamp than the pending one is ignored.
        let _ = a.adapt(3, &[50.0; 6]);
        a.commit(4);
        assert_eq!(a.adapt(5, &[6.0; 6]), [1.0; 6]);
        // NaN passes through untouched (the hold rejects it) and changes nothing.
        let y = a.adapt(6, &[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(y[0].is_nan());
        a.commit(6);
        assert_eq!(a.trim(), [5.0; 6]);
        // Reset: the next accepted sample is the new trim.
        a.reset();
        assert_eq!(a.trim(), [0.0; 6]);
        assert_eq!(a.adapt(7, &[-2.0; 6]), [0.0; 6]);
        a.commit(7);
        assert_eq!(a.adapt(8, &[-1.0; 6]), [1.0; 6]);
    }

    #[test]
    fn a_new_time_line_engages_again_on_its_first_sample() {
        for trim in [
            TrimMethod::Capture { window_s: 0.0 },
            TrimMethod::Washout { corner_hz: 0.05 },
        ] {
            let mut c = total(trim);
            c.angular_kind = Kind::Perturbation;
            let mut a = InputAdapter::new(c);
            a.adapt(10, &[9.0; 6]);
            a.commit(10);
            // The simulator resets to another trim; the hold re-arms on this sample.
            let old = a.adapt(5, &[4.0, 4.0, 4.0, 0.5, 0.5, 0.5]);
            assert!((old[0] + 5.0).abs() < 1e-9, "{trim:?}: {old:?}");
            let y = a.restart_on_pending().unwrap();
            assert_eq!(y, [0.0, 0.0, 0.0, 0.5, 0.5, 0.5], "{trim:?}");
            assert_eq!(a.trim(), [4.0, 4.0, 4.0, 0.0, 0.0, 0.0]);
            let next = a.adapt(6, &[4.5; 6]);
            assert!((next[0] - 0.5).abs() < 1e-9, "{trim:?}: {next:?}");
            assert!(a.restart_on_pending().is_some());
        }
        assert!(InputAdapter::default().restart_on_pending().is_none());
    }

    #[test]
    fn washout_step_response_is_exp_on_irregular_stamps() {
        // u = 0 at t = 0, then a unit step from t1 = 1 ms on, samples at uneven intervals:
        // the washout's exact response is y(t) = exp(-w (t - t1)) at each sample after t1.
        let fc = 0.5;
        let w = 2.0 * std::f64::consts::PI * fc;
        let mut a = InputAdapter::new(total(TrimMethod::Washout { corner_hz: fc }));
        assert_eq!(a.adapt(0, &[0.0; 6]), [0.0; 6]);
        a.commit(0);
        let t1 = 1_000_000i64;
        let mut t = t1;
        for k in 0..400 {
            let y = a.adapt(t, &[1.0; 6]);
            a.commit(t);
            let expected = (-w * (t - t1) as f64 * 1e-9).exp();
            assert!(
                (y[0] - expected).abs() < 1e-12,
                "k {k}: {} vs {expected}",
                y[0]
            );
            t += 1_000_000 + 700_000 * (k % 3); // 1, 1.7, 2.4 ms
        }
    }

    #[test]
    fn washout_passes_a_sine_with_the_first_order_gain_and_phase() {
        // At the corner frequency: gain 1/sqrt(2), phase lead 45 deg; a decade above:
        // gain 0.995, lead 5.7 deg. 1 kHz samples, 40 s, fitted over the last 10 s.
        for (fc, f) in [(0.5, 0.5), (0.1, 1.0)] {
            let mut a = InputAdapter::new(total(TrimMethod::Washout { corner_hz: fc }));
            let dt = 1e-3;
            let (mut sc, mut ss, mut n) = (0.0, 0.0, 0.0);
            for k in 0..40_000i64 {
                let t = k as f64 * dt;
                let u = 9.81 + (2.0 * std::f64::consts::PI * f * t).sin();
                let y = a.adapt(k * 1_000_000, &[u; 6])[2];
                a.commit(k * 1_000_000);
                if t >= 30.0 {
                    sc += y * (2.0 * std::f64::consts::PI * f * t).cos();
                    ss += y * (2.0 * std::f64::consts::PI * f * t).sin();
                    n += 1.0;
                }
            }
            let (re, im) = (2.0 * ss / n, 2.0 * sc / n);
            let gain = re.hypot(im);
            let phase = im.atan2(re).to_degrees();
            let r = f / fc;
            let g_ref = r / (1.0 + r * r).sqrt();
            let p_ref = (1.0 / r).atan().to_degrees();
            assert!(
                (gain - g_ref).abs() < 2e-3,
                "fc {fc}: gain {gain} vs {g_ref}"
            );
            assert!(
                (phase - p_ref).abs() < 0.2,
                "fc {fc}: phase {phase} vs {p_ref}"
            );
        }
    }
}

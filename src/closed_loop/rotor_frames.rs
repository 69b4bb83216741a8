//! Frames of the rotor motion during the collective-bounce limit cycle (paper section 3.3,
//! Figure 7: "frames of main rotor motion ... during a cycle of collective bounce
//! oscillation after the instability developed into a limit cycle oscillation").
//!
//! The nonlinear coupled loop (`ClosedLoop`) is run past the growth into the limit cycle;
//! the last complete cycle of the coning (between the last two upward crossings of its
//! mean over the second half of the run) is cut into `n` equal-phase instants, and at each
//! the azimuth, flap and lag of every blade are read from the vehicle state at that step.
//! The geometry is the model's own (`vehicle::rotor::BladeFrame`), so a drawn tip sits
//! where the simulated blade is. Drawing: `rotor_frames_plot`.
use std::f64::consts::TAU;

use serde::Serialize;

use crate::lti::StateSpace;
use crate::vehicle::rotor::BladeFrame;

use super::error::{ClosedLoopError, Result};
use super::scenario::Scenario;
use super::sim::{ClosedLoop, LoopSettings, TrimmedVehicle};

/// One blade at one instant, rad: azimuth in [0, 2 pi) (from aft, anticlockwise from above), flap
/// (up about the hinge), lag (positive lagging, against the rotation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BladePose {
    pub azimuth: f64,
    pub flap: f64,
    pub lag: f64,
}

/// One frame: the rotor at time `t`, at `phase` (0..1) of the drawn cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frame {
    pub t: f64,
    pub phase: f64,
    pub blades: Vec<BladePose>,
    /// Mean flap of the blades (the loop's `Sample::coning`), rad.
    pub coning: f64,
    /// Pilot collective after the travel limits, rad; seat accel_z (REP 103 perturbation).
    pub theta_collective: f64,
    pub accel_z: f64,
}

/// Rotor geometry for drawing: body FRD axes of the hub (the model's `Airframe`), m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RotorGeometry {
    pub radius: f64,
    pub hinge_offset: f64,
    /// Shaft axis (up), hub x (aft), hub y (right).
    pub k: [f64; 3],
    pub i_h: [f64; 3],
    pub j_h: [f64; 3],
}

/// A point of the drawn cycle: time, coning and pilot collective.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CyclePoint {
    pub t: f64,
    pub coning: f64,
    pub theta_collective: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RotorFrames {
    pub gearing: [f64; 4],
    pub period_s: f64,
    pub cycle_start_s: f64,
    /// Coning over the drawn cycle: mean and half its peak-to-peak, rad.
    pub coning_mean: f64,
    pub coning_amplitude: f64,
    /// Mean lag of the blades over the cycle, rad.
    pub lag_mean: f64,
    /// The collective was on its travel limit during the cycle.
    pub saturated: bool,
    pub geometry: RotorGeometry,
    pub cycle: Vec<CyclePoint>,
    pub frames: Vec<Frame>,
}

/// Runs the coupled loop for `duration` s and captures `n_frames` frames of its last
/// complete coning cycle.
pub fn capture(
    vehicle: &TrimmedVehicle,
    pilot: &StateSpace,
    settings: LoopSettings,
    scenario: &Scenario,
    duration: f64,
    n_frames: usize,
) -> Result<RotorFrames> {
    if !(2..=24).contains(&n_frames) {
        return Err(ClosedLoopError::Input(format!(
            "{n_frames} frames: must be 2 to 24"
        )));
    }
    if !(duration.is_finite() && duration > 0.0 && duration <= 600.0) {
        return Err(ClosedLoopError::Input(format!(
            "duration {duration} s: must be in (0, 600]"
        )));
    }
    let gearing = settings.gearing;
    let dt = settings.dt;
    let mut cl = ClosedLoop::new(vehicle, pilot, settings)?;
    let l = *cl.vehicle_model().layout();
    let nb = l.n_blades;
    let n = (duration / dt).round() as usize;
    let mut poses: Vec<BladePose> = Vec::with_capacity(n * nb);
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        let t = cl.time();
        let x = cl.vehicle_state();
        for i in 0..nb {
            poses.push(BladePose {
                azimuth: cl.vehicle_model().azimuth(x, i).rem_euclid(TAU),
                flap: x[l.beta(i)],
                lag: x[l.zeta(i)],
            });
        }
        samples.push(cl.step(scenario.disturbance(t))?);
    }
    // Upward crossings of the coning's mean over the second half, with hysteresis (armed
    // only after dropping a quarter of the half-range below the mean) so that the rotor's
    // N/rev ripple and a slow drift are not taken for a cycle.
    let half = n / 2;
    let c: Vec<f64> = samples.iter().map(|s| s.coning).collect();
    let tail = &c[half..];
    let mean = tail.iter().sum::<f64>() / tail.len().max(1) as f64;
    let (lo, hi) = tail
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    let band = 0.25 * 0.5 * (hi - lo);
    let mut armed = false;
    let mut ups = Vec::new();
    for k in half + 1..n {
        if c[k] < mean - band {
            armed = true;
        } else if armed && c[k - 1] < mean && c[k] >= mean {
            ups.push(samples[k - 1].t + dt * (mean - c[k - 1]) / (c[k] - c[k - 1]));
            armed = false;
        }
    }
    let [t_a, t_b] = match ups.as_slice() {
        [.., a, b] => [*a, *b],
        _ => {
            return Err(ClosedLoopError::Input(format!(
                "no complete coning cycle in the second half of {duration} s \
                 (gearing below critical, or the run is too short)"
            )))
        }
    };
    let period = t_b - t_a;
    let (k_a, k_b) = (
        (t_a / dt).ceil() as usize,
        ((t_b / dt).floor() as usize).min(n - 1),
    );
    let span = &samples[k_a..=k_b];
    let (lo, hi) = span
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.coning), hi.max(s.coning))
        });
    let amplitude = 0.5 * (hi - lo);
    if amplitude.is_nan() || amplitude <= 1e-6 {
        return Err(ClosedLoopError::Input(format!(
            "coning amplitude {amplitude:.2e} rad: no oscillation to draw"
        )));
    }
    let lag_mean = poses[k_a * nb..(k_b + 1) * nb]
        .iter()
        .map(|p| p.lag)
        .sum::<f64>()
        / ((k_b + 1 - k_a) * nb) as f64;
    let frames = (0..n_frames)
        .map(|j| {
            let phase = j as f64 / n_frames as f64;
            let k = (((t_a + phase * period) / dt).round() as usize).clamp(k_a, k_b);
            let s = &samples[k];
            Frame {
                t: s.t,
                phase,
                blades: poses[k * nb..(k + 1) * nb].to_vec(),
                coning: s.coning,
                theta_collective: s.theta[0],
                accel_z: s.y[2],
            }
        })
        .collect();
    let af = cl.vehicle_model().airframe();
    let r = &cl.vehicle_model().params().rotor;
    Ok(RotorFrames {
        gearing,
        period_s: period,
        cycle_start_s: t_a,
        coning_mean: span.iter().map(|s| s.coning).sum::<f64>() / span.len() as f64,
        coning_amplitude: amplitude,
        lag_mean,
        saturated: span.iter().any(|s| s.saturated),
        geometry: RotorGeometry {
            radius: r.radius,
            hinge_offset: r.hinge_offset,
            k: af.k.into(),
            i_h: af.i_h.into(),
            j_h: af.j_h.into(),
        },
        cycle: span
            .iter()
            .map(|s| CyclePoint {
                t: s.t,
                coning: s.coning,
                theta_collective: s.theta[0],
            })
            .collect(),
        frames,
    })
}

impl RotorGeometry {
    /// Blade tip relative to the hub centre, body FRD, m: e e_r + (R - e) b with the
    /// model's blade axis b (`BladeFrame`; `j_h` carries the sense of rotation). Its height
    /// along the shaft is (R - e) sin(flap). (The 2 cm lag-flap link is not drawn.)
    pub fn tip(&self, b: &BladePose) -> [f64; 3] {
        let (k, i, j) = (self.k.into(), self.i_h.into(), self.j_h.into());
        let f = BladeFrame::new(&i, &j, &k, b.azimuth, b.flap, b.lag, 0.0, 0.0, 1.0);
        (self.hinge_offset * f.e_r + (self.radius - self.hinge_offset) * f.b).into()
    }
    /// The hinge relative to the hub centre, body FRD, m.
    pub fn hinge(&self, azimuth: f64) -> [f64; 3] {
        let (i, j): (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>) =
            (self.i_h.into(), self.j_h.into());
        let (s, c) = azimuth.sin_cos();
        (self.hinge_offset * (c * i + s * j)).into()
    }
}

impl RotorFrames {
    /// `b` with its flap and lag moved away from the cycle means by the factor `k`
    /// (k = 1: as simulated), to make sub-degree motion visible in a drawing.
    pub fn exaggerated(&self, b: &BladePose, k: f64) -> BladePose {
        BladePose {
            azimuth: b.azimuth,
            // b + (k - 1)(b - mean): exactly b at k = 1.
            flap: b.flap + (k - 1.0) * (b.flap - self.coning_mean),
            lag: b.lag + (k - 1.0) * (b.lag - self.lag_mean),
        }
    }
}

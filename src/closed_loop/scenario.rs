//! Scenarios of the coupled simulation: the forced inputs, their defaults, and the recorded
//! time history (CSV).
use std::fmt::Write as _;
use std::str::FromStr;

use crate::lti::StateSpace;
use crate::vehicle::excitation::{Excitation, Kind};

use super::error::{ClosedLoopError, Result};
use super::sim::{ClosedLoop, LoopSettings, Sample, TrimmedVehicle};

/// A forced input on one vehicle input channel (inceptor-equivalent rad, added to the pilot's
/// geared deflection; not seen by the pilot model, which only feels the accelerations).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scenario {
    /// Collective bounce perturbation: a rectangular collective pulse of `amplitude` rad from
    /// `start` for `width` s. ASSUMED defaults 0.01 rad (0.57 deg), 0.5 s, 0.1 s: short
    /// enough to excite the 2-5 Hz band of the bounce mode.
    Bounce {
        amplitude: f64,
        start: f64,
        width: f64,
    },
    /// Lateral cyclic doublet (paper Figure 8): +amplitude for `half` s from `start`, then
    /// -amplitude for `half` s. ASSUMED defaults 0.0175 rad (1 deg), 0.5 s, 0.5 s.
    RollDoublet {
        amplitude: f64,
        start: f64,
        half: f64,
    },
    /// Any `puma_node` excitation (`excitation.*` parameters): the same waveform code, so a
    /// run of `biopilot sim` and a DDS run with the same excitation get the same input.
    Excitation(Excitation),
}

impl FromStr for Scenario {
    type Err = ClosedLoopError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "bounce" => Ok(Scenario::Bounce {
                amplitude: 0.01,
                start: 0.5,
                width: 0.1,
            }),
            "roll-doublet" => Ok(Scenario::RollDoublet {
                amplitude: 0.0175,
                start: 0.5,
                half: 0.5,
            }),
            other => Err(ClosedLoopError::Input(format!(
                "unknown scenario '{other}' (expected bounce or roll-doublet)"
            ))),
        }
    }
}

impl Scenario {
    pub fn name(&self) -> &'static str {
        match self {
            Scenario::Bounce { .. } => "bounce",
            Scenario::RollDoublet { .. } => "roll-doublet",
            Scenario::Excitation(_) => "excitation",
        }
    }

    /// The scenario as a `puma_node` excitation (the pulse is a `step` of finite duration,
    /// the doublet a `doublet` of twice the half length).
    pub fn excitation(&self) -> Excitation {
        let e = Excitation::default();
        match *self {
            Scenario::Bounce {
                amplitude,
                start,
                width,
            } => Excitation {
                kind: Kind::Step,
                axis: 0,
                amplitude,
                start_s: start,
                duration_s: width,
                ..e
            },
            Scenario::RollDoublet {
                amplitude,
                start,
                half,
            } => Excitation {
                kind: Kind::Doublet,
                axis: 2,
                amplitude,
                start_s: start,
                duration_s: 2.0 * half,
                ..e
            },
            Scenario::Excitation(x) => x,
        }
    }

    /// The forced input at time `t` (evaluated by `puma_node`'s waveform code).
    pub fn disturbance(&self, t: f64) -> [f64; 4] {
        self.excitation().increments(t)
    }
}

/// A recorded run.
#[derive(Debug, Clone)]
pub struct TimeHistory {
    pub scenario: &'static str,
    pub settings: LoopSettings,
    pub samples: Vec<Sample>,
    /// Set when the vehicle diverged before the requested duration (the samples up to there
    /// are kept).
    pub stopped: Option<String>,
}

/// Runs `scenario` for `duration` s, recording every `record_every`-th step.
pub fn run(
    vehicle: &TrimmedVehicle,
    pilot: &StateSpace,
    settings: LoopSettings,
    scenario: &Scenario,
    duration: f64,
    record_every: usize,
) -> Result<TimeHistory> {
    if !(duration.is_finite() && duration > 0.0 && duration <= 600.0) {
        return Err(ClosedLoopError::Input(format!(
            "duration {duration} s: must be in (0, 600]"
        )));
    }
    if record_every == 0 {
        return Err(ClosedLoopError::Input("record_every must be >= 1".into()));
    }
    scenario
        .excitation()
        .validate()
        .map_err(ClosedLoopError::Input)?;
    let mut cl = ClosedLoop::new(vehicle, pilot, settings.clone())?;
    let n = (duration / settings.dt).round() as usize;
    let mut samples = Vec::with_capacity(n / record_every + 1);
    let mut stopped = None;
    for k in 0..n {
        let d = scenario.disturbance(cl.time());
        match cl.step(d) {
            Ok(s) => {
                if k % record_every == 0 {
                    samples.push(s);
                }
            }
            Err(e) => {
                stopped = Some(e.to_string());
                break;
            }
        }
    }
    Ok(TimeHistory {
        scenario: scenario.name(),
        settings,
        samples,
        stopped,
    })
}

/// CSV column names, in the order of [`csv_row`].
pub const CSV_HEADER: &str = "gearing,t_s,accel_x,accel_y,accel_z,ang_accel_x,ang_accel_y,ang_accel_z,rate_x,rate_y,rate_z,\
theta_collective,theta_cyclic_longitudinal,theta_cyclic_lateral,theta_pedals,\
u_collective,u_cyclic_longitudinal,u_cyclic_lateral,u_pedals,roll_rad,pitch_rad,coning_rad,thrust_n,saturated";

/// One CSV row; `gearing` labels the run (the largest axis gearing).
pub fn csv_row(out: &mut String, gearing: f64, s: &Sample) {
    let _ = write!(out, "{gearing},{}", s.t);
    for v in s.y.iter().chain(&s.theta).chain(&s.u) {
        let _ = write!(out, ",{v:e}");
    }
    let _ = writeln!(
        out,
        ",{:e},{:e},{:e},{:e},{}",
        s.roll,
        s.pitch,
        s.coning,
        s.thrust,
        u8::from(s.saturated)
    );
}

impl TimeHistory {
    /// The label of the run: the largest gearing of the axes.
    pub fn gearing_label(&self) -> f64 {
        self.settings.gearing.iter().cloned().fold(0.0, f64::max)
    }
}

/// Long-format CSV of several runs (one block of rows per run).
pub fn to_csv(runs: &[TimeHistory]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in runs {
        let g = r.gearing_label();
        for s in &r.samples {
            csv_row(&mut out, g, s);
        }
    }
    out
}

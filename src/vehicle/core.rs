//! The real-time core of `puma_node`: inceptor validation, hold with timeout
//! decay, one RK4 step of the nonlinear Puma, the pilot-seat acceleration as a
//! perturbation from trim, and the vehicle's health.
//!
//! DDS-free so that it can be tested on its own. Everything is allocated in
//! [`VehicleCore::new`] (trim, model, integrator); `accept` and `step` touch
//! only preallocated buffers. The one exception is the step on which the
//! vehicle stops (diverged or left the envelope): its reason is formatted into
//! a `String` once, after which the core never steps again.
use crate::signal::input_hold::{HoldCounters, InputHold, Reject, Stamped};
use crate::vehicle::{self, Inceptors, Model, Params, Rk4, Trim};

use super::excitation::Excitation;
use crate::vehicle::gearing_ramp::GearingRamp;
use crate::vehicle::hold::{self, Hold};

/// Inceptor fields of `InceptorDeflection` (no pedals: the pilot model has none).
pub const INCEPTOR_INPUTS: [&str; 3] = ["collective", "cyclic_longitudinal", "cyclic_lateral"];

/// Envelope of the model's validity: beyond it the node stops the vehicle.
/// The rigid-body equations hold everywhere, but trim-referenced accelerations
/// and the rotor aerodynamics (no reverse flow beyond mu ~ 0.5, fuselage tables
/// valid within +-20 deg) do not; these bounds are generous on purpose.
pub const MAX_ATTITUDE_RAD: f64 = 1.4; // 80 deg bank or pitch
pub const MAX_RATE_RAD_S: f64 = 3.0;
pub const MAX_SPEED_M_S: f64 = 120.0;

/// One inceptor sample as handed from the DDS task to the step thread:
/// [collective, cyclic_longitudinal, cyclic_lateral], rad.
pub type InceptorSample = Stamped<3>;

/// Static configuration of the core.
#[derive(Debug, Clone)]
pub struct CoreConfig {
    pub speed_kt: f64,
    pub params: Params,
    /// Vehicle step, s.
    pub dt: f64,
    /// Reject samples with any field above this magnitude, rad.
    pub max_input: f64,
    /// Wall mode: hold the last valid sample this long, then decay to trim.
    pub input_timeout_s: f64,
    pub input_decay_tau_s: f64,
    pub excitation: Excitation,
}

/// Rejection counters (only the step thread writes them).
pub type Counters = HoldCounters;

/// The accelerations one step produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutput {
    /// Pilot-seat specific force (m/s^2) then body angular acceleration
    /// (rad/s^2), REP 103 body axes (x forward, y left, z up), minus trim.
    pub accel: [f64; 6],
    /// Simulation time of the state these accelerations belong to, s.
    pub t: f64,
    /// Stamp of the pilot sample used (0 if none yet).
    pub input_stamp_ns: i64,
    /// Receive time of that sample if this step is the first to use it, else 0.
    pub fresh_received_mono_ns: u64,
    pub input_age_s: f64,
    pub timed_out: bool,
}

/// The vehicle's state of health.
#[derive(Debug, Clone, PartialEq)]
pub enum Health {
    Ok,
    /// Stopped for good at simulation time `t`; `reason` says why.
    Stopped {
        t: f64,
        reason: String,
    },
}

/// Revolution mean of the free modal accelerations with the airframe held at
/// `x0` (the rotor marching through its periodic trim).
fn mean_modal_acceleration(
    model: &mut Model,
    rk: &mut Rk4,
    trim: &Trim,
    x0: &[f64],
) -> vehicle::Result<Vec<f64>> {
    let l = *model.layout();
    let (mut x, mut dx) = (x0.to_vec(), vec![0.0; l.len]);
    let mut mean = vec![0.0; l.n_modes];
    let u = Inceptors::default();
    for k in 0..trim.steps_per_rev {
        let t = k as f64 * trim.step_s;
        model.hold_airframe = false;
        model.derivative(t, &x, &u, &mut dx)?;
        for (j, m) in mean.iter_mut().enumerate() {
            *m += dx[l.eta_dot(j)] / trim.steps_per_rev as f64;
        }
        model.hold_airframe = true;
        rk.step(model, t, trim.step_s, &mut x, &u)?;
    }
    model.hold_airframe = false;
    Ok(mean)
}

/// The trim state with the elastic modes at their static deflection under
/// the trim loads. The trim (`vehicle::trim`) holds the modes undeformed; let
/// go there, each mode would swing about its deflected position with an
/// acceleration of the order of the trim load over the modal mass (about 2 g
/// at the seat with the default modes), ringing for seconds at 2 % damping.
/// Fixed-point iteration eta += mean(eta_ddot) / omega^2 (the modal stiffness
/// over the modal mass; the coupling of the mean-axis modes to the rigid body
/// and rotor is weak) until the revolution-mean modal accelerations are below
/// 1e-6 of the first one's, at most 20 iterations. Returns the state.
pub fn settle_elastic(model: &mut Model, rk: &mut Rk4, trim: &Trim) -> Result<Vec<f64>, String> {
    let l = *model.layout();
    let omega2: Vec<f64> = model
        .params()
        .airframe
        .modes
        .iter()
        .map(|m| (2.0 * std::f64::consts::PI * m.freq_hz).powi(2))
        .collect();
    let mut x = trim.state.clone();
    let err = |e: vehicle::VehicleError| format!("static elastic deflection: {e}");
    let norm = |a: &[f64]| a.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut first = None;
    for _ in 0..20 {
        let a = mean_modal_acceleration(model, rk, trim, &x).map_err(err)?;
        let n = norm(&a);
        let f = *first.get_or_insert(n);
        if n <= 1e-6 * f || n == 0.0 {
            break;
        }
        for (j, aj) in a.iter().enumerate() {
            x[l.eta(j)] += aj / omega2[j];
        }
    }
    Ok(x)
}

/// Trim, model, integrator and the held pilot input.
pub struct VehicleCore {
    cfg: CoreConfig,
    trim: Trim,
    model: Model,
    rk: Rk4,
    x: Vec<f64>,
    dx: Vec<f64>,
    /// Trim value of the six published channels (REP 103), subtracted.
    reference: [f64; 6],
    steps: u64,
    input: InputHold<3>,
    health: Health,
    /// The gearing is applied here, not in the model (whose gearing is 1), so that it can
    /// ramp (`gearing_ramp.*`) and so that the excitation is not geared (`biopilot sim`'s
    /// convention: u = G theta + excitation). `gearing` is the current value.
    ramp: GearingRamp,
    gearing: [f64; 4],
    /// Optional voluntary-pilot hover hold (`hold.*`), about the start state.
    hold: Hold,
    hold_ref: [f64; 3],
}

/// Seat specific force and angular acceleration of `model.out` in REP 103
/// (FRD -> x, -y, -z).
fn rep103(model: &Model) -> [f64; 6] {
    let f = model.out.pilot_specific_force;
    let a = model.out.rigid_accel;
    [f.x, -f.y, -f.z, a[3], -a[4], -a[5]]
}

impl VehicleCore {
    /// Trims at `cfg.speed_kt` and starts from the trim state at t = 0.
    pub fn new(cfg: CoreConfig) -> Result<Self, String> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be positive and finite, got {v}"))
            }
        };
        positive("dt", cfg.dt)?;
        let input = InputHold::new(
            cfg.max_input,
            cfg.dt,
            cfg.input_timeout_s,
            cfg.input_decay_tau_s,
        )?;
        cfg.excitation.validate()?;
        // RK4 at 1 ms is justified in docs/puma.md (|lambda| dt = 0.22); a
        // step above 2 ms leaves that margin and is refused.
        if cfg.dt > 2e-3 {
            return Err(format!(
                "dt {} s is above the 2 ms the explicit RK4 integration is validated for",
                cfg.dt
            ));
        }
        // The model runs at its nominal gearing 1; the core applies cfg.params.gearing.
        let mut unit = cfg.params.clone();
        unit.gearing = [1.0; 4];
        let trim = vehicle::trim(cfg.speed_kt, &unit)
            .map_err(|e| format!("trim at {} kt: {e}", cfg.speed_kt))?;
        let mut model = Model::new(unit).map_err(|e| e.to_string())?;
        model.trim = trim.controls;
        let n = model.layout().len;
        let mut rk = Rk4::new(n);
        let x0 = settle_elastic(&mut model, &mut rk, &trim)?;
        let reference = Self::trim_reference(&mut model, &mut rk, &trim, &x0)?;
        let cfg_gearing = cfg.params.gearing;
        let mut core = VehicleCore {
            x: x0,
            dx: vec![0.0; n],
            cfg,
            trim,
            model,
            rk,
            reference,
            steps: 0,
            input,
            health: Health::Ok,
            ramp: GearingRamp::default(),
            gearing: cfg_gearing,
            hold: Hold::default(),
            hold_ref: [0.0; 3],
        };
        core.hold_ref = hold::reference(&core.x);
        // Fill `model.out` for the initial output.
        core.evaluate(0.0, &Inceptors::default())
            .map_err(|e| format!("initial state: {e}"))?;
        Ok(core)
    }

    /// The trim value of the published channels: their average over one rotor
    /// revolution of the periodic trim (airframe held), so the N/rev vibration
    /// at the seat stays in the published perturbation and only its mean goes.
    fn trim_reference(
        model: &mut Model,
        rk: &mut Rk4,
        trim: &Trim,
        x0: &[f64],
    ) -> Result<[f64; 6], String> {
        let mut x = x0.to_vec();
        let n = trim.steps_per_rev;
        let mut sum = [0.0; 6];
        model.hold_airframe = true;
        let u = Inceptors::default();
        for k in 0..n {
            rk.step(model, k as f64 * trim.step_s, trim.step_s, &mut x, &u)
                .map_err(|e| format!("trim reference: {e}"))?;
            for (s, v) in sum.iter_mut().zip(rep103(model)) {
                *s += v;
            }
        }
        model.hold_airframe = false;
        Ok(sum.map(|s| s / n as f64))
    }

    fn evaluate(&mut self, t: f64, u: &Inceptors) -> vehicle::Result<()> {
        self.model.derivative(t, &self.x, u, &mut self.dx)
    }

    pub fn trim(&self) -> &Trim {
        &self.trim
    }
    pub fn dt(&self) -> f64 {
        self.cfg.dt
    }
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Simulation time, s (steps x dt: no accumulated rounding).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.cfg.dt
    }
    pub fn counters(&self) -> &Counters {
        self.input.counters()
    }
    pub fn health(&self) -> &Health {
        &self.health
    }
    pub fn reference(&self) -> [f64; 6] {
        self.reference
    }
    pub fn state(&self) -> &[f64] {
        &self.x
    }
    pub fn config(&self) -> &CoreConfig {
        &self.cfg
    }

    /// The published channels at the current state (trim perturbation).
    pub fn output(&self) -> [f64; 6] {
        let y = rep103(&self.model);
        std::array::from_fn(|k| y[k] - self.reference[k])
    }

    /// Validates a sample; a valid one replaces the held input.
    pub fn accept(&mut self, s: &InceptorSample) -> Result<(), Reject> {
        self.input.accept(s)
    }

    /// Adds a gearing ramp (from the configured gearing, on simulation time).
    pub fn with_gearing_ramp(mut self, ramp: GearingRamp) -> Result<Self, String> {
        ramp.validate(&self.cfg.params.gearing)
            .map_err(|e| e.to_string())?;
        self.ramp = ramp;
        self.gearing = ramp.gearing(&self.cfg.params.gearing, self.time());
        Ok(self)
    }

    /// Adds the hover hold (`closed_loop::hold`), about the start state.
    pub fn with_hold(mut self, h: Hold) -> Result<Self, String> {
        h.validate()
            .map_err(|(name, reason)| format!("parameter {name}: {reason}"))?;
        self.hold = h;
        Ok(self)
    }

    /// Replaces the input hold's time line settings (future bound, re-arm count, lockstep
    /// gap counting; `node::input_hold`). A re-arm re-arms the input only: the vehicle is
    /// the simulator here and keeps its own time.
    pub fn with_timeline(mut self, t: crate::signal::input_hold::Timeline) -> Result<Self, String> {
        self.input = self.input.with_timeline(t)?;
        Ok(self)
    }

    /// The gearing the last step used (the configured one before the first step).
    pub fn gearing(&self) -> [f64; 4] {
        self.gearing
    }

    /// The inceptor rotations this step uses: held pilot input (decayed after a
    /// timeout in wall mode) times the gearing at time `t`, pedals 0, plus the
    /// excitation at time `t` (not geared).
    fn inceptors(&mut self, t: f64, held: &[f64; 3]) -> Inceptors {
        let e = self.cfg.excitation.increments(t);
        let g = self.ramp.gearing(&self.cfg.params.gearing, t);
        self.gearing = g;
        let h = self.hold.command(&self.x, &self.hold_ref);
        Inceptors {
            collective: g[0] * held[0] + e[0] + h[0],
            cyclic_longitudinal: g[1] * held[1] + e[1] + h[1],
            cyclic_lateral: g[2] * held[2] + e[2] + h[2],
            pedals: e[3] + h[3],
        }
    }

    fn stop(&mut self, t: f64, reason: String) {
        self.health = Health::Stopped { t, reason };
    }

    /// Checks the state after a step; `Some(reason)` when outside the envelope.
    fn envelope(&self) -> Option<String> {
        use crate::vehicle::layout::{P, PHI, U};
        let x = &self.x;
        let speed = (x[U] * x[U] + x[U + 1] * x[U + 1] + x[U + 2] * x[U + 2]).sqrt();
        if x[PHI].abs() > MAX_ATTITUDE_RAD || x[PHI + 1].abs() > MAX_ATTITUDE_RAD {
            return Some(format!(
                "left the envelope: bank {:.1} deg, pitch {:.1} deg (limit {:.0} deg)",
                x[PHI].to_degrees(),
                x[PHI + 1].to_degrees(),
                MAX_ATTITUDE_RAD.to_degrees()
            ));
        }
        if (P..P + 3).any(|k| x[k].abs() > MAX_RATE_RAD_S) {
            return Some(format!(
                "left the envelope: body rates ({:.2}, {:.2}, {:.2}) rad/s (limit {MAX_RATE_RAD_S})",
                x[P],
                x[P + 1],
                x[P + 2]
            ));
        }
        if speed > MAX_SPEED_M_S {
            return Some(format!(
                "left the envelope: speed {speed:.1} m/s (limit {MAX_SPEED_M_S})"
            ));
        }
        None
    }

    /// One vehicle step of `dt` on the held input. Returns the accelerations at
    /// the end of the step (the new state), or `None` once the vehicle has
    /// stopped (see [`Self::health`]). `decay` (wall mode) fades the held
    /// input to trim after the input timeout; lockstep passes false.
    pub fn step(&mut self, decay: bool) -> Option<StepOutput> {
        if self.health != Health::Ok {
            return None;
        }
        let t0 = self.time();
        let dt = self.cfg.dt;
        // Taken before the step can fail, as before the refactor: a stopped core is never
        // stepped again, so the hold's bookkeeping of that last step does not matter.
        let held = self.input.take(decay);
        let u = self.inceptors(t0, &held.values);
        if let Err(e) = self.rk.step(&mut self.model, t0, dt, &mut self.x, &u) {
            self.stop(t0 + dt, format!("vehicle diverged: {e}"));
            return None;
        }
        self.steps += 1;
        let t1 = self.time();
        // Accelerations of the new state. They do not depend on u (the servos
        // are states), so the input of this step is as good as the next one's.
        if let Err(e) = self.evaluate(t1, &u) {
            self.stop(t1, format!("vehicle diverged: {e}"));
            return None;
        }
        let accel = self.output();
        if accel.iter().any(|a| !a.is_finite()) {
            self.stop(t1, "vehicle diverged: non-finite seat acceleration".into());
            return None;
        }
        if let Some(reason) = self.envelope() {
            self.stop(t1, reason);
            return None;
        }
        Some(StepOutput {
            accel,
            t: t1,
            input_stamp_ns: held.stamp_ns,
            fresh_received_mono_ns: held.fresh_received_mono_ns,
            input_age_s: held.age_s,
            timed_out: held.timed_out,
        })
    }
}

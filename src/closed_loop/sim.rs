//! The coupled nonlinear simulation: the pilot model (ZOH-discretized at the step) and the
//! nonlinear SA330 model (RK4) advanced together in one process, deterministically, with the
//! conventions of the DDS pair `pilot_node` + `puma_node` in lockstep (docs/closed_loop.md,
//! "Timing"), so that the two agree sample for sample.
//!
//! One step k -> k+1 at step dt (default 1 ms), t_k = k dt:
//! 1. theta_k = sat(C x_p,k + D y_k): the pilot's inceptor rotations, clamped to the travel
//!    limits (`y_k` needs the vehicle outputs at x_k first only when D != 0; without
//!    feedthrough no extra evaluation is made). `pilot_node`: the answer to the acceleration
//!    sample stamped t_k, itself stamped t_k.
//! 2. u_k = d_k + G(t_k) (.) theta_k: the inceptor signal the vehicle's control system receives,
//!    with d_k the scenario's disturbance (a forced input, not fed through the pilot, not
//!    geared) and G the gearing per axis relative to the vehicle's nominal one (G = 0: the
//!    inceptor motion is not fed back, the paper's "baseline"), ramped by `settings.ramp`.
//!    `puma_node`: the same expression, excitation for d.
//! 3. RK4 over [t_k, t_k + dt] with u_k held; the vehicle's seat accelerations do not depend
//!    directly on u (the inceptors act through the servo states), so the outputs evaluated in
//!    the first RK4 stage are y_k exactly (`puma_node` evaluates them once more after the
//!    step and publishes them stamped t_k + dt).
//! 4. x_p,k+1 = A x_p,k + B y_k.
//!
//! The start is `puma_node`'s: its trim, its static elastic deflection and its trim
//! reference (`vehicle::core::VehicleCore::new`).
//!
//! This is the sampled-data loop whose linearization is the ZOH pilot in feedback with the
//! vehicle sampled at dt; `super::linear` analyses its continuous counterpart.
use crate::lti::StateSpace;
use crate::vehicle::layout::P;
use crate::vehicle::{Inceptors, Model, Params, Rk4, Trim};

use super::error::{ClosedLoopError, Result};
use super::pilot::DiscretePilot;
use crate::vehicle::gearing_ramp::GearingRamp;
use crate::vehicle::hold::{self, Hold};

/// ASSUMED inceptor travel about the hover trim position, rad (symmetric). Collective: half
/// of the cockpit's 24 deg lever range (data/cockpit/heliflight_r_like.csv, trim at 50 %);
/// cyclic and pedals: the `pilot_node` default output limit of 0.35 rad.
pub const DEFAULT_TRAVEL: [f64; 4] = [0.2094, 0.35, 0.35, 0.35];

/// Vehicle outputs in REP 103 body axes, perturbation from the trim mean.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VehicleOutputs(pub [f64; 9]);

/// One recorded instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// Seat specific force, angular acceleration and rates (REP 103), perturbations.
    pub y: [f64; 9],
    /// Pilot inceptor rotations after the travel limits, rad.
    pub theta: [f64; 4],
    /// Inceptor signal into the control system (disturbance + G theta), rad.
    pub u: [f64; 4],
    /// Roll and pitch attitude perturbations, rad (REP 103: roll right +, pitch nose down +).
    pub roll: f64,
    pub pitch: f64,
    /// Collective flap (coning) of the blades, rad: the mean of the flap angles.
    pub coning: f64,
    /// Main-rotor thrust, N.
    pub thrust: f64,
    /// True when some pilot channel is on its travel limit.
    pub saturated: bool,
    /// The gearing this step used (ramped).
    pub gearing: [f64; 4],
}

/// Settings of a coupled run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSettings {
    pub dt: f64,
    /// Gearing per vehicle input (collective, cyclic_longitudinal, cyclic_lateral, pedals).
    pub gearing: [f64; 4],
    /// Inceptor travel limits about trim, rad (> 0).
    pub travel: [f64; 4],
    /// Gearing ramp from `gearing` (default none).
    pub ramp: GearingRamp,
    /// Low-bandwidth attitude and vertical-speed hold (default off).
    pub hold: Hold,
}

impl Default for LoopSettings {
    fn default() -> Self {
        LoopSettings {
            dt: 1e-3,
            gearing: [1.0; 4],
            travel: DEFAULT_TRAVEL,
            ramp: GearingRamp::default(),
            hold: Hold::default(),
        }
    }
}

impl LoopSettings {
    pub fn validate(&self) -> Result<()> {
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= 2e-3) {
            return Err(ClosedLoopError::Input(format!(
                "step {} s: must be in (0, 2 ms] (RK4 stability of the rotor model, docs/puma.md)",
                self.dt
            )));
        }
        for k in 0..4 {
            if !(self.gearing[k].is_finite() && self.gearing[k] >= 0.0) {
                return Err(ClosedLoopError::Input(format!(
                    "gearing[{k}] = {}: must be finite and >= 0",
                    self.gearing[k]
                )));
            }
            if !(self.travel[k].is_finite() && self.travel[k] > 0.0) {
                return Err(ClosedLoopError::Input(format!(
                    "travel limit[{k}] = {}: must be finite and > 0",
                    self.travel[k]
                )));
            }
        }
        self.ramp
            .validate(&self.gearing)
            .map_err(|e| ClosedLoopError::Input(e.to_string()))?;
        self.hold
            .validate()
            .map_err(|(n, r)| ClosedLoopError::Input(format!("{n}: {r}")))?;
        Ok(())
    }
}

/// The trimmed vehicle a coupled run starts from (trim is the expensive part: reuse it).
#[derive(Debug, Clone)]
pub struct TrimmedVehicle {
    pub params: Params,
    pub trim: Trim,
    /// Mean REP 103 outputs over one revolution of the unperturbed trim (the reference
    /// the perturbations are measured from: seat specific force includes gravity).
    pub baseline: [f64; 9],
    pub baseline_attitude: [f64; 2],
}

/// REP 103 outputs from the model's FRD outputs and the state (rates).
fn outputs_rep103(m: &Model, x: &[f64]) -> [f64; 9] {
    let f = m.out.pilot_specific_force;
    let a = m.out.rigid_accel;
    [
        f.x,
        -f.y,
        -f.z,
        a[3],
        -a[4],
        -a[5],
        x[P],
        -x[P + 1],
        -x[P + 2],
    ]
}

impl TrimmedVehicle {
    /// Trims the vehicle (hover: `speed_kt` = 0) with the vehicle's nominal gearing 1 (the
    /// loop's gearing is applied by the loop) and starts where `puma_node` starts
    /// (`VehicleCore::new`: trim, elastic modes at their static deflection, trim reference
    /// = revolution mean of the outputs with the airframe held). The rates' reference is
    /// their trim value (the airframe is held in that mean).
    pub fn new(mut params: Params, speed_kt: f64) -> Result<Self> {
        use crate::vehicle::core::{CoreConfig, VehicleCore};
        use crate::vehicle::excitation::Excitation;
        params.gearing = [1.0; 4];
        let core = VehicleCore::new(CoreConfig {
            speed_kt,
            params: params.clone(),
            dt: 1e-3,
            max_input: 0.5,
            input_timeout_s: 0.1,
            input_decay_tau_s: 0.05,
            excitation: Excitation::default(),
        })
        .map_err(ClosedLoopError::Model)?;
        let mut trim = core.trim().clone();
        trim.state = core.state().to_vec();
        let r = core.reference();
        let x = &trim.state;
        let baseline = [
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            r[5],
            x[P],
            -x[P + 1],
            -x[P + 2],
        ];
        let baseline_attitude = [trim.attitude.phi, trim.attitude.theta];
        Ok(TrimmedVehicle {
            params,
            trim,
            baseline,
            baseline_attitude,
        })
    }
}

/// Revolutions of the settling run of [`settle_elastic`].
pub const SETTLE_REVS: usize = 8;

/// (The start `biopilot sim` used before it took `puma_node`'s; kept for comparison.)
/// The trim holds the elastic modes undeformed (docs/puma.md), so releasing them starts a
/// lightly damped (2 %) transient at 5-27 Hz that the pilot would feel for seconds, and that
/// is no part of any scenario. This settles them: `SETTLE_REVS` whole revolutions (the
/// trim's own step, so the azimuth returns to its start) of the free vehicle with every mode
/// damped at 0.7, after which the rigid-body states are put back to their trim values and
/// the rotor, inflow and servo states keep their (periodic) settled values.
pub fn settle_elastic(params: &Params, trim: &Trim) -> Result<Vec<f64>> {
    let mut p = params.clone();
    for mode in &mut p.airframe.modes {
        mode.damping_ratio = 0.7;
    }
    let mut m = Model::new(p)?;
    m.trim = trim.controls;
    let l = *m.layout();
    let mut x = trim.state.clone();
    let mut rk = Rk4::new(l.len);
    let dt = trim.step_s;
    let u = Inceptors::default();
    for k in 0..SETTLE_REVS * trim.steps_per_rev {
        rk.step(&mut m, k as f64 * dt, dt, &mut x, &u)?;
    }
    x[..crate::vehicle::layout::RIGID]
        .copy_from_slice(&trim.state[..crate::vehicle::layout::RIGID]);
    Ok(x)
}

/// Pilot and vehicle stepped together.
pub struct ClosedLoop {
    model: Model,
    rk: Rk4,
    x: Vec<f64>,
    scratch: Vec<f64>,
    k: u64,
    pilot: DiscretePilot,
    settings: LoopSettings,
    baseline: [f64; 9],
    attitude0: [f64; 2],
    blades: Vec<usize>,
    hold_ref: [f64; 3],
}

impl ClosedLoop {
    pub fn new(
        vehicle: &TrimmedVehicle,
        pilot: &StateSpace,
        settings: LoopSettings,
    ) -> Result<Self> {
        settings.validate()?;
        let pilot = DiscretePilot::new(pilot, settings.dt)?;
        let mut model = Model::new(vehicle.params.clone())?;
        model.trim = vehicle.trim.controls;
        let l = *model.layout();
        if vehicle.trim.state.len() != l.len {
            return Err(ClosedLoopError::Model(format!(
                "trim state has {} entries, the model {}",
                vehicle.trim.state.len(),
                l.len
            )));
        }
        Ok(ClosedLoop {
            rk: Rk4::new(l.len),
            x: vehicle.trim.state.clone(),
            scratch: vec![0.0; l.len],
            k: 0,
            pilot,
            baseline: vehicle.baseline,
            attitude0: vehicle.baseline_attitude,
            blades: (0..l.n_blades).map(|i| l.beta(i)).collect(),
            hold_ref: hold::reference(&vehicle.trim.state),
            model,
            settings,
        })
    }

    pub fn time(&self) -> f64 {
        self.k as f64 * self.settings.dt
    }
    pub fn settings(&self) -> &LoopSettings {
        &self.settings
    }
    /// The vehicle state x_k at `time()` (layout: `vehicle_model().layout()`), read by the
    /// rotor frames (`closed_loop::rotor_frames`).
    pub fn vehicle_state(&self) -> &[f64] {
        &self.x
    }
    pub fn vehicle_model(&self) -> &Model {
        &self.model
    }
    /// Mutable access for the before/after benchmark (`Model::reference_step`).
    #[doc(hidden)]
    pub fn vehicle_model_mut(&mut self) -> &mut Model {
        &mut self.model
    }

    /// One step with the disturbance `d` (inceptor-equivalent, rad, per vehicle input).
    /// Allocation-free. Returns the sample at the start of the step.
    pub fn step(&mut self, d: [f64; 4]) -> Result<Sample> {
        let t = self.time();
        let dt = self.settings.dt;
        let mut y = [0.0; 9];
        if self.pilot.has_feedthrough() {
            // Outputs at x_k do not depend on the inceptors (servo states in between).
            self.model
                .derivative(t, &self.x, &Inceptors::default(), &mut self.scratch)?;
            y = self.rep103_perturbation();
        }
        let mut theta = [0.0; 4];
        self.pilot.output(&y, &mut theta);
        let mut saturated = false;
        let mut u = [0.0; 4];
        let gearing = self.settings.ramp.gearing(&self.settings.gearing, t);
        let h = self.settings.hold.command(&self.x, &self.hold_ref);
        for i in 0..4 {
            let lim = self.settings.travel[i];
            if theta[i].abs() > lim {
                theta[i] = theta[i].clamp(-lim, lim);
                saturated = true;
            }
            // The order of `puma_node` (core): geared pilot, plus excitation, plus hold.
            u[i] = gearing[i] * theta[i] + d[i] + h[i];
        }
        let rates = [self.x[P], self.x[P + 1], self.x[P + 2]];
        let attitude = [
            self.x[crate::vehicle::layout::PHI],
            self.x[crate::vehicle::layout::PHI + 1],
        ];
        let coning = self.blades.iter().map(|&b| self.x[b]).sum::<f64>() / self.blades.len() as f64;
        self.rk.step(
            &mut self.model,
            t,
            dt,
            &mut self.x,
            &Inceptors::from_array(u),
        )?;
        // model.out now holds the outputs at x_k (first RK4 stage).
        let f = self.model.out.pilot_specific_force;
        let a = self.model.out.rigid_accel;
        let raw = [
            f.x, -f.y, -f.z, a[3], -a[4], -a[5], rates[0], -rates[1], -rates[2],
        ];
        for i in 0..9 {
            y[i] = raw[i] - self.baseline[i];
        }
        self.pilot.advance(&y);
        self.k += 1;
        Ok(Sample {
            t,
            y,
            theta,
            u,
            roll: attitude[0] - self.attitude0[0],
            pitch: -(attitude[1] - self.attitude0[1]),
            coning,
            thrust: self.model.out.thrust,
            saturated,
            gearing,
        })
    }

    fn rep103_perturbation(&self) -> [f64; 9] {
        let raw = outputs_rep103(&self.model, &self.x);
        std::array::from_fn(|i| raw[i] - self.baseline[i])
    }
}

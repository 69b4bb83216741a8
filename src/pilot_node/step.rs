//! The real-time core of `pilot_node`: input validation, sample hold with
//! timeout decay, one discrete state-space step, output clamping.
//!
//! Pure and DDS-free so that it can be tested (and proven allocation-free)
//! on its own. Everything is allocated in [`PilotCore::new`]; `accept` and
//! `step` touch only preallocated buffers.
use thiserror::Error;

use super::input_adapter::InputAdapter;
use crate::lti::modal_form::modal_form;
use crate::lti::step_kernel::{DenseKernel, ModalKernel};
use crate::lti::{StateSpace, TimeDomain};
use crate::signal::input_hold::{HoldCounters, InputHold, Stamped};
pub use crate::signal::input_hold::{Reject, Timeline};
use crate::signal::pao_dither::Dither;

/// The six channels an `AccelStamped` message carries, in message order
/// (REP 103 body axes of the seat, perturbation from trim).
pub const ACCEL_CHANNELS: [&str; 6] = [
    "accel_x",
    "accel_y",
    "accel_z",
    "ang_accel_x",
    "ang_accel_y",
    "ang_accel_z",
];

/// The three inceptor fields of `InceptorDeflection`, in message order.
pub const INCEPTOR_OUTPUTS: [&str; 3] = ["collective", "cyclic_longitudinal", "cyclic_lateral"];

/// One acceleration sample as handed from the DDS task to the step (the six channels in
/// [`ACCEL_CHANNELS`] order).
pub type Sample = Stamped<6>;

/// Rejection and event counters of the core (the input hold's and the output's; plain
/// integers: only the step writes them, the step loop publishes copies).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Acceptance and rejection of input samples.
    pub input: HoldCounters,
    /// Outputs that hit an output limit.
    pub clamped: u64,
    /// Steps whose model output was not finite (state reset, output 0).
    pub nonfinite_output: u64,
}

/// Static configuration of the core.
#[derive(Debug, Clone, PartialEq)]
pub struct CoreConfig {
    /// Rejection limit on the magnitude of every channel (m/s^2 or rad/s^2).
    pub max_input: f64,
    /// Symmetric limits on [collective, cyclic_longitudinal, cyclic_lateral], rad.
    pub output_limits: [f64; 3],
    /// After this long without a valid sample the held input decays (wall mode), s.
    pub input_timeout_s: f64,
    /// Time constant of that exponential decay to zero, s.
    pub input_decay_tau_s: f64,
}

#[derive(Debug, Error, PartialEq)]
pub enum CoreError {
    #[error("model input \"{0}\" cannot be supplied by geometry_msgs/msg/AccelStamped (channels: accel_x accel_y accel_z ang_accel_x ang_accel_y ang_accel_z)")]
    UnboundInput(String),
    #[error("the model must be discrete (discretize it at the node step first)")]
    NotDiscrete,
    #[error("the model has no output named collective, cyclic_longitudinal or cyclic_lateral")]
    NoInceptorOutput,
    #[error("invalid core setting: {0}")]
    Config(String),
}

/// Result of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResult {
    /// [collective, cyclic_longitudinal, cyclic_lateral], rad, finite and clamped.
    pub inceptors: [f64; 3],
    /// Stamp of the sample this step used (0 if none yet).
    pub input_stamp_ns: i64,
    /// Receive time of that sample if this is the first step to use it, else 0.
    pub fresh_received_mono_ns: u64,
    /// Seconds since the last valid sample was accepted (infinite if none).
    pub input_age_s: f64,
    /// True while the held input is decaying after a timeout.
    pub timed_out: bool,
    /// The model input of this step, in [`ACCEL_CHANNELS`] order (held, decayed).
    pub input: [f64; 6],
    /// The probing dither included in `inceptors` (zeros when off; see `pao_dither`).
    pub dither: [f64; 3],
}

/// Which kernel a [`DiscreteStepper`] may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KernelChoice {
    /// The modal kernel when the model's eigenbasis is well conditioned
    /// (see `modal_form`), else the dense one.
    Auto,
    /// Always the dense kernel.
    Dense,
}

#[derive(Debug, Clone)]
enum Kernel {
    Dense(DenseKernel),
    Modal(ModalKernel),
}

/// Discrete state-space stepper with flat, preallocated matrices: the dense
/// fused kernel, or the modal one (O(n) state update) when its basis is well
/// conditioned. Both give the same input-output map (to ~κ(T)·ε).
#[derive(Debug, Clone)]
pub struct DiscreteStepper {
    m: usize,
    p: usize,
    kernel: Kernel,
    /// Why the modal kernel was not used (None if it is, or was not asked for).
    modal_refusal: Option<String>,
}

impl DiscreteStepper {
    pub fn new(sys: &StateSpace) -> Result<Self, CoreError> {
        Self::with_kernel(sys, KernelChoice::Auto)
    }

    pub fn with_kernel(sys: &StateSpace, choice: KernelChoice) -> Result<Self, CoreError> {
        if !matches!(sys.domain(), TimeDomain::Discrete { .. }) {
            return Err(CoreError::NotDiscrete);
        }
        let (m, p) = (sys.n_inputs(), sys.n_outputs());
        let dense = || Kernel::Dense(DenseKernel::new(sys.a(), sys.b(), sys.c(), sys.d()));
        let (kernel, modal_refusal) = match choice {
            KernelChoice::Dense => (dense(), None),
            KernelChoice::Auto => match modal_form(sys.a(), sys.b(), sys.c()) {
                Ok(form) => (Kernel::Modal(ModalKernel::new(&form, sys.d())), None),
                Err(why) => (dense(), Some(why.to_string())),
            },
        };
        Ok(DiscreteStepper {
            m,
            p,
            kernel,
            modal_refusal,
        })
    }

    pub fn n_inputs(&self) -> usize {
        self.m
    }

    pub fn n_outputs(&self) -> usize {
        self.p
    }

    /// "modal" or "dense".
    pub fn kernel_name(&self) -> &'static str {
        match self.kernel {
            Kernel::Dense(_) => "dense",
            Kernel::Modal(_) => "modal",
        }
    }

    /// Why the modal kernel was refused, if it was tried and refused.
    pub fn modal_refusal(&self) -> Option<&str> {
        self.modal_refusal.as_deref()
    }

    /// y[k] = C x[k] + D u[k]; x[k+1] = A x[k] + B u[k]. Returns y[k].
    #[inline]
    pub fn step(&mut self, u: &[f64]) -> &[f64] {
        debug_assert_eq!(u.len(), self.m);
        match &mut self.kernel {
            Kernel::Dense(k) => k.step(u),
            Kernel::Modal(k) => k.step(u),
        }
    }

    pub fn reset(&mut self) {
        match &mut self.kernel {
            Kernel::Dense(k) => k.reset(),
            Kernel::Modal(k) => k.reset(),
        }
    }

    /// The physical state x (allocates: not for the step thread).
    pub fn state(&self) -> Vec<f64> {
        match &self.kernel {
            Kernel::Dense(k) => k.state(),
            Kernel::Modal(k) => k.state(),
        }
    }
}

/// Validation + hold + step + clamp, for both timing modes.
#[derive(Debug, Clone)]
pub struct PilotCore {
    cfg: CoreConfig,
    dt: f64,
    stepper: DiscreteStepper,
    /// For each model input, the message channel that feeds it.
    input_channel: Vec<usize>,
    /// For each inceptor field, the model output that feeds it (None = 0).
    output_source: [Option<usize>; 3],
    u: Vec<f64>,
    /// Simulator conventions → REP 103 SI perturbation, before the hold (`input_adapter`).
    adapter: InputAdapter,
    hold: InputHold<6>,
    dither: Dither,
    clamped: u64,
    nonfinite_output: u64,
    step_count: u64,
}

impl PilotCore {
    /// Binds model inputs to message channels and outputs to inceptor fields by
    /// name. `sys` must be discrete with step `dt`.
    pub fn new(sys: &StateSpace, cfg: CoreConfig) -> Result<Self, CoreError> {
        Self::with_kernel(sys, cfg, KernelChoice::Auto)
    }

    /// As [`PilotCore::new`] with an explicit kernel choice (benchmarks, tests).
    pub fn with_kernel(
        sys: &StateSpace,
        cfg: CoreConfig,
        choice: KernelChoice,
    ) -> Result<Self, CoreError> {
        let dt = sys.sample_time().ok_or(CoreError::NotDiscrete)?;
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(CoreError::Config(format!(
                    "{name} must be positive and finite, got {v}"
                )))
            }
        };
        let hold = InputHold::new(
            cfg.max_input,
            dt,
            cfg.input_timeout_s,
            cfg.input_decay_tau_s,
        )
        .map_err(CoreError::Config)?;
        for (name, v) in INCEPTOR_OUTPUTS.iter().zip(cfg.output_limits) {
            positive(&format!("{name}_limit"), v)?;
        }
        let input_channel = sys
            .inputs()
            .iter()
            .map(|p| {
                ACCEL_CHANNELS
                    .iter()
                    .position(|c| *c == p.name)
                    .ok_or_else(|| CoreError::UnboundInput(p.name.clone()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut output_source = [None; 3];
        for (k, name) in INCEPTOR_OUTPUTS.iter().enumerate() {
            output_source[k] = sys.outputs().iter().position(|p| p.name == *name);
        }
        if output_source.iter().all(Option::is_none) {
            return Err(CoreError::NoInceptorOutput);
        }
        let stepper = DiscreteStepper::with_kernel(sys, choice)?;
        Ok(PilotCore {
            cfg,
            dt,
            u: vec![0.0; stepper.n_inputs()],
            stepper,
            input_channel,
            output_source,
            hold,
            adapter: InputAdapter::default(),
            dither: Dither::off(),
            clamped: 0,
            nonfinite_output: 0,
            step_count: 0,
        })
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    pub fn stepper(&self) -> &DiscreteStepper {
        &self.stepper
    }

    pub fn counters(&self) -> Counters {
        Counters {
            input: *self.hold.counters(),
            clamped: self.clamped,
            nonfinite_output: self.nonfinite_output,
        }
    }

    pub fn steps(&self) -> u64 {
        self.step_count
    }

    /// Adds `dither` to the outputs from the next step on, on the inceptor fields the
    /// model drives (the others stay 0).
    pub fn set_dither(&mut self, dither: Dither) {
        self.dither = dither;
    }

    /// New symmetric output limits from the next step on (`ros2 param set limits.*`);
    /// each must be positive and finite, else nothing changes. Allocation-free.
    pub fn set_output_limits(&mut self, limits: [f64; 3]) -> bool {
        let ok = limits.iter().all(|l| l.is_finite() && *l > 0.0);
        if ok {
            self.cfg.output_limits = limits;
        }
        ok
    }

    pub fn output_limits(&self) -> [f64; 3] {
        self.cfg.output_limits
    }

    /// Maps every sample through `adapter` (axes, units, trim removal) before validation
    /// and hold; the default is the identity.
    pub fn set_input_adapter(&mut self, adapter: InputAdapter) {
        self.adapter = adapter;
    }

    pub fn input_adapter(&self) -> &InputAdapter {
        &self.adapter
    }

    /// Which inceptor fields the model drives.
    pub fn output_bound(&self) -> [bool; 3] {
        self.output_source.map(|s| s.is_some())
    }

    /// Replaces the input hold's time line settings (future bound, re-arm count, lockstep
    /// gap counting; `input_hold`).
    pub fn with_timeline(mut self, t: Timeline) -> Result<Self, CoreError> {
        self.hold = self.hold.with_timeline(t).map_err(CoreError::Config)?;
        Ok(self)
    }

    /// Maps a sample through the input adapter and validates it; a valid one replaces the
    /// held input. Rejected samples are counted and leave the state untouched. When the
    /// hold re-arms on a new time line (a simulator reset) or applies a reset request, the
    /// model state is reset to rest and the adapter starts again (its trim belongs to the
    /// old time line): the first sample of the new line is re-mapped under a fresh trim.
    pub fn accept(&mut self, s: &Sample) -> Result<(), Reject> {
        let epoch = self.hold.epoch();
        let r = if s.is_reset_request() {
            // A reset request carries no values: it must not move the adapter's trim.
            self.hold.accept(s)
        } else {
            // The adapter's trim estimate moves only on samples the hold accepts.
            let adapted = Sample {
                values: self.adapter.adapt(s.stamp_ns, &s.values),
                ..*s
            };
            self.hold.accept(&adapted)
        };
        if self.hold.epoch() != epoch {
            self.stepper.reset();
            if r.is_ok() {
                // Re-armed on (or replayed) the last mapped sample: engage the adapter
                // again on it and hold its value under the new trim.
                if let Some(values) = self.adapter.restart_on_pending() {
                    self.hold.replace_held(values);
                }
            } else {
                self.adapter.reset();
            }
        } else if r.is_ok() {
            self.adapter.commit(s.stamp_ns);
        }
        r
    }

    /// One model step on the held input. In wall mode (`decay` true) the
    /// input is held and, after `input_timeout_s` without a valid sample,
    /// decays exponentially to zero; lockstep calls this once per accepted
    /// sample with `decay` false.
    pub fn step(&mut self, decay: bool) -> StepResult {
        let held = self.hold.take(decay);
        for (uj, &ch) in self.u.iter_mut().zip(&self.input_channel) {
            *uj = held.values[ch];
        }
        let y = self.stepper.step(&self.u);
        let mut out = [0.0; 3];
        let mut finite = true;
        for (o, src) in out.iter_mut().zip(self.output_source) {
            if let Some(i) = src {
                *o = y[i];
                finite &= o.is_finite();
            }
        }
        if !finite {
            // Only an unstable model can get here (inputs are finite and bounded):
            // restart from rest rather than publish garbage.
            self.nonfinite_output += 1;
            self.stepper.reset();
            out = [0.0; 3];
        }
        // The dither enters before the limits, as any other output would.
        let mut dither = self.dither.sample();
        for ((o, r), src) in out.iter_mut().zip(&mut dither).zip(self.output_source) {
            if src.is_some() {
                *o += *r;
            } else {
                *r = 0.0;
            }
        }
        for (o, lim) in out.iter_mut().zip(self.cfg.output_limits) {
            if o.abs() > lim {
                *o = o.clamp(-lim, lim);
                self.clamped += 1;
            }
        }
        self.step_count += 1;
        StepResult {
            inceptors: out,
            input_stamp_ns: held.stamp_ns,
            fresh_received_mono_ns: held.fresh_received_mono_ns,
            input_age_s: held.age_s,
            timed_out: held.timed_out,
            input: held.values,
            dither,
        }
    }

    /// Seconds since the last valid sample, in model time.
    pub fn input_age_s(&self) -> f64 {
        self.hold.age_s()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::Port;
    use faer::Mat;
    /// From the input adapter's tests (`input_adapter`): the trim inside a whole core.
    #[test]
    fn in_the_core_only_accepted_samples_move_the_trim() {
        use crate::pilot_node::input_adapter::{AdapterConfig, Frame, Kind, LinearUnits};
        // y = 0.01 accel_z (feedthrough), JSBSim's convention in: FRD, ft/s^2, total.
        let sys = StateSpace::new(
            Mat::zeros(1, 1),
            Mat::zeros(1, 1),
            Mat::zeros(1, 1),
            Mat::from_fn(1, 1, |_, _| 0.01),
            vec![Port::new("accel_z", "m/s^2")],
            vec![Port::new("collective", "rad")],
            TimeDomain::Discrete { dt: 0.001 },
        )
        .unwrap();
        let mut core = PilotCore::new(
            &sys,
            CoreConfig {
                max_input: 20.0,
                output_limits: [1.0; 3],
                input_timeout_s: 1.0,
                input_decay_tau_s: 1.0,
            },
        )
        .unwrap();
        core.set_input_adapter(InputAdapter::new(AdapterConfig {
            frame: Frame::Frd,
            linear_units: LinearUnits::Imperial,
            linear_kind: Kind::Total,
            ..AdapterConfig::default()
        }));
        let s = |stamp: i64, fz_ft: f64| Sample {
            stamp_ns: stamp,
            values: [0.0, 0.0, fz_ft, 0.0, 0.0, 0.0],
            received_mono_ns: 1,
        };
        // Hover: -32.174 ft/s^2 along FRD z is the trim; the first step sees 0.
        core.accept(&s(1, -32.174)).unwrap();
        assert_eq!(core.step(false).inceptors[0], 0.0);
        // 1000 ft/s^2 is over max_input after the trim is removed: rejected, trim kept.
        assert_eq!(core.accept(&s(2, 1000.0)), Err(Reject::OverLimit));
        // 1 ft/s^2 more upward specific force (FRD z more negative) = +0.3048 m/s^2 up.
        core.accept(&s(3, -33.174)).unwrap();
        let y = core.step(false).inceptors[0];
        assert!((y - 0.01 * 0.3048).abs() < 1e-15, "{y}");
        assert_eq!(core.input_adapter().trim()[2], -32.174 * -0.3048);
    }

    /// The embedded default pilot model (`pilot::default_model`) binds to this core's channels.
    #[test]
    fn ports_bind_to_the_node_channels() {
        let mf = crate::pilot::default_model::load();
        let inputs: Vec<&str> = mf.model.inputs().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(inputs, ACCEL_CHANNELS);
        let outputs: Vec<&str> = mf.model.outputs().iter().map(|p| p.name.as_str()).collect();
        assert_eq!(outputs, INCEPTOR_OUTPUTS);
        assert!(mf.model.is_continuous());
    }

    /// x[k+1] = a x[k] + b u, y = c x + d u, a first-order discrete system.
    fn first_order(a: f64, b: f64, c: f64, d: f64, input: &str, output: &str) -> StateSpace {
        StateSpace::new(
            Mat::from_fn(1, 1, |_, _| a),
            Mat::from_fn(1, 1, |_, _| b),
            Mat::from_fn(1, 1, |_, _| c),
            Mat::from_fn(1, 1, |_, _| d),
            vec![Port::new(input, "m/s^2")],
            vec![Port::new(output, "rad")],
            TimeDomain::Discrete { dt: 0.001 },
        )
        .unwrap()
    }

    fn cfg() -> CoreConfig {
        CoreConfig {
            max_input: 50.0,
            output_limits: [1.0, 1.0, 1.0],
            input_timeout_s: 0.01,
            input_decay_tau_s: 0.005,
        }
    }

    fn sample(stamp: i64, az: f64) -> Sample {
        Sample {
            stamp_ns: stamp,
            values: [0.0, 0.0, az, 0.0, 0.0, 0.0],
            received_mono_ns: 7,
        }
    }

    #[test]
    fn stepper_matches_recursion_by_hand() {
        let sys = first_order(0.5, 2.0, 3.0, 0.25, "accel_z", "collective");
        let mut s = DiscreteStepper::new(&sys).unwrap();
        let (mut x, u) = (0.0, [1.0, -2.0, 0.5, 4.0]);
        for uk in u {
            let y = s.step(&[uk])[0];
            assert_eq!(y, 3.0 * x + 0.25 * uk);
            x = 0.5 * x + 2.0 * uk;
        }
    }

    #[test]
    fn stepper_multi_state_matches_dense_product() {
        // 3 states, 2 inputs, 2 outputs with distinct entries.
        let a = Mat::from_fn(3, 3, |i, j| 0.1 * (i as f64) - 0.05 * (j as f64) + 0.01);
        let b = Mat::from_fn(3, 2, |i, j| (i + 2 * j) as f64 * 0.3 - 0.2);
        let c = Mat::from_fn(2, 3, |i, j| (i * 3 + j) as f64 * 0.1 - 0.25);
        let d = Mat::from_fn(2, 2, |i, j| if i == j { 0.5 } else { -0.1 });
        let ports = |names: &[&str]| names.iter().map(|n| Port::new(*n, "-")).collect();
        let sys = StateSpace::new(
            a.clone(),
            b.clone(),
            c.clone(),
            d.clone(),
            ports(&["accel_x", "accel_z"]),
            ports(&["collective", "cyclic_lateral"]),
            TimeDomain::Discrete { dt: 0.01 },
        )
        .unwrap();
        let mut st = DiscreteStepper::new(&sys).unwrap();
        let mut x = Mat::<f64>::zeros(3, 1);
        for k in 0..20 {
            let u = Mat::from_fn(2, 1, |i, _| ((k * 7 + i * 3) % 5) as f64 - 2.0);
            let y_ref = &c * &x + &d * &u;
            let y = st.step(&[u[(0, 0)], u[(1, 0)]]).to_vec();
            for i in 0..2 {
                assert!((y[i] - y_ref[(i, 0)]).abs() < 1e-12);
            }
            x = &a * &x + &b * &u;
        }
    }

    #[test]
    fn unbound_input_is_a_start_up_error() {
        let sys = first_order(0.5, 1.0, 1.0, 0.0, "pedal_force", "collective");
        let err = PilotCore::new(&sys, cfg()).unwrap_err();
        assert_eq!(err, CoreError::UnboundInput("pedal_force".into()));
    }

    #[test]
    fn continuous_model_is_refused() {
        let mut sys = first_order(0.5, 1.0, 1.0, 0.0, "accel_z", "collective");
        sys = StateSpace::new(
            sys.a().clone(),
            sys.b().clone(),
            sys.c().clone(),
            sys.d().clone(),
            sys.inputs().to_vec(),
            sys.outputs().to_vec(),
            TimeDomain::Continuous,
        )
        .unwrap();
        assert_eq!(
            PilotCore::new(&sys, cfg()).unwrap_err(),
            CoreError::NotDiscrete
        );
    }

    #[test]
    fn missing_outputs_are_zero_and_reported_unbound() {
        let sys = first_order(0.0, 1.0, 1.0, 0.0, "accel_z", "cyclic_lateral");
        let mut core = PilotCore::new(&sys, cfg()).unwrap();
        assert_eq!(core.output_bound(), [false, false, true]);
        core.accept(&sample(1, 0.5)).unwrap();
        core.step(true);
        let r = core.step(true);
        assert_eq!(r.inceptors, [0.0, 0.0, 0.5]);
    }

    #[test]
    fn bad_samples_are_rejected_counted_and_not_used() {
        // Pure feedthrough y = u so the held input is visible in the output.
        let sys = first_order(0.0, 0.0, 0.0, 0.01, "accel_z", "collective");
        let mut core = PilotCore::new(&sys, cfg()).unwrap();
        assert_eq!(core.accept(&sample(10, 2.0)), Ok(()));
        assert_eq!(core.accept(&sample(11, f64::NAN)), Err(Reject::NonFinite));
        assert_eq!(
            core.accept(&sample(12, f64::INFINITY)),
            Err(Reject::NonFinite)
        );
        assert_eq!(core.accept(&sample(13, 1e6)), Err(Reject::OverLimit));
        assert_eq!(core.accept(&sample(10, 3.0)), Err(Reject::Duplicate));
        assert_eq!(core.accept(&sample(5, 3.0)), Err(Reject::Late));
        let r = core.step(true);
        assert_eq!(r.inceptors[0], 0.02);
        assert_eq!(r.input_stamp_ns, 10);
        let c = core.counters().input;
        assert_eq!(
            (c.accepted, c.nonfinite, c.over_limit, c.duplicate, c.late),
            (1, 2, 1, 1, 1)
        );
        assert_eq!(c.rejected(), 5);
    }

    #[test]
    fn burst_keeps_newest_and_counts_superseded() {
        let sys = first_order(0.0, 0.0, 0.0, 0.01, "accel_z", "collective");
        let mut core = PilotCore::new(&sys, cfg()).unwrap();
        for k in 1..=5 {
            core.accept(&sample(k, k as f64)).unwrap();
        }
        let r = core.step(true);
        assert_eq!(r.inceptors[0], 0.05);
        assert_eq!(core.counters().input.superseded, 4);
        assert_eq!(r.fresh_received_mono_ns, 7);
        assert_eq!(core.step(true).fresh_received_mono_ns, 0);
    }

    #[test]
    fn output_is_clamped_to_limits() {
        let sys = first_order(0.0, 0.0, 0.0, 0.1, "accel_z", "collective");
        let mut core = PilotCore::new(&sys, cfg()).unwrap();
        core.accept(&sample(1, 40.0)).unwrap();
        assert_eq!(core.step(true).inceptors[0], 1.0);
        core.accept(&sample(2, -40.0)).unwrap();
        assert_eq!(core.step(true).inceptors[0], -1.0);
        assert_eq!(core.counters().clamped, 2);
    }

    #[test]
    fn held_input_decays_after_timeout() {
        // dt 1 ms, timeout 10 ms, tau 5 ms: feedthrough shows the input gain.
        let sys = first_order(0.0, 0.0, 0.0, 0.01, "accel_z", "collective");
        let mut core = PilotCore::new(&sys, cfg()).unwrap();
        core.accept(&sample(1, 10.0)).unwrap();
        let mut outs = Vec::new();
        for _ in 0..40 {
            outs.push(core.step(true));
        }
        // Held exactly while the age is within the timeout (age 0..=10 ms).
        for r in &outs[..11] {
            assert_eq!(r.inceptors[0], 0.1);
            assert!(!r.timed_out);
        }
        // Then each step multiplies by exp(-dt/tau).
        let f = (-0.001f64 / 0.005).exp();
        for (k, r) in outs[11..].iter().enumerate() {
            assert!(r.timed_out);
            let expected = 0.1 * f.powi(k as i32 + 1);
            assert!((r.inceptors[0] - expected).abs() < 1e-15);
        }
        // A new sample restores the full input.
        core.accept(&sample(2, 10.0)).unwrap();
        assert_eq!(core.step(true).inceptors[0], 0.1);
    }

    #[test]
    fn lockstep_does_not_decay() {
        let sys = first_order(0.0, 0.0, 0.0, 0.01, "accel_z", "collective");
        let mut core = PilotCore::new(&sys, cfg()).unwrap();
        core.accept(&sample(1, 10.0)).unwrap();
        for _ in 0..100 {
            assert_eq!(core.step(false).inceptors[0], 0.1);
        }
    }

    #[test]
    fn unstable_model_output_stays_finite() {
        let sys = first_order(1e200, 1.0, 1e200, 0.0, "accel_z", "collective");
        let mut core = PilotCore::new(&sys, cfg()).unwrap();
        core.accept(&sample(1, 1.0)).unwrap();
        for _ in 0..10 {
            let r = core.step(true);
            assert!(r.inceptors.iter().all(|v| v.is_finite() && v.abs() <= 1.0));
        }
        assert!(core.counters().nonfinite_output > 0);
    }

    #[test]
    fn a_re_arm_or_a_reset_request_restarts_the_model_from_rest() {
        // x[k+1] = 0.9 x + u, y = x: the state remembers the old time line.
        let sys = first_order(0.9, 1.0, 1.0, 0.0, "accel_z", "collective");
        let t = Timeline {
            max_jump_ns: 1_000,
            rearm_samples: 2,
            expected_step_ns: 0,
        };
        let mut core = PilotCore::new(&sys, cfg())
            .unwrap()
            .with_timeline(t)
            .unwrap();
        let mut fresh = core.clone();
        for k in 0..50 {
            core.accept(&sample(10_000 + k, 0.1)).unwrap();
            core.step(false);
        }
        // A backwards time line: the second consistent sample re-arms.
        assert_eq!(core.accept(&sample(5, 0.2)), Err(Reject::Late));
        assert_eq!(core.accept(&sample(6, 0.2)), Ok(()));
        fresh.accept(&sample(6, 0.2)).unwrap();
        for k in 0..5 {
            let (a, b) = (core.step(false), fresh.step(false));
            assert_eq!(a.inceptors, b.inceptors, "step {k} after the re-arm");
            core.accept(&sample(7 + k, 0.3)).unwrap();
            fresh.accept(&sample(7 + k, 0.3)).unwrap();
        }
        assert_eq!(core.counters().input.time_resets, 1);
        // A reset request: zero input from rest until the next sample.
        assert_eq!(
            core.accept(&Sample::reset_request(0)),
            Err(Reject::ResetApplied)
        );
        assert_eq!(core.step(false).inceptors, [0.0; 3]);
        assert_eq!(core.counters().input.reset_requests, 1);
    }

    #[test]
    fn no_sample_means_zero_input() {
        let sys = first_order(0.0, 0.0, 0.0, 0.01, "accel_z", "collective");
        let mut core = PilotCore::new(&sys, cfg()).unwrap();
        let r = core.step(true);
        assert_eq!(r.inceptors, [0.0; 3]);
        assert!(r.input_age_s.is_infinite());
    }
}

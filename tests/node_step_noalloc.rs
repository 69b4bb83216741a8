//! Proves the step allocates nothing (wall: on the step thread; lockstep: inline
//! on the I/O task, lockstep_io.rs): the embedded model and a
//! 64-state, 6-input, 3-output model, wall and lockstep iterations, including
//! the ring transfers, the eventfd wake-up, the PAO tap and a run-time change of the
//! output limits, all run under assert_no_alloc; with the simulator input adapter (axes,
//! units, trim capture or washout) as well. (Recording and the live view are not on the
//! step: the I/O tasks log what they publish, `ros::media`.)
//! One test function, because the violation counter is process-global.
use std::sync::Arc;

use assert_no_alloc::{assert_no_alloc, reset_violation_count, violation_count, AllocDisabler};
use biopilot::lti::at_step;
use biopilot::lti::{Port, StateSpace, TimeDomain};
use biopilot::pilot::default_model;
use biopilot::pilot_node::input_adapter::{
    AdapterConfig, AngularUnits, Frame, InputAdapter, Kind, LinearUnits, TrimMethod,
};
use biopilot::pilot_node::runtime_params::SharedLimits;
use biopilot::pilot_node::step::{CoreConfig, KernelChoice, PilotCore, Sample, ACCEL_CHANNELS};
use biopilot::pilot_node::step_loop::{EventFd, SharedStats, StepLoop};
use biopilot::runtime::pao_tap::tap;
use biopilot::signal::pao_dither::Dither;
use faer::Mat;

#[global_allocator]
static A: AllocDisabler = AllocDisabler;

fn cfg() -> CoreConfig {
    CoreConfig {
        max_input: 100.0,
        output_limits: [0.35; 3],
        input_timeout_s: 0.01,
        input_decay_tau_s: 0.005,
    }
}

/// A stable 64-state model with all six channels in and three inceptors out.
fn big_model() -> StateSpace {
    let n = 64;
    let a = Mat::from_fn(n, n, |i, j| {
        if i == j {
            0.9
        } else {
            0.001 * (((i * 7 + j * 3) % 11) as f64 - 5.0)
        }
    });
    let b = Mat::from_fn(n, 6, |i, j| 0.01 * ((i + j) % 5) as f64);
    let c = Mat::from_fn(3, n, |i, j| 0.01 * ((i * 5 + j) % 7) as f64);
    let inputs = ACCEL_CHANNELS
        .iter()
        .map(|c| Port::new(*c, "m/s^2"))
        .collect();
    let outputs = ["collective", "cyclic_longitudinal", "cyclic_lateral"]
        .iter()
        .map(|c| Port::new(*c, "rad"))
        .collect();
    StateSpace::new(
        a,
        b,
        c,
        Mat::zeros(3, 6),
        inputs,
        outputs,
        TimeDomain::Discrete { dt: 0.001 },
    )
    .unwrap()
}

fn sample(k: i64) -> Sample {
    let v = (k as f64 * 0.01).sin();
    Sample {
        stamp_ns: 1_000_000 * k,
        values: [v, -v, 2.0 * v, 0.1 * v, 0.0, f64::from(k as i32 % 3)],
        received_mono_ns: 1,
    }
}

fn exercise(mut core: PilotCore, label: &str) {
    // With the online PAO margin on: the dither in the step, the tap push per step.
    core.set_dither(Dither::multisine([0.002, 0.001, 0.003], 4096, 1e-3, (1.0, 20.0)).unwrap());
    let (tap_w, mut tap_r) = tap(1024);
    let (mut in_p, in_c) = rtrb::RingBuffer::new(64);
    let (out_p, mut out_c) = rtrb::RingBuffer::new(64);
    let wake = EventFd::new().unwrap();
    let mut lp = StepLoop::new(
        core,
        in_c,
        out_p,
        Arc::new(SharedStats::default()),
        wake.try_clone().unwrap(),
    );
    lp.tap = Some(tap_w);
    // Run-time output limits (`ros2 param set limits.*`), changed mid-run below.
    let limits = Arc::new(SharedLimits::new([0.35; 3]));
    lp.limits = Some(limits.clone());
    reset_violation_count();
    for k in 1..200i64 {
        // Every few steps a burst, a duplicate and a NaN arrive.
        in_p.push(sample(k)).unwrap();
        if k % 5 == 0 {
            in_p.push(sample(k)).unwrap();
            let mut bad = sample(k + 1);
            bad.values[2] = f64::NAN;
            in_p.push(bad).unwrap();
        }
        assert_no_alloc(|| lp.wall_iteration(0, 10, 1_000 * k));
        while out_c.pop().is_ok() {}
    }
    for k in 200..400i64 {
        if k == 300 {
            limits.store([1e-4, 0.35, 0.35]);
        }
        in_p.push(sample(k)).unwrap();
        in_p.push(sample(k - 100)).unwrap(); // late: rejected
        let n = assert_no_alloc(|| lp.lockstep_iteration());
        assert_eq!(n, 1);
        while out_c.pop().is_ok() {}
    }
    assert_eq!(violation_count(), 0, "{label}: the step allocated");
    assert_eq!(
        lp.core.output_limits(),
        [1e-4, 0.35, 0.35],
        "{label}: new limits taken"
    );
    assert!(lp.core.counters().input.late >= 200);
    // Every step reached the tap, dither included.
    let mut taken = Vec::new();
    tap_r.drain(&mut taken);
    assert_eq!(taken.len() as u64, lp.core.steps());
    assert!(
        taken.iter().any(|t| t.dither[0] != 0.0) && taken.iter().all(|t| t.dither[0].abs() < 0.01)
    );
    assert!(wake.drain());
}

#[test]
fn step_work_does_not_allocate() {
    // Negative control: the detector sees an allocation in scope.
    reset_violation_count();
    let v = assert_no_alloc(|| vec![1u8; 16]);
    assert_eq!(v.len(), 16);
    assert!(
        violation_count() > 0,
        "assert_no_alloc does not detect allocations"
    );

    let embedded = at_step::at_step(&default_model::load().model, 0.001).unwrap();
    // Both kernels: the modal one the node picks and the dense fallback.
    for choice in [KernelChoice::Auto, KernelChoice::Dense] {
        for (sys, name) in [(&embedded, "embedded"), (&big_model(), "64-state")] {
            let core = PilotCore::with_kernel(sys, cfg(), choice).unwrap();
            let label = format!("{name} model, {} kernel", core.stepper().kernel_name());
            exercise(core, &label);
        }
    }
    // The input adapter in the step (issue 18): FRD, imperial, degrees, total inputs, with
    // both trim methods (the washout computes an exp per sample; the capture a mean).
    for trim in [
        TrimMethod::Washout { corner_hz: 0.05 },
        TrimMethod::Capture { window_s: 0.05 },
    ] {
        let mut core = PilotCore::new(&embedded, cfg()).unwrap();
        core.set_input_adapter(InputAdapter::new(AdapterConfig {
            frame: Frame::Frd,
            linear_units: LinearUnits::Imperial,
            angular_units: AngularUnits::Deg,
            linear_kind: Kind::Total,
            angular_kind: Kind::Total,
            trim,
        }));
        exercise(
            core,
            &format!("embedded model, simulator adapter, {trim:?}"),
        );
    }
}

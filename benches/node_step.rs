//! pilot_node step time: validation + hold + one discrete step + clamping
//! (`PilotCore::accept` + `step`), for the embedded default pilot model (the
//! reduced full pilot, ZOH at 1 kHz) and a 64-state, 6-input, 3-output model, each with the
//! kernel the node picks (modal: the eigenbasis is well conditioned) and with
//! the dense fallback kernel forced. Target < 1 us.
//! Run with `cargo bench --bench node_step`.
use std::hint::black_box;
use std::time::Duration;

use biopilot::lti::{discretize, Discretization, Port, StateSpace, TimeDomain};
use biopilot::pilot::default_model;
use biopilot::pilot_node::step::{
    CoreConfig, KernelChoice, PilotCore, Sample, ACCEL_CHANNELS, INCEPTOR_OUTPUTS,
};
use biopilot::signal::pao_dither::Dither;
use criterion::{criterion_group, criterion_main, Criterion};
use faer::Mat;

fn cfg() -> CoreConfig {
    CoreConfig {
        max_input: 100.0,
        output_limits: [10.0; 3],
        input_timeout_s: 0.1,
        input_decay_tau_s: 0.05,
    }
}

/// Stable continuous 64-state model (32 damped modes, coupled), ZOH at 1 kHz:
/// a dense discrete A, as a detailed pilot model would give.
fn model_64() -> StateSpace {
    let n = 64;
    let a = Mat::from_fn(n, n, |i, j| {
        let m = i / 2;
        let w = 2.0 * std::f64::consts::PI * (0.5 + m as f64);
        match (i % 2, j) {
            (0, j) if j == i + 1 => 1.0,
            (1, j) if j == i - 1 => -w * w,
            (1, j) if j == i => -0.4 * w,
            (1, j) if j % 2 == 0 => 0.5 * (((i * 13 + j * 7) % 9) as f64 - 4.0),
            _ => 0.0,
        }
    });
    let b = Mat::from_fn(n, 6, |i, j| {
        if i % 2 == 1 {
            ((i + 3 * j) % 5) as f64 - 2.0
        } else {
            0.0
        }
    });
    let c = Mat::from_fn(3, n, |i, j| 0.01 * (((i * 11 + j) % 7) as f64 - 3.0));
    let sys = StateSpace::new(
        a,
        b,
        c,
        Mat::zeros(3, 6),
        ACCEL_CHANNELS
            .iter()
            .map(|c| Port::new(*c, "m/s^2"))
            .collect(),
        INCEPTOR_OUTPUTS
            .iter()
            .map(|c| Port::new(*c, "rad"))
            .collect(),
        TimeDomain::Continuous,
    )
    .unwrap();
    discretize(&sys, 0.001, Discretization::Zoh).unwrap()
}

/// `kernel`: which kernel the core must have ended up with (the bench name says it).
fn bench_core(c: &mut Criterion, name: &str, sys: &StateSpace, choice: KernelChoice, kernel: &str) {
    bench_core_with(c, name, sys, choice, kernel, None);
}

/// As `bench_core`, with the online PAO margin's dither in the step when given.
fn bench_core_with(
    c: &mut Criterion,
    name: &str,
    sys: &StateSpace,
    choice: KernelChoice,
    kernel: &str,
    dither: Option<Dither>,
) {
    let mut core = PilotCore::with_kernel(sys, cfg(), choice).unwrap();
    if let Some(d) = dither {
        core.set_dither(d);
    }
    assert_eq!(
        core.stepper().kernel_name(),
        kernel,
        "{name}: {:?}",
        core.stepper().modal_refusal()
    );
    let mut k = 0i64;
    c.bench_function(name, |b| {
        b.iter(|| {
            k += 1;
            let v = (k % 200) as f64 * 0.01 - 1.0;
            let s = Sample {
                stamp_ns: k,
                values: [v, -v, v, 0.1 * v, -0.1 * v, 0.2 * v],
                received_mono_ns: 1,
            };
            let _ = core.accept(black_box(&s));
            black_box(core.step(true))
        })
    });
}

fn benches(c: &mut Criterion) {
    let embedded = discretize(&default_model::load().model, 0.001, Discretization::Zoh).unwrap();
    let big = model_64();
    let (auto, dense) = (KernelChoice::Auto, KernelChoice::Dense);
    let n = embedded.n_states();
    let modal_name = format!("pilot_step/embedded_default_{n}_states_modal");
    let dense_name = format!("pilot_step/embedded_default_{n}_states_dense");
    bench_core(c, &modal_name, &embedded, auto, "modal");
    bench_core(c, &dense_name, &embedded, dense, "dense");
    // The node's default online-margin dither (16.384 s multisine on the three axes).
    let dither = Dither::multisine([0.002; 3], 16_384, 0.001, (0.5, 20.0)).unwrap();
    bench_core_with(
        c,
        &format!("{modal_name}_pao_dither"),
        &embedded,
        auto,
        "modal",
        Some(dither),
    );
    bench_core(
        c,
        "pilot_step/64_states_6_in_3_out_modal",
        &big,
        auto,
        "modal",
    );
    bench_core(
        c,
        "pilot_step/64_states_6_in_3_out_dense",
        &big,
        dense,
        "dense",
    );
}

criterion_group! {
    name = node_step;
    config = Criterion::default().measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1));
    targets = benches
}
criterion_main!(node_step);

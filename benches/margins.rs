//! The model-based PAO margin recompute (issues 15 and 20, target <= 50 ms for the default
//! pilot x hover Puma): what `pilot_node`'s monitor does when the gearing changes, i.e.
//! `closed_loop::analyze` (closed-loop eigenvalues for the verdict, the generalized Nyquist
//! count of every ray checked against them) on a `LoopModel` prepared once at start-up.
//! Measured as wall time and, because the machine is shared, also as the CPU time of the
//! calling thread (criterion `iter_custom`), which the other processes do not inflate.
//! `legacy_band_limited` is the pre-issue-15 computation (`axis_margin` per axis and the
//! characteristic-loci cyclic margin on 1-20 Hz, Hessenberg FRF), for the ratio in one run.
use std::hint::black_box;
use std::time::{Duration, Instant};

use biopilot::closed_loop::{
    analyze, axis_margin, default_pilot, default_vehicle, mimo, AnalysisOptions, LoopModel,
};
use criterion::{criterion_group, criterion_main, Criterion};

fn thread_cpu() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes the timespec it is given.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

fn bench(c: &mut Criterion) {
    let vehicle = default_vehicle().expect("embedded vehicle").model;
    let pilot = default_pilot().model;
    let name = format!(
        "default_pilot_{}_states_x_hover_{}_states",
        pilot.n_states(),
        vehicle.n_states()
    );
    let mut g = c.benchmark_group("pao_margin_recompute");
    g.sample_size(20);
    let mut lm = LoopModel::new(&vehicle, &pilot).expect("loop model");
    let opts = AnalysisOptions {
        threads: 1,
        ..AnalysisOptions::default()
    };
    // Alternate two gearings so that nothing is cached between iterations but T itself.
    let mut flip = false;
    let mut next_gearing = move || {
        flip = !flip;
        if flip {
            [1.0, 1.0, 1.0, 1.0]
        } else {
            [0.8, 1.0, 1.0, 1.0]
        }
    };
    g.bench_function(format!("{name}/wall"), |b| {
        b.iter(|| black_box(analyze(&mut lm, &next_gearing(), &opts).unwrap()))
    });
    g.bench_function(format!("{name}/thread_cpu"), |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let g = next_gearing();
                let t0 = thread_cpu();
                black_box(analyze(&mut lm, &g, &opts).unwrap());
                total += thread_cpu() - t0;
            }
            total
        })
    });
    g.bench_function(format!("{name}/prepare_loop_model"), |b| {
        b.iter(|| black_box(LoopModel::new(&vehicle, &pilot).unwrap()))
    });
    g.sample_size(10);
    g.bench_function(format!("{name}/legacy_band_limited"), |b| {
        b.iter_custom(|iters| {
            let t0 = Instant::now();
            for _ in 0..iters {
                let gg = next_gearing();
                for p in pilot.outputs() {
                    black_box(axis_margin(&vehicle, &pilot, &gg, &p.name, (1.0, 20.0)).unwrap());
                }
                black_box(mimo::cyclic_margin(&vehicle, &pilot, &gg, (1.0, 20.0)).unwrap());
            }
            t0.elapsed()
        })
    });
    g.finish();
}

criterion_group! {
    name = margins;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(6));
    targets = bench
}
criterion_main!(margins);

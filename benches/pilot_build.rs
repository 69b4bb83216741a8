//! One full pilot build (issue 6 target: under 2 s): torso CMS assembly,
//! static optimization and linearization of both arms, coupling, balanced
//! truncation with the order search, and the FRF of every channel of the
//! full and reduced models at 500 frequencies; default (cockpit) seat, and
//! the build alone with the passive torso (`seat none`) beside it.
use biopilot::lti::freq_response;
use biopilot::pilot::arms::ArmsConfig;
use biopilot::pilot::coupled::build::band_frequencies;
use biopilot::pilot::coupled::{build_reduced, BuildOptions, PilotOptions};
use biopilot::pilot::torso::Seat;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let cfg = ArmsConfig::shipped().unwrap();
    let opts = BuildOptions::default();
    let freqs = band_frequencies((0.1, 15.0), 500).unwrap();
    let mut g = c.benchmark_group("pilot_build");
    g.sample_size(10);
    g.bench_function("full_build_PT_50_reduce_frf500", |b| {
        b.iter(|| {
            let built = build_reduced(&opts, &cfg, &mut |_| {}).unwrap();
            let full = freq_response(&built.full.ss, &freqs).unwrap();
            let red = freq_response(&built.file.model, &freqs).unwrap();
            (full, red)
        })
    });
    // The same build on the passive torso (issue 13: what the trunk support costs).
    let none = BuildOptions {
        pilot: PilotOptions {
            seat: Seat::None,
            ..PilotOptions::default()
        },
        ..BuildOptions::default()
    };
    g.bench_function("full_build_PT_50_reduce_frf500_seat_none", |b| {
        b.iter(|| build_reduced(&none, &cfg, &mut |_| {}).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! What recording costs the I/O thread per message (issue 19): `Tap::log` (CDR
//! serialization + a non-blocking hand-off to the media thread, which writes the MCAP file
//! with zstd chunks) for the two 1 kHz topics, against building the same message alone.
//! Run with `cargo bench --bench media`.
use std::hint::black_box;
use std::time::{Duration, Instant};

use biopilot::ros::media::{Media, MediaConfig, Tap};
use biopilot::ros::messages::{AccelStamped, Header, InceptorDeflection, Time};
use biopilot::ros::params::Reliability;
use biopilot::ros::qos;
use criterion::{criterion_group, criterion_main, Criterion};

fn inceptors(k: u64) -> InceptorDeflection {
    InceptorDeflection {
        header: Header {
            stamp: Time::from_nanos(k as i64 * 1_000_000),
            frame_id: "pilot-full-PT-50".into(),
        },
        collective: (k as f64 * 1e-3).sin() * 1e-3,
        cyclic_longitudinal: 1e-4,
        cyclic_lateral: -1e-4,
        input_stamp: Time::from_nanos(k as i64 * 1_000_000),
        step: k,
    }
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let media = Media::start(&MediaConfig {
        record: dir.path().join("bench.mcap").display().to_string(),
        node: "/bench".into(),
        ..Default::default()
    })
    .unwrap();
    let q = qos::profile(Reliability::Reliable, 100);
    let out = Tap::new::<InceptorDeflection>(&media, "/pilot/inceptors", &q).unwrap();
    let inp = Tap::new::<AccelStamped>(&media, "/cockpit/accel", &q).unwrap();
    let mut g = c.benchmark_group("media");
    g.measurement_time(Duration::from_secs(3));
    // Timed per message with the media thread given time to drain every 1024 messages, so
    // that the queue never fills (a full queue drops, which is cheaper than a hand-off).
    fn timed(iters: u64, mut f: impl FnMut(u64)) -> Duration {
        let mut total = Duration::ZERO;
        for i in 0..iters {
            if i % 1024 == 1023 {
                std::thread::sleep(Duration::from_millis(5));
            }
            let t = Instant::now();
            f(i);
            total += t.elapsed();
        }
        total
    }
    g.bench_function("build InceptorDeflection (baseline)", |b| {
        b.iter_custom(|n| timed(n, |i| drop(black_box(inceptors(i)))))
    });
    g.bench_function("build + Tap::log InceptorDeflection", |b| {
        b.iter_custom(|n| timed(n, |i| out.log(&inceptors(i))))
    });
    let a = AccelStamped::default();
    g.bench_function("Tap::log AccelStamped", |b| {
        b.iter_custom(|n| timed(n, |_| inp.log(black_box(&a))))
    });
    g.finish();
    let counts = media.counts();
    media.finish().unwrap().unwrap();
    eprintln!(
        "media bench: {} logged, {} dropped",
        counts.logged, counts.dropped
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);

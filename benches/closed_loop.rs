//! Real-time factor of the in-process coupled simulation (issue 8: >= 10x at 1 ms): one
//! closed-loop step = pilot output + travel limits + one RK4 step of the nonlinear Puma
//! (4 derivative evaluations) + pilot state update, from the settled hover trim, for the
//! embedded default pilot (3 states) and the arms-only musculoskeletal pilot (PT task).
//! Real-time factor = 1 ms / (wall time per step).
use std::hint::black_box;

use biopilot::closed_loop::{default_pilot, ClosedLoop, LoopSettings, Scenario, TrimmedVehicle};
use biopilot::pilot::arms::{bdft_arms, ArmsConfig};
use biopilot::pilot::muscle::Task;
use biopilot::vehicle::Params;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn bench(c: &mut Criterion) {
    let tv = TrimmedVehicle::new(Params::default(), 0.0).expect("hover trim");
    let arms = bdft_arms(Task::PT, 0.5, &ArmsConfig::shipped().unwrap()).unwrap();
    let sc: Scenario = "bounce".parse().unwrap();
    let mut g = c.benchmark_group("closed_loop_step_1ms");
    for (name, pilot) in [("default_pilot", default_pilot().model), ("arms_pt", arms)] {
        let st = LoopSettings {
            gearing: [0.8; 4],
            ..Default::default()
        };
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            let mut cl = ClosedLoop::new(&tv, &pilot, st.clone()).unwrap();
            b.iter(|| {
                // Restart after 2 s so the free hover stays near trim.
                if cl.time() > 2.0 {
                    cl = ClosedLoop::new(&tv, &pilot, st.clone()).unwrap();
                }
                let s = cl.step(sc.disturbance(cl.time())).unwrap();
                black_box(s);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

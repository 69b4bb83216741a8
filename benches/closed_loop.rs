//! Real-time factor of the in-process coupled simulation (issue 8: >= 10x at 1 ms): one
//! closed-loop step = pilot output + travel limits + one RK4 step of the nonlinear Puma
//! (4 derivative evaluations) + pilot state update, from the settled hover trim, for the
//! embedded default pilot (since issue 6 the 18-state reduced full pilot,
//! `models/pilot-default.json`), the previous 3-state Mayo 1989 default (labelled
//! comparison, `models/pilot-default-mayo1989.json`) and the arms-only musculoskeletal
//! pilot (PT task).
//! `_reference`: the default pilot with the pre-issue-20 vehicle step
//! (`Model::reference_step`), for before/after in the same run.
//! Real-time factor = 1 ms / (wall time per step).
use std::hint::black_box;

use biopilot::closed_loop::{default_pilot, ClosedLoop, LoopSettings, Scenario, TrimmedVehicle};
use biopilot::model_file::ModelFile;
use biopilot::pilot::arms::{bdft_arms, ArmsConfig};
use biopilot::pilot::default_model::MAYO_MODEL_JSON;
use biopilot::pilot::muscle::Task;
use biopilot::vehicle::Params;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn bench(c: &mut Criterion) {
    let tv = TrimmedVehicle::new(Params::default(), 0.0).expect("hover trim");
    let arms = bdft_arms(Task::PT, 0.5, &ArmsConfig::shipped().unwrap()).unwrap();
    let mayo = ModelFile::from_json_str(MAYO_MODEL_JSON, "models/pilot-default-mayo1989.json")
        .expect("embedded Mayo model")
        .model;
    let sc: Scenario = "bounce".parse().unwrap();
    let mut g = c.benchmark_group("closed_loop_step_1ms");
    let default = default_pilot().model;
    let default_name = format!("default_pilot_{}_states", default.n_states());
    let default_reference = format!("{default_name}_reference");
    for (name, pilot, reference) in [
        (default_reference.as_str(), default.clone(), true),
        (default_name.as_str(), default, false),
        ("mayo1989_3_states", mayo, false),
        ("arms_pt", arms, false),
    ] {
        let st = LoopSettings {
            gearing: [0.8; 4],
            ..Default::default()
        };
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            let fresh = || {
                let mut cl = ClosedLoop::new(&tv, &pilot, st.clone()).unwrap();
                cl.vehicle_model_mut().reference_step = reference;
                cl
            };
            let mut cl = fresh();
            b.iter(|| {
                // Restart after 2 s so the free hover stays near trim.
                if cl.time() > 2.0 {
                    cl = fresh();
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

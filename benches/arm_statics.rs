//! Static optimization of one arm's activations (issue 5 target: one solve
//! under 100 µs; the dual Newton solver, and the clarabel fallback on the
//! same problem) and the full limb linearization.
use biopilot::pilot::arm::{Side, N_Q};
use biopilot::pilot::arms::statics::{solve_qp, solve_qp_clarabel};
use biopilot::pilot::arms::{limb_model, ArmsConfig};
use biopilot::pilot::muscle::Task;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let cfg = ArmsConfig::shipped().unwrap();
    for (side, task) in [(Side::Right, Task::PT), (Side::Left, Task::RT)] {
        let lm = limb_model(side, task, 0.5, &cfg).unwrap();
        let st = lm.limb.static_terms(&lm.eq.q, &lm.eq.theta).unwrap();
        let nq = lm.eq.basis.rows(0, N_Q).into_owned();
        let a_eq = nq.transpose() * &st.r;
        let b_eq = -(nq.transpose() * (&st.p + &st.gravity));
        let acc = lm.eq.task.cocontraction;
        c.bench_function(&format!("static_opt_qp_{side:?}_{}", task.name()), |b| {
            b.iter(|| solve_qp(std::hint::black_box(&a_eq), &b_eq, acc).unwrap())
        });
        // The interior-point fallback on the same problem, for the ratio.
        c.bench_function(
            &format!("static_opt_qp_clarabel_{side:?}_{}", task.name()),
            |b| b.iter(|| solve_qp_clarabel(std::hint::black_box(&a_eq), &b_eq, acc).unwrap()),
        );
        c.bench_function(
            &format!("equilibrium_and_linearize_{side:?}_{}", task.name()),
            |b| {
                b.iter(|| {
                    let eq = lm.limb.equilibrium(lm.eq.task).unwrap();
                    lm.limb.linearize(&eq).unwrap()
                })
            },
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

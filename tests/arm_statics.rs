//! Static optimization: KKT conditions, torque residual < 1e-8 N·m,
//! equilibrium checked independently, infeasibility reported.
use biopilot::pilot::arm::{Side, N_Q};
use biopilot::pilot::arms::statics::solve_qp;
use biopilot::pilot::arms::{limb_model, ArmsConfig};
use biopilot::pilot::muscle::Task;
use nalgebra::{DMatrix, DVector};

#[test]
fn kkt_and_torque_residual_for_all_tasks_and_arms() {
    let cfg = ArmsConfig::shipped().unwrap();
    for task in Task::ALL {
        for (side, coll) in [(Side::Left, 0.5), (Side::Left, 0.9), (Side::Right, 0.5)] {
            let lm = limb_model(side, task, coll, &cfg).unwrap();
            let eq = &lm.eq;
            assert!(
                eq.torque_residual < 1e-8,
                "{task:?} {side:?}: residual {}",
                eq.torque_residual
            );
            let k = eq.kkt;
            assert!(
                k.stationarity < 1e-9 && k.equality < 1e-9,
                "{task:?} {side:?} {k:?}"
            );
            assert!(
                k.bound_violation == 0.0 && k.min_multiplier >= -1e-9 && k.complementarity < 1e-9
            );
            assert!(eq.activation.iter().all(|a| (0.0..=1.0).contains(a)));
            // Independent equilibrium check: the nonlinear generalized force
            // at rest plus the closure reactions vanishes.
            let qa: Vec<f64> = eq.q.iter().chain(&eq.theta).copied().collect();
            let g = lm
                .limb
                .generalized_force(eq, &qa, &vec![0.0; qa.len()], &[0.0; 6])
                .unwrap();
            let jt = lm
                .limb
                .closure(&eq.q, &eq.theta, false)
                .unwrap()
                .jac
                .transpose();
            assert!((g + jt * &eq.lambda).amax() < 1e-8);
            // Co-contraction shifts the optimum: PT activations average near a_cc.
            let mean = eq.activation.iter().sum::<f64>() / eq.activation.len() as f64;
            if task == Task::PT {
                assert!(
                    (mean - eq.task.cocontraction).abs() < 0.02,
                    "PT mean {mean}"
                );
            }
        }
    }
}

#[test]
fn qp_matches_a_hand_solved_problem() {
    // min (a0² + a1²) s.t. a0 + a1 = 1.2, 0 ≤ a ≤ 1 → a = (0.6, 0.6);
    // with a0 + 3 a1 = 3.5 the unconstrained optimum a1 = 1.05 hits the
    // bound, so a1 = 1, a0 = 0.5.
    let (a, k) = solve_qp(
        &DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
        &DVector::from_vec(vec![1.2]),
        0.0,
    )
    .unwrap();
    assert!(
        (a[0] - 0.6).abs() < 1e-12 && (a[1] - 0.6).abs() < 1e-12,
        "{a:?} {k:?}"
    );
    let (a, k) = solve_qp(
        &DMatrix::from_row_slice(1, 2, &[1.0, 3.0]),
        &DVector::from_vec(vec![3.5]),
        0.0,
    )
    .unwrap();
    assert!(
        (a[0] - 0.5).abs() < 1e-12 && (a[1] - 1.0).abs() < 1e-12,
        "{a:?} {k:?}"
    );
    assert!(k.min_multiplier >= 0.0 && k.stationarity < 1e-12);
}

#[test]
fn infeasible_balance_is_an_error_naming_the_cause() {
    let err = solve_qp(
        &DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 1.0]),
        &DVector::from_vec(vec![5.0]),
        0.0,
    )
    .unwrap_err();
    assert!(err.contains("infeasible"), "{err}");
    // A limb that cannot hold a heavy load: gravity × 1e4 on the right arm (far beyond muscle capacity).
    let cfg = ArmsConfig::shipped().unwrap();
    let lm = limb_model(Side::Right, Task::RT, 0.5, &cfg).unwrap();
    let st = lm.limb.static_terms(&lm.eq.q, &lm.eq.theta).unwrap();
    let nq = lm.eq.basis.rows(0, N_Q).into_owned();
    let b = -(nq.transpose() * (&st.p + &st.gravity * 1e4));
    assert!(solve_qp(&(nq.transpose() * &st.r), &b, 0.0)
        .unwrap_err()
        .contains("infeasible"));
}

/// Deterministic uniform numbers in [0, 1) (64-bit LCG, Knuth's constants).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn fast_solver_agrees_with_clarabel_on_random_feasible_problems() {
    // Feasible by construction: b = A a* for a point a* in the box (about a
    // third of its entries on a bound). Sizes as the arm problems (25
    // bundles, a few rows) and around them; rows scaled over 2 decades as
    // moment-arm torques are.
    let mut r = Lcg(2026);
    let mut solved = 0;
    for case in 0..600 {
        let nb = 3 + (r.next() * 30.0) as usize;
        let k = 1 + (r.next() * (nb.min(8) as f64 - 1.0)) as usize;
        let a_cc = if case % 3 == 0 { 0.0 } else { 0.3 * r.next() };
        let a_eq = DMatrix::from_fn(k, nb, |i, _| {
            (r.next() - 0.5) * 10f64.powi(i as i32 % 3 - 1)
        });
        let a_star = DVector::from_fn(nb, |_, _| {
            let u = r.next();
            if u < 0.2 {
                0.0
            } else if u < 0.33 {
                1.0
            } else {
                r.next()
            }
        });
        // Slater: the optimum must be regular (a strictly interior feasible
        // point, which needs more free directions than bound entries of a*),
        // as at the arm postures; otherwise the multipliers need not exist.
        let at_bound = a_star.iter().filter(|v| **v == 0.0 || **v == 1.0).count();
        if nb - k <= at_bound {
            continue;
        }
        solved += 1;
        let b = &a_eq * &a_star;
        let (a_fast, k_fast) = solve_qp(&a_eq, &b, a_cc).unwrap();
        let (a_ref, k_ref) =
            biopilot::pilot::arms::statics::solve_qp_clarabel(&a_eq, &b, a_cc).unwrap();
        let obj = |a: &[f64]| a.iter().map(|v| (v - a_cc).powi(2)).sum::<f64>();
        let (f_fast, f_ref) = (obj(&a_fast), obj(&a_ref));
        let scale = 1.0 + b.amax();
        // The fast solver's answer is a KKT point to round-off ...
        assert!(
            k_fast.equality < 1e-9 * scale
                && k_fast.bound_violation == 0.0
                && k_fast.stationarity < 1e-9
                && k_fast.min_multiplier >= -1e-9
                && k_fast.complementarity < 1e-9,
            "case {case}: {k_fast:?}"
        );
        // ... clarabel's runs at loose interior-point tolerances (its polish
        // does not always settle), so it is checked to 1e-6.
        assert!(
            k_ref.equality < 1e-6 * scale && k_ref.bound_violation < 1e-6,
            "case {case} clarabel: {k_ref:?}"
        );
        // Strictly convex: one optimum, so the same objective and point, and
        // the certified optimum is no worse than clarabel's.
        assert!(
            (f_fast - f_ref).abs() <= 1e-5 * (1.0 + f_ref) && f_fast <= f_ref + 1e-6 * scale,
            "case {case} (k {k}, nb {nb}): {f_fast} vs {f_ref}"
        );
        let dx = a_fast
            .iter()
            .zip(&a_ref)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(dx < 1e-3, "case {case}: activations differ by {dx}");
        // a* is feasible, so the optimum is no worse.
        assert!(f_fast <= obj(a_star.as_slice()) + 1e-12);
    }
    assert!(solved > 300, "only {solved} regular cases");
}

#[test]
fn random_infeasible_problems_give_the_named_error() {
    // Σ a ≤ nb in the box: asking for more is infeasible for both solvers.
    let mut r = Lcg(7);
    for _ in 0..20 {
        let nb = 2 + (r.next() * 25.0) as usize;
        let a_eq = DMatrix::from_fn(2, nb, |i, _| if i == 0 { 1.0 } else { r.next() - 0.5 });
        let b = DVector::from_vec(vec![nb as f64 * (1.05 + r.next()), 0.0]);
        let err = solve_qp(&a_eq, &b, 0.1).unwrap_err();
        assert!(err.contains("infeasible"), "{err}");
    }
}

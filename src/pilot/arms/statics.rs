//! Static optimization of muscle activations at the closure posture
//! (paper section 2.2): minimize Σ (a_i − a_cc)² subject to the equilibrium
//! of limb and massless lever under gravity, muscle forces and the closure
//! reactions, and 0 ≤ a_i ≤ 1; a QP solved by a dual Newton method
//! (`box_qp`), with clarabel (then polished on the active set so that the
//! torque balance holds to round-off) as fallback and independent check.
//!
//! Equilibrium in augmented coordinates: G(Q) + Φ_Qᵀ λ = 0 with
//! G = [Q_muscle + Q_gravity; 0 (massless, unsprung lever)]. Projecting on an
//! orthonormal basis N of ker Φ_Q eliminates λ: Nᵀ G = 0, linear in a.
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use nalgebra::{DMatrix, DVector};

use super::box_qp::solve_dual_newton;
use super::closure::{null_space, Limb};
use crate::pilot::arm::N_Q;
use crate::pilot::muscle::{HillLaw, TaskParams};

/// KKT conditions of the QP at the returned activations.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct KktReport {
    /// max |2(a − a_cc) + A_eqᵀν − μ_lo + μ_hi|.
    pub stationarity: f64,
    /// max |A_eq a − b_eq|.
    pub equality: f64,
    /// Largest bound violation (0 if feasible).
    pub bound_violation: f64,
    /// Smallest bound multiplier (must be ≥ 0).
    pub min_multiplier: f64,
    /// max |μ_i · slack_i|.
    pub complementarity: f64,
}

/// The reference equilibrium of one limb.
#[derive(Debug, Clone)]
pub struct Equilibrium {
    pub q: [f64; N_Q],
    pub theta: Vec<f64>,
    /// Activation per bundle.
    pub activation: Vec<f64>,
    /// Bundle index of each strand.
    pub strand_bundle: Vec<usize>,
    pub strand_length: Vec<f64>,
    pub strand_force: Vec<f64>,
    /// Closure multipliers λ (reactions Φ_Qᵀλ).
    pub lambda: DVector<f64>,
    /// Basis N of the admissible motions (nQ × dof).
    pub basis: DMatrix<f64>,
    /// max |G + Φ_Qᵀ λ| over the augmented coordinates [N·m].
    pub torque_residual: f64,
    pub kkt: KktReport,
    pub task: TaskParams,
}

/// Linear statics at a posture: Q_muscle = R a + p (v = 0), gravity, closure.
pub struct StaticTerms {
    pub r: DMatrix<f64>,
    pub p: DVector<f64>,
    pub gravity: DVector<f64>,
    pub phi_jac: DMatrix<f64>,
    pub strand_bundle: Vec<usize>,
    pub strand_length: Vec<f64>,
}

impl Limb {
    /// Bundle index of each strand.
    pub fn strand_bundles(&self) -> Vec<usize> {
        self.arm
            .bundles
            .iter()
            .enumerate()
            .flat_map(|(b, bd)| std::iter::repeat_n(b, bd.strands.len()))
            .collect()
    }

    /// R, p, gravity and Φ_Q at (q, θ).
    pub fn static_terms(&self, q: &[f64; N_Q], theta: &[f64]) -> Result<StaticTerms, String> {
        let pose = self.arm.pose(q)?;
        let geo = self.arm.all_strands(&pose, false)?;
        let sb = self.strand_bundles();
        let nb = self.arm.bundles.len();
        let strands: Vec<_> = self
            .arm
            .bundles
            .iter()
            .flat_map(|b| b.strands.iter())
            .collect();
        let mut r = DMatrix::zeros(N_Q, nb);
        let mut p = DVector::zeros(N_Q);
        let f2 = HillLaw::f2(0.0);
        for (i, (g, s)) in geo.iter().zip(&strands).enumerate() {
            let x = g.length / s.params.l0;
            let active = s.params.f0 * HillLaw::f1(x) * f2;
            let passive = s.params.f0 * HillLaw::f3(x);
            // Tension f does virtual work −f δl: generalized force −f ∂l/∂q.
            for j in 0..N_Q {
                r[(j, sb[i])] -= active * g.grad[j];
                p[j] -= passive * g.grad[j];
            }
        }
        let c = self.closure(q, theta, false)?;
        Ok(StaticTerms {
            r,
            p,
            gravity: self.arm.gravity_force(&pose),
            phi_jac: c.jac,
            strand_bundle: sb,
            strand_length: geo.iter().map(|g| g.length).collect(),
        })
    }

    /// Closure posture at θ_ref plus static optimization for `task`.
    pub fn equilibrium(&self, task: TaskParams) -> Result<Equilibrium, String> {
        let theta = self.theta_ref.clone();
        let q = self.solve_posture(&theta)?;
        let st = self.static_terms(&q, &theta)?;
        let n = self.n_aug();
        let dof = n - 6;
        let basis = null_space(&st.phi_jac, dof).map_err(|e| format!("{}: {e}", self.label))?;
        let nq = basis.rows(0, N_Q).into_owned();
        let a_eq = nq.transpose() * &st.r;
        let b_eq = -(nq.transpose() * (&st.p + &st.gravity));
        let (a, kkt) = solve_qp(&a_eq, &b_eq, task.cocontraction)
            .map_err(|e| format!("{}: {e}", self.label))?;
        // Reactions from the least-squares solution of Φ_Qᵀ λ = −G.
        let mut g = DVector::zeros(n);
        let gq = &st.r * DVector::from_column_slice(&a) + &st.p + &st.gravity;
        g.rows_mut(0, N_Q).copy_from(&gq);
        let jt = st.phi_jac.transpose();
        let lambda = (jt.transpose() * &jt)
            .try_inverse()
            .ok_or_else(|| format!("{}: closure Jacobian rank deficient", self.label))?
            * (jt.transpose() * -&g);
        let torque_residual = (&g + &jt * &lambda).amax();
        let strand_force = self.strand_forces(&q, &a)?;
        Ok(Equilibrium {
            q,
            theta,
            activation: a,
            strand_bundle: st.strand_bundle,
            strand_length: st.strand_length,
            strand_force,
            lambda,
            basis,
            torque_residual,
            kkt,
            task,
        })
    }

    /// Isometric strand tensions at posture q for bundle activations a.
    pub fn strand_forces(&self, q: &[f64; N_Q], a: &[f64]) -> Result<Vec<f64>, String> {
        let pose = self.arm.pose(q)?;
        let geo = self.arm.all_strands(&pose, false)?;
        let sb = self.strand_bundles();
        let strands = self.arm.bundles.iter().flat_map(|b| b.strands.iter());
        Ok(geo
            .iter()
            .zip(strands)
            .enumerate()
            .map(|(i, (g, s))| s.params.force(g.length, 0.0, a[sb[i]]))
            .collect())
    }
}

/// min Σ (a − a_cc)² s.t. A a = b, 0 ≤ a ≤ 1.
///
/// First the dual semismooth Newton method of `box_qp` (a few µs; its
/// result is a certified KKT point); if it does not converge — an infeasible
/// or degenerate problem — the interior-point solver [`solve_qp_clarabel`],
/// which also names infeasibility.
pub fn solve_qp(
    a_eq: &DMatrix<f64>,
    b_eq: &DVector<f64>,
    a_cc: f64,
) -> Result<(Vec<f64>, KktReport), String> {
    if a_eq.nrows() != b_eq.len() || !a_cc.is_finite() {
        return Err(format!(
            "static optimization: {} equality rows but {} right-hand sides (a_cc {a_cc})",
            a_eq.nrows(),
            b_eq.len()
        ));
    }
    if a_eq.iter().chain(b_eq.iter()).all(|v| v.is_finite()) {
        let tol = 1e-11 * (1.0 + b_eq.amax());
        if let Some((a, nu)) = solve_dual_newton(a_eq, b_eq, a_cc, tol) {
            return Ok((a.clone(), kkt_report(a_eq, b_eq, a_cc, &a, &nu)));
        }
    }
    solve_qp_clarabel(a_eq, b_eq, a_cc)
}

/// The same QP by clarabel's interior-point method, then an active-set
/// polish: the fallback of [`solve_qp`] and its independent check in tests.
pub fn solve_qp_clarabel(
    a_eq: &DMatrix<f64>,
    b_eq: &DVector<f64>,
    a_cc: f64,
) -> Result<(Vec<f64>, KktReport), String> {
    let (k, nb) = a_eq.shape();
    let p = CscMatrix::new(nb, nb, (0..=nb).collect(), (0..nb).collect(), vec![2.0; nb]);
    let q = vec![-2.0 * a_cc; nb];
    // Constraint rows: [A_eq; I; −I] a + s = [b; 1; 0].
    let mut dense = vec![vec![0.0; nb]; k + 2 * nb];
    for i in 0..k {
        for j in 0..nb {
            dense[i][j] = a_eq[(i, j)];
        }
    }
    for j in 0..nb {
        dense[k + j][j] = 1.0;
        dense[k + nb + j][j] = -1.0;
    }
    let a_csc = CscMatrix::from(dense.iter().map(|r| r.as_slice()));
    let mut b = b_eq.iter().copied().collect::<Vec<_>>();
    b.extend(std::iter::repeat_n(1.0, nb));
    b.extend(std::iter::repeat_n(0.0, nb));
    let cones = [ZeroConeT(k), NonnegativeConeT(2 * nb)];
    // Loose interior-point tolerances: the iterate only has to identify the
    // active set; `polish` then solves the KKT system exactly.
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-5)
        .tol_gap_rel(1e-5)
        .tol_feas(1e-6)
        .equilibrate_enable(false)
        .build()
        .map_err(|e| format!("clarabel settings: {e:?}"))?;
    let mut solver = DefaultSolver::new(&p, &q, &a_csc, &b, &cones, settings)
        .map_err(|e| format!("clarabel setup: {e:?}"))?;
    solver.solve();
    if std::env::var("BIOPILOT_QP_DEBUG").is_ok() {
        eprintln!(
            "clarabel: {} iterations, {:.1} us",
            solver.solution.iterations,
            solver.solution.solve_time * 1e6
        );
    }
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return Err("static optimization infeasible: the muscles cannot balance gravity and the inceptor at this posture with 0 <= a <= 1".into())
        }
        s => return Err(format!("static optimization failed: clarabel status {s:?}")),
    }
    let x = solver.solution.x.clone();
    let polished = polish(a_eq, b_eq, a_cc, &x);
    let (a, nu) = match polished {
        Some(v) => v,
        None => {
            // Keep clarabel's point with its equality multipliers.
            (x, DVector::from_column_slice(&solver.solution.z[..k]))
        }
    };
    Ok((a.clone(), kkt_report(a_eq, b_eq, a_cc, &a, &nu)))
}

/// Active-set polish: starts from clarabel's active bounds and solves the
/// equality-constrained least-squares problem on the free set exactly;
/// bounds violated by that solution are added, bounds with a negative
/// multiplier released, until the KKT conditions hold (a few passes at most;
/// clarabel only has to identify the active set, not resolve it to 1e-12).
/// Returns None if this does not settle.
fn polish(
    a_eq: &DMatrix<f64>,
    b_eq: &DVector<f64>,
    a_cc: f64,
    x: &[f64],
) -> Option<(Vec<f64>, DVector<f64>)> {
    let nb = x.len();
    let tol = 1e-6;
    // state: 0 free, -1 at lower bound, +1 at upper bound.
    let mut state: Vec<i8> = x
        .iter()
        .map(|&v| {
            if v < tol {
                -1
            } else if v > 1.0 - tol {
                1
            } else {
                0
            }
        })
        .collect();
    for _ in 0..4 * nb {
        let free: Vec<usize> = (0..nb).filter(|&i| state[i] == 0).collect();
        let mut a: Vec<f64> = state
            .iter()
            .map(|&s| if s > 0 { 1.0 } else { 0.0 })
            .collect();
        let af = DMatrix::from_fn(a_eq.nrows(), free.len(), |r, c| a_eq[(r, free[c])]);
        let fixed = DVector::from_column_slice(&a);
        let rhs = b_eq - a_eq * fixed - &af * DVector::from_element(free.len(), a_cc);
        let w = (&af * af.transpose()).try_inverse()? * rhs;
        let af_w = af.transpose() * &w;
        let mut changed = false;
        for (c, &i) in free.iter().enumerate() {
            a[i] = a_cc + af_w[c];
            if a[i] < 0.0 {
                state[i] = -1;
                changed = true;
            } else if a[i] > 1.0 {
                state[i] = 1;
                changed = true;
            }
        }
        if changed {
            continue;
        }
        // Stationarity 2(a − a_cc) + A_eqᵀν = μ_lo − μ_hi with ν = −2w.
        let nu = -2.0 * w;
        let g = (DVector::from_column_slice(&a) - DVector::from_element(nb, a_cc)) * 2.0
            + a_eq.transpose() * &nu;
        // Release the bound with the most negative multiplier, if any.
        let worst = (0..nb)
            .filter(|&i| state[i] != 0)
            .map(|i| (i, if state[i] < 0 { g[i] } else { -g[i] }))
            .fold(None, |acc: Option<(usize, f64)>, b| match acc {
                Some(a) if a.1 <= b.1 => Some(a),
                _ => Some(b),
            });
        match worst {
            Some((i, m)) if m < -1e-12 => state[i] = 0,
            _ => return Some((a, nu)),
        }
    }
    None
}

fn kkt_report(
    a_eq: &DMatrix<f64>,
    b_eq: &DVector<f64>,
    a_cc: f64,
    a: &[f64],
    nu: &DVector<f64>,
) -> KktReport {
    let av = DVector::from_column_slice(a);
    let g = (&av - DVector::from_element(a.len(), a_cc)) * 2.0 + a_eq.transpose() * nu;
    // Bound multipliers from the gradient: g = μ_lo − μ_hi.
    let (mut stat, mut minmul, mut comp, mut viol) = (0.0f64, f64::INFINITY, 0.0f64, 0.0f64);
    for i in 0..a.len() {
        viol = viol.max(-a[i]).max(a[i] - 1.0);
        let (mu_lo, mu_hi) = if a[i] <= 1e-12 {
            (g[i], 0.0)
        } else if a[i] >= 1.0 - 1e-12 {
            (0.0, -g[i])
        } else {
            stat = stat.max(g[i].abs());
            (0.0, 0.0)
        };
        minmul = minmul.min(mu_lo).min(mu_hi);
        comp = comp
            .max((mu_lo * a[i]).abs())
            .max((mu_hi * (1.0 - a[i])).abs());
    }
    KktReport {
        stationarity: stat,
        equality: (a_eq * av - b_eq).amax(),
        bound_violation: viol.max(0.0),
        min_multiplier: minmul,
        complementarity: comp,
    }
}

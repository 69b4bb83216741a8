//! The static-optimization QP min Σ (a_i − a_cc)² s.t. A a = b, 0 ≤ a ≤ 1,
//! solved through its dual: for multipliers ν of the k equality rows
//! (k = the limb's admissible motions, a handful; a has one entry per
//! bundle), the Lagrangian L = Σ (a − a_cc)² + νᵀ(A a − b) is minimized over
//! the box in closed form,
//!   a(ν) = clip(a_cc − (Aᵀν)/2, 0, 1),
//! and the dual function θ(ν) = L(a(ν), ν) is concave, C¹, piecewise
//! quadratic, with ∇θ = A a(ν) − b. A semismooth Newton method on θ
//! (generalized Hessian −½ A_F A_Fᵀ over the free set F, Armijo
//! backtracking) maximizes it in a few k×k solves; once F is right the step
//! is exact.
//!
//! Every a(ν) lies in the box and satisfies stationarity with non-negative
//! bound multipliers by construction, so A a = b (to `tol`) is the whole KKT
//! certificate: a convex QP's KKT point is its global optimum. An infeasible
//! problem has an unbounded dual, which shows as no convergence; the caller
//! then falls back to the interior-point solver, which names infeasibility.
use nalgebra::{DMatrix, DVector};

/// Newton iterations before giving up (the arm problems take 3-8).
const MAX_ITER: usize = 60;

/// a(ν) = clip(a_cc − (Aᵀν)/2, 0, 1) and the free-set mask (ties count as
/// free: a valid element of the generalized Jacobian, and it keeps the
/// Hessian non-singular at ν = 0 when a_cc = 0).
fn primal(at_nu: &DVector<f64>, a_cc: f64, a: &mut [f64], free: &mut [bool]) {
    for i in 0..a.len() {
        let xi = a_cc - 0.5 * at_nu[i];
        free[i] = (0.0..=1.0).contains(&xi);
        a[i] = xi.clamp(0.0, 1.0);
    }
}

/// θ(ν) for the a = a(ν) already computed.
fn dual_value(a: &[f64], a_cc: f64, nu: &DVector<f64>, resid: &DVector<f64>) -> f64 {
    a.iter().map(|v| (v - a_cc).powi(2)).sum::<f64>() + nu.dot(resid)
}

/// The optimum (a, ν) if the dual Newton method certifies it with
/// max |A a − b| ≤ `tol`; None if it does not converge (infeasible or
/// degenerate problems: use the interior-point solver).
pub fn solve_dual_newton(
    a_eq: &DMatrix<f64>,
    b_eq: &DVector<f64>,
    a_cc: f64,
    tol: f64,
) -> Option<(Vec<f64>, DVector<f64>)> {
    let (k, nb) = a_eq.shape();
    let at = a_eq.transpose();
    let mut nu = DVector::<f64>::zeros(k);
    let mut a = vec![0.0; nb];
    let mut free = vec![false; nb];
    let eval = |nu: &DVector<f64>, a: &mut [f64], free: &mut [bool]| {
        primal(&(&at * nu), a_cc, a, free);
        let resid = a_eq * DVector::from_column_slice(a) - b_eq;
        let theta = dual_value(a, a_cc, nu, &resid);
        (resid, theta)
    };
    let (mut resid, mut theta) = eval(&nu, &mut a, &mut free);
    // A scale for the Levenberg shift used only when A_F A_Fᵀ is singular.
    let shift = 1e-12 * (a_eq.norm_squared() / k.max(1) as f64).max(f64::MIN_POSITIVE);
    for _ in 0..MAX_ITER {
        if !theta.is_finite() {
            return None;
        }
        if resid.amax() <= tol {
            return Some((a, nu));
        }
        // H = ½ A_F A_Fᵀ.
        let mut h = DMatrix::<f64>::zeros(k, k);
        for (j, _) in free.iter().enumerate().filter(|(_, f)| **f) {
            let col = a_eq.column(j);
            h.ger(0.5, &col, &col, 1.0);
        }
        let d = match h.clone().cholesky() {
            Some(ch) => ch.solve(&resid),
            None => {
                for i in 0..k {
                    h[(i, i)] += shift;
                }
                h.cholesky()?.solve(&resid)
            }
        };
        // Armijo backtracking on the concave dual (ascent direction: ∇θ·d > 0).
        let slope = resid.dot(&d);
        if slope.is_nan() || slope <= 0.0 {
            return None;
        }
        let mut t = 1.0;
        let (mut a_try, mut free_try) = (vec![0.0; nb], vec![false; nb]);
        loop {
            let nu_try = &nu + &d * t;
            let (r_try, th_try) = eval(&nu_try, &mut a_try, &mut free_try);
            if th_try >= theta + 1e-4 * t * slope || t < 1e-12 {
                if th_try < theta {
                    // No ascent even for a tiny step: round-off floor.
                    return None;
                }
                nu = nu_try;
                a.copy_from_slice(&a_try);
                free.copy_from_slice(&free_try);
                resid = r_try;
                theta = th_try;
                break;
            }
            t *= 0.5;
        }
    }
    None
}

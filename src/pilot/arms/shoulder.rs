//! A limb whose shoulder moves relative to the cockpit (for the coupled
//! pilot, `pilot::coupled`). The arms-only model fixes the glenohumeral
//! base B to the cockpit C, which carries the lever. Here B is displaced
//! relative to C by a small rigid motion s = [d; φ] (translation of the
//! glenohumeral centre, rotation vector, cockpit axes):
//!   X_C = p_sh + d + R(φ) (X_B − p_sh),  R(φ) = exp([φ]×).
//! Muscles run between the thorax/scapula (fixed in B) and the arm, so their
//! lengths depend on q only. The closure is written in B:
//!   Φ_pos = p_hand(q) − p_sh − Rᵀ (p_lever(θ) − p_sh − d),
//!   Φ_ori = e_h,a(q) · Rᵀ e_g,b(θ)   (the pairs of `Limb::closure`),
//! which equals `Limb::closure` at s = 0.
//!
//! Linearization on Y = [s; Q] (Q = [q; θ]):
//! - K_QQ is the analytic `augmented_stiffness`. The blocks with s come from
//!   W(Y) = V_gravity(Y) − λ·Φ(Y), whose Hessian is the gravity and
//!   closure-reaction stiffness (muscles contribute nothing with s): central
//!   second differences of W, symmetric by construction.
//! - M_Y = [[M_ss, M_sQ], [M_Qs, M_QQ]]: M_ss is the arm's rigid-body
//!   inertia about the glenohumeral centre, M_Qs = −`base_accel_force`.
//! - The constraint Φ_s s + Φ_Q δQ = 0 gives δQ = P s + N z with
//!   P = −Φ_Q⁺ Φ_s, so w = [s; z] are independent and T = [[I, 0], [P, N]].
//!   M_w = Tᵀ M_Y T (same for C, K), F_w = −Tᵀ M_Y[:, s] per unit absolute
//!   acceleration of B. The s rows of the w equations are the forces and
//!   moments the arm applies to the shoulder (two-way coupling).
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};

use super::bdft::LimbModel;
use super::closure::Limb;
use crate::pilot::arm::kinematics::gravity;
use crate::pilot::arm::N_Q;

/// Step of the second differences of W [m, rad]: truncation O(h²) and
/// rounding ε|W|/h² are both ~1e-7 of the entries (test below).
const FD_STEP: f64 = 1e-4;

/// Linear limb model with the shoulder base motion as coordinates.
#[derive(Debug, Clone)]
pub struct ShoulderLimb {
    /// Over w = [d (3); φ (3); z (dof)].
    pub m: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub k: DMatrix<f64>,
    /// (6 + dof) × 6: generalized force per unit absolute acceleration of B
    /// (linear of the glenohumeral centre, then angular).
    pub f: DMatrix<f64>,
    /// Lever coordinates from w (nθ × (6 + dof)).
    pub out: DMatrix<f64>,
    /// Glenohumeral centre in the cockpit frame [m].
    pub shoulder: Vector3<f64>,
    /// Static force [N] and moment about the shoulder [N·m] the arm applies
    /// to the base at the equilibrium (−∇_s W plus nothing from muscles,
    /// whose reactions are internal to B): the preload the linear torso omits.
    pub static_reaction: [f64; 6],
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Limb {
    /// Closure residual at Y = [d; φ; q; θ] (values only).
    pub fn closure_moving_base(&self, y: &[f64]) -> Result<DVector<f64>, String> {
        let nl = self.lever.n();
        if y.len() != 6 + N_Q + nl {
            return Err(format!("moving-base closure needs {} values", 6 + N_Q + nl));
        }
        let d = Vector3::new(y[0], y[1], y[2]);
        let rt = Rotation3::new(Vector3::new(y[3], y[4], y[5]))
            .matrix()
            .transpose();
        let ap = self.arm.pose(&y[6..6 + N_Q])?;
        let lp = self.lever.pose(&y[6 + N_Q..]);
        let sh = self.arm.shoulder;
        let ph = ap.point(N_Q, &self.arm.grip0);
        let pl = lp.point(nl, &self.lever.grip0);
        let eh: Vec<Vector3<f64>> = (0..2)
            .map(|k| ap.vector(N_Q, &Vector3::ith(k, 1.0)))
            .collect();
        let eg: Vec<Vector3<f64>> = (1..3)
            .map(|k| rt * lp.vector(nl, &self.lever.grasp0.column(k).into()))
            .collect();
        let pos = ph - sh - rt * (pl - sh - d);
        let mut phi = DVector::zeros(6);
        for r in 0..3 {
            phi[r] = pos[r];
        }
        for (r, (a, b)) in [(0usize, 0usize), (0, 1), (1, 1)].iter().enumerate() {
            phi[3 + r] = eh[*a].dot(&eg[*b]);
        }
        Ok(phi)
    }

    /// Gravity potential of the arm at Y [J] (cockpit not rotating).
    fn gravity_potential(&self, y: &[f64]) -> Result<f64, String> {
        let d = Vector3::new(y[0], y[1], y[2]);
        let r = Rotation3::new(Vector3::new(y[3], y[4], y[5]));
        let pose = self.arm.pose(&y[6..6 + N_Q])?;
        let g = gravity();
        let sh = self.arm.shoulder;
        Ok(self
            .arm
            .bodies
            .iter()
            .map(|b| {
                let c = sh + d + r * (pose.point(b.depth, &b.com0) - sh);
                -b.mass * g.dot(&c)
            })
            .sum())
    }

    /// W(Y) = V_gravity − λ·Φ: −∇W is the gravity plus closure-reaction force.
    pub fn reaction_potential(&self, y: &[f64], lambda: &DVector<f64>) -> Result<f64, String> {
        Ok(self.gravity_potential(y)? - lambda.dot(&self.closure_moving_base(y)?))
    }

    /// ∂Φ/∂s at s = 0 (6×6, columns d then φ), analytic: ∂(−Rᵀv)/∂φ = −[v]×.
    pub fn closure_base_jacobian(&self, q: &[f64], theta: &[f64]) -> Result<DMatrix<f64>, String> {
        let nl = self.lever.n();
        let ap = self.arm.pose(q)?;
        let lp = self.lever.pose(theta);
        let pl = lp.point(nl, &self.lever.grip0);
        let w = pl - self.arm.shoulder;
        let mut j = DMatrix::zeros(6, 6);
        let sw = skew(&w);
        for r in 0..3 {
            j[(r, r)] = 1.0;
            for c in 0..3 {
                j[(r, 3 + c)] = -sw[(r, c)];
            }
        }
        let eh: Vec<Vector3<f64>> = (0..2)
            .map(|k| ap.vector(N_Q, &Vector3::ith(k, 1.0)))
            .collect();
        let eg: Vec<Vector3<f64>> = (1..3)
            .map(|k| lp.vector(nl, &self.lever.grasp0.column(k).into()))
            .collect();
        // e_h · (Rᵀ e_g) ≈ e_h·e_g − φ·(e_g × e_h).
        for (r, (a, b)) in [(0usize, 0usize), (0, 1), (1, 1)].iter().enumerate() {
            let v = eh[*a].cross(&eg[*b]);
            for c in 0..3 {
                j[(3 + r, 3 + c)] = v[c];
            }
        }
        Ok(j)
    }

    /// Rigid-body inertia of the arm about the glenohumeral centre (6×6,
    /// [linear; angular]): Σ Pᵀ m P + diag(0, I), P = [I, −[r]×].
    pub fn base_inertia(&self, q: &[f64]) -> Result<DMatrix<f64>, String> {
        let pose = self.arm.pose(q)?;
        let mut m = DMatrix::zeros(6, 6);
        for b in &self.arm.bodies {
            let r = pose.point(b.depth, &b.com0) - self.arm.shoulder;
            let rot = pose.rot[b.depth];
            let inertia = rot * b.inertia0 * rot.transpose();
            let mut p = DMatrix::zeros(3, 6);
            let sr = skew(&r);
            for i in 0..3 {
                p[(i, i)] = 1.0;
                for c in 0..3 {
                    p[(i, 3 + c)] = -sr[(i, c)];
                }
            }
            m += p.transpose() * &p * b.mass;
            for i in 0..3 {
                for c in 0..3 {
                    m[(3 + i, 3 + c)] += inertia[(i, c)];
                }
            }
        }
        Ok(m)
    }

    /// Hessian rows of W for the six base coordinates (6 × ny), by central
    /// second differences.
    pub fn reaction_hessian_base_rows(
        &self,
        y0: &[f64],
        lambda: &DVector<f64>,
    ) -> Result<DMatrix<f64>, String> {
        let ny = y0.len();
        let h = FD_STEP;
        let w = |di: usize, si: f64, dj: usize, sj: f64| -> Result<f64, String> {
            let mut y = y0.to_vec();
            y[di] += si * h;
            y[dj] += sj * h;
            self.reaction_potential(&y, lambda)
        };
        let mut hess = DMatrix::zeros(6, ny);
        for i in 0..6 {
            for j in 0..ny {
                hess[(i, j)] = (w(i, 1.0, j, 1.0)? - w(i, 1.0, j, -1.0)? - w(i, -1.0, j, 1.0)?
                    + w(i, -1.0, j, -1.0)?)
                    / (4.0 * h * h);
            }
        }
        Ok(hess)
    }
}

/// The limb of `lm` with its shoulder base as six extra coordinates.
pub fn shoulder_model(lm: &LimbModel) -> Result<ShoulderLimb, String> {
    let limb = &lm.limb;
    let eq = &lm.eq;
    let nq = limb.n_aug();
    let nl = limb.lever.n();
    let ny = 6 + nq;
    let y0: Vec<f64> = [0.0; 6]
        .iter()
        .chain(&eq.q)
        .chain(&eq.theta)
        .copied()
        .collect();
    // Stiffness on Y.
    let (kaug, cq) = limb.augmented_stiffness(eq)?;
    let hs = limb.reaction_hessian_base_rows(&y0, &eq.lambda)?;
    let mut ky = DMatrix::zeros(ny, ny);
    ky.view_mut((6, 6), (nq, nq)).copy_from(&kaug);
    for i in 0..6 {
        for j in 0..ny {
            ky[(i, j)] = hs[(i, j)];
            if j >= 6 {
                ky[(j, i)] = hs[(i, j)];
            }
        }
    }
    let mut cy = DMatrix::zeros(ny, ny);
    cy.view_mut((6, 6), (N_Q, N_Q)).copy_from(&cq);
    // Mass on Y.
    let pose = limb.arm.pose(&eq.q)?;
    let mut my = DMatrix::zeros(ny, ny);
    my.view_mut((0, 0), (6, 6))
        .copy_from(&limb.base_inertia(&eq.q)?);
    my.view_mut((6, 6), (N_Q, N_Q))
        .copy_from(&limb.arm.mass_matrix(&pose));
    let mqs = -limb.arm.base_accel_force(&pose);
    my.view_mut((6, 0), (N_Q, 6)).copy_from(&mqs);
    my.view_mut((0, 6), (6, N_Q)).copy_from(&mqs.transpose());
    // Kinematics of the constraint: δQ = P s + N z.
    let jq = limb.closure(&eq.q, &eq.theta, false)?.jac;
    let js = limb.closure_base_jacobian(&eq.q, &eq.theta)?;
    let inv = (&jq * jq.transpose())
        .try_inverse()
        .ok_or_else(|| format!("{}: closure Jacobian singular", limb.label))?;
    let p = -(jq.transpose() * inv * js);
    let dof = eq.basis.ncols();
    let nw = 6 + dof;
    let mut t = DMatrix::zeros(ny, nw);
    t.view_mut((0, 0), (6, 6))
        .copy_from(&DMatrix::identity(6, 6));
    t.view_mut((6, 0), (nq, 6)).copy_from(&p);
    t.view_mut((6, 6), (nq, dof)).copy_from(&eq.basis);
    let m = t.transpose() * &my * &t;
    let grad0 = {
        // −∇_s W at Y0 by central differences (first derivative, h² error).
        let mut g = [0.0; 6];
        for (i, gi) in g.iter_mut().enumerate() {
            let mut yp = y0.clone();
            let mut ym = y0.clone();
            yp[i] += FD_STEP;
            ym[i] -= FD_STEP;
            *gi = -(limb.reaction_potential(&yp, &eq.lambda)?
                - limb.reaction_potential(&ym, &eq.lambda)?)
                / (2.0 * FD_STEP);
        }
        g
    };
    Ok(ShoulderLimb {
        m: (&m + m.transpose()) * 0.5,
        c: t.transpose() * &cy * &t,
        k: t.transpose() * &ky * &t,
        f: -(t.transpose() * my.columns(0, 6)),
        out: t.rows(6 + N_Q, nl).into_owned(),
        shoulder: limb.arm.shoulder,
        static_reaction: grad0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pilot::arm::Side;
    use crate::pilot::arms::{limb_model, ArmsConfig};
    use crate::pilot::muscle::Task;

    fn model(side: Side) -> LimbModel {
        limb_model(side, Task::PT, 0.5, &ArmsConfig::shipped().unwrap()).unwrap()
    }

    fn y0(lm: &LimbModel) -> Vec<f64> {
        [0.0; 6]
            .iter()
            .chain(&lm.eq.q)
            .chain(&lm.eq.theta)
            .copied()
            .collect()
    }

    #[test]
    fn moving_base_closure_matches_fixed_closure_and_its_jacobian() {
        for side in [Side::Left, Side::Right] {
            let lm = model(side);
            let y = y0(&lm);
            let fixed = lm.limb.closure(&lm.eq.q, &lm.eq.theta, false).unwrap();
            let moving = lm.limb.closure_moving_base(&y).unwrap();
            assert!((&fixed.phi - &moving).amax() < 1e-15);
            // Analytic ∂Φ/∂s against central differences of the nonlinear closure.
            let js = lm
                .limb
                .closure_base_jacobian(&lm.eq.q, &lm.eq.theta)
                .unwrap();
            let h = 1e-6;
            for j in 0..6 {
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[j] += h;
                ym[j] -= h;
                let fd = (lm.limb.closure_moving_base(&yp).unwrap()
                    - lm.limb.closure_moving_base(&ym).unwrap())
                    / (2.0 * h);
                for r in 0..6 {
                    assert!((fd[r] - js[(r, j)]).abs() < 1e-8, "{side:?} {r} {j}");
                }
            }
        }
    }

    #[test]
    fn reaction_potential_reproduces_gravity_and_closure_stiffness() {
        // The Q-block of ∇²W must equal the analytic −∂G_grav/∂q − Σλ∇²Φ
        // (the non-muscle part of `augmented_stiffness`).
        let lm = model(Side::Right);
        let y = y0(&lm);
        let nq = lm.limb.n_aug();
        let pose = lm.limb.arm.pose(&lm.eq.q).unwrap();
        let mut analytic = DMatrix::zeros(nq, nq);
        analytic
            .view_mut((0, 0), (N_Q, N_Q))
            .copy_from(&(-lm.limb.arm.gravity_force_jacobian(&pose)));
        let cl = lm.limb.closure(&lm.eq.q, &lm.eq.theta, true).unwrap();
        for (l, hh) in lm.eq.lambda.iter().zip(&cl.hess) {
            analytic -= hh * *l;
        }
        let h = 1e-4;
        let w = |i: usize, si: f64, j: usize, sj: f64| {
            let mut yy = y.clone();
            yy[6 + i] += si * h;
            yy[6 + j] += sj * h;
            lm.limb.reaction_potential(&yy, &lm.eq.lambda).unwrap()
        };
        let scale = analytic.amax();
        for i in 0..nq {
            for j in 0..nq {
                let fd = (w(i, 1.0, j, 1.0) - w(i, 1.0, j, -1.0) - w(i, -1.0, j, 1.0)
                    + w(i, -1.0, j, -1.0))
                    / (4.0 * h * h);
                assert!(
                    (fd - analytic[(i, j)]).abs() < 1e-5 * scale,
                    "{i} {j}: {fd} vs {}",
                    analytic[(i, j)]
                );
            }
        }
    }

    #[test]
    fn base_inertia_is_the_arm_rigid_body_inertia() {
        let lm = model(Side::Left);
        let mb = lm.limb.base_inertia(&lm.eq.q).unwrap();
        let mass: f64 = lm.limb.arm.bodies.iter().map(|b| b.mass).sum();
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { mass } else { 0.0 };
                assert!((mb[(i, j)] - e).abs() < 1e-12);
            }
        }
        assert!((&mb - mb.transpose()).amax() < 1e-12);
        // Positive definite (a real body with extent).
        assert!(mb.symmetric_eigenvalues().min() > 0.0);
    }

    #[test]
    fn shoulder_model_z_block_is_the_arms_only_model() {
        for side in [Side::Left, Side::Right] {
            let lm = model(side);
            let sl = shoulder_model(&lm).unwrap();
            let dof = lm.reduced.m.nrows();
            let zz = |m: &DMatrix<f64>| m.view((6, 6), (dof, dof)).into_owned();
            assert!((zz(&sl.m) - &lm.reduced.m).amax() < 1e-12 * lm.reduced.m.amax());
            assert!((zz(&sl.k) - &lm.reduced.k).amax() < 1e-12 * lm.reduced.k.amax());
            assert!((zz(&sl.c) - &lm.reduced.c).amax() < 1e-12 * lm.reduced.c.amax());
            let fz = sl.f.view((6, 0), (dof, 6)).into_owned();
            assert!((fz - &lm.reduced.f).amax() < 1e-12 * lm.reduced.f.amax());
            // Force balance of the arm: what it applies to the shoulder is its
            // weight plus the lever's reaction on the hand (λ_pos, the
            // multipliers of the position rows of Φ).
            let w: f64 = lm.limb.arm.bodies.iter().map(|b| b.mass).sum::<f64>();
            let g = gravity();
            for i in 0..3 {
                let expect = w * g[i] + lm.eq.lambda[i];
                assert!(
                    (sl.static_reaction[i] - expect).abs() < 1e-6 * w * 9.81,
                    "{side:?} {i}: {} vs {expect}",
                    sl.static_reaction[i]
                );
            }
        }
    }
}

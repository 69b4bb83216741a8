//! Linearization about the reference equilibrium (paper eq. 3): muscle
//! stiffness and damping including the reflex, geometric stiffness of the
//! muscle forces, gravity and the closure reactions, and the mass matrix,
//! projected on the admissible motions Q = Q0 + N z:
//!   M_r = N_qᵀ M N_q,  C_r = N_qᵀ (Σ c_i ∇l_i ∇l_iᵀ) N_q,
//!   K_r = −Nᵀ (∂G/∂Q + Σ_j λ_j ∇²Φ_j) N,  F_r = N_qᵀ F_base.
//! The λ·∇²Φ term is the stiffness of the closure reactions carrying the
//! arm's weight; without it the reduced model is wrong to first order.
//! [`Limb::linearize_fd`] computes the same matrices by differentiating the
//! nonlinear virtual work Tᵀ G numerically along the exact constraint
//! manifold, as an independent check.
use nalgebra::{DMatrix, DVector};

use super::closure::Limb;
use super::statics::Equilibrium;
use crate::pilot::arm::N_Q;

/// Reduced second-order model M z'' + C z' + K z = F u, lever angles θ = out z.
#[derive(Debug, Clone)]
pub struct Reduced {
    pub m: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub k: DMatrix<f64>,
    /// dof × 6: columns are base linear (x, y, z) then angular (x, y, z) acceleration.
    pub f: DMatrix<f64>,
    /// Lever coordinates from z (nθ × dof).
    pub out: DMatrix<f64>,
}

impl Limb {
    /// Nonlinear generalized force on the augmented coordinates at (Q, Q'),
    /// with reflex activations a = a_eq + Kp (l − l_eq)/l0 + Kd l'/v0 and base
    /// acceleration `u` (6). Lever rows are zero (massless, unsprung).
    pub fn generalized_force(
        &self,
        eq: &Equilibrium,
        qa: &[f64],
        qda: &[f64],
        u: &[f64; 6],
    ) -> Result<DVector<f64>, String> {
        let q = &qa[..N_Q];
        let pose = self.arm.pose(q)?;
        let geo = self.arm.all_strands(&pose, false)?;
        let strands = self.arm.bundles.iter().flat_map(|b| b.strands.iter());
        let mut g = DVector::zeros(self.n_aug());
        for (i, (pg, s)) in geo.iter().zip(strands).enumerate() {
            let ld = pg.velocity(&qda[..N_Q]);
            let a = eq.activation[eq.strand_bundle[i]]
                + eq.task.kp * (pg.length - eq.strand_length[i]) / s.params.l0
                + eq.task.kd * ld / s.params.v0;
            let f = s.params.force(pg.length, ld, a);
            for j in 0..N_Q {
                g[j] -= f * pg.grad[j];
            }
        }
        let gq = self.arm.gravity_force(&pose)
            + self.arm.base_accel_force(&pose) * DVector::from_column_slice(u);
        for j in 0..N_Q {
            g[j] += gq[j];
        }
        Ok(g)
    }

    /// Analytic linearization at `eq`.
    pub fn linearize(&self, eq: &Equilibrium) -> Result<Reduced, String> {
        let (kaug, cq) = self.augmented_stiffness(eq)?;
        let pose = self.arm.pose(&eq.q)?;
        Ok(self.project(eq, &kaug, &cq, &pose))
    }

    /// Stiffness on the augmented coordinates Q = [q; θ] (nQ×nQ),
    /// K = −∂G/∂Q − Σ λ_j ∇²Φ_j, and the muscle damping on q (7×7), before
    /// projection on ker Φ_Q. The coupled pilot (`pilot::coupled`) extends
    /// them with the shoulder-base coordinates.
    pub fn augmented_stiffness(
        &self,
        eq: &Equilibrium,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), String> {
        let n = self.n_aug();
        let pose = self.arm.pose(&eq.q)?;
        let geo = self.arm.all_strands(&pose, true)?;
        let strands = self.arm.bundles.iter().flat_map(|b| b.strands.iter());
        let mut gq = self.arm.gravity_force_jacobian(&pose);
        let mut cq = DMatrix::zeros(N_Q, N_Q);
        for (i, (pg, s)) in geo.iter().zip(strands).enumerate() {
            let st = s.params.state(
                pg.length,
                0.0,
                eq.activation[eq.strand_bundle[i]],
                eq.task.kp,
                eq.task.kd,
            );
            let h = pg.hess.as_ref().ok_or("strand Hessian missing")?;
            for j in 0..N_Q {
                for k in 0..N_Q {
                    let rr = pg.grad[j] * pg.grad[k];
                    gq[(j, k)] -= st.stiffness * rr + st.force * h[j * N_Q + k];
                    cq[(j, k)] += st.damping * rr;
                }
            }
        }
        let cl = self.closure(&eq.q, &eq.theta, true)?;
        let mut kaug = DMatrix::zeros(n, n);
        kaug.view_mut((0, 0), (N_Q, N_Q)).copy_from(&(-gq));
        for (lam, h) in eq.lambda.iter().zip(&cl.hess) {
            kaug -= h * *lam;
        }
        Ok((kaug, cq))
    }

    fn project(
        &self,
        eq: &Equilibrium,
        kaug: &DMatrix<f64>,
        cq: &DMatrix<f64>,
        pose: &crate::pilot::arm::ChainPose,
    ) -> Reduced {
        let nb = &eq.basis;
        let nq = nb.rows(0, N_Q).into_owned();
        let m = nq.transpose() * self.arm.mass_matrix(pose) * &nq;
        let k = nb.transpose() * kaug * nb;
        Reduced {
            m: (&m + m.transpose()) * 0.5,
            c: nq.transpose() * cq * &nq,
            k,
            f: nq.transpose() * self.arm.base_accel_force(pose),
            out: nb.rows(N_Q, self.lever.n()).into_owned(),
        }
    }

    /// Point on the closure manifold Q0 + N z + Y μ (Y = Φ_Q0ᵀ) and its
    /// tangent T = ∂Q/∂z, by Newton on μ.
    pub fn manifold_point(
        &self,
        eq: &Equilibrium,
        z: &DVector<f64>,
    ) -> Result<(Vec<f64>, DMatrix<f64>), String> {
        let q0: Vec<f64> = eq.q.iter().chain(&eq.theta).copied().collect();
        let y = self.closure(&eq.q, &eq.theta, false)?.jac.transpose();
        let base = DVector::from_vec(q0) + &eq.basis * z;
        let mut mu = DVector::zeros(6);
        for _ in 0..50 {
            let qa = &base + &y * &mu;
            let c = self.closure(&qa.as_slice()[..N_Q], &qa.as_slice()[N_Q..], false)?;
            let jy = (&c.jac * &y)
                .try_inverse()
                .ok_or("closure projection singular")?;
            let step = &jy * &c.phi;
            mu -= &step;
            if step.amax() < 1e-15 {
                break;
            }
        }
        let qa = &base + &y * &mu;
        let c = self.closure(&qa.as_slice()[..N_Q], &qa.as_slice()[N_Q..], false)?;
        if c.phi.amax() > 1e-11 {
            return Err("manifold projection did not converge".into());
        }
        let jy = (&c.jac * &y)
            .try_inverse()
            .ok_or("closure projection singular")?;
        let t = &eq.basis - &y * (jy * (&c.jac * &eq.basis));
        Ok((qa.as_slice().to_vec(), t))
    }

    /// Reduced generalized force T(z)ᵀ G(Q(z), T(z) z') (virtual work).
    pub fn reduced_force(
        &self,
        eq: &Equilibrium,
        z: &DVector<f64>,
        zd: &DVector<f64>,
        u: &[f64; 6],
    ) -> Result<DVector<f64>, String> {
        let (qa, t) = self.manifold_point(eq, z)?;
        let qda = &t * zd;
        Ok(t.transpose() * self.generalized_force(eq, &qa, qda.as_slice(), u)?)
    }

    /// Finite-difference linearization (central differences, step `h`).
    pub fn linearize_fd(&self, eq: &Equilibrium, h: f64) -> Result<Reduced, String> {
        let dof = eq.basis.ncols();
        let zero = DVector::zeros(dof);
        let mut k = DMatrix::zeros(dof, dof);
        let mut c = DMatrix::zeros(dof, dof);
        let u0 = [0.0; 6];
        for j in 0..dof {
            let mut e = DVector::zeros(dof);
            e[j] = h;
            let kp = self.reduced_force(eq, &e, &zero, &u0)?;
            let km = self.reduced_force(eq, &(-&e), &zero, &u0)?;
            k.set_column(j, &(-(kp - km) / (2.0 * h)));
            let cp = self.reduced_force(eq, &zero, &e, &u0)?;
            let cm = self.reduced_force(eq, &zero, &(-&e), &u0)?;
            c.set_column(j, &(-(cp - cm) / (2.0 * h)));
        }
        let mut f = DMatrix::zeros(dof, 6);
        let g0 = self.reduced_force(eq, &zero, &zero, &u0)?;
        for j in 0..6 {
            let mut u = [0.0; 6];
            u[j] = 1.0;
            f.set_column(j, &(self.reduced_force(eq, &zero, &zero, &u)? - &g0));
        }
        let pose = self.arm.pose(&eq.q)?;
        let nq = eq.basis.rows(0, N_Q).into_owned();
        let m = nq.transpose() * self.arm.mass_matrix(&pose) * &nq;
        Ok(Reduced {
            m,
            c,
            k,
            f,
            out: eq.basis.rows(N_Q, self.lever.n()).into_owned(),
        })
    }
}

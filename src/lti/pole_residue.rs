//! Fast frequency response in pole-residue form, G(s) = D + sum_j R_j / (s - lambda_j), from
//! one eigendecomposition of A: O(n p m) per frequency against the O(n^2) Hessenberg solve of
//! [`FrfEvaluator`]. The margin analyses evaluate the same pilot x vehicle loop at thousands
//! of frequencies per gearing, so this is what makes a margin recompute fast.
//!
//! The form is only used when it is trustworthy: the eigenvector basis must be well
//! conditioned (||V||_1 ||V^-1||_1 <= [`MAX_BASIS_COND`]) and the form must reproduce the
//! Hessenberg evaluation at test frequencies around every pole (relative difference <=
//! [`MAX_CHECK_ERROR`]); otherwise [`ResponseEvaluator`] falls back to the Hessenberg solve,
//! which is exact but slower. Residues of a complex pair are conjugates, so G(conj s) =
//! conj G(s) holds to round-off.
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};

use super::eig::eigen;
use super::error::{LtiError, Result};
use super::freq_response::FrfEvaluator;
use super::state_space::{StateSpace, TimeDomain};

/// Largest accepted condition number of the eigenvector basis.
pub const MAX_BASIS_COND: f64 = 1e9;
/// Largest accepted relative difference to the Hessenberg evaluation at the check points.
pub const MAX_CHECK_ERROR: f64 = 1e-8;

/// G(s) of a state-space model as poles and residues.
#[derive(Debug, Clone)]
pub struct PoleResidue {
    p: usize,
    m: usize,
    domain: TimeDomain,
    poles: Vec<c64>,
    /// R_j, p x m row-major, one block per pole.
    residues: Vec<c64>,
    d: Vec<f64>,
    /// 1 / (s - lambda_j) for the current point.
    work: Vec<c64>,
}

impl PoleResidue {
    /// The pole-residue form of `sys`, checked (see the module documentation).
    pub fn new(sys: &StateSpace) -> Result<Self> {
        let (n, m, p) = (sys.n_states(), sys.n_inputs(), sys.n_outputs());
        let (poles, v) = eigen(sys.a())?;
        let (residues, cond) = if n == 0 {
            (Vec::new(), 1.0)
        } else {
            let lu = v.partial_piv_lu();
            let w = lu.inverse();
            let norm1 = |x: &Mat<c64>| {
                (0..x.ncols())
                    .map(|j| (0..x.nrows()).map(|i| x[(i, j)].norm()).sum::<f64>())
                    .fold(0.0, f64::max)
            };
            let cond = norm1(&v) * norm1(&w);
            if !cond.is_finite() || cond > MAX_BASIS_COND {
                return Err(LtiError::Numerical(format!(
                    "eigenvector basis condition number {cond:.2e} > {MAX_BASIS_COND:.0e}: \
                     A is (nearly) defective, no pole-residue form"
                )));
            }
            let (b, c) = (sys.b(), sys.c());
            let mut r = vec![c64::new(0.0, 0.0); n * p * m];
            for j in 0..n {
                // C v_j (p) and w_j^T B (m).
                let cv: Vec<c64> = (0..p)
                    .map(|o| (0..n).map(|k| v[(k, j)] * c[(o, k)]).sum())
                    .collect();
                let wb: Vec<c64> = (0..m)
                    .map(|i| (0..n).map(|k| w[(j, k)] * b[(k, i)]).sum())
                    .collect();
                for o in 0..p {
                    for i in 0..m {
                        r[j * p * m + o * m + i] = cv[o] * wb[i];
                    }
                }
            }
            (r, cond)
        };
        let d = (0..p)
            .flat_map(|o| (0..m).map(move |i| (o, i)))
            .map(|(o, i)| sys.d()[(o, i)])
            .collect();
        let pr = PoleResidue {
            p,
            m,
            domain: sys.domain(),
            work: vec![c64::new(0.0, 0.0); poles.len()],
            poles,
            residues,
            d,
        };
        pr.check_against(sys, cond)?;
        Ok(pr)
    }

    /// Compares with the Hessenberg evaluation near every pole and across the band.
    fn check_against(&self, sys: &StateSpace, cond: f64) -> Result<()> {
        let mut exact = FrfEvaluator::new(sys);
        let mut freqs: Vec<f64> = Vec::new();
        for lam in &self.poles {
            let s = super::eig::s_equivalent(*lam, self.domain);
            let f = s.norm() / (2.0 * std::f64::consts::PI);
            if f.is_finite() && f > 0.0 {
                freqs.extend([0.5 * f, s.im.abs() / (2.0 * std::f64::consts::PI), 2.0 * f]);
            }
        }
        if let Some(dt) = sys.sample_time() {
            freqs.retain(|f| *f < 0.5 / dt);
            freqs.push(0.49 / dt);
        }
        freqs.push(0.0);
        freqs.sort_by(f64::total_cmp);
        freqs.dedup();
        // At most ~64 points, spread over the list.
        let step = (freqs.len() / 64).max(1);
        let (mut a, mut b) = (
            vec![c64::new(0.0, 0.0); self.p * self.m],
            vec![c64::new(0.0, 0.0); self.p * self.m],
        );
        let mut work = self.work.clone();
        for f in freqs.iter().step_by(step) {
            let s = exact.point(*f);
            if exact.eval_into(s, &mut a).is_err() {
                continue; // on a pole: nothing to compare
            }
            self.eval_with(s, &mut work, &mut b);
            let scale = a.iter().map(|x| x.norm()).fold(0.0, f64::max);
            let err = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (x - y).norm())
                .fold(0.0, f64::max);
            let within = err <= MAX_CHECK_ERROR * scale.max(f64::MIN_POSITIVE); // false for NaN
            if !within && scale > 0.0 {
                return Err(LtiError::Numerical(format!(
                    "pole-residue form differs from the exact response by {:.1e} (relative) \
                     at {f} Hz (basis condition {cond:.1e})",
                    err / scale
                )));
            }
        }
        Ok(())
    }

    pub fn poles(&self) -> &[c64] {
        &self.poles
    }

    pub fn domain(&self) -> TimeDomain {
        self.domain
    }

    pub fn n_outputs(&self) -> usize {
        self.p
    }

    pub fn n_inputs(&self) -> usize {
        self.m
    }

    fn eval_with(&self, s: c64, work: &mut [c64], out: &mut [c64]) {
        let pm = self.p * self.m;
        for (k, o) in out.iter_mut().enumerate() {
            *o = c64::new(self.d[k], 0.0);
        }
        for (j, lam) in self.poles.iter().enumerate() {
            work[j] = c64::new(1.0, 0.0) / (s - lam);
        }
        for (j, w) in work.iter().enumerate() {
            let r = &self.residues[j * pm..(j + 1) * pm];
            for (o, rv) in out.iter_mut().zip(r) {
                *o += rv * w;
            }
        }
    }

    /// G at the complex point `s` (p x m row-major into `out`). Non-finite at a pole.
    pub fn eval_into(&mut self, s: c64, out: &mut [c64]) {
        assert_eq!(
            out.len(),
            self.p * self.m,
            "output buffer must hold p*m values"
        );
        let mut work = std::mem::take(&mut self.work);
        self.eval_with(s, &mut work, out);
        self.work = work;
    }
}

/// Frequency response by pole-residue form when it is trustworthy, else by the Hessenberg
/// solve.
pub enum ResponseEvaluator {
    Modal(PoleResidue),
    Hessenberg(FrfEvaluator),
}

impl ResponseEvaluator {
    pub fn new(sys: &StateSpace) -> Self {
        match PoleResidue::new(sys) {
            Ok(pr) => ResponseEvaluator::Modal(pr),
            Err(_) => ResponseEvaluator::Hessenberg(FrfEvaluator::new(sys)),
        }
    }

    /// "pole-residue" or "hessenberg".
    pub fn kind(&self) -> &'static str {
        match self {
            ResponseEvaluator::Modal(_) => "pole-residue",
            ResponseEvaluator::Hessenberg(_) => "hessenberg",
        }
    }

    /// The Laplace / z variable at frequency `f_hz` for `domain`.
    pub fn point(domain: TimeDomain, f_hz: f64) -> c64 {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        match domain {
            TimeDomain::Continuous => c64::new(0.0, w),
            TimeDomain::Discrete { dt } => c64::from_polar(1.0, w * dt),
        }
    }

    /// G(s) into `out`; `false` where it is not finite (on a pole).
    pub fn eval_into(&mut self, s: c64, out: &mut [c64]) -> bool {
        match self {
            ResponseEvaluator::Modal(pr) => pr.eval_into(s, out),
            ResponseEvaluator::Hessenberg(h) => {
                if h.eval_into(s, out).is_err() {
                    return false;
                }
            }
        }
        out.iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::Port;

    fn sys(domain: TimeDomain) -> StateSpace {
        let a = Mat::from_fn(4, 4, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => -40.0,
            (1, 1) => -0.4,
            (2, 2) => -3.0,
            (3, 3) => -0.2,
            (3, 2) => 1.5,
            (0, 3) => 0.3,
            _ => 0.0,
        });
        let a = match domain {
            TimeDomain::Continuous => a,
            TimeDomain::Discrete { dt } => {
                crate::lti::expm(&Mat::from_fn(4, 4, |i, j| a[(i, j)] * dt)).unwrap()
            }
        };
        let b = Mat::from_fn(4, 2, |i, j| ((i + 2 * j) as f64 * 0.7).sin());
        let c = Mat::from_fn(2, 4, |i, j| ((3 * i + j) as f64 * 0.3).cos());
        let d = Mat::from_fn(2, 2, |i, j| if i == j { 0.1 } else { 0.0 });
        StateSpace::new(
            a,
            b,
            c,
            d,
            vec![Port::new("u1", "-"), Port::new("u2", "-")],
            vec![Port::new("y1", "-"), Port::new("y2", "-")],
            domain,
        )
        .unwrap()
    }

    #[test]
    fn matches_the_hessenberg_response() {
        for domain in [TimeDomain::Continuous, TimeDomain::Discrete { dt: 0.01 }] {
            let s = sys(domain);
            let mut pr = PoleResidue::new(&s).unwrap();
            let mut h = FrfEvaluator::new(&s);
            let (mut a, mut b) = (vec![c64::new(0.0, 0.0); 4], vec![c64::new(0.0, 0.0); 4]);
            for f in [0.0, 0.01, 0.3, 1.0, 1.006, 7.0, 40.0] {
                let p = h.point(f);
                h.eval_into(p, &mut a).unwrap();
                pr.eval_into(p, &mut b);
                for (x, y) in a.iter().zip(&b) {
                    assert!((x - y).norm() < 1e-11 * (1.0 + x.norm()), "{f}: {x} {y}");
                }
            }
        }
    }

    #[test]
    fn a_defective_matrix_falls_back_to_hessenberg() {
        // A Jordan block: no eigenvector basis.
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) | (1, 1) => -1.0,
            (0, 1) => 1.0,
            _ => 0.0,
        });
        let s = StateSpace::new(
            a,
            Mat::from_fn(2, 1, |i, _| i as f64),
            Mat::from_fn(1, 2, |_, j| (j == 0) as u8 as f64),
            Mat::zeros(1, 1),
            vec![Port::new("u", "-")],
            vec![Port::new("y", "-")],
            TimeDomain::Continuous,
        )
        .unwrap();
        let mut e = ResponseEvaluator::new(&s);
        assert_eq!(e.kind(), "hessenberg");
        let mut out = [c64::new(0.0, 0.0)];
        // 1/(s+1)^2 at s = j.
        assert!(e.eval_into(c64::new(0.0, 1.0), &mut out));
        let want = c64::new(1.0, 0.0) / (c64::new(1.0, 1.0) * c64::new(1.0, 1.0));
        assert!((out[0] - want).norm() < 1e-12);
    }
}

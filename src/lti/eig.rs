//! Eigenvalues of a real matrix on the calling thread, and what an eigenvalue means for
//! stability in either time domain.
//!
//! The matrix is balanced first (diagonal similarity by powers of two, the row/column
//! scaling of LAPACK's gebal / Parlett & Reinsch 1969): a loop model with a gain of 1e10 in
//! one entry and 1 elsewhere otherwise loses digits in every eigenvalue (seen: a 480 Hz
//! crossing located 0.3 % off).
//!
//! Why sequential: the margin analyses solve many eigenproblems of ~150 states; with faer's
//! global (rayon) parallelism one 150x150 solve took 9-12 ms on the shared 2-core machine and
//! 5 ms on one thread (`examples`-style timing, 14 Dec 2026), and the callers parallelize at a
//! coarser level (rays, population members) anyway.
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors};
use faer::{c64, Mat, Par};

use super::error::{LtiError, Result};
use super::state_space::TimeDomain;

/// D^-1 A D with D = diag(scale) a power-of-two scaling that makes every row and column
/// (off the diagonal) of similar 1-norm; returns the balanced matrix and D.
pub fn balance(a: &Mat<f64>) -> (Mat<f64>, Vec<f64>) {
    const RADIX: f64 = 2.0;
    let n = a.nrows();
    let mut b = a.clone();
    let mut scale = vec![1.0; n];
    for _ in 0..100 {
        let mut done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += b[(j, i)].abs();
                    r += b[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / RADIX;
            while c < g {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            g = r * RADIX;
            while c > g {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                for j in 0..n {
                    b[(i, j)] /= f;
                    b[(j, i)] *= f;
                }
                scale[i] *= f;
            }
        }
        if done {
            break;
        }
    }
    (b, scale)
}

fn evd(a: &Mat<f64>, vectors: bool) -> Result<(Vec<c64>, Option<Mat<f64>>)> {
    let n = a.nrows();
    if n != a.ncols() {
        return Err(LtiError::Dimension {
            what: "eigenproblem".into(),
            expected: "a square matrix".into(),
            found: format!("{}x{}", a.nrows(), a.ncols()),
        });
    }
    // Balancing needs finite entries (an infinite row norm never settles).
    if (0..n).any(|i| (0..n).any(|j| !a[(i, j)].is_finite())) {
        return Err(LtiError::Numerical(
            "eigenvalues: the matrix has non-finite entries".into(),
        ));
    }
    let (a, scale) = balance(a);
    if n == 0 {
        return Ok((Vec::new(), vectors.then(|| Mat::zeros(0, 0))));
    }
    let mut s_re = Diag::<f64>::zeros(n);
    let mut s_im = Diag::<f64>::zeros(n);
    let mut u = vectors.then(|| Mat::<f64>::zeros(n, n));
    let want = if vectors {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    let scratch = evd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        want,
        Par::Seq,
        Default::default(),
    );
    evd_real(
        a.as_ref(),
        s_re.as_mut(),
        s_im.as_mut(),
        None,
        u.as_mut().map(|m| m.as_mut()),
        Par::Seq,
        MemStack::new(&mut MemBuffer::new(scratch)),
        Default::default(),
    )
    .map_err(|e| LtiError::Numerical(format!("eigenvalues: {e:?}")))?;
    // Back to the original coordinates: v = D v_balanced.
    if let Some(u) = u.as_mut() {
        for i in 0..n {
            for j in 0..n {
                u[(i, j)] *= scale[i];
            }
        }
    }
    let vals: Vec<c64> = (0..n).map(|i| c64::new(s_re[i], s_im[i])).collect();
    if vals.iter().any(|v| !v.is_finite()) {
        return Err(LtiError::Numerical("eigenvalues are not finite".into()));
    }
    Ok((vals, u))
}

/// Eigenvalues of `a` (unordered), on this thread.
pub fn eigenvalues(a: &Mat<f64>) -> Result<Vec<c64>> {
    Ok(evd(a, false)?.0)
}

/// Eigenvalues and right eigenvectors (columns, unit 2-norm) of `a`, on this thread.
pub fn eigen(a: &Mat<f64>) -> Result<(Vec<c64>, Mat<c64>)> {
    let (vals, u) = evd(a, true)?;
    let u = u.expect("vectors requested");
    let n = vals.len();
    let mut v = Mat::<c64>::zeros(n, n);
    // faer packs a complex pair (lambda_j, conj) as U[:, j] = Re v_j, U[:, j+1] = Im v_j.
    let mut j = 0;
    while j < n {
        if vals[j].im == 0.0 || j + 1 == n {
            for i in 0..n {
                v[(i, j)] = c64::new(u[(i, j)], 0.0);
            }
            j += 1;
        } else {
            for i in 0..n {
                let z = c64::new(u[(i, j)], u[(i, j + 1)]);
                v[(i, j)] = z;
                v[(i, j + 1)] = z.conj();
            }
            j += 2;
        }
    }
    for j in 0..n {
        let nrm = (0..n).map(|i| v[(i, j)].norm_sqr()).sum::<f64>().sqrt();
        if nrm > 0.0 {
            for i in 0..n {
                v[(i, j)] /= nrm;
            }
        }
    }
    Ok((vals, v))
}

/// The continuous-time equivalent s of an eigenvalue: itself, or ln(z)/dt.
pub fn s_equivalent(lambda: c64, domain: TimeDomain) -> c64 {
    match domain {
        TimeDomain::Continuous => lambda,
        TimeDomain::Discrete { dt } => {
            if lambda.norm() == 0.0 {
                c64::new(-1e300, 0.0)
            } else {
                c64::new(lambda.norm().ln(), lambda.arg()) / dt
            }
        }
    }
}

/// Growth rate of the mode, 1/s: Re s (> 0 grows).
pub fn growth_rate(lambda: c64, domain: TimeDomain) -> f64 {
    s_equivalent(lambda, domain).re
}

/// Oscillation frequency of the mode, Hz (>= 0): |Im s| / 2 pi.
pub fn mode_freq_hz(lambda: c64, domain: TimeDomain) -> f64 {
    s_equivalent(lambda, domain).im.abs() / (2.0 * std::f64::consts::PI)
}

/// Relative tolerance on the growth rate within which a mode counts as on the stability
/// boundary rather than unstable: |Re s| <= BOUNDARY_REL (1 + |s|).
pub const BOUNDARY_REL: f64 = 1e-9;

/// -1 (decays), 0 (on the boundary within [`BOUNDARY_REL`]), +1 (grows).
pub fn stability_sign(lambda: c64, domain: TimeDomain) -> i32 {
    let s = s_equivalent(lambda, domain);
    let tol = BOUNDARY_REL * (1.0 + s.norm());
    if s.re > tol {
        1
    } else if s.re < -tol {
        -1
    } else {
        0
    }
}

/// Number of growing modes (sign +1).
pub fn count_unstable(values: &[c64], domain: TimeDomain) -> usize {
    values
        .iter()
        .filter(|v| stability_sign(**v, domain) > 0)
        .count()
}

/// True for an eigenvalue in the upper half plane or on the real axis: one representative
/// per conjugate pair (the real eigensolver returns pairs with exactly opposite Im and real
/// eigenvalues with Im exactly 0).
pub fn upper_representative(lambda: c64) -> bool {
    lambda.im >= 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigen_pairs_reproduce_the_matrix() {
        // A rotation-with-decay block and a real mode.
        let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) | (1, 1) => -0.5,
            (0, 1) => 2.0,
            (1, 0) => -2.0,
            (2, 2) => 3.0,
            (0, 2) => 1.0,
            _ => 0.0,
        });
        let (vals, v) = eigen(&a).unwrap();
        for (j, lam) in vals.iter().enumerate() {
            for i in 0..3 {
                let av: c64 = (0..3).map(|k| v[(k, j)] * a[(i, k)]).sum();
                assert!((av - v[(i, j)] * lam).norm() < 1e-12);
            }
        }
        assert_eq!(count_unstable(&vals, TimeDomain::Continuous), 1);
    }

    #[test]
    fn balancing_keeps_the_spectrum_of_a_badly_scaled_matrix() {
        // Companion-like chain with one entry of 1e10: eigenvalues -1, -2, -3 exactly
        // (lower triangular), hidden behind the scaling.
        let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) => -1.0,
            (1, 1) => -2.0,
            (2, 2) => -3.0,
            (1, 0) => 1e10,
            (2, 1) => 1e-10,
            _ => 0.0,
        });
        let (b, d) = balance(&a);
        for i in 0..3 {
            for j in 0..3 {
                let want = a[(i, j)] * d[j] / d[i];
                assert!((b[(i, j)] - want).abs() <= 1e-12 * want.abs().max(1.0));
            }
        }
        let mut ev: Vec<f64> = eigenvalues(&a).unwrap().iter().map(|v| v.re).collect();
        ev.sort_by(f64::total_cmp);
        for (got, want) in ev.iter().zip([-3.0, -2.0, -1.0]) {
            assert!((got - want).abs() <= 1e-12, "{ev:?}");
        }
        // Eigenvectors: the backward error is small in the balanced coordinates, where the
        // solver works (|B v_b - lam v_b| <= tol |B| |v_b|, v_b = D^-1 v). Componentwise in the
        // original coordinates it cannot be: the exact vector for -3 is e3, and a round-off
        // of 4e-17 in its first entry comes back 1e10 times larger in the second through the
        // 1e10 coupling, as any backward-stable solver leaves it.
        let b_norm = (0..3)
            .map(|i| (0..3).map(|j| b[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let (vals, v) = eigen(&a).unwrap();
        for (j, lam) in vals.iter().enumerate() {
            let vb_norm = (0..3)
                .map(|k| (v[(k, j)] / d[k]).norm())
                .fold(0.0, f64::max);
            for i in 0..3 {
                let av: c64 = (0..3).map(|k| v[(k, j)] * a[(i, k)]).sum();
                let r = ((av - v[(i, j)] * lam) / d[i]).norm();
                assert!(r <= 1e-12 * b_norm * vb_norm, "mode {j} row {i}: {r:e}");
            }
        }
    }

    #[test]
    fn discrete_modes_map_through_the_log() {
        let dt = 0.01;
        let s = c64::new(-0.3, 2.0 * std::f64::consts::PI * 5.0);
        let z = (s * dt).exp();
        let d = TimeDomain::Discrete { dt };
        assert!((growth_rate(z, d) + 0.3).abs() < 1e-9);
        assert!((mode_freq_hz(z, d) - 5.0).abs() < 1e-9);
        assert_eq!(stability_sign(c64::new(1.0, 0.0), d), 0);
        assert_eq!(stability_sign(c64::new(1.01, 0.0), d), 1);
    }
}

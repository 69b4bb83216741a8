//! Small dense complex matrices (row-major slices, a few rows): determinant and solve by
//! Gaussian elimination with partial pivoting, eigenvalues, and the matching of two
//! eigenvalue sets. What the generalized Nyquist analysis does at every frequency on the
//! r x r loop matrix of a gain ray (r = number of inceptor axes on the ray).
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_cplx, evd_scratch, ComputeEigenvectors};
use faer::{c64, Mat, Par};

/// det(A) and, when `rhs` is given (n x k row-major), A^-1 rhs in place. `a` is n x n
/// row-major and is overwritten. Returns `None` for an exactly singular A.
pub fn det_solve(n: usize, a: &mut [c64], rhs: Option<(&mut [c64], usize)>) -> Option<c64> {
    assert_eq!(a.len(), n * n);
    let mut det = c64::new(1.0, 0.0);
    let (mut rhs, k) = match rhs {
        Some((r, k)) => (Some(r), k),
        None => (None, 0),
    };
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&i, &j| a[i * n + col].norm().total_cmp(&a[j * n + col].norm()))
            .unwrap_or(col);
        if a[piv * n + col].norm() == 0.0 {
            return None;
        }
        if piv != col {
            for j in 0..n {
                a.swap(piv * n + j, col * n + j);
            }
            if let Some(r) = rhs.as_deref_mut() {
                for j in 0..k {
                    r.swap(piv * k + j, col * k + j);
                }
            }
            det = -det;
        }
        let p = a[col * n + col];
        det *= p;
        for i in col + 1..n {
            let l = a[i * n + col] / p;
            if l == c64::new(0.0, 0.0) {
                continue;
            }
            for j in col..n {
                let t = a[col * n + j];
                a[i * n + j] -= l * t;
            }
            if let Some(r) = rhs.as_deref_mut() {
                for j in 0..k {
                    let t = r[col * k + j];
                    r[i * k + j] -= l * t;
                }
            }
        }
    }
    if let Some(r) = rhs {
        for i in (0..n).rev() {
            for j in 0..k {
                let mut acc = r[i * k + j];
                for l in i + 1..n {
                    acc -= a[i * n + l] * r[l * k + j];
                }
                r[i * k + j] = acc / a[i * n + i];
            }
        }
    }
    Some(det)
}

/// Eigenvalues of the n x n row-major complex matrix `a`: closed form for n <= 2 (the
/// smaller root of a quadratic from the product, against cancellation), faer's QR for more.
pub fn eigenvalues(n: usize, a: &[c64]) -> Vec<c64> {
    assert_eq!(a.len(), n * n);
    match n {
        0 => Vec::new(),
        1 => vec![a[0]],
        2 => {
            let tr = a[0] + a[3];
            let det = a[0] * a[3] - a[1] * a[2];
            let disc = (tr * tr * 0.25 - det).sqrt();
            let half = tr * 0.5;
            // The root of larger modulus directly, the other from the product.
            let big = if (half + disc).norm() >= (half - disc).norm() {
                half + disc
            } else {
                half - disc
            };
            let small = if big.norm() > 0.0 {
                det / big
            } else {
                c64::new(0.0, 0.0)
            };
            vec![big, small]
        }
        _ => {
            let m = Mat::<c64>::from_fn(n, n, |i, j| a[i * n + j]);
            let mut s = Diag::<c64>::zeros(n);
            let scratch = evd_scratch::<c64>(
                n,
                ComputeEigenvectors::No,
                ComputeEigenvectors::No,
                Par::Seq,
                Default::default(),
            );
            match evd_cplx(
                m.as_ref(),
                s.as_mut(),
                None,
                None,
                Par::Seq,
                MemStack::new(&mut MemBuffer::new(scratch)),
                Default::default(),
            ) {
                Ok(()) => (0..n).map(|i| s[i]).collect(),
                Err(_) => vec![c64::new(f64::NAN, f64::NAN); n],
            }
        }
    }
}

/// Relative distance of two complex numbers, |ln(b/a)| (log-modulus and angle), so that
/// loci of very different size are matched by shape rather than by absolute distance. Both
/// below `floor` in modulus count as equal.
pub fn log_distance(a: c64, b: c64, floor: f64) -> f64 {
    let (na2, nb2) = (a.norm_sqr(), b.norm_sqr());
    let f2 = floor * floor;
    if na2 < f2 && nb2 < f2 {
        return 0.0;
    }
    if na2 == 0.0 || nb2 == 0.0 {
        return f64::INFINITY;
    }
    // ln(b/a) = ln|b/a| + i arg(b conj(a)).
    let re = 0.5 * (nb2 / na2).ln();
    let im = (b * a.conj()).arg();
    (re * re + im * im).sqrt()
}

/// Relative distance |b - a| / max(|a|, |b|, floor): a cheap scale-free metric (no
/// logarithm) for matching.
pub fn rel_distance(a: c64, b: c64, floor: f64) -> f64 {
    let s = a.norm_sqr().max(b.norm_sqr()).max(floor * floor);
    ((b - a).norm_sqr() / s).sqrt()
}

/// Reorders `cur` so that cur[l] continues prev[l]: the permutation of least total
/// [`rel_distance`] (exhaustive up to 4 values, greedy beyond).
pub fn match_to(prev: &[c64], cur: &mut [c64], floor: f64) {
    let n = prev.len();
    assert_eq!(cur.len(), n);
    if n <= 1 {
        return;
    }
    let d = |i: usize, j: usize| rel_distance(prev[i], cur[j], floor);
    if n <= 4 {
        let dm: Vec<f64> = (0..n * n).map(|k| d(k / n, k % n).min(1e300)).collect();
        // Already in order (the usual case): nothing to permute.
        let identity: f64 = (0..n).map(|i| dm[i * n + i]).sum();
        if (0..n).all(|i| (0..n).all(|j| j == i || dm[i * n + j] > dm[i * n + i] + identity)) {
            return;
        }
        let mut perm: Vec<usize> = (0..n).collect();
        let mut best = perm.clone();
        let mut best_cost = f64::INFINITY;
        permutations(&mut perm, 0, &mut |p| {
            let cost: f64 = (0..n).map(|i| dm[i * n + p[i]]).sum();
            if cost < best_cost {
                best_cost = cost;
                best = p.to_vec();
            }
        });
        let orig = cur.to_vec();
        for i in 0..n {
            cur[i] = orig[best[i]];
        }
        return;
    }
    let orig = cur.to_vec();
    let mut pairs: Vec<(f64, usize, usize)> = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| (d(i, j), i, j))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut used_i, mut used_j) = (vec![false; n], vec![false; n]);
    for (_, i, j) in pairs {
        if !used_i[i] && !used_j[j] {
            used_i[i] = true;
            used_j[j] = true;
            cur[i] = orig[j];
        }
    }
}

fn permutations(p: &mut [usize], k: usize, f: &mut dyn FnMut(&[usize])) {
    if k == p.len() {
        f(p);
        return;
    }
    for i in k..p.len() {
        p.swap(k, i);
        permutations(p, k + 1, f);
        p.swap(k, i);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> c64 {
        c64::new(re, im)
    }

    #[test]
    fn determinant_and_solve() {
        let mut a = vec![c(2.0, 1.0), c(0.0, 1.0), c(1.0, 0.0), c(3.0, -1.0)];
        let orig = a.clone();
        let mut x = vec![c(1.0, 0.0), c(0.0, 2.0)];
        let det = det_solve(2, &mut a, Some((&mut x, 1))).unwrap();
        let want = orig[0] * orig[3] - orig[1] * orig[2];
        assert!((det - want).norm() < 1e-14);
        let r0 = orig[0] * x[0] + orig[1] * x[1] - c(1.0, 0.0);
        let r1 = orig[2] * x[0] + orig[3] * x[1] - c(0.0, 2.0);
        assert!(r0.norm() < 1e-14 && r1.norm() < 1e-14);
        let mut sing = vec![c(1.0, 0.0), c(2.0, 0.0), c(2.0, 0.0), c(4.0, 0.0)];
        assert!(det_solve(2, &mut sing, None).is_none());
    }

    #[test]
    fn eigenvalues_of_small_matrices() {
        for n in 1..=4 {
            let a: Vec<c64> = (0..n * n)
                .map(|k| c((k as f64 * 0.37).sin(), (k as f64 * 0.71).cos()))
                .collect();
            let ev = eigenvalues(n, &a);
            let tr: c64 = (0..n).map(|i| a[i * n + i]).sum();
            let sum: c64 = ev.iter().sum();
            assert!((tr - sum).norm() < 1e-12, "n {n}");
            let mut m = a.clone();
            let det = det_solve(n, &mut m, None).unwrap();
            let prod: c64 = ev.iter().product();
            assert!((det - prod).norm() < 1e-12, "n {n}");
        }
    }

    #[test]
    fn matching_follows_the_branches() {
        let prev = [c(1.0, 0.1), c(-0.01, 0.002), c(5.0, -3.0)];
        let mut cur = [c(5.1, -2.9), c(1.02, 0.12), c(-0.011, 0.0021)];
        match_to(&prev, &mut cur, 1e-12);
        assert!((cur[0] - c(1.02, 0.12)).norm() < 1e-15);
        assert!((cur[1] - c(-0.011, 0.0021)).norm() < 1e-15);
        assert!((cur[2] - c(5.1, -2.9)).norm() < 1e-15);
    }
}

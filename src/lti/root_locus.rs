//! Root locus by eigenvalue continuation: the closed-loop eigenvalues of a loop along a gain
//! ray, followed from k = 0, with every crossing of the stability boundary located on the
//! eigenvalues themselves. This is the truth the frequency-domain count (`nyquist`) is
//! checked against: it assumes nothing about the open loop (unstable, marginal, defective)
//! and samples no frequency axis.
//!
//! The loop: `sys` (r inputs, r outputs) with positive feedback u = k diag(d) y, so
//! A(k) = A + B K (I - D K)^-1 C, K = k diag(d). From k = 0 to `k_max` the eigenvalues are
//! computed at adaptive steps and matched to the previous step (greedy, nearest first). A
//! step is refused (halved) while an eigenvalue near the boundary moves by more than its
//! distance to it, while a matched pair moves by more than half its distance to the next
//! eigenvalue there, or while the counted change of unstable eigenvalues disagrees with the
//! matched sign changes; so a pair cannot cross and come back between two steps unnoticed
//! unless the step has reached `min_step`. Each crossing is then located by Illinois on the
//! growth rate of the tracked eigenvalue. The eigenvalue it started from at k = 0 is carried
//! along as the branch's origin.
use faer::{c64, Mat};
use serde::Serialize;

use super::eig::{
    count_unstable, eigenvalues, growth_rate, mode_freq_hz, stability_sign, upper_representative,
};
use super::error::{LtiError, Result};
use super::state_space::{StateSpace, TimeDomain};

/// Range and resolution of the continuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocusOptions {
    pub k_max: f64,
    /// Smallest step, relative to k_max.
    pub min_step: f64,
    /// Largest step, relative to k_max.
    pub max_step: f64,
    /// Eigenvalue solves allowed.
    pub max_solves: usize,
}

impl LocusOptions {
    pub fn up_to(k_max: f64) -> Self {
        LocusOptions {
            k_max,
            min_step: 1e-6,
            max_step: 1.0 / 24.0,
            max_solves: 4000,
        }
    }
}

/// A crossing of the stability boundary found by continuation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LocusCrossing {
    pub gain: f64,
    pub freq_hz: f64,
    /// Change of the number of unstable eigenvalues as k increases through `gain`.
    pub change: i32,
    /// The eigenvalue on the boundary (re, im; upper half plane).
    pub eigenvalue: [f64; 2],
    /// Where the branch started at k = 0 (re, im), and its frequency, Hz.
    pub origin: [f64; 2],
    pub origin_freq_hz: f64,
}

/// The continuation's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RootLocus {
    pub k_max: f64,
    pub unstable_at_zero: usize,
    pub unstable_at_max: usize,
    pub crossings: Vec<LocusCrossing>,
    pub solves: usize,
    /// False when a step was accepted at the smallest step size with a count the matched
    /// eigenvalues did not explain, or the solve budget ran out.
    pub resolved: bool,
    /// (k, number of unstable eigenvalues) at every accepted step.
    pub path: Vec<(f64, usize)>,
}

impl RootLocus {
    /// Z(k) from Z(0) and the crossings (k <= k_max).
    pub fn unstable_at(&self, k: f64) -> i64 {
        self.unstable_at_zero as i64
            + self
                .crossings
                .iter()
                .filter(|c| c.gain < k)
                .map(|c| c.change as i64)
                .sum::<i64>()
    }
}

/// The closed-loop state matrix A(k) of `sys` under u = k diag(d) y.
pub struct RayFamily<'a> {
    sys: &'a StateSpace,
    dir: Vec<f64>,
}

impl<'a> RayFamily<'a> {
    pub fn new(sys: &'a StateSpace, dir: &[f64]) -> Result<Self> {
        if sys.n_inputs() != sys.n_outputs() || dir.len() != sys.n_inputs() {
            return Err(LtiError::Dimension {
                what: "gain ray".into(),
                expected: format!(
                    "a square loop and one direction entry per channel ({} inputs)",
                    sys.n_inputs()
                ),
                found: format!(
                    "{} outputs, {} direction entries",
                    sys.n_outputs(),
                    dir.len()
                ),
            });
        }
        if dir.iter().any(|v| !v.is_finite()) {
            return Err(LtiError::InvalidArgument(
                "gain ray direction must be finite".into(),
            ));
        }
        Ok(RayFamily {
            sys,
            dir: dir.to_vec(),
        })
    }

    /// A(k); errors when I - D K is singular (an ill-posed algebraic loop).
    pub fn matrix(&self, k: f64) -> Result<Mat<f64>> {
        let r = self.dir.len();
        let (a, b, c, d) = (self.sys.a(), self.sys.b(), self.sys.c(), self.sys.d());
        let kd = |j: usize| k * self.dir[j];
        // M = K (I - D K)^-1 (r x r).
        let i_dk = Mat::from_fn(r, r, |i, j| (i == j) as u8 as f64 - d[(i, j)] * kd(j));
        let f = i_dk.partial_piv_lu();
        let inv = faer::linalg::solvers::DenseSolveCore::inverse(&f);
        if (0..r).any(|i| (0..r).any(|j| !inv[(i, j)].is_finite())) {
            return Err(LtiError::Numerical(format!(
                "I - D K is singular at gain {k}: the loop is ill-posed there"
            )));
        }
        let m = Mat::from_fn(r, r, |i, j| kd(i) * inv[(i, j)]);
        Ok(a + b * &m * c)
    }

    pub fn domain(&self) -> TimeDomain {
        self.sys.domain()
    }
}

/// Greedy matching of `new` to `old` by distance: perm[i] = index in `new` for old[i].
fn match_sets(old: &[c64], new: &[c64]) -> Vec<usize> {
    let n = old.len();
    let mut pairs: Vec<(f64, u32, u32)> = Vec::with_capacity(n * n);
    for (i, a) in old.iter().enumerate() {
        for (j, b) in new.iter().enumerate() {
            pairs.push(((a - b).norm(), i as u32, j as u32));
        }
    }
    pairs.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let (mut ui, mut uj) = (vec![false; n], vec![false; n]);
    let mut perm = vec![0; n];
    let mut left = n;
    for (_, i, j) in pairs {
        let (i, j) = (i as usize, j as usize);
        if !ui[i] && !uj[j] {
            ui[i] = true;
            uj[j] = true;
            perm[i] = j;
            left -= 1;
            if left == 0 {
                break;
            }
        }
    }
    perm
}

/// Distance of each eigenvalue to its nearest neighbour in the same set.
fn gaps(v: &[c64]) -> Vec<f64> {
    (0..v.len())
        .map(|i| {
            (0..v.len())
                .filter(|&j| j != i)
                .map(|j| (v[i] - v[j]).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// Distance to the stability boundary in the eigenvalue's own plane.
fn boundary_distance(v: c64, domain: TimeDomain) -> f64 {
    match domain {
        TimeDomain::Continuous => v.re.abs(),
        TimeDomain::Discrete { .. } => (v.norm() - 1.0).abs(),
    }
}

struct Step {
    k: f64,
    vals: Vec<c64>,
}

/// Follows the closed-loop eigenvalues of `sys` along the ray `dir` from 0 to `opts.k_max`.
pub fn root_locus(sys: &StateSpace, dir: &[f64], opts: LocusOptions) -> Result<RootLocus> {
    if !(opts.k_max.is_finite() && opts.k_max > 0.0) {
        return Err(LtiError::InvalidArgument(format!(
            "k_max must be positive and finite, got {}",
            opts.k_max
        )));
    }
    let fam = RayFamily::new(sys, dir)?;
    let domain = fam.domain();
    let mut solves = 0usize;
    let solve = |k: f64, solves: &mut usize| -> Result<Vec<c64>> {
        *solves += 1;
        eigenvalues(&fam.matrix(k)?)
    };
    let v0 = solve(0.0, &mut solves)?;
    let n = v0.len();
    let z0 = count_unstable(&v0, domain);
    let origin = v0.clone();
    let labels: Vec<usize> = (0..n).collect();
    let mut cur = Step { k: 0.0, vals: v0 };
    let (h_min, h_max) = (opts.min_step * opts.k_max, opts.max_step * opts.k_max);
    let mut h = h_max;
    let mut crossings = Vec::new();
    let mut path = vec![(0.0, z0)];
    let mut resolved = true;
    while cur.k < opts.k_max {
        if solves >= opts.max_solves {
            resolved = false;
            break;
        }
        let kn = (cur.k + h).min(opts.k_max);
        let vn = solve(kn, &mut solves)?;
        let perm = match_sets(&cur.vals, &vn);
        let g_old = gaps(&cur.vals);
        let mut ok = true;
        let mut sign_changes: Vec<usize> = Vec::new();
        for i in 0..n {
            let (a, b) = (cur.vals[i], vn[perm[i]]);
            let disp = (b - a).norm();
            let near = boundary_distance(a, domain).min(boundary_distance(b, domain)) < 2.0 * disp;
            let (sa, sb) = (stability_sign(a, domain), stability_sign(b, domain));
            if near && disp > 0.5 * g_old[i] {
                ok = false; // the match near the boundary is not trustworthy
            }
            if sa == sb
                && sa != 0
                && near
                && boundary_distance(a, domain) < disp
                && boundary_distance(b, domain) < disp
            {
                ok = false; // could have crossed and come back
            }
            if sa != sb && upper_representative(a) {
                sign_changes.push(i);
            }
        }
        let zn = count_unstable(&vn, domain);
        let explained: i64 = sign_changes
            .iter()
            .map(|&i| {
                let (a, b) = (cur.vals[i], vn[perm[i]]);
                let mult = if a.im.abs() > 0.0 || b.im.abs() > 0.0 {
                    2
                } else {
                    1
                };
                (stability_sign(b, domain).max(0) - stability_sign(a, domain).max(0)) as i64 * mult
            })
            .sum();
        let zc = count_unstable(&cur.vals, domain);
        if explained != zn as i64 - zc as i64 {
            ok = false;
        }
        if !ok && h > h_min * 1.0001 {
            h = (h * 0.5).max(h_min);
            continue;
        }
        if !ok {
            resolved = false;
        }
        // Locate every crossing of this step.
        for &i in &sign_changes {
            let (a, b) = (cur.vals[i], vn[perm[i]]);
            let (sa, sb) = (stability_sign(a, domain), stability_sign(b, domain));
            if sa.max(0) == sb.max(0) {
                continue; // between "decaying" and "on the boundary": no change of count
            }
            let mult = if a.im.abs() > 0.0 || b.im.abs() > 0.0 {
                2
            } else {
                1
            };
            let (kc, lam) = locate(&fam, cur.k, kn, a, b, &mut solves)?;
            let o = origin[labels[i]];
            let o = if o.im < 0.0 { o.conj() } else { o };
            crossings.push(LocusCrossing {
                gain: kc,
                freq_hz: mode_freq_hz(lam, domain),
                change: (sb.max(0) - sa.max(0)) * mult,
                eigenvalue: [lam.re, lam.im.abs()],
                origin: [o.re, o.im],
                origin_freq_hz: mode_freq_hz(o, domain),
            });
        }
        // Position i keeps following the same branch (and its label).
        let vals: Vec<c64> = (0..n).map(|i| vn[perm[i]]).collect();
        cur = Step { k: kn, vals };
        path.push((kn, zn));
        h = (h * 1.5).min(h_max);
    }
    crossings.sort_by(|a, b| a.gain.total_cmp(&b.gain));
    let unstable_at_max = path.last().map_or(z0, |p| p.1);
    Ok(RootLocus {
        k_max: opts.k_max,
        unstable_at_zero: z0,
        unstable_at_max,
        crossings,
        solves,
        resolved,
        path,
    })
}

/// The gain in [ka, kb] at which the eigenvalue going from `a` to `b` reaches the boundary,
/// and the eigenvalue there (Illinois on its growth rate).
fn locate(
    fam: &RayFamily,
    ka: f64,
    kb: f64,
    a: c64,
    b: c64,
    solves: &mut usize,
) -> Result<(f64, c64)> {
    let domain = fam.domain();
    let (mut xa, mut xb) = (ka, kb);
    let (mut la, mut lb) = (a, b);
    let (mut ra, mut rb) = (growth_rate(a, domain), growth_rate(b, domain));
    let mut best = if ra.abs() < rb.abs() {
        (xa, la)
    } else {
        (xb, lb)
    };
    let mut best_r = ra.abs().min(rb.abs());
    let tol = 1e-12 * kb.max(1e-300);
    for _ in 0..80 {
        if (xb - xa).abs() <= tol {
            break;
        }
        let mut x = xb - rb * (xb - xa) / (rb - ra);
        if !(x.is_finite() && x > xa.min(xb) && x < xa.max(xb)) {
            x = 0.5 * (xa + xb);
        }
        // The eigenvalue at x nearest to the straight path between the bracket's ends.
        let t = (x - xa) / (xb - xa);
        let target = la + (lb - la) * t;
        *solves += 1;
        let vals = eigenvalues(&fam.matrix(x)?)?;
        let lx = vals
            .into_iter()
            .min_by(|p, q| (p - target).norm().total_cmp(&(q - target).norm()))
            .expect("a non-empty spectrum");
        let rx = growth_rate(lx, domain);
        if rx.abs() < best_r {
            best = (x, lx);
            best_r = rx.abs();
        }
        if rx == 0.0 {
            break;
        }
        if rx * rb < 0.0 {
            xa = xb;
            ra = rb;
            la = lb;
        } else {
            ra *= 0.5;
        }
        xb = x;
        rb = rx;
        lb = lx;
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::Port;

    /// -1/(s+1)^3 in controllable form: crossing at k = 8, w = sqrt(3).
    #[test]
    fn cubic_loop_crosses_at_eight() {
        let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) | (0, 1) => -3.0,
            (0, 2) => -1.0,
            (1, 0) | (2, 1) => 1.0,
            _ => 0.0,
        });
        let sys = StateSpace::new(
            a,
            Mat::from_fn(3, 1, |i, _| (i == 0) as u8 as f64),
            Mat::from_fn(1, 3, |_, j| if j == 2 { -1.0 } else { 0.0 }),
            Mat::zeros(1, 1),
            vec![Port::new("u", "-")],
            vec![Port::new("y", "-")],
            TimeDomain::Continuous,
        )
        .unwrap();
        let rl = root_locus(&sys, &[1.0], LocusOptions::up_to(20.0)).unwrap();
        assert!(rl.resolved);
        assert_eq!(rl.crossings.len(), 1, "{:?}", rl.crossings);
        let c = rl.crossings[0];
        assert!((c.gain - 8.0).abs() < 1e-8, "{c:?}");
        assert!((c.freq_hz - 3f64.sqrt() / (2.0 * std::f64::consts::PI)).abs() < 1e-8);
        assert_eq!(c.change, 2);
        // The branch that crosses starts at the triple pole s = -1.
        assert!((c.origin[0] + 1.0).abs() < 1e-4);
        assert_eq!((rl.unstable_at_zero, rl.unstable_at_max), (0, 2));
    }
}

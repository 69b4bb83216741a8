//! Generalized Nyquist analysis of a gain ray: every gain k > 0 at which a closed-loop pole
//! crosses the stability boundary, over the whole frequency axis, with the direction of the
//! crossing and the number of unstable closed-loop poles at every gain.
//!
//! # The ray
//! A loop u = K y closed around a plant (positive feedback, critical point +1) whose gains
//! move along a ray K(k) = K_b + k diag(d) (K_b zero on the ray's r channels). With the
//! channels off the ray closed at K_b, the ray sees the r x r loop L(s) from its inputs to its
//! outputs; a closed-loop pole lies at s on the boundary iff 1/k is an eigenvalue mu_l(s) of
//! diag(d) L(s) (characteristic loci, MacFarlane & Postlethwaite 1977). The caller supplies,
//! per frequency, those loci and the base determinant det(I - K_b T(s)) of the whole loop
//! T with only K_b closed (1 for a ray that holds every channel).
//!
//! # Counting (argument principle)
//! With P the open-loop unstable poles of T, the generalized Nyquist theorem gives the
//! unstable closed-loop poles Z as P minus the counter-clockwise windings of the return
//! difference det(I - K T) along the contour (s = jw, w from -inf to inf, or z = e^{jw dt}
//! once round the unit circle). Factorizing det(I - K(k) T) = det(I - K_b T) prod_l
//! (1 - k mu_l):
//!
//!   Z(0) = P - W(det(I - K_b T)),   Z(k) = Z(0) - sum_l W(mu_l about 1/k).
//!
//! The winding of the loci about x = 1/k > 0 is a ray cast along the real axis to the right
//! of x: each crossing of the positive real axis at mu_c > x adds sign(d Im mu / dw), twice
//! for w > 0 (the mirror image at -w crosses the same way) and once at w = 0 (and at the
//! Nyquist frequency of a discrete loop). So Z(k) jumps at k_c = 1/mu_c by
//! change = -multiplicity sign(d Im mu / dw): +2 when a complex pair enters the unstable
//! region as k grows, -2 when it leaves, +-1 for a real pole through s = 0 (z = 1 or -1).
//!
//! # Sampling
//! The loci are sampled from 0 Hz to the end of the axis: the Nyquist frequency of a
//! discrete loop, or for a continuous one beyond every pole until every locus and the base
//! determinant follow a power law (no crossing can follow), a decade at a time. Samples
//! cluster around lightly damped poles given as hints; then every interval where a locus or
//! the base determinant turns by more than [`MAX_STEP`] (in |ln(b/a)|: ~14 deg or 28 % of
//! modulus), or where two loci come closer than they move, is halved until resolved. Each
//! crossing of the real axis and of |k0 mu| = 1 is refined on the model (Illinois). A
//! feature narrower than the sampling can still hide between two samples; that is what the
//! count check against the closed-loop eigenvalues (and the eigenvalue continuation,
//! `root_locus`) is for.
use faer::c64;
use serde::Serialize;

use super::eig::s_equivalent;
use super::error::{LtiError, Result};
use super::pole_residue::ResponseEvaluator;
use super::small_complex::{log_distance, match_to, rel_distance};
use super::state_space::{StateSpace, TimeDomain};

/// One sample of a ray: the characteristic loci and the base determinant.
#[derive(Debug, Clone, PartialEq)]
pub struct RayPoint {
    pub loci: Vec<c64>,
    pub base: c64,
}

/// What the analysis needs besides the evaluation.
#[derive(Debug, Clone)]
pub struct RayOptions {
    pub domain: TimeDomain,
    /// Poles (eigenvalues in `domain`) near which the response can turn fast: of the open
    /// loop, and of the closed loop where known.
    pub hints: Vec<c64>,
    pub points_per_decade: usize,
    /// Unstable open-loop poles of T (the denominator of the base determinant).
    pub open_loop_unstable: usize,
    /// Gain at which to report the gain crossovers |k0 mu| = 1 (phase margin); none if 0.
    pub current_gain: f64,
    /// A continuous sweep reaches at least this frequency (e.g. the Nyquist frequency of
    /// the step the loop runs at).
    pub band_end_hz: Option<f64>,
}

impl RayOptions {
    pub fn new(domain: TimeDomain) -> Self {
        RayOptions {
            domain,
            hints: Vec::new(),
            points_per_decade: 60,
            open_loop_unstable: 0,
            current_gain: 0.0,
            band_end_hz: None,
        }
    }
}

/// A gain at which a closed-loop pole is on the stability boundary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RayCrossing {
    /// k on the ray.
    pub gain: f64,
    pub freq_hz: f64,
    /// Change of the number of unstable closed-loop poles as k increases through `gain`.
    pub change: i32,
}

/// A gain crossover at the current gain: |k0 mu| = 1, and arg mu there (deg, from +1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GainCrossover {
    pub freq_hz: f64,
    pub phase_deg: f64,
}

/// The result for one ray.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RayNyquist {
    /// Ascending in gain.
    pub crossings: Vec<RayCrossing>,
    /// Counter-clockwise windings of the base determinant about 0 along the whole contour.
    pub base_winding: i64,
    /// Z(0) = P - base_winding: unstable closed-loop poles with the ray's gains at 0.
    pub unstable_at_zero: i64,
    pub gain_crossovers: Vec<GainCrossover>,
    /// Last frequency sampled, Hz.
    pub f_end_hz: f64,
    pub samples: usize,
    /// False when the sampling limits were hit or a winding was not near an integer: the
    /// counts are then not to be trusted.
    pub resolved: bool,
}

impl RayNyquist {
    /// Z(k) from the crossings and Z(0).
    pub fn unstable_at(&self, k: f64) -> i64 {
        self.unstable_at_zero
            + self
                .crossings
                .iter()
                .filter(|c| c.gain < k)
                .map(|c| c.change as i64)
                .sum::<i64>()
    }
}

/// Largest |ln(b/a)| of a locus or the base determinant between neighbouring samples.
pub const MAX_STEP: f64 = 0.25;
/// Loci smaller than this never reach 1/k for k below 1e6: not resolved, not counted.
pub const LOCUS_FLOOR: f64 = 1e-6;
const MAX_SAMPLES: usize = 60_000;
const MAX_TAIL_DECADES: usize = 14;
const TAIL_PHASE_RAD: f64 = 0.01;
const TAIL_SLOPE_TOL: f64 = 0.02;

struct Sweep<'a> {
    eval: &'a mut dyn FnMut(f64) -> Option<RayPoint>,
    r: usize,
}

impl Sweep<'_> {
    fn at(&mut self, f: f64) -> Result<RayPoint> {
        // A pole exactly on the contour: step aside (a pole at 0 Hz cannot be avoided).
        let mut g = f;
        for _ in 0..4 {
            if let Some(p) = (self.eval)(g) {
                if p.loci.len() != self.r {
                    return Err(LtiError::Dimension {
                        what: "ray loci".into(),
                        expected: format!("{} values", self.r),
                        found: format!("{} values", p.loci.len()),
                    });
                }
                if p.base.is_finite() && p.loci.iter().all(|m| m.is_finite()) {
                    return Ok(p);
                }
            }
            if f == 0.0 {
                break;
            }
            g *= 1.0 + 1e-7;
        }
        Err(LtiError::Numerical(format!(
            "the loop response is not finite at {f} Hz: an open-loop pole on the stability \
             boundary (the Nyquist count needs none there; use the eigenvalue continuation)"
        )))
    }
}

fn log_grid(f0: f64, f1: f64, ppd: usize) -> Vec<f64> {
    if f1 <= f0 {
        return vec![f0];
    }
    let n = ((f1 / f0).log10() * ppd as f64).ceil().max(1.0) as usize;
    (0..=n)
        .map(|k| f0 * (f1 / f0).powf(k as f64 / n as f64))
        .collect()
}

fn midpoint(a: f64, b: f64) -> f64 {
    if a > 0.0 {
        (a * b).sqrt()
    } else {
        0.5 * (a + b)
    }
}

/// Every crossing of the ray, Z(0), the gain crossovers at `opts.current_gain`.
/// `eval(f)` returns the loci (always `r` of them) and the base determinant at f Hz.
pub fn ray_nyquist(
    r: usize,
    eval: &mut dyn FnMut(f64) -> Option<RayPoint>,
    opts: &RayOptions,
) -> Result<RayNyquist> {
    if !(10..=2000).contains(&opts.points_per_decade) {
        return Err(LtiError::InvalidArgument(format!(
            "points_per_decade must be in 10..=2000, got {}",
            opts.points_per_decade
        )));
    }
    let mut sw = Sweep { eval, r };
    let nyquist = match opts.domain {
        TimeDomain::Continuous => None,
        TimeDomain::Discrete { dt } => Some(0.5 / dt),
    };
    // Natural and damped frequencies of the hints.
    let two_pi = 2.0 * std::f64::consts::PI;
    let hints: Vec<(f64, f64, f64)> = opts
        .hints
        .iter()
        .map(|h| {
            let s = s_equivalent(*h, opts.domain);
            let fnat = s.norm() / two_pi;
            let zeta = if s.norm() > 0.0 {
                -s.re / s.norm()
            } else {
                1.0
            };
            (fnat, s.im.abs() / two_pi, zeta)
        })
        .filter(|(f, _, _)| f.is_finite() && *f > 0.0 && nyquist.is_none_or(|n| *f < n))
        .collect();
    let slowest = hints.iter().map(|h| h.0).fold(f64::INFINITY, f64::min);
    let fastest = hints.iter().map(|h| h.0).fold(0.0, f64::max);
    let mut f_lo = if slowest.is_finite() {
        (slowest / 30.0).max(1e-7)
    } else {
        1e-3
    };
    let mut f_hi = match nyquist {
        Some(n) => n,
        None => (fastest * 30.0)
            .max(opts.band_end_hz.unwrap_or(0.0))
            .max(f_lo * 1e3),
    };
    if let Some(n) = nyquist {
        f_lo = f_lo.min(n * 1e-4);
    }
    let mut freqs = vec![0.0];
    freqs.extend(log_grid(f_lo, f_hi, opts.points_per_decade));
    for (fnat, fd, zeta) in &hints {
        if zeta.abs() >= 0.5 {
            continue;
        }
        let fc = if *fd > 0.0 { *fd } else { *fnat };
        let w = zeta.abs().max(1e-6);
        // Within a decade of a grid point a well damped pole needs nothing more.
        let span = if zeta.abs() < 0.3 { 4 } else { 0 };
        for j in -span..=span {
            let f = fc * (1.0 + w * j as f64 / 2.0);
            if f > f_lo && f < f_hi {
                freqs.push(f);
            }
        }
    }
    freqs.sort_by(f64::total_cmp);
    freqs.dedup();
    let mut pts: Vec<(f64, RayPoint)> = Vec::with_capacity(freqs.len());
    for f in freqs {
        pts.push((f, sw.at(f)?));
    }
    let mut resolved = true;

    // The low end: nothing may happen between 0 and f_lo.
    for _ in 0..6 {
        match_all(&mut pts);
        if !needs_split(&pts[0].1, &pts[1].1) {
            break;
        }
        f_lo /= 10.0;
        let extra: Vec<f64> = log_grid(f_lo, pts[1].0, opts.points_per_decade);
        let mut add = Vec::new();
        for f in extra.into_iter().filter(|f| *f < pts[1].0) {
            add.push((f, sw.at(f)?));
        }
        pts.splice(1..1, add);
    }
    // The high end of a continuous loop: push out until every locus is a power law.
    if nyquist.is_none() {
        let mut pushed = 0;
        loop {
            match_all(&mut pts);
            if tail_settled(&pts, f_hi) {
                break;
            }
            if pushed == MAX_TAIL_DECADES {
                resolved = false;
                break;
            }
            let new_hi = f_hi * 10.0;
            for f in log_grid(f_hi, new_hi, opts.points_per_decade)
                .into_iter()
                .skip(1)
            {
                pts.push((f, sw.at(f)?));
            }
            f_hi = new_hi;
            pushed += 1;
        }
    }
    // Refinement, depth first from left to right: each new sample is matched to the one
    // before it, and an interval that moved too much gets its midpoint first.
    match_all(&mut pts);
    let initial = std::mem::take(&mut pts);
    let mut total = initial.len();
    let mut iter = initial.into_iter();
    pts.extend(iter.next());
    for q in iter {
        let mut stack = vec![q];
        while let Some(mut top) = stack.pop() {
            let a = pts.last().expect("the first sample");
            match_to(&a.1.loci, &mut top.1.loci, LOCUS_FLOOR);
            let wide = top.0 - a.0 > 1e-10 * top.0.max(1e-3);
            if wide && needs_split(&a.1, &top.1) {
                if total >= MAX_SAMPLES {
                    resolved = false;
                    pts.push(top);
                    continue;
                }
                let f = midpoint(a.0, top.0);
                let mid = (f, sw.at(f)?);
                total += 1;
                stack.push(top);
                stack.push(mid);
            } else {
                pts.push(top);
            }
        }
    }
    // The ends of the axis are real matrices (0 Hz, and the Nyquist frequency of a
    // discrete loop): a locus there is real or one of a conjugate pair; snap the real ones.
    let last = pts.len() - 1;
    let ends: &[usize] = if nyquist.is_some() { &[0, last] } else { &[0] };
    for &e in ends {
        for mu in pts[e].1.loci.iter_mut() {
            if mu.im.abs() <= 1e-9 * mu.norm() {
                mu.im = 0.0;
            }
        }
    }

    // Base winding: arg change over [0, end] is half the whole contour's.
    let darg: f64 = pts
        .windows(2)
        .map(|w| (w[1].1.base / w[0].1.base).arg())
        .sum();
    let w_real = darg / std::f64::consts::PI;
    let base_winding = w_real.round();
    if (w_real - base_winding).abs() > 0.05 {
        resolved = false;
    }
    let base_winding = base_winding as i64;

    let mut crossings = Vec::new();
    let mut gain_crossovers = Vec::new();
    for l in 0..r {
        // Endpoint crossings: a locus starting (or, for a discrete loop, ending) on the
        // positive real axis.
        let mut endpoint = |at: usize, next: usize, sign_flip: i32| {
            let mu = pts[at].1.loci[l];
            let nb = pts[next].1.loci[l];
            if mu.re > 0.0 && mu.norm() >= LOCUS_FLOOR && mu.im == 0.0 {
                let s = nb.im.signum() as i32;
                if s != 0 && nb.im.abs() > 1e-9 * nb.norm() {
                    crossings.push(RayCrossing {
                        gain: 1.0 / mu.re,
                        freq_hz: pts[at].0,
                        change: -s * sign_flip,
                    });
                }
            }
        };
        endpoint(0, 1, 1);
        if nyquist.is_some() {
            endpoint(last, last - 1, -1);
        }
        let mut sign_prev = 0.0;
        for i in 1..pts.len() {
            let (a, b) = (pts[i - 1].1.loci[l], pts[i].1.loci[l]);
            if a.norm().max(b.norm()) < LOCUS_FLOOR {
                continue;
            }
            // Interior crossings of the real axis (a sample exactly on it takes the sign of
            // the one before, so the change is seen once).
            let sa = if a.im != 0.0 {
                a.im.signum()
            } else {
                sign_prev
            };
            let sb = b.im.signum();
            if sb != 0.0 {
                sign_prev = sb;
            }
            if sa != 0.0 && sb != 0.0 && sa != sb {
                let t = a.im / (a.im - b.im);
                let re = a.re + t * (b.re - a.re);
                if re > -0.5 * a.norm().max(b.norm()) {
                    let (fa, fb) = (pts[i - 1].0, pts[i].0);
                    let (fc, mu) =
                        refine(&mut sw, fa, fb, a, b, |m: c64| m.im).unwrap_or_else(|| {
                            let f = fa + t * (fb - fa);
                            (f, c64::new(re, 0.0))
                        });
                    if mu.re > 0.0 && mu.norm() >= LOCUS_FLOOR {
                        crossings.push(RayCrossing {
                            gain: 1.0 / mu.re,
                            freq_hz: fc,
                            change: -2 * (sb as i32),
                        });
                    }
                }
            }
            // Gain crossovers at the current gain.
            let k0 = opts.current_gain;
            if k0 > 0.0 && a.norm() > 0.0 && b.norm() > 0.0 {
                let (ga, gb) = ((k0 * a.norm()).ln(), (k0 * b.norm()).ln());
                if ga * gb < 0.0 {
                    let (fa, fb) = (pts[i - 1].0, pts[i].0);
                    let found = refine(&mut sw, fa, fb, a, b, |m: c64| (k0 * m.norm()).ln());
                    let (fc, mu) = found.unwrap_or_else(|| {
                        let t = ga / (ga - gb);
                        (fa + t * (fb - fa), a + (b - a) * t)
                    });
                    gain_crossovers.push(GainCrossover {
                        freq_hz: fc,
                        phase_deg: mu.arg().to_degrees(),
                    });
                }
            }
        }
    }
    crossings.sort_by(|a, b| a.gain.total_cmp(&b.gain));
    gain_crossovers.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    Ok(RayNyquist {
        crossings,
        base_winding,
        unstable_at_zero: opts.open_loop_unstable as i64 - base_winding,
        gain_crossovers,
        f_end_hz: pts[last].0,
        samples: pts.len(),
        resolved,
    })
}

/// The ray of a state-space loop with every channel on it (r inputs = r outputs, u = k
/// diag(d) y): a sampler of the loci of diag(d) L(s) (base determinant 1), and the
/// options with its poles as hints and its unstable poles counted.
pub fn loop_ray(
    sys: &StateSpace,
    dir: &[f64],
) -> Result<(impl FnMut(f64) -> Option<RayPoint>, RayOptions)> {
    let r = sys.n_inputs();
    if sys.n_outputs() != r || dir.len() != r {
        return Err(LtiError::Dimension {
            what: "loop ray".into(),
            expected: format!("a square loop with {r} direction entries"),
            found: format!("{} outputs, {} entries", sys.n_outputs(), dir.len()),
        });
    }
    let poles = super::eig::eigenvalues(sys.a())?;
    let mut opts = RayOptions::new(sys.domain());
    opts.open_loop_unstable = super::eig::count_unstable(&poles, sys.domain());
    opts.hints = poles;
    let mut ev = ResponseEvaluator::new(sys);
    let domain = sys.domain();
    let dir = dir.to_vec();
    let mut buf = vec![c64::new(0.0, 0.0); r * r];
    let f = move |f_hz: f64| {
        if !ev.eval_into(ResponseEvaluator::point(domain, f_hz), &mut buf) {
            return None;
        }
        let m: Vec<c64> = (0..r * r).map(|k| buf[k] * dir[k / r]).collect();
        Some(RayPoint {
            loci: super::small_complex::eigenvalues(r, &m),
            base: c64::new(1.0, 0.0),
        })
    };
    Ok((f, opts))
}

fn match_all(pts: &mut [(f64, RayPoint)]) {
    for i in 1..pts.len() {
        let (prev, cur) = pts.split_at_mut(i);
        match_to(&prev[i - 1].1.loci, &mut cur[0].1.loci, LOCUS_FLOOR);
    }
}

/// Did a locus or the base determinant move by more than MAX_STEP, or two loci come closer
/// than they moved (loci already matched)?
/// |ln(b/a)| > MAX_STEP, with the logarithm only where a cheap bound does not decide.
fn moved(a: c64, b: c64, floor: f64) -> f64 {
    let q = rel_distance(a, b, floor);
    if q < 0.5 * MAX_STEP {
        q
    } else {
        log_distance(a, b, floor)
    }
}

fn needs_split(a: &RayPoint, b: &RayPoint) -> bool {
    if moved(a.base, b.base, 0.0) > MAX_STEP {
        return true;
    }
    let relevant = |x: c64| x.norm() >= LOCUS_FLOOR;
    let mut disp = vec![0.0; a.loci.len()];
    for (l, (x, y)) in a.loci.iter().zip(&b.loci).enumerate() {
        if relevant(*x) || relevant(*y) {
            disp[l] = moved(*x, *y, LOCUS_FLOOR);
            if disp[l] > MAX_STEP {
                return true;
            }
        }
    }
    // Two (relevant) loci closer to each other than they move: the matching may have
    // swapped them.
    for i in 0..b.loci.len() {
        for j in i + 1..b.loci.len() {
            if relevant(b.loci[i])
                && relevant(b.loci[j])
                && moved(b.loci[i], b.loci[j], LOCUS_FLOOR) < 2.0 * disp[i].max(disp[j])
            {
                return true;
            }
        }
    }
    false
}

/// Over the last decade every locus and the base determinant keep their phase and change
/// their modulus by an integer power of ten (a rational tail, which cannot cross).
fn tail_settled(pts: &[(f64, RayPoint)], f_hi: f64) -> bool {
    let n = pts.len();
    let k = pts.partition_point(|p| p.0 <= f_hi / 10.0 * (1.0 + 1e-9));
    if k == 0 || k >= n {
        return false;
    }
    let a = &pts[k - 1].1;
    let b = &pts[n - 1].1;
    let settled = |x: c64, y: c64| {
        if x.norm() < LOCUS_FLOOR && y.norm() < LOCUS_FLOOR {
            return true;
        }
        if x.norm() == 0.0 || y.norm() == 0.0 {
            return false;
        }
        let slope = (y.norm() / x.norm()).log10();
        (y / x).arg().abs() < TAIL_PHASE_RAD && (slope - slope.round()).abs() < TAIL_SLOPE_TOL
    };
    settled(a.base, b.base) && a.loci.iter().zip(&b.loci).all(|(x, y)| settled(*x, *y))
}

/// The root of `residual(mu(f))` between fa and fb (Illinois in log f), following the locus
/// from `a` to `b`; `None` without a sign change on the model.
fn refine(
    sw: &mut Sweep,
    fa: f64,
    fb: f64,
    a: c64,
    b: c64,
    residual: impl Fn(c64) -> f64,
) -> Option<(f64, c64)> {
    let log = fa > 0.0;
    let (mut xa, mut xb) = if log { (fa.ln(), fb.ln()) } else { (fa, fb) };
    let to_f = |x: f64| if log { x.exp() } else { x };
    let (x0, x1) = (xa, xb);
    let pick = |x: f64, sw: &mut Sweep| -> Option<c64> {
        // The locus at f nearest to the straight path from a to b.
        let t = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
        let target = a + (b - a) * t;
        let p = sw.at(to_f(x)).ok()?;
        p.loci.into_iter().min_by(|u, v| {
            log_distance(target, *u, LOCUS_FLOOR).total_cmp(&log_distance(target, *v, LOCUS_FLOOR))
        })
    };
    let (mut ra, mut rb) = (residual(a), residual(b));
    if ra * rb >= 0.0 {
        return None;
    }
    let (mut best_x, mut best_mu, mut best_r) = if ra.abs() < rb.abs() {
        (xa, a, ra.abs())
    } else {
        (xb, b, rb.abs())
    };
    let tol = 1e-14 * xa.abs().max(xb.abs()).max(1e-12);
    for _ in 0..100 {
        if (xb - xa).abs() <= tol {
            break;
        }
        let mut x = xb - rb * (xb - xa) / (rb - ra);
        if !(x.is_finite() && x > xa.min(xb) && x < xa.max(xb)) {
            x = 0.5 * (xa + xb);
        }
        let mu = pick(x, sw)?;
        let rx = residual(mu);
        if rx.abs() < best_r {
            (best_x, best_mu, best_r) = (x, mu, rx.abs());
        }
        if rx == 0.0 {
            break;
        }
        if rx * rb < 0.0 {
            xa = xb;
            ra = rb;
        } else {
            ra *= 0.5;
        }
        xb = x;
        rb = rx;
    }
    Some((to_f(best_x), best_mu))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// L(s) = g / (s + 1)^3: one locus, base 1.
    fn cubic(g: f64) -> impl FnMut(f64) -> Option<RayPoint> {
        move |f: f64| {
            let s = c64::new(0.0, 2.0 * std::f64::consts::PI * f);
            let d = (s + 1.0) * (s + 1.0) * (s + 1.0);
            Some(RayPoint {
                loci: vec![c64::new(g, 0.0) / d],
                base: c64::new(1.0, 0.0),
            })
        }
    }

    #[test]
    fn cubic_loop_crosses_where_routh_says() {
        // Positive feedback of -1/(s+1)^3: 1 + k/(s+1)^3 = 0 at k = 8, w = sqrt(3).
        let mut opts = RayOptions::new(TimeDomain::Continuous);
        opts.hints = vec![c64::new(-1.0, 0.0)];
        let r = ray_nyquist(1, &mut cubic(-1.0), &opts).unwrap();
        assert!(r.resolved);
        assert_eq!(r.crossings.len(), 1, "{:?}", r.crossings);
        let c = r.crossings[0];
        assert!((c.gain - 8.0).abs() < 1e-9, "{c:?}");
        assert!((c.freq_hz - 3f64.sqrt() / (2.0 * std::f64::consts::PI)).abs() < 1e-9);
        assert_eq!(c.change, 2);
        assert_eq!(r.unstable_at(7.0), 0);
        assert_eq!(r.unstable_at(9.0), 2);
        // +1/(s+1)^3: a real pole through s = 0 at k = 1.
        let r = ray_nyquist(1, &mut cubic(1.0), &opts).unwrap();
        assert_eq!(r.crossings.len(), 1, "{:?}", r.crossings);
        assert_eq!(r.crossings[0].change, 1);
        assert!((r.crossings[0].gain - 1.0).abs() < 1e-12);
        assert_eq!(r.crossings[0].freq_hz, 0.0);
    }
}

//! Crossover search on a model for [`model_loop_margins`]: a log grid that
//! covers the dynamics, then refinement of each bracketed crossover on the model.
//!
//! Grid ends: a decade beyond the slowest and fastest pole (a discrete model stops at
//! Nyquist), then pushed outward a decade at a time until the response is a power law
//! (phase change < 0.1° and an integer log-log slope over the last decade). A rational
//! L has no phase crossover inside such a tail (its phase is within ~0.1° of its limit
//! there), and a gain crossover ahead in the tail is reached by jumping the power law's
//! distance to 0 dB. Lightly damped poles get extra samples across their half-power band
//! so that the phase swing is resolved. Each crossover is then refined by the Illinois
//! (modified regula falsi) method in log-frequency on the model itself.
use faer::c64;

use super::error::{LtiError, Result};
use super::freq_response::FrfEvaluator;
use super::margins::{
    find_brackets, summarize, wrap180, Crossing, Kind, LoopMargins, LoopSign, MarginGrid,
};
use super::poles::poles;
use super::state_space::StateSpace;

/// Margins of the loop from input `input` to output `output` of `sys` (the loop transfer
/// L = G[output, input]), evaluated on a grid chosen by `grid` and refined on the model.
pub fn model_loop_margins(
    sys: &StateSpace,
    input: &str,
    output: &str,
    sign: LoopSign,
    grid: &MarginGrid,
) -> Result<LoopMargins> {
    let siso = sys.select(&[input], &[output])?;
    let crossings = model_crossings(&siso, sign, grid)?;
    Ok(summarize(sign, &crossings))
}

/// Outward pushes of one grid end, in decades, before giving up.
const MAX_EXTENSION_DECADES: f64 = 16.0;
/// Power-law test on the last decade of a grid end.
const TAIL_PHASE_DEG: f64 = 0.1;
const TAIL_SLOPE_TOL: f64 = 0.01;
/// Poles with |ζ| below this get extra samples around their damped frequency.
const RESONANT_DAMPING: f64 = 0.2;

/// SISO L' = sign · G evaluated at one frequency; `None` where G is not finite (a pole).
struct Loop {
    ev: FrfEvaluator,
    factor: f64,
    buf: [c64; 1],
}

impl Loop {
    fn at(&mut self, f_hz: f64) -> Option<c64> {
        let s = self.ev.point(f_hz);
        self.ev.eval_into(s, &mut self.buf).ok()?;
        let v = self.buf[0] * self.factor;
        (v.re.is_finite() && v.im.is_finite()).then_some(v)
    }
}

/// Every crossover of the SISO model `siso` (negative convention after applying `sign`).
pub(crate) fn model_crossings(
    siso: &StateSpace,
    sign: LoopSign,
    grid: &MarginGrid,
) -> Result<Vec<(Kind, Crossing)>> {
    if !(10..=10_000).contains(&grid.points_per_decade) {
        return Err(LtiError::InvalidArgument(format!(
            "points_per_decade must be in 10..=10000, got {}",
            grid.points_per_decade
        )));
    }
    let nyquist = siso.sample_time().map(|dt| 0.5 / dt);
    let mut lp = Loop {
        ev: FrfEvaluator::new(siso),
        factor: sign.factor(),
        buf: [c64::new(0.0, 0.0)],
    };
    let pole_list = poles(siso)?;
    let (f_lo, f_hi) = grid_range(&mut lp, &pole_list, nyquist, grid)?;

    let ppd = grid.points_per_decade as f64;
    let n = ((f_hi / f_lo).log10() * ppd).ceil().max(1.0) as usize;
    let mut freqs: Vec<f64> = (0..=n)
        .map(|k| f_lo * (f_hi / f_lo).powf(k as f64 / n as f64))
        .collect();
    freqs.push(0.0);
    for p in &pole_list {
        let zeta = p.damping;
        if zeta.abs() >= RESONANT_DAMPING || p.natural_freq_hz <= 0.0 {
            continue;
        }
        let fd = p.natural_freq_hz * (1.0 - zeta * zeta).sqrt();
        let half_band = zeta.abs().max(1e-9);
        for k in -40..=40 {
            let f = fd * (1.0 + half_band * k as f64 / 8.0);
            if f > f_lo && f < f_hi {
                freqs.push(f);
            }
        }
    }
    freqs.sort_by(f64::total_cmp);
    freqs.dedup();
    let (mut fs, mut vals) = (Vec::with_capacity(freqs.len()), Vec::new());
    for f in freqs {
        if let Some(v) = lp.at(f) {
            fs.push(f);
            vals.push(v);
        }
    }
    if fs.len() < 2 {
        return Err(LtiError::Numerical(
            "loop response could not be evaluated on the frequency grid".into(),
        ));
    }
    Ok(find_brackets(&fs, &vals)
        .into_iter()
        .map(|b| {
            let c = if b.lo == b.hi {
                b.estimate
            } else {
                refine(&mut lp, b.kind, fs[b.lo], fs[b.hi]).unwrap_or(b.estimate)
            };
            (b.kind, c)
        })
        .collect())
}

/// Grid ends in Hz (f_lo > 0), from the user's choice or the poles plus tail extension.
fn grid_range(
    lp: &mut Loop,
    pole_list: &[super::poles::Pole],
    nyquist: Option<f64>,
    grid: &MarginGrid,
) -> Result<(f64, f64)> {
    for (what, v) in [("f_min_hz", grid.f_min_hz), ("f_max_hz", grid.f_max_hz)] {
        if let Some(f) = v {
            if !(f.is_finite() && f > 0.0) {
                return Err(LtiError::InvalidArgument(format!(
                    "{what} must be positive and finite, got {f}"
                )));
            }
        }
    }
    if let (Some(fmax), Some(nyq)) = (grid.f_max_hz, nyquist) {
        if fmax > nyq * (1.0 + 1e-12) {
            return Err(LtiError::InvalidArgument(format!(
                "f_max_hz = {fmax} is above the Nyquist frequency {nyq} Hz of the discrete model"
            )));
        }
    }
    let natural: Vec<f64> = pole_list
        .iter()
        .map(|p| p.natural_freq_hz)
        .filter(|f| f.is_finite() && *f > 0.0 && nyquist.is_none_or(|n| *f <= n))
        .collect();
    let slowest = natural.iter().copied().fold(f64::INFINITY, f64::min);
    let fastest = natural.iter().copied().fold(0.0, f64::max);
    let mut lo = if slowest.is_finite() {
        slowest / 10.0
    } else {
        0.01
    };
    let mut hi = if fastest > 0.0 { fastest * 10.0 } else { 100.0 };
    if let Some(nyq) = nyquist {
        hi = nyq;
        lo = lo.min(nyq / 100.0);
    }
    let lo = match grid.f_min_hz {
        Some(f) => f,
        None => settle_tail(lp, lo, 0.1)?,
    };
    let hi = match (grid.f_max_hz, nyquist) {
        (Some(f), _) => f,
        (None, Some(nyq)) => nyq,
        (None, None) => settle_tail(lp, hi.max(lo * 10.0), 10.0)?,
    };
    if hi <= lo {
        return Err(LtiError::InvalidArgument(format!(
            "frequency range is empty: f_min = {lo} Hz, f_max = {hi} Hz"
        )));
    }
    Ok((lo, hi))
}

/// Pushes a grid end outward (`step` = 10 upward, 0.1 downward) until the last decade is
/// a power-law tail with no gain crossover ahead.
fn settle_tail(lp: &mut Loop, start: f64, step: f64) -> Result<f64> {
    let mut f = start;
    let mut pushed = 0.0;
    while pushed <= MAX_EXTENSION_DECADES {
        let (Some(end), Some(inner)) = (lp.at(f), lp.at(f / step)) else {
            f *= step;
            pushed += 1.0;
            continue;
        };
        let dphase = wrap180((end.arg() - inner.arg()).to_degrees());
        // Change of log10|L| per decade outward.
        let slope = (end.norm() / inner.norm()).log10();
        let power_law = dphase.abs() < TAIL_PHASE_DEG
            && slope.is_finite()
            && (slope - slope.round()).abs() < TAIL_SLOPE_TOL;
        if !power_law {
            f *= step;
            pushed += 1.0;
            continue;
        }
        let level = end.norm().log10();
        if slope.abs() > 0.5 && level * slope < 0.0 {
            // |L| heads for 1 along the tail: jump past it.
            let decades = (level.abs() / slope.abs()).ceil() + 1.0;
            f *= step.powf(decades);
            pushed += decades;
            continue;
        }
        return Ok(f);
    }
    Err(LtiError::Numerical(format!(
        "loop response has no power-law tail within {MAX_EXTENSION_DECADES} decades of \
         {start} Hz; give MarginGrid f_min_hz/f_max_hz explicitly"
    )))
}

/// The crossover of `kind` between `fa` and `fb`, on the model; `None` if the model does
/// not confirm a sign change there or the refined point does not satisfy the condition.
fn refine(lp: &mut Loop, kind: Kind, fa: f64, fb: f64) -> Option<Crossing> {
    // Residual: ln|L'| for a gain crossover; for a phase crossover arg(-L') in degrees,
    // which is ∠L' - target (all targets are ≡ -180°) and continuous near the root.
    let mut residual = |f: f64| -> Option<f64> {
        let v = lp.at(f)?;
        Some(match kind {
            Kind::Gain => v.norm().ln(),
            Kind::Phase { .. } => (-v).arg().to_degrees(),
        })
    };
    // Work in x = ln f unless the bracket starts at DC.
    let log = fa > 0.0;
    let to_f = |x: f64| if log { x.exp() } else { x };
    let (mut a, mut b) = if log { (fa.ln(), fb.ln()) } else { (fa, fb) };
    let tol = if log { 1e-13 } else { 1e-13 * fb };
    let (mut ra, mut rb) = (residual(fa)?, residual(fb)?);
    let bracketed = ra * rb < 0.0;
    if !bracketed {
        return None;
    }
    let mut best = if ra.abs() < rb.abs() {
        (a, ra.abs())
    } else {
        (b, rb.abs())
    };
    for _ in 0..200 {
        if (b - a).abs() <= tol {
            break;
        }
        let mut x = b - rb * (b - a) / (rb - ra);
        if !(x.is_finite() && x > a.min(b) && x < a.max(b)) {
            x = 0.5 * (a + b);
        }
        let rx = residual(to_f(x))?;
        if rx.abs() < best.1 {
            best = (x, rx.abs());
        }
        if rx == 0.0 {
            break;
        }
        if rx * rb < 0.0 {
            a = b;
            ra = rb;
        } else {
            ra *= 0.5;
        }
        b = x;
        rb = rx;
    }
    let f = to_f(best.0);
    let v = lp.at(f)?;
    let ok = match kind {
        Kind::Gain => v.norm().ln().abs() < 1e-9,
        Kind::Phase { .. } => (-v).arg().to_degrees().abs() < 1e-7,
    };
    ok.then(|| Crossing {
        f_hz: f,
        magnitude: v.norm(),
        phase_deg: v.arg().to_degrees(),
    })
}

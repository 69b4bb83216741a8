//! PAO margins you can trust: the verdict at the current gearing from the closed-loop
//! eigenvalues (`verdict`), and for every gain ray of the loop (each axis, the cyclic pair,
//! all axes together; `LoopModel::rays`) every gearing at which a closed-loop pole crosses
//! the stability boundary, from 0 Hz to the end of the frequency axis, with the number of
//! unstable modes at every gearing.
//!
//! Two methods, one checked against the other:
//! - fast path: the generalized Nyquist count of each ray (`lti::nyquist`) on the
//!   pole-residue response of the open loop; its count of unstable modes at the current
//!   gearing (from the open-loop unstable poles and the crossings) must equal the
//!   eigenvalue count of the verdict, ray by ray, or the ray is re-done by continuation;
//! - truth: eigenvalue continuation in the gearing from 0 (`lti::root_locus`) on the ray's
//!   state-space loop, up to `k_max`; with it the two crossing lists must agree.
//!
//! Margins on a ray (parameter k, current k0): Z(k) is piecewise constant, changing at the
//! crossings. Its minimum over the ray, the floor, counts the modes this ray's gearing
//! cannot remove (the vehicle's own hover oscillation, for one); the ray is stable at k
//! when Z(k) is at the floor. At a stable k0 in the interval (k_lo, k_hi) of the stable set:
//! critical gearing k_hi, gain margin k_hi/k0 (> 1), and for a conditionally stable loop
//! the lower critical gearing k_lo and lower gain margin k_lo/k0 (< 1). At an unstable k0
//! the gain margin is the upper edge of the nearest stable interval below over k0 (< 1),
//! or 0 when there is none: a gain margin above 1 always means stable on that ray.
use serde::Serialize;

use crate::lti::nyquist::{ray_nyquist, RayNyquist, RayOptions};
use crate::lti::root_locus::{root_locus, LocusOptions, RootLocus};

use super::error::Result;
use super::linear::Gearing;
use super::loop_model::{LoopModel, Ray};
use super::verdict::{classify, verdict, Verdict};

/// How far and how thoroughly to look.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysisOptions {
    /// Step of the loop as run (`pilot_node`, `biopilot sim`), s: the band reported ends at
    /// its Nyquist frequency 0.5 / step_s (crossings of the continuous models above it are
    /// still found and flagged).
    pub step_s: f64,
    /// Eigenvalue continuation on every ray up to this multiple of the ray's current
    /// parameter (at least `CONTINUATION_MIN`), or none (fast path only; a ray whose count
    /// check fails is still re-done by continuation).
    pub continuation: Option<f64>,
    pub points_per_decade: usize,
    /// Threads for the continuation of the rays (0: every core).
    pub threads: usize,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            step_s: 1e-3,
            continuation: None,
            points_per_decade: 60,
            threads: 0,
        }
    }
}

/// The continuation always reaches at least this ray parameter.
pub const CONTINUATION_MIN: f64 = 4.0;
/// Crossings agree when their gearings differ by less than this (relative) and their
/// frequencies by less than this (relative, or 1e-6 Hz).
const AGREE_GAIN: f64 = 1e-5;
const AGREE_FREQ: f64 = 1e-4;

/// A gearing at which a closed-loop pole is on the stability boundary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Crossing {
    /// Ray parameter (for an axis ray: that axis' gearing).
    pub gearing: f64,
    pub freq_hz: f64,
    /// Change of the number of unstable modes as the gearing grows through this one.
    pub change: i32,
    pub above_nyquist: bool,
    /// The open-loop pole (of this ray at gearing 0) whose branch crosses, from the
    /// continuation: frequency, Hz.
    pub branch_from_hz: Option<f64>,
}

/// The continuation's cross-check of a ray.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContinuationCheck {
    pub k_max: f64,
    pub eigen_solves: usize,
    pub resolved: bool,
    /// The fast path's crossings up to k_max equal the continuation's (and Z(0)).
    pub agrees: bool,
    pub crossings: Vec<crate::lti::root_locus::LocusCrossing>,
}

/// Margins and crossings of one ray.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RayMargin {
    pub ray: String,
    pub axes: Vec<String>,
    /// Gearing per ray axis at parameter 1.
    pub direction: Vec<f64>,
    /// Current ray parameter.
    pub gearing: f64,
    pub stable: bool,
    pub unstable_now: i64,
    pub unstable_at_zero: i64,
    pub unstable_floor: i64,
    pub critical_gearing: Option<f64>,
    pub critical_freq_hz: Option<f64>,
    pub gain_margin: Option<f64>,
    pub lower_critical_gearing: Option<f64>,
    pub lower_gain_margin: Option<f64>,
    /// When unstable: the lowest gearing above the current one at which the ray is stable.
    pub stabilizing_gearing: Option<f64>,
    /// Smallest |phase| at the gain crossovers of the current gearing, deg (angle from +1).
    pub phase_margin_deg: Option<f64>,
    pub phase_margin_freq_hz: Option<f64>,
    /// Every crossing, ascending in gearing.
    pub crossings: Vec<Crossing>,
    /// "nyquist" (fast path, count checked) or "continuation" (fast path disagreed).
    pub source: &'static str,
    /// The Nyquist count of unstable modes at the current gearing equals the eigenvalues'.
    pub count_check: bool,
    pub nyquist_resolved: bool,
    pub nyquist_samples: usize,
    pub continuation: Option<ContinuationCheck>,
}

impl RayMargin {
    /// Number of unstable closed-loop modes at ray parameter `k` (a pair counts 2), from
    /// the count at the current gearing and the crossings.
    pub fn unstable_at(&self, k: f64) -> i64 {
        self.unstable_at_zero
            + self
                .crossings
                .iter()
                .filter(|c| c.gearing < k)
                .map(|c| c.change as i64)
                .sum::<i64>()
    }
}

/// The whole analysis at one gearing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaoAnalysis {
    pub gearing: Gearing,
    pub axes: Vec<String>,
    /// 0 Hz to the Nyquist frequency of the step.
    pub band_hz: (f64, f64),
    pub verdict: Verdict,
    pub rays: Vec<RayMargin>,
    /// How the open loop's frequency response was evaluated.
    pub evaluator: &'static str,
    /// Every ray's fast path agreed with the eigenvalues (and with the continuation where
    /// it ran).
    pub fast_path_agrees: bool,
}

impl PaoAnalysis {
    pub fn ray(&self, name: &str) -> Option<&RayMargin> {
        self.rays.iter().find(|r| r.ray == name)
    }
}

/// Crossings as (gain, change, freq, branch origin) with the margins they imply.
struct Summary {
    stable: bool,
    floor: i64,
    at_zero: i64,
    critical: Option<(f64, f64)>,
    lower: Option<f64>,
    stabilizing: Option<f64>,
}

/// Z(k) around k0 from the eigenvalue count `z_now` and the crossings, and the margins.
fn summarize(z_now: i64, k0: f64, crossings: &[Crossing]) -> Summary {
    // Merge equal gearings; keep the frequency of the first destabilizing one.
    let mut bps: Vec<(f64, i32, f64)> = Vec::new();
    for c in crossings {
        match bps.last_mut() {
            Some(b) if (b.0 - c.gearing).abs() <= 1e-12 * c.gearing.max(1e-300) => {
                b.1 += c.change;
                if b.1 > 0 && c.change > 0 && b.2.is_nan() {
                    b.2 = c.freq_hz;
                }
            }
            _ => bps.push((
                c.gearing,
                c.change,
                if c.change > 0 { c.freq_hz } else { f64::NAN },
            )),
        }
    }
    bps.retain(|b| b.1 != 0);
    // Interval j is (edge[j], edge[j+1]) with edge[0] = 0, edge[n+1] = inf.
    let below: i64 = bps.iter().filter(|b| b.0 < k0).map(|b| b.1 as i64).sum();
    let at_zero = z_now - below;
    let mut z = vec![at_zero];
    for b in &bps {
        z.push(z.last().copied().unwrap_or(0) + b.1 as i64);
    }
    let floor = z.iter().copied().min().unwrap_or(z_now);
    let j0 = bps.iter().filter(|b| b.0 < k0).count();
    let edge = |j: usize| -> Option<f64> {
        if j == 0 {
            None
        } else {
            Some(bps[j - 1].0)
        }
    };
    let stable = z[j0] == floor;
    if stable {
        let critical = bps.get(j0).map(|b| (b.0, b.2));
        Summary {
            stable,
            floor,
            at_zero,
            critical,
            lower: edge(j0),
            stabilizing: None,
        }
    } else {
        // The nearest stable interval below: its upper edge is a crossing below k0.
        let below = (0..j0).rev().find(|&j| z[j] == floor);
        let critical = below.map(|j| (bps[j].0, bps[j].2));
        let above = (j0 + 1..z.len()).find(|&j| z[j] == floor);
        Summary {
            stable,
            floor,
            at_zero,
            critical,
            lower: None,
            stabilizing: above.and_then(edge),
        }
    }
}

/// The fast path's crossings for a ray.
fn nyquist_crossings(
    model: &mut LoopModel,
    ray: &Ray,
    hints: &[faer::c64],
    opts: &AnalysisOptions,
) -> Result<RayNyquist> {
    let mut ro = RayOptions::new(model.open.domain());
    ro.hints = hints.to_vec();
    ro.points_per_decade = opts.points_per_decade;
    ro.open_loop_unstable = model.open_unstable;
    ro.current_gain = ray.current;
    ro.band_end_hz = Some(0.5 / opts.step_s);
    let r = ray.axes.len();
    let mut eval = |f: f64| model.ray_point(ray, f);
    Ok(ray_nyquist(r, &mut eval, &ro)?)
}

fn to_crossings(rn: &RayNyquist, f_nyq: f64) -> Vec<Crossing> {
    rn.crossings
        .iter()
        .map(|c| Crossing {
            gearing: c.gain,
            freq_hz: c.freq_hz,
            change: c.change,
            above_nyquist: c.freq_hz > f_nyq,
            branch_from_hz: None,
        })
        .collect()
}

fn continuation(model: &LoopModel, ray: &Ray, factor: f64) -> Result<RootLocus> {
    let k_max = (factor * ray.current).max(CONTINUATION_MIN);
    let sys = model.ray_loop(ray)?;
    Ok(root_locus(
        &sys,
        &ray.direction,
        LocusOptions::up_to(k_max),
    )?)
}

/// Do the fast path's crossings up to k_max match the continuation's?
fn agree(fast: &[Crossing], fast_z0: i64, rl: &RootLocus) -> bool {
    if fast_z0 != rl.unstable_at_zero as i64 {
        return false;
    }
    let k_max = rl.k_max;
    // Crossings within the agreement tolerance of k_max may fall on either side.
    let inside: Vec<&Crossing> = fast
        .iter()
        .filter(|c| c.gearing <= k_max * (1.0 - AGREE_GAIN))
        .collect();
    let truth: Vec<_> = rl
        .crossings
        .iter()
        .filter(|c| c.gain <= k_max * (1.0 - AGREE_GAIN))
        .collect();
    if inside.len() != truth.len() {
        return false;
    }
    let mut used = vec![false; truth.len()];
    for c in inside {
        let hit = truth.iter().enumerate().position(|(j, t)| {
            !used[j]
                && t.change == c.change
                && (t.gain - c.gearing).abs() <= AGREE_GAIN * c.gearing.max(1e-9)
                && (t.freq_hz - c.freq_hz).abs() <= AGREE_FREQ * c.freq_hz.max(0.01)
        });
        match hit {
            Some(j) => used[j] = true,
            None => return false,
        }
    }
    true
}

/// The analysis at gearing `g`.
pub fn analyze(model: &mut LoopModel, g: &Gearing, opts: &AnalysisOptions) -> Result<PaoAnalysis> {
    if !(opts.step_s.is_finite() && opts.step_s > 0.0) {
        return Err(super::ClosedLoopError::Input(format!(
            "step {} s: must be positive",
            opts.step_s
        )));
    }
    let f_nyq = 0.5 / opts.step_s;
    let k = model.axis_gains(g);
    // The eigenvalues at G first: they anchor every ray's count, and their frequencies
    // refine the sweep where the closed loop is lightly damped.
    let mut v = verdict(model, &k)?;
    let z_now = v.unstable_count as i64;
    let mut hints = model.open_poles.clone();
    hints.extend(v.eigenvalues.iter().copied());
    let rays = model.rays(g);
    // Phase 1, the fast path of every ray (sequential: the rays share T's cache).
    struct Fast {
        crossings: Vec<Crossing>,
        z0: Option<i64>,
        resolved: bool,
        samples: usize,
        pm: Option<(f64, f64)>,
        count_check: bool,
    }
    let mut fast = Vec::with_capacity(rays.len());
    for ray in &rays {
        let f = match nyquist_crossings(model, ray, &hints, opts) {
            Ok(rn) => {
                let pm = rn
                    .gain_crossovers
                    .iter()
                    .min_by(|a, b| a.phase_deg.abs().total_cmp(&b.phase_deg.abs()))
                    .map(|c| (c.phase_deg, c.freq_hz));
                Fast {
                    crossings: to_crossings(&rn, f_nyq),
                    z0: Some(rn.unstable_at_zero),
                    resolved: rn.resolved,
                    samples: rn.samples,
                    pm,
                    count_check: false,
                }
            }
            Err(_) => Fast {
                crossings: Vec::new(),
                z0: None,
                resolved: false,
                samples: 0,
                pm: None,
                count_check: false,
            },
        };
        let predicted_now = f.z0.map(|z0| {
            z0 + f
                .crossings
                .iter()
                .filter(|c| c.gearing < ray.current)
                .map(|c| c.change as i64)
                .sum::<i64>()
        });
        let count_check = f.resolved && predicted_now == Some(z_now);
        fast.push(Fast { count_check, ..f });
    }
    // Phase 2, the eigenvalue continuation where asked for or where the count disagreed,
    // one ray per thread.
    let want: Vec<bool> = fast
        .iter()
        .map(|f| opts.continuation.is_some() || !f.count_check)
        .collect();
    let factor = opts.continuation.unwrap_or(CONTINUATION_MIN);
    let threads = match opts.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        t => t,
    };
    let truth: Vec<Option<Result<RootLocus>>> = {
        let model_ref: &LoopModel = model;
        let jobs: Vec<usize> = (0..rays.len()).filter(|&i| want[i]).collect();
        let next = std::sync::atomic::AtomicUsize::new(0);
        let results = std::sync::Mutex::new(Vec::new());
        std::thread::scope(|sc| {
            for _ in 0..threads.min(jobs.len()) {
                sc.spawn(|| loop {
                    let j = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&i) = jobs.get(j) else { break };
                    let r = continuation(model_ref, &rays[i], factor);
                    results
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .push((i, r));
                });
            }
        });
        let mut out: Vec<Option<Result<RootLocus>>> = (0..rays.len()).map(|_| None).collect();
        for (i, r) in results.into_inner().unwrap_or_else(|p| p.into_inner()) {
            out[i] = Some(r);
        }
        out
    };
    let mut out = Vec::with_capacity(rays.len());
    let mut all_agree = true;
    for ((ray, f), rl) in rays.iter().zip(fast).zip(truth) {
        let Fast {
            mut crossings,
            z0: nyq_z0,
            resolved,
            samples,
            pm,
            count_check,
        } = f;
        let mut source = "nyquist";
        let mut check = None;
        if let Some(rl) = rl {
            let rl = rl?;
            let ok = count_check && agree(&crossings, nyq_z0.unwrap_or(-1), &rl);
            if !ok {
                // The eigenvalues are the truth: their crossings up to k_max, the fast
                // path's beyond (flagged by the check).
                let mut c: Vec<Crossing> = rl
                    .crossings
                    .iter()
                    .map(|t| Crossing {
                        gearing: t.gain,
                        freq_hz: t.freq_hz,
                        change: t.change,
                        above_nyquist: t.freq_hz > f_nyq,
                        branch_from_hz: Some(t.origin_freq_hz),
                    })
                    .collect();
                c.extend(crossings.iter().filter(|x| x.gearing > rl.k_max).cloned());
                crossings = c;
                source = "continuation";
            } else {
                // Same crossings: attach the branch origins.
                for c in crossings.iter_mut() {
                    if let Some(t) = rl.crossings.iter().find(|t| {
                        t.change == c.change
                            && (t.gain - c.gearing).abs() <= AGREE_GAIN * c.gearing.max(1e-9)
                    }) {
                        c.branch_from_hz = Some(t.origin_freq_hz);
                    }
                }
            }
            all_agree &= ok;
            check = Some(ContinuationCheck {
                k_max: rl.k_max,
                eigen_solves: rl.solves,
                resolved: rl.resolved,
                agrees: ok,
                crossings: rl.crossings.clone(),
            });
        }
        all_agree &= count_check;
        crossings.sort_by(|a, b| a.gearing.total_cmp(&b.gearing));
        let s = summarize(z_now, ray.current, &crossings);
        let k0 = ray.current;
        let ratio = |x: f64| if k0 > 0.0 { Some(x / k0) } else { None };
        let gain_margin = if s.stable {
            s.critical.and_then(|c| ratio(c.0))
        } else {
            Some(
                s.critical
                    .map_or(0.0, |c| if k0 > 0.0 { c.0 / k0 } else { 0.0 }),
            )
        };
        out.push(RayMargin {
            ray: ray.name.clone(),
            axes: ray.axes.iter().map(|&a| model.axes[a].clone()).collect(),
            direction: ray.direction.clone(),
            gearing: k0,
            stable: s.stable,
            unstable_now: z_now,
            unstable_at_zero: s.at_zero,
            unstable_floor: s.floor,
            critical_gearing: s.critical.map(|c| c.0),
            critical_freq_hz: s.critical.map(|c| c.1).filter(|f| f.is_finite()),
            gain_margin,
            lower_critical_gearing: s.lower,
            lower_gain_margin: s.lower.and_then(ratio),
            stabilizing_gearing: s.stabilizing,
            phase_margin_deg: if k0 > 0.0 { pm.map(|p| p.0) } else { None },
            phase_margin_freq_hz: if k0 > 0.0 { pm.map(|p| p.1) } else { None },
            crossings,
            source,
            count_check,
            nyquist_resolved: resolved,
            nyquist_samples: samples,
            continuation: check,
        });
    }
    // The verdict's classification: crossings into the unstable region along t G, t <= 1.
    let crossed_in: i64 = match out.iter().find(|r| r.ray == "all") {
        Some(all) => all
            .crossings
            .iter()
            .filter(|c| c.gearing <= all.gearing && c.change > 0)
            .map(|c| c.change as i64)
            .sum(),
        // One axis: its own ray is t G.
        None => out
            .first()
            .map(|r| {
                r.crossings
                    .iter()
                    .filter(|c| c.gearing <= r.gearing && c.change > 0)
                    .map(|c| c.change as i64)
                    .sum()
            })
            .unwrap_or(0),
    };
    classify(&mut v, model, crossed_in.max(0) as usize);
    Ok(PaoAnalysis {
        gearing: *g,
        axes: model.axes.clone(),
        band_hz: (0.0, f_nyq),
        verdict: v,
        rays: out,
        evaluator: model.evaluator_kind(),
        fast_path_agrees: all_agree,
    })
}

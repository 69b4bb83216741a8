//! PAO margins over a sampled pilot population (the paper stresses the large variability
//! between subjects): the reduced full pilot of every sampled subject, built as
//! `biopilot sweep --sample` builds it (`pilot::coupled::sweep::sample_population`, ASSUMED
//! population), closed with one vehicle model, analysed by `pao_analysis` at one gearing;
//! then the distribution of the critical gearing per ray and the fraction of pilots for
//! whom the loop is unstable at that gearing. Members are independent: one per worker
//! thread at a time.
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use serde::Serialize;

use crate::lti::StateSpace;
use crate::pilot::arms::ArmsConfig;
use crate::pilot::coupled::assembly::PilotOptions;
use crate::pilot::coupled::build::{build_reduced, BuildOptions};
use crate::pilot::coupled::sweep::sample_population;
use crate::pilot::muscle::Task;

use super::linear::Gearing;
use super::loop_model::LoopModel;
use super::pao_analysis::{analyze, AnalysisOptions};
use super::verdict::VerdictKind;

/// What to sample and how to analyse it.
#[derive(Debug, Clone)]
pub struct PopulationOptions {
    pub n: usize,
    pub seed: u64,
    pub task: Task,
    pub collective: f64,
    /// Trunk support of every pilot (`pilot::torso::support`).
    pub seat: crate::pilot::torso::Seat,
    pub gearing: Gearing,
    pub analysis: AnalysisOptions,
    pub threads: usize,
}

/// One ray's result for one pilot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemberRay {
    pub ray: String,
    pub critical_gearing: Option<f64>,
    pub critical_freq_hz: Option<f64>,
    pub gain_margin: Option<f64>,
    pub stable: bool,
}

/// One sampled pilot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Member {
    pub index: usize,
    pub sex: &'static str,
    pub stature_m: f64,
    pub bmi: f64,
    pub order: Option<usize>,
    pub verdict: Option<VerdictKind>,
    pub rays: Vec<MemberRay>,
    pub fast_path_agrees: Option<bool>,
    pub error: Option<String>,
}

/// Distribution of one ray's critical gearing over the members that have one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RayEnvelope {
    pub ray: String,
    /// Members with a critical gearing (a crossing bounding the stable set).
    pub n: usize,
    pub p5: Option<f64>,
    pub p50: Option<f64>,
    pub p95: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Fraction of the analysed members for whom this ray is unstable at the gearing.
    pub fraction_unstable: f64,
    /// The sorted critical gearings (for the CDF).
    pub critical_gearings: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Envelope {
    pub members: usize,
    pub analysed: usize,
    pub failed: usize,
    /// Fraction of the analysed members whose loop has a PAO mode at the gearing.
    pub fraction_pao: f64,
    /// Fraction whose fast path agreed with the eigenvalues (and the continuation).
    pub fraction_fast_path_agrees: f64,
    pub rays: Vec<RayEnvelope>,
}

/// Linear-interpolation percentile (p in 0..=100) of sorted values.
pub fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let x = p / 100.0 * (sorted.len() - 1) as f64;
    let (i, t) = (x.floor() as usize, x - x.floor());
    let j = (i + 1).min(sorted.len() - 1);
    Some(sorted[i] + t * (sorted[j] - sorted[i]))
}

fn member(
    index: usize,
    case: &crate::pilot::coupled::sweep::Case,
    cfg: &ArmsConfig,
    vehicle: &StateSpace,
    opts: &PopulationOptions,
) -> Member {
    let mut m = Member {
        index,
        sex: if case.subject.male { "male" } else { "female" },
        stature_m: case.subject.stature_m,
        bmi: case.subject.bmi,
        order: None,
        verdict: None,
        rays: Vec::new(),
        fast_path_agrees: None,
        error: None,
    };
    let mut c = cfg.clone();
    c.subject = case.subject.clone();
    let bo = BuildOptions {
        pilot: PilotOptions {
            task: case.task,
            collective: case.collective,
            seat: opts.seat,
            ..PilotOptions::default()
        },
        ..BuildOptions::default()
    };
    let built = match build_reduced(&bo, &c, &mut |_| {}) {
        Ok(b) => b,
        Err(e) => {
            m.error = Some(format!("pilot build: {e}"));
            return m;
        }
    };
    m.order = Some(built.order);
    let result = LoopModel::new(vehicle, &built.file.model)
        .and_then(|mut lm| analyze(&mut lm, &opts.gearing, &opts.analysis));
    match result {
        Ok(a) => {
            m.verdict = Some(a.verdict.verdict);
            m.fast_path_agrees = Some(a.fast_path_agrees);
            m.rays = a
                .rays
                .iter()
                .map(|r| MemberRay {
                    ray: r.ray.clone(),
                    critical_gearing: r.critical_gearing,
                    critical_freq_hz: r.critical_freq_hz,
                    gain_margin: r.gain_margin,
                    stable: r.stable,
                })
                .collect();
        }
        Err(e) => m.error = Some(format!("analysis: {e}")),
    }
    m
}

/// Builds and analyses the population; `done` is called after each member (from the
/// worker threads). Members come back in sample order.
pub fn run_population(
    opts: &PopulationOptions,
    cfg: &ArmsConfig,
    vehicle: &StateSpace,
    done: &(dyn Fn(&Member) + Sync),
) -> (Vec<Member>, Envelope) {
    let cases = sample_population(opts.n, opts.seed, &[opts.task], &[opts.collective]);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Member>> = Mutex::new(Vec::with_capacity(cases.len()));
    // The analysis' own continuation threads would compete with the members': one each.
    let mut member_opts = opts.clone();
    member_opts.analysis.threads = 1;
    std::thread::scope(|s| {
        for _ in 0..opts.threads.max(1) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(case) = cases.get(i) else { break };
                let r = member(i, case, cfg, vehicle, &member_opts);
                done(&r);
                results.lock().unwrap_or_else(|p| p.into_inner()).push(r);
            });
        }
    });
    let mut v = results.into_inner().unwrap_or_else(|p| p.into_inner());
    v.sort_by_key(|m| m.index);
    let env = envelope(&v);
    (v, env)
}

/// The distributions over the members.
pub fn envelope(members: &[Member]) -> Envelope {
    let ok: Vec<&Member> = members.iter().filter(|m| m.error.is_none()).collect();
    let frac = |pred: &dyn Fn(&Member) -> bool| {
        if ok.is_empty() {
            0.0
        } else {
            ok.iter().filter(|m| pred(m)).count() as f64 / ok.len() as f64
        }
    };
    let mut names: Vec<String> = Vec::new();
    for m in &ok {
        for r in &m.rays {
            if !names.contains(&r.ray) {
                names.push(r.ray.clone());
            }
        }
    }
    let rays = names
        .iter()
        .map(|name| {
            let mut g: Vec<f64> = ok
                .iter()
                .filter_map(|m| m.rays.iter().find(|r| &r.ray == name))
                .filter_map(|r| r.critical_gearing)
                .collect();
            g.sort_by(f64::total_cmp);
            let unstable = ok
                .iter()
                .filter(|m| m.rays.iter().any(|r| &r.ray == name && !r.stable))
                .count();
            RayEnvelope {
                ray: name.clone(),
                n: g.len(),
                p5: percentile(&g, 5.0),
                p50: percentile(&g, 50.0),
                p95: percentile(&g, 95.0),
                min: g.first().copied(),
                max: g.last().copied(),
                fraction_unstable: if ok.is_empty() {
                    0.0
                } else {
                    unstable as f64 / ok.len() as f64
                },
                critical_gearings: g,
            }
        })
        .collect();
    Envelope {
        members: members.len(),
        analysed: ok.len(),
        failed: members.len() - ok.len(),
        fraction_pao: frac(&|m| m.verdict == Some(VerdictKind::UnstablePao)),
        fraction_fast_path_agrees: frac(&|m| m.fast_path_agrees == Some(true)),
        rays,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.0), Some(1.0));
        assert_eq!(percentile(&v, 50.0), Some(3.0));
        assert_eq!(percentile(&v, 100.0), Some(5.0));
        assert!((percentile(&v, 5.0).unwrap() - 1.2).abs() < 1e-12);
        assert_eq!(percentile(&[], 50.0), None);
    }
}

//! Sweeps of the full pilot over subjects and operating points: one
//! reduced build per case, in parallel, with the BDFT peak of every channel
//! (groundwork for PAO-margin envelopes across pilots).
//!
//! Parallelism is `std::thread::scope` with a shared work counter: the cases
//! are independent and coarse (~0.1-0.3 s each), so a work queue needs no
//! extra crate.
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use serde::Serialize;

use super::assembly::PilotOptions;
use super::build::{band_frequencies, build_reduced, BuildOptions};
use crate::lti::freq_response;
use crate::pilot::arm::Subject;
use crate::pilot::arms::ArmsConfig;
use crate::pilot::muscle::Task;
use crate::pilot::torso::Seat;

/// One case of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub subject: Subject,
    pub task: Task,
    pub collective: f64,
}

/// Peak of |G| of one channel of the full linear model over the band.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelPeak {
    pub output: String,
    pub input: String,
    pub peak_gain: f64,
    pub peak_frequency_hz: f64,
}

/// Result of one case (`error` set, and no numbers, if the build failed).
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    pub index: usize,
    pub sex: &'static str,
    pub age_years: f64,
    pub stature_m: f64,
    pub bmi: f64,
    pub task: &'static str,
    pub collective: f64,
    pub seat: &'static str,
    pub full_order: Option<usize>,
    pub order: Option<usize>,
    pub max_relative_error: Option<f64>,
    pub peaks: Vec<ChannelPeak>,
    pub error: Option<String>,
}

/// Full factorial grid of the given values.
pub fn grid(
    statures: &[f64],
    bmis: &[f64],
    males: &[bool],
    tasks: &[Task],
    collectives: &[f64],
) -> Vec<Case> {
    let mut v = Vec::new();
    for &male in males {
        for &stature_m in statures {
            for &bmi in bmis {
                let subject = Subject {
                    male,
                    stature_m,
                    bmi,
                    ..Subject::default()
                };
                push_cases(&mut v, &subject, tasks, collectives);
            }
        }
    }
    v
}

/// One case per task and collective for `subject`, in that order.
fn push_cases(v: &mut Vec<Case>, subject: &Subject, tasks: &[Task], collectives: &[f64]) {
    for &task in tasks {
        for &collective in collectives {
            v.push(Case {
                subject: subject.clone(),
                task,
                collective,
            });
        }
    }
}

/// Deterministic xorshift64* generator (no dependency; reproducible by seed).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// `n` subjects sampled from an ASSUMED adult pilot population: sex 50/50;
/// stature normal, male 1.76 ± 0.07 m, female 1.63 ± 0.065 m (typical adult
/// anthropometric surveys, not a specific pilot survey), clipped to ±2.5 SD;
/// BMI normal 25.5 ± 3.0, clipped to 19-33. Each subject is combined with
/// every task and collective given.
pub fn sample_population(n: usize, seed: u64, tasks: &[Task], collectives: &[f64]) -> Vec<Case> {
    let mut rng = Rng(seed.max(1));
    let mut v = Vec::new();
    for _ in 0..n {
        let male = rng.uniform() < 0.5;
        let (mu, sd) = if male { (1.76, 0.07) } else { (1.63, 0.065) };
        let stature_m = mu + sd * rng.normal().clamp(-2.5, 2.5);
        let bmi = (25.5 + 3.0 * rng.normal()).clamp(19.0, 33.0);
        let subject = Subject {
            male,
            stature_m,
            bmi,
            ..Subject::default()
        };
        push_cases(&mut v, &subject, tasks, collectives);
    }
    v
}

fn run_case(index: usize, case: &Case, base: &ArmsConfig, seat: Seat, freqs: &[f64]) -> CaseResult {
    let mut r = CaseResult {
        index,
        sex: if case.subject.male { "male" } else { "female" },
        age_years: case.subject.age_years,
        stature_m: case.subject.stature_m,
        bmi: case.subject.bmi,
        task: case.task.name(),
        collective: case.collective,
        seat: seat.name(),
        full_order: None,
        order: None,
        max_relative_error: None,
        peaks: Vec::new(),
        error: None,
    };
    let mut cfg = base.clone();
    cfg.subject = case.subject.clone();
    let opts = BuildOptions {
        pilot: PilotOptions {
            task: case.task,
            collective: case.collective,
            seat,
            ..PilotOptions::default()
        },
        ..BuildOptions::default()
    };
    let built = match build_reduced(&opts, &cfg, &mut |_| {}) {
        Ok(b) => b,
        Err(e) => {
            r.error = Some(e.to_string());
            return r;
        }
    };
    let sys = &built.full.ss;
    match freq_response(sys, freqs) {
        Ok(g) => {
            for (j, inp) in sys.inputs().iter().enumerate() {
                for (i, out) in sys.outputs().iter().enumerate() {
                    let (k, peak) = (0..freqs.len())
                        .map(|k| (k, g.value(k, i, j).norm()))
                        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
                    r.peaks.push(ChannelPeak {
                        output: out.name.clone(),
                        input: inp.name.clone(),
                        peak_gain: peak,
                        peak_frequency_hz: freqs[k],
                    });
                }
            }
        }
        Err(e) => r.error = Some(e.to_string()),
    }
    r.full_order = Some(sys.n_states());
    r.order = Some(built.order);
    r.max_relative_error = Some(built.max_error);
    r
}

/// Runs every case on `threads` threads with the default (cockpit) seat;
/// `done` is called after each case (from the worker threads). Results are
/// in case order.
pub fn run_sweep(
    cases: &[Case],
    cfg: &ArmsConfig,
    threads: usize,
    done: &(dyn Fn(&CaseResult) + Sync),
) -> Vec<CaseResult> {
    run_sweep_on(cases, cfg, Seat::default(), threads, done)
}

/// [`run_sweep`] with the trunk support `seat` for every case.
pub fn run_sweep_on(
    cases: &[Case],
    cfg: &ArmsConfig,
    seat: Seat,
    threads: usize,
    done: &(dyn Fn(&CaseResult) + Sync),
) -> Vec<CaseResult> {
    let freqs = band_frequencies((0.1, 15.0), 300).expect("constant band is valid");
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<CaseResult>> = Mutex::new(Vec::with_capacity(cases.len()));
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(case) = cases.get(i) else { break };
                let r = run_case(i, case, cfg, seat, &freqs);
                done(&r);
                results.lock().unwrap_or_else(|p| p.into_inner()).push(r);
            });
        }
    });
    let mut v = results.into_inner().unwrap_or_else(|p| p.into_inner());
    v.sort_by_key(|r| r.index);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_the_full_factorial() {
        let g = grid(
            &[1.7, 1.8],
            &[22.0],
            &[true, false],
            &Task::ALL,
            &[0.5, 0.9],
        );
        assert_eq!(g.len(), 2 * 2 * 3 * 2);
    }

    #[test]
    fn population_is_reproducible_and_in_range() {
        let a = sample_population(50, 7, &[Task::PT], &[0.5]);
        let b = sample_population(50, 7, &[Task::PT], &[0.5]);
        assert_eq!(a, b);
        for c in &a {
            assert!(c.subject.validate().is_ok());
            assert!((19.0..=33.0).contains(&c.subject.bmi));
        }
        assert!(a.iter().any(|c| c.subject.male) && a.iter().any(|c| !c.subject.male));
    }

    #[test]
    fn parallel_sweep_equals_serial_and_keeps_order() {
        let cfg = ArmsConfig::shipped().unwrap();
        let cases = grid(&[1.7, 1.85], &[24.0], &[true], &[Task::PT], &[0.5]);
        let par = run_sweep(&cases, &cfg, 2, &|_| {});
        let ser = run_sweep(&cases, &cfg, 1, &|_| {});
        assert_eq!(par.len(), 2);
        for (p, s) in par.iter().zip(&ser) {
            assert!(p.error.is_none(), "{:?}", p.error);
            assert_eq!(p.order, s.order);
            assert_eq!(p.stature_m, s.stature_m);
            for (a, b) in p.peaks.iter().zip(&s.peaks) {
                assert_eq!(a.peak_gain, b.peak_gain);
            }
        }
        // A taller, heavier pilot is a different model.
        assert_ne!(par[0].peaks[0].peak_gain, par[1].peaks[0].peak_gain);
    }
}

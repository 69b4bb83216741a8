//! `biopilot margin --sample N`: the PAO margins over a sampled pilot population
//! (`closed_loop::population`): distribution of the critical gearing per ray (P5/P50/P95),
//! the fraction of pilots unstable at the gearing, a CDF plot; progress bar, parallel.
use anyhow::{Context, Result};
use biopilot::closed_loop::population::{run_population, PopulationOptions};
use biopilot::closed_loop::population_plot::{check_path, population_plot};
use biopilot::pilot::muscle::Task;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;

use super::bdft::arms_config;
use super::margin::MarginArgs;
use super::output::{num, print_json};
use super::pilot_select::vehicle_model;

pub fn run(a: &MarginArgs) -> Result<()> {
    let n = a.sample.context("--sample N")?;
    anyhow::ensure!(
        (1..=100_000).contains(&n),
        "--sample {n}: must be in 1..=100000"
    );
    anyhow::ensure!(
        a.pilot.pilot.is_none(),
        "--sample builds its pilots: it takes --task, not --pilot"
    );
    anyhow::ensure!(
        a.collective.is_finite() && (0.0..=1.0).contains(&a.collective),
        "--collective {}: must be in [0, 1]",
        a.collective
    );
    if let Some(p) = &a.plot {
        check_path(p)?;
    }
    let g = a.gearing()?;
    let analysis = a.analysis()?;
    let task: Task = a.pilot.task.map(Into::into).unwrap_or(Task::PT);
    let (vname, vehicle) = vehicle_model(&a.vehicle)?;
    let cfg = arms_config(&None)?;
    let threads = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let opts = PopulationOptions {
        n,
        seed: a.seed,
        task,
        collective: a.collective,
        seat: a.pilot.seat.map(Into::into).unwrap_or_default(),
        gearing: g,
        analysis,
        threads,
    };
    let bar = ProgressBar::new(n as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} pilots  {elapsed} (eta {eta})")
            .map_err(|e| anyhow::anyhow!("{e}"))?,
    );
    let t0 = std::time::Instant::now();
    let (members, env) = run_population(&opts, &cfg, &vehicle, &|_| bar.inc(1));
    bar.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    eprintln!(
        "{n} pilots on {threads} threads in {wall:.0} s, {} failed",
        env.failed
    );
    // Current ray parameter: the axis gearing for an axis, 1 for the scaled rays (0 when
    // every gearing on them is 0).
    let current: Vec<f64> = env
        .rays
        .iter()
        .map(|r| match r.ray.as_str() {
            "collective" => g[0],
            "cyclic_longitudinal" => g[1],
            "cyclic_lateral" => g[2],
            "cyclic" => (g[1] > 0.0 || g[2] > 0.0) as u8 as f64,
            _ => g.iter().any(|v| *v > 0.0) as u8 as f64,
        })
        .collect();
    if let Some(p) = &a.plot {
        population_plot(
            p,
            &env,
            &current,
            &format!(
                "Critical gearing, {} pilots ({}), {vname}",
                env.analysed,
                task.name()
            ),
        )?;
        eprintln!("wrote {}", p.display());
    }
    if a.json {
        return print_json(&json!({
            "vehicle": vname, "gearing": g, "task": task.name(), "collective": a.collective,
            "seed": a.seed, "threads": threads, "wall_s": wall,
            "seat": opts.seat,
            "population": "ASSUMED adult population of pilot::coupled::sweep::sample_population",
            "envelope": env, "members": members,
        }));
    }
    println!(
        "vehicle {vname}\npopulation {n} pilots (seed {}, task {}, collective {}, seat {}), gearing {:?}",
        a.seed,
        task.name(),
        num(a.collective),
        opts.seat,
        g
    );
    println!(
        "analysed {} ({} failed); PAO mode at this gearing: {:.1} %; fast path agreed with \
         the eigenvalues{}: {:.1} %",
        env.analysed,
        env.failed,
        100.0 * env.fraction_pao,
        if a.fast { "" } else { " and the continuation" },
        100.0 * env.fraction_fast_path_agrees
    );
    println!(
        "{:<20} {:>5} {:>10} {:>10} {:>10} {:>10} {:>10} {:>12}",
        "ray", "n", "P5", "P50", "P95", "min", "max", "unstable now"
    );
    let o = |v: Option<f64>| v.map(num).unwrap_or_else(|| "none".into());
    for r in &env.rays {
        println!(
            "{:<20} {:>5} {:>10} {:>10} {:>10} {:>10} {:>10} {:>11.1}%",
            r.ray,
            r.n,
            o(r.p5),
            o(r.p50),
            o(r.p95),
            o(r.min),
            o(r.max),
            100.0 * r.fraction_unstable
        );
    }
    Ok(())
}

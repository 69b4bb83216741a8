//! `biopilot sweep`: reduced full-pilot builds over a grid or a sampled
//! population of subjects and operating points, in parallel, writing the
//! BDFT peak gain and frequency of every channel and the reduced order of
//! each case as CSV or JSON.
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use biopilot::model_file::write_atomic;
use biopilot::pilot::coupled::sweep::{grid, run_sweep_on, sample_population, CaseResult};
use biopilot::pilot::muscle::Task;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use super::bdft::arms_config;
use super::output::print_json;

fn list(s: &str, what: &str) -> Result<Vec<f64>> {
    s.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .with_context(|| format!("--{what}: '{t}' is not a number"))
        })
        .collect()
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Statures [m], comma-separated (grid mode)
    #[arg(long, default_value = "1.65,1.78,1.90")]
    pub stature: String,
    /// BMIs, comma-separated (grid mode)
    #[arg(long, default_value = "22,26.5,30")]
    pub bmi: String,
    /// Sexes, comma-separated: male, female (grid mode)
    #[arg(long, default_value = "male,female")]
    pub sex: String,
    /// Tasks, comma-separated: PT, FT, RT
    #[arg(long, default_value = "PT")]
    pub task: String,
    /// Collective settings 0-1, comma-separated
    #[arg(long, default_value = "0.5")]
    pub collective: String,
    /// Sample N subjects from the assumed population instead of the grid
    #[arg(long, value_name = "N")]
    pub sample: Option<usize>,
    /// Seed of the population sample
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: available cores)
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Data directory (default: the shipped data)
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Trunk support of every case: none, upright or cockpit
    #[arg(long, value_enum, default_value = "cockpit")]
    pub seat: super::seat::SeatArg,
    /// Write the results here: .csv or .json
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Print the results as JSON on stdout
    #[arg(long)]
    pub json: bool,
}

/// The three diagonal BDFT channels in the CSV (all 18 are in the JSON).
const MAIN: [(&str, &str, &str); 3] = [
    ("heave_collective", "collective", "accel_z"),
    ("surge_cyclic_lon", "cyclic_longitudinal", "accel_x"),
    ("sway_cyclic_lat", "cyclic_lateral", "accel_y"),
];

fn csv(results: &[CaseResult]) -> String {
    let mut s = String::from(
        "case,sex,age_years,stature_m,bmi,task,collective,full_order,order,max_relative_error",
    );
    for (tag, _, _) in MAIN {
        s.push_str(&format!(",{tag}_peak_gain,{tag}_peak_hz"));
    }
    s.push_str(",error\n");
    let opt = |v: Option<String>| v.unwrap_or_default();
    for r in results {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}",
            r.index,
            r.sex,
            r.age_years,
            r.stature_m,
            r.bmi,
            r.task,
            r.collective,
            opt(r.full_order.map(|v| v.to_string())),
            opt(r.order.map(|v| v.to_string())),
            opt(r.max_relative_error.map(|v| format!("{v:e}")))
        ));
        for (_, o, i) in MAIN {
            match r.peaks.iter().find(|p| p.output == o && p.input == i) {
                Some(p) => s.push_str(&format!(",{:e},{}", p.peak_gain, p.peak_frequency_hz)),
                None => s.push_str(",,"),
            }
        }
        let err = r.error.clone().unwrap_or_default().replace('"', "'");
        s.push_str(&format!(",\"{err}\"\n"));
    }
    s
}

pub fn run(args: &SweepArgs) -> Result<()> {
    let cfg = arms_config(&args.data)?;
    let tasks: Vec<Task> = args
        .task
        .split(',')
        .map(|t| t.trim().parse::<Task>().map_err(anyhow::Error::msg))
        .collect::<Result<_>>()?;
    let collectives = list(&args.collective, "collective")?;
    let cases = match args.sample {
        Some(n) => sample_population(n, args.seed, &tasks, &collectives),
        None => {
            let males: Vec<bool> = args
                .sex
                .split(',')
                .map(|s| match s.trim() {
                    "male" => Ok(true),
                    "female" => Ok(false),
                    o => bail!("--sex: '{o}' is not male or female"),
                })
                .collect::<Result<_>>()?;
            grid(
                &list(&args.stature, "stature")?,
                &list(&args.bmi, "bmi")?,
                &males,
                &tasks,
                &collectives,
            )
        }
    };
    for c in &cases {
        c.subject.validate().map_err(anyhow::Error::msg)?;
    }
    if cases.is_empty() {
        bail!("the sweep has no cases");
    }
    let threads = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let bar = ProgressBar::new(cases.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} cases  {elapsed} (eta {eta})")
            .map_err(|e| anyhow::anyhow!("{e}"))?,
    );
    let results = run_sweep_on(&cases, &cfg, args.seat.into(), threads, &|_| bar.inc(1));
    bar.finish_and_clear();
    let failed = results.iter().filter(|r| r.error.is_some()).count();
    eprintln!(
        "{} cases on {threads} threads, {failed} failed",
        results.len()
    );
    if let Some(path) = &args.output {
        let text = match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => csv(&results),
            Some("json") => serde_json::to_string_pretty(&results)? + "\n",
            _ => bail!("--output must end in .csv or .json"),
        };
        write_atomic(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    if args.json {
        return print_json(&serde_json::to_value(&results)?);
    }
    if args.output.is_none() {
        print!("{}", csv(&results));
    }
    Ok(())
}

//! `biopilot model info FILE`: what a model file holds.
use anyhow::Result;
use biopilot::lti::{self, TimeDomain};
use serde_json::json;

use std::path::PathBuf;

use super::output::{load_model, num, print_json, JsonFlag};

#[derive(clap::Args, Debug)]
pub struct ModelInfoArgs {
    /// A biopilot-lti/1 JSON file
    pub file: PathBuf,
    #[command(flatten)]
    pub json: JsonFlag,
}

pub fn run(args: &ModelInfoArgs) -> Result<()> {
    let file = load_model(&args.file)?;
    let sys = &file.model;
    let poles = lti::poles(sys)?;
    let stable = lti::is_stable(sys)?;
    // A pole at s = 0 (or z = 1) makes the DC gain undefined: report null, not infinity.
    let dc = lti::dc_gain(sys).ok();
    let domain = match sys.domain() {
        TimeDomain::Continuous => "continuous".to_string(),
        TimeDomain::Discrete { dt } => format!("discrete, dt = {} s", num(dt)),
    };
    if args.json.json {
        let dc_json = dc.as_ref().map(|g| {
            (0..g.nrows())
                .map(|i| (0..g.ncols()).map(|j| g[(i, j)]).collect::<Vec<_>>())
                .collect::<Vec<_>>()
        });
        return print_json(&json!({
            "file": args.file.display().to_string(),
            "name": file.name,
            "description": file.description,
            "sample_time": sys.sample_time(),
            "n_states": sys.n_states(),
            "inputs": sys.inputs(),
            "outputs": sys.outputs(),
            "poles": poles,
            "stable": stable,
            "dc_gain": dc_json,
            "metadata": file.metadata,
        }));
    }
    println!("model      {}  ({})", file.name, args.file.display());
    if !file.description.is_empty() {
        println!("about      {}", file.description);
    }
    println!("time       {domain}");
    println!(
        "size       {} states, {} inputs, {} outputs",
        sys.n_states(),
        sys.n_inputs(),
        sys.n_outputs()
    );
    for (side, ports) in [("inputs", sys.inputs()), ("outputs", sys.outputs())] {
        let list: Vec<String> = ports
            .iter()
            .map(|p| format!("{} [{}]", p.name, p.unit))
            .collect();
        println!("{side:<10} {}", list.join(", "));
    }
    println!("stable     {}", if stable { "yes" } else { "NO" });
    println!(
        "poles      {:>24} {:>12} {:>10}",
        "value", "f_n [Hz]", "damping"
    );
    for p in &poles {
        let v = if p.im == 0.0 {
            num(p.re)
        } else {
            format!(
                "{} {} {}j",
                num(p.re),
                if p.im < 0.0 { "-" } else { "+" },
                num(p.im.abs())
            )
        };
        println!(
            "           {v:>24} {:>12} {:>10}",
            num(p.natural_freq_hz),
            num(p.damping)
        );
    }
    match dc {
        Some(g) => {
            println!("DC gain    (rows: outputs, columns: inputs)");
            for (i, o) in sys.outputs().iter().enumerate() {
                let row: Vec<String> = (0..g.ncols())
                    .map(|j| format!("{:>12}", num(g[(i, j)])))
                    .collect();
                println!("           {:<20} {}", o.name, row.join(" "));
            }
        }
        None => println!("DC gain    undefined (pole at s = 0 / z = 1)"),
    }
    Ok(())
}

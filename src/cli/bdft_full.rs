//! `biopilot bdft --config full`: BDFT of the complete pilot (torso CMS and
//! both arms, paper Figure 6), every translational and angular channel, with
//! the arms-only model beside it.
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use biopilot::lti::{self, ChannelResponse};
use biopilot::model_file::ModelFile;
use biopilot::pilot::coupled::{self, Coupling, PilotOptions};
use biopilot::pilot::muscle::Task;
use biopilot::plot::{bode_plot, BodeCurve};
use serde_json::json;

use super::bdft::{arms_config, BdftArgs};
use super::freq_spec::parse_freq_spec;
use super::output::{num, print_json};

/// `<stem><suffix>.<ext>` next to `path`.
fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("bdft");
    let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("svg");
    path.with_file_name(format!("{stem}{suffix}.{ext}"))
}

fn curves(rs: &[&ChannelResponse], tag: &str) -> Vec<BodeCurve> {
    rs.iter()
        .map(|r| BodeCurve {
            label: format!("{} -> {}{tag}", r.input, r.output),
            magnitude: r.magnitude.clone(),
            phase_deg: r.phase_deg.clone(),
        })
        .collect()
}

pub fn run(args: &BdftArgs) -> Result<()> {
    let freqs = parse_freq_spec(&args.freqs, args.log)?;
    let mut cfg = arms_config(&args.data)?;
    cfg.subject = args.subject.subject()?;
    let task: Task = args.task.into();
    let coupling: Coupling = args.coupling.parse().map_err(anyhow::Error::msg)?;
    let opts = PilotOptions {
        task,
        collective: args.collective,
        coupling,
        seat: args.seat.into(),
        ..PilotOptions::default()
    };
    let what = format!(
        "{} at {} collective, seat {}",
        task.name(),
        args.collective,
        opts.seat
    );
    let full = coupled::pilot_model(&opts, &cfg)
        .with_context(|| format!("building the full pilot ({what})"))?;
    let arms = coupled::assembly::arms_only(&opts, &cfg)
        .with_context(|| format!("building the arms-only BDFT ({what})"))?;
    let name = format!("full-bdft-{}-{:.0}", task.name(), args.collective * 100.0);
    if let Some(path) = &args.export {
        let desc = format!(
            "BDFT of the full pilot (torso CMS + arms, {coupling:?} coupling, seat {}), task {}, collective {:.0} %: seat accelerations [m/s^2, rad/s^2] to inceptor rotations [rad]",
            opts.seat,
            task.name(),
            args.collective * 100.0
        );
        let mut mf = ModelFile::new(&name, desc, full.ss.clone());
        mf.metadata = json!({
            "task": task.name(),
            "collective": args.collective,
            "coupling": coupling,
            "seat": opts.seat,
        });
        mf.save(path)?;
        eprintln!("wrote {}", path.display());
    }
    let rf = lti::channels(&full.ss, &lti::freq_response(&full.ss, &freqs)?);
    let ra = lti::channels(&arms, &lti::freq_response(&arms, &freqs)?);
    if let Some(path) = &args.plot {
        let trans: Vec<&ChannelResponse> =
            rf.iter().filter(|r| !r.input.starts_with("ang")).collect();
        let ang: Vec<&ChannelResponse> = rf.iter().filter(|r| r.input.starts_with("ang")).collect();
        bode_plot(
            path,
            &format!("{name}: translational"),
            &freqs,
            &curves(&trans, ""),
            true,
        )?;
        let main = [
            ("collective", "accel_z"),
            ("cyclic_longitudinal", "accel_x"),
            ("cyclic_lateral", "accel_y"),
        ];
        let pick = |rs: &[ChannelResponse]| -> Vec<ChannelResponse> {
            main.iter()
                .filter_map(|(o, i)| rs.iter().find(|r| r.output == *o && r.input == *i))
                .cloned()
                .collect()
        };
        let (pf, pa) = (pick(&rf), pick(&ra));
        let mut cmp = curves(&pf.iter().collect::<Vec<_>>(), " (full)");
        cmp.extend(curves(&pa.iter().collect::<Vec<_>>(), " (arms only)"));
        let p2 = sibling(path, "_vs_arms");
        bode_plot(&p2, &format!("{name} vs arms only"), &freqs, &cmp, true)?;
        let p3 = sibling(path, "_angular");
        bode_plot(
            &p3,
            &format!("{name}: angular"),
            &freqs,
            &curves(&ang, ""),
            true,
        )?;
        eprintln!(
            "wrote {}, {}, {}",
            path.display(),
            p2.display(),
            p3.display()
        );
    }
    if args.json {
        return print_json(&json!({
            "model": name,
            "coupling": coupling,
            "sample_time": null,
            "frequencies_hz": freqs,
            "responses": rf,
            "arms_only": ra,
            "shoulder_mismatch_m": full.shoulder_mismatch_m,
            "shoulder_preload": full.shoulder_preload,
        }));
    }
    println!(
        "full pilot: {} states ({} torso, {} + {} arm coordinates), {coupling:?} coupling",
        full.ss.n_states(),
        full.n_dof[0],
        full.n_dof[1],
        full.n_dof[2]
    );
    for r in &rf {
        let unit = if r.input.starts_with("ang") {
            "rad/s^2"
        } else {
            "m/s^2"
        };
        let a = ra
            .iter()
            .find(|x| x.input == r.input && x.output == r.output);
        println!("{} [rad] <- {} [{unit}]", r.output, r.input);
        println!(
            "  {:>12} {:>14} {:>12} {:>16}",
            "freq [Hz]", "magnitude", "phase [deg]", "arms-only mag"
        );
        for (k, f) in freqs.iter().enumerate() {
            println!(
                "  {:>12} {:>14} {:>12.3} {:>16}",
                num(*f),
                num(r.magnitude[k]),
                r.phase_deg[k],
                a.map_or("-".to_string(), |a| num(a.magnitude[k]))
            );
        }
    }
    Ok(())
}

//! Sensitivity of the arms-only BDFT to the inceptor geometry (docs/arms.md
//! section 4): the collective's surge/heave and sway/heave peak ratios
//! (0.1-20 Hz) against the lever elevation (lever turned about the 50 %
//! grip) and the pivot height (whole collective moved up or down, design
//! posture recomputed), at 50 % and 90 % collective for PT, RT and FT; and
//! the cyclic's surge/sway ratios against stick length and pivot position.
//! `cargo run --release --example inceptor_geometry -- docs/figures`
//! writes `collective_elevation.png`, `collective_height.png` and prints
//! the markdown tables.
use biopilot::lti::freq_response;
use biopilot::pilot::arm::Side;
use biopilot::pilot::arms::design::design_posture;
use biopilot::pilot::arms::{bdft_arms, ArmsConfig};
use biopilot::pilot::inceptor::Cockpit;
use biopilot::pilot::muscle::Task;
use biopilot::plot::panels_plot;
use nalgebra::Vector3;

/// Peak |H| over the band of (output, input).
fn peaks(cfg: &ArmsConfig, task: Task, coll: f64, freqs: &[f64]) -> Option<[[f64; 3]; 3]> {
    let sys = bdft_arms(task, coll, cfg).ok()?;
    let fr = freq_response(&sys, freqs).ok()?;
    let mut p = [[0.0; 3]; 3];
    for (o, row) in p.iter_mut().enumerate() {
        for (i, v) in row.iter_mut().enumerate() {
            *v = (0..freqs.len())
                .map(|k| fr.value(k, o, i).norm())
                .fold(0.0, f64::max);
        }
    }
    Some(p)
}

/// The collective turned about its 50 % grip to elevation `el` (rad) at 50 %, same travel.
fn with_elevation(c: &Cockpit, el: f64) -> Cockpit {
    let mut c = c.clone();
    let a50 = c.collective_angle(0.5).unwrap_or(0.0);
    let l = c.collective_length;
    let grip = c.collective_hinge + Vector3::new(l * a50.cos(), 0.0, l * a50.sin());
    let half = 0.5 * (c.collective_angle_range.1 - c.collective_angle_range.0);
    c.collective_hinge = grip - Vector3::new(l * el.cos(), 0.0, l * el.sin());
    c.collective_angle_range = (el - half, el + half);
    c
}

const TASKS: [Task; 3] = [Task::PT, Task::RT, Task::FT];
const COLLS: [f64; 2] = [0.5, 0.9];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or("docs/figures".into()));
    std::fs::create_dir_all(&dir)?;
    let base = ArmsConfig::shipped()?;
    let freqs: Vec<f64> = (0..200)
        .map(|k| 0.1 * 200f64.powf(k as f64 / 199.0))
        .collect();
    let labels: Vec<String> = COLLS
        .iter()
        .flat_map(|c| {
            TASKS
                .iter()
                .map(move |t| format!("{} {:.0} %", t.name(), c * 100.0))
        })
        .collect();
    let ratio_rows = |cfg: &ArmsConfig| -> Vec<(f64, f64)> {
        let mut v = Vec::new();
        for c in COLLS {
            for t in TASKS {
                v.push(match peaks(cfg, t, c, &freqs) {
                    Some(p) => (p[0][0] / p[0][2], p[0][1] / p[0][2]),
                    None => (f64::NAN, f64::NAN),
                });
            }
        }
        v
    };
    let el50 = base.cockpit.collective_angle(0.5)?.to_degrees();
    // 1. Elevation about the fixed 50 % grip (the posture does not change).
    let elevations: Vec<f64> = (0..=14).map(|k| -30.0 + 3.0 * k as f64).collect();
    let mut surge = vec![Vec::new(); labels.len()];
    let mut sway = vec![Vec::new(); labels.len()];
    println!("### Collective: lever elevation at 50 % (lever turned about the 50 % grip; shipped {el50:.1} deg)\n");
    println!("| elevation at 50 % [deg] | {} |", labels.join(" | "));
    println!("|---|{}", "---|".repeat(labels.len()));
    for el in &elevations {
        let mut cfg = base.clone();
        cfg.cockpit = with_elevation(&base.cockpit, el.to_radians());
        let r = ratio_rows(&cfg);
        let cells: Vec<String> = r.iter().map(|(a, b)| format!("{a:.2} / {b:.2}")).collect();
        println!("| {el:+.0} | {} |", cells.join(" | "));
        for (k, (a, b)) in r.iter().enumerate() {
            surge[k].push(*a);
            sway[k].push(*b);
        }
    }
    panels_plot(
        &dir.join("collective_elevation.png"),
        "arms-only collective BDFT peak ratios vs lever elevation at 50 % (grip fixed)",
        "lever elevation at 50 % collective [deg]",
        &elevations,
        &labels,
        &[
            ("surge/heave peak".into(), surge),
            ("sway/heave peak".into(), sway),
        ],
    )?;
    // 2. Pivot height: the whole collective moved vertically (grip with it),
    // the design posture recomputed for the new grip.
    let shifts: Vec<f64> = (0..=8).map(|k| -0.08 + 0.02 * k as f64).collect();
    let mut surge = vec![Vec::new(); labels.len()];
    let mut sway = vec![Vec::new(); labels.len()];
    println!("\n### Collective: pivot height (collective moved vertically with its grip, elevation {el50:.1} deg, design posture recomputed)\n");
    println!("| pivot z [m] | {} |", labels.join(" | "));
    println!("|---|{}", "---|".repeat(labels.len()));
    let mut zs = Vec::new();
    for dz in &shifts {
        let mut cfg = base.clone();
        cfg.cockpit.collective_hinge.z += dz;
        let r = match design_posture(
            Side::Left,
            &cfg.paths,
            &cfg.subject,
            &cfg.cockpit,
            base.cockpit.left_design,
            1e-9,
        ) {
            Ok((q, _)) => {
                cfg.cockpit.left_design = q;
                ratio_rows(&cfg)
            }
            Err(_) => vec![(f64::NAN, f64::NAN); labels.len()],
        };
        let z = cfg.cockpit.collective_hinge.z;
        zs.push(z);
        let cells: Vec<String> = r.iter().map(|(a, b)| format!("{a:.2} / {b:.2}")).collect();
        println!("| {z:.3} | {} |", cells.join(" | "));
        for (k, (a, b)) in r.iter().enumerate() {
            surge[k].push(*a);
            sway[k].push(*b);
        }
    }
    panels_plot(
        &dir.join("collective_height.png"),
        "arms-only collective BDFT peak ratios vs pivot height (collective moved vertically)",
        "collective pivot height above the SRP [m]",
        &zs,
        &labels,
        &[
            ("surge/heave peak".into(), surge),
            ("sway/heave peak".into(), sway),
        ],
    )?;
    // 3. Cyclic: stick length and pivot x (design posture recomputed).
    println!("\n### Cyclic: stick length and pivot position (design posture recomputed)\n");
    println!("| pivot x [m] | stick [m] | task | lon: surge/sway | lat: surge/sway | heave / min(surge, sway), lon and lat |");
    println!("|---|---|---|---|---|---|");
    let c0 = &base.cockpit;
    for dx in [-0.10, 0.0, 0.10] {
        for len in [0.50, c0.cyclic_length, 0.75] {
            let mut cfg = base.clone();
            cfg.cockpit.cyclic_hinge.x += dx;
            // Same grip height: the pivot moves down when the stick is longer.
            cfg.cockpit.cyclic_hinge.z -= len - c0.cyclic_length;
            cfg.cockpit.cyclic_length = len;
            let Ok((q, _)) = design_posture(
                Side::Right,
                &cfg.paths,
                &cfg.subject,
                &cfg.cockpit,
                c0.right_design,
                1e-9,
            ) else {
                println!(
                    "| {:.2} | {len:.2} | - | unreachable | | |",
                    cfg.cockpit.cyclic_hinge.x
                );
                continue;
            };
            cfg.cockpit.right_design = q;
            for t in TASKS {
                if let Some(p) = peaks(&cfg, t, 0.5, &freqs) {
                    let (lo, la) = (p[1], p[2]);
                    println!(
                        "| {:.2} | {len:.2} | {} | {:.2} | {:.2} | {:.3}, {:.3} |",
                        cfg.cockpit.cyclic_hinge.x,
                        t.name(),
                        lo[0] / lo[1],
                        la[0] / la[1],
                        lo[2] / lo[0].min(lo[1]),
                        la[2] / la[0].min(la[1])
                    );
                }
            }
        }
    }
    eprintln!(
        "wrote {}/collective_elevation.png, collective_height.png",
        dir.display()
    );
    Ok(())
}

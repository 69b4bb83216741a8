//! The population's critical gearings as empirical CDFs, one panel per ray (log gearing
//! axis), with the current gearing, P5/P50/P95 and the fraction of pilots unstable at the
//! current gearing marked; SVG or PNG, written atomically.
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::population::Envelope;
use crate::model_file::write_atomic;

const FONT: &str = "sans-serif";
const PANEL_W: u32 = 420;
const PANEL_H: u32 = 300;

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing the population plot: {e}")
}

/// Checks the file name: true for .png, false for .svg.
pub fn check_path(path: &Path) -> Result<bool> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("svg") => Ok(false),
        Some("png") => Ok(true),
        _ => bail!("{}: the plot is written as .svg or .png", path.display()),
    }
}

/// `current[i]` is the current ray parameter of `env.rays[i]` (1 for the scaled rays).
pub fn population_plot(path: &Path, env: &Envelope, current: &[f64], title: &str) -> Result<()> {
    let png = check_path(path)?;
    let rays: Vec<_> = env.rays.iter().filter(|r| r.n > 0).collect();
    if rays.is_empty() {
        bail!("no member has a critical gearing: nothing to plot");
    }
    let cols = 2.min(rays.len()) as u32;
    let rows = rays.len().div_ceil(2) as u32;
    let size = (cols * PANEL_W, 50 + rows * PANEL_H);
    let cur: Vec<f64> = env
        .rays
        .iter()
        .zip(current)
        .filter(|(r, _)| r.n > 0)
        .map(|(_, c)| *c)
        .collect();
    let guarded = |f: &mut dyn FnMut() -> Result<()>| -> Result<()> {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
            .map_err(|_| anyhow!("population plot rendering panicked (font or backend failure)"))?
    };
    if png {
        let name = path.file_name().context("no file name")?.to_string_lossy();
        let tmp = path.with_file_name(format!(".{name}.tmp-{}.png", std::process::id()));
        let r = guarded(&mut || {
            let root = BitMapBackend::new(&tmp, size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            draw(&root, &rays, &cur, env, title, cols)?;
            root.present().map_err(err)
        })
        .and_then(|()| {
            std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
        });
        if r.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        return r;
    }
    let mut svg = String::new();
    guarded(&mut || {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        draw(&root, &rays, &cur, env, title, cols)?;
        root.present().map_err(err)
    })?;
    write_atomic(path, svg.as_bytes()).with_context(|| format!("cannot write {}", path.display()))
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rays: &[&super::population::RayEnvelope],
    current: &[f64],
    env: &Envelope,
    title: &str,
    cols: u32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (top, body) = root.split_vertically(50);
    top.draw(&Text::new(
        format!(
            "{title}: {} pilots, {:.0} % with a PAO mode at the gearing",
            env.analysed,
            100.0 * env.fraction_pao
        ),
        (10, 15),
        (FONT, 18).into_font(),
    ))
    .map_err(err)?;
    let rows = rays.len().div_ceil(cols as usize);
    let panels = body.split_evenly((rows, cols as usize));
    for ((ray, cur), area) in rays.iter().zip(current).zip(panels.iter()) {
        let g = &ray.critical_gearings;
        let lo = g[0].min(*cur).max(1e-3) / 1.5;
        let hi = g[g.len() - 1].max(*cur) * 1.5;
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!(
                    "{}: P5 {:.3}, P50 {:.3}, P95 {:.3}; {:.0} % unstable",
                    ray.ray,
                    ray.p5.unwrap_or(f64::NAN),
                    ray.p50.unwrap_or(f64::NAN),
                    ray.p95.unwrap_or(f64::NAN),
                    100.0 * ray.fraction_unstable
                ),
                (FONT, 14).into_font(),
            )
            .margin(8)
            .x_label_area_size(34)
            .y_label_area_size(44)
            .build_cartesian_2d((lo..hi).log_scale(), 0.0..1.0)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("critical gearing (ray parameter)")
            .y_desc("fraction of pilots")
            .label_style((FONT, 12).into_font())
            .draw()
            .map_err(err)?;
        let n = g.len() as f64;
        // Empirical CDF as a staircase.
        let mut pts = vec![(lo, 0.0)];
        for (i, x) in g.iter().enumerate() {
            pts.push((*x, i as f64 / n));
            pts.push((*x, (i + 1) as f64 / n));
        }
        pts.push((hi, 1.0));
        chart
            .draw_series(LineSeries::new(pts, BLUE.stroke_width(2)))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                vec![(*cur, 0.0), (*cur, 1.0)],
                RED.stroke_width(2),
            ))
            .map_err(err)?;
        for p in [ray.p5, ray.p50, ray.p95].into_iter().flatten() {
            chart
                .draw_series(LineSeries::new(
                    vec![(p, 0.0), (p, 0.04)],
                    BLACK.stroke_width(2),
                ))
                .map_err(err)?;
        }
    }
    Ok(())
}

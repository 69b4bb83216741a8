//! Drawing of [`RotorFrames`] as an SVG (paper Figure 7): one column per frame with the
//! rotor seen from the side (body x forward to the right, height along the shaft up) and
//! from above (body y right, x forward up), every blade drawn from the hub through its
//! hinge to its tip at the simulated azimuth, flap and lag (perturbations from the cycle
//! means multiplied by the stated factor), and below the coning against time over the
//! drawn cycle with the frame instants marked.
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::rotor_frames::{BladePose, RotorFrames};
use crate::model_file::write_atomic;

const FONT: &str = "sans-serif";
const COLUMN_W: u32 = 250;
/// Side-view height; the top view below gets COLUMN_W - 4 so that its plotting area is
/// square (4 px margins, 34 px y labels, 30 px x labels): angles between blades are true.
const SIDE_H: u32 = 190;
const BLADE_COLOURS: [RGBColor; 6] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
];

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing the rotor frames: {e}")
}

/// Writes the frames to `path` (.svg, or .png) with flap and lag perturbations times
/// `exaggeration`. Written atomically (rendered, then renamed over the target).
pub fn rotor_frames_svg(
    path: &Path,
    rf: &RotorFrames,
    exaggeration: f64,
    title: &str,
) -> Result<()> {
    let png = check_request(path, exaggeration)?;
    if rf.frames.is_empty() || rf.cycle.len() < 2 {
        bail!("no frames to draw");
    }
    let n = rf.frames.len() as u32;
    let size = (60 + n * COLUMN_W, 40 + SIDE_H + COLUMN_W - 4 + 210);
    let guarded = |f: &mut dyn FnMut() -> Result<()>| -> Result<()> {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
            .map_err(|_| anyhow!("rotor frames rendering panicked (font or backend failure)"))?
    };
    if png {
        let name = path.file_name().context("no file name")?.to_string_lossy();
        let tmp = path.with_file_name(format!(".{name}.tmp-{}.png", std::process::id()));
        let r = guarded(&mut || {
            let root = BitMapBackend::new(&tmp, size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            draw(&root, rf, exaggeration, title)?;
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
        draw(&root, rf, exaggeration, title)?;
        root.present().map_err(err)
    })?;
    write_atomic(path, svg.as_bytes()).with_context(|| format!("cannot write {}", path.display()))
}

/// Checks the file name (.svg or .png; returns true for .png) and the exaggeration, so that
/// a caller can refuse before simulating.
pub fn check_request(path: &Path, exaggeration: f64) -> Result<bool> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let png = match ext.as_deref() {
        Some("svg") => false,
        Some("png") => true,
        _ => bail!(
            "{}: the rotor frames are written as .svg (or .png)",
            path.display()
        ),
    };
    if !(exaggeration.is_finite() && (1.0..=100.0).contains(&exaggeration)) {
        bail!("exaggeration {exaggeration}: must be in [1, 100]");
    }
    Ok(png)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rf: &RotorFrames,
    k: f64,
    title: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let g = &rf.geometry;
    let poses: Vec<Vec<BladePose>> = rf
        .frames
        .iter()
        .map(|f| f.blades.iter().map(|b| rf.exaggerated(b, k)).collect())
        .collect();
    // Height along the shaft (up) and the in-plane coordinates, body axes.
    let up = |p: [f64; 3]| p[0] * g.k[0] + p[1] * g.k[1] + p[2] * g.k[2];
    let heights: Vec<f64> = poses.iter().flatten().map(|b| up(g.tip(b))).collect();
    let (h_lo, h_hi) = heights
        .iter()
        .fold((0.0f64, 0.0f64), |(lo, hi), h| (lo.min(*h), hi.max(*h)));
    let pad = 0.15 * (h_hi - h_lo).max(0.2);
    let (h_lo, h_hi) = (h_lo - pad, h_hi + pad);
    let r = g.radius * 1.08;

    let subtitle = format!(
        "{title}: collective gearing {:.3} x nominal, limit cycle {:.2} Hz",
        rf.gearing[0],
        1.0 / rf.period_s,
    );
    let strip_caption = format!(
        "coning {:.2} +- {:.2} deg over the drawn cycle ({:.3} s; markers: frames){}; flap and lag about their cycle means x {k}",
        rf.coning_mean.to_degrees(),
        rf.coning_amplitude.to_degrees(),
        rf.period_s,
        if rf.saturated { "; collective on its travel limits" } else { "" },
    );
    let body = root
        .titled(&subtitle, (FONT, 16).into_font())
        .map_err(err)?;
    let (frames_area, strip) = body.split_vertically(SIDE_H + COLUMN_W - 4);
    let columns = frames_area
        .margin(0, 0, 30, 30)
        .split_evenly((1, rf.frames.len()));
    for ((col, f), pose) in columns.iter().zip(&rf.frames).zip(&poses) {
        let (side, top) = col.split_vertically(SIDE_H);
        let caption = format!(
            "t {:.3} s, {:.0} deg, coning {:.2} deg",
            f.t,
            360.0 * f.phase,
            f.coning.to_degrees()
        );
        let mut c = ChartBuilder::on(&side)
            .caption(caption, (FONT, 12))
            .margin(4)
            .x_label_area_size(30)
            .y_label_area_size(34)
            .build_cartesian_2d(-r..r, h_lo..h_hi)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc("x fwd [m]")
            .y_desc("height [m]")
            .x_labels(5)
            .y_labels(5)
            .label_style((FONT, 10))
            .light_line_style(TRANSPARENT)
            .draw()
            .map_err(err)?;
        for (i, b) in pose.iter().enumerate() {
            let (h, t) = (g.hinge(b.azimuth), g.tip(b));
            let col = BLADE_COLOURS[i % BLADE_COLOURS.len()];
            c.draw_series(LineSeries::new(
                [(0.0, 0.0), (h[0], up(h)), (t[0], up(t))],
                col.stroke_width(2),
            ))
            .map_err(err)?;
        }
        let mut c = ChartBuilder::on(&top)
            .margin(4)
            .x_label_area_size(30)
            .y_label_area_size(34)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc("y right [m]")
            .y_desc("x fwd [m]")
            .x_labels(5)
            .y_labels(5)
            .label_style((FONT, 10))
            .light_line_style(TRANSPARENT)
            .draw()
            .map_err(err)?;
        for (i, b) in pose.iter().enumerate() {
            let (h, t) = (g.hinge(b.azimuth), g.tip(b));
            let col = BLADE_COLOURS[i % BLADE_COLOURS.len()];
            c.draw_series(LineSeries::new(
                [(0.0, 0.0), (h[1], h[0]), (t[1], t[0])],
                col.stroke_width(2),
            ))
            .map_err(err)?;
        }
    }
    let t0 = rf.cycle[0].t;
    let t1 = rf.cycle[rf.cycle.len() - 1].t;
    let deg: Vec<(f64, f64)> = rf
        .cycle
        .iter()
        .map(|p| (p.t, p.coning.to_degrees()))
        .collect();
    let (lo, hi) = deg
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    let pad = 0.1 * (hi - lo).max(1e-3);
    let mut c = ChartBuilder::on(&strip.margin(5, 10, 30, 30))
        .caption(strip_caption, (FONT, 13))
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(t0..t1.max(t0 + 1e-6), (lo - pad)..(hi + pad))
        .map_err(err)?;
    c.configure_mesh()
        .x_desc("time [s]")
        .y_desc("coning [deg]")
        .label_style((FONT, 11))
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(err)?;
    c.draw_series(LineSeries::new(deg, BLACK.stroke_width(2)))
        .map_err(err)?;
    c.draw_series(
        rf.frames
            .iter()
            .map(|f| Circle::new((f.t, f.coning.to_degrees()), 5, BLADE_COLOURS[0].filled())),
    )
    .map_err(err)?;
    Ok(())
}

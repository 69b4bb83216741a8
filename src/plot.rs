//! Figures: Bode plots and time histories, written as SVG or PNG (chosen by the file
//! extension) with plotters.
//!
//! Every figure is written atomically (rendered completely, then renamed over the target),
//! so a reader never sees a half-written file. The legend sits in its own column to the
//! right of the axes, sized from the measured label widths, so it never hides a curve.
//! Text needs a system font ("sans-serif" through fontconfig, e.g. DejaVu Sans); when none
//! can be loaded the functions return an error rather than panic.
use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use plotters::coord::ranged1d::{
    AsRangedCoord, KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter,
};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::model_file::write_atomic;

/// One frequency-response curve: |G| (linear, in the channel's output/input units) and
/// phase in degrees, one value per frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct BodeCurve {
    pub label: String,
    pub magnitude: Vec<f64>,
    pub phase_deg: Vec<f64>,
}

/// One named time history, one value per time sample.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries {
    pub label: String,
    pub values: Vec<f64>,
}

/// Bode plot: magnitude in dB (20·log10|G|) above, phase in degrees below, against
/// frequency in Hz (log axis when `log_x`). Zero magnitudes (−∞ dB) break the curve.
/// The format follows the extension of `path`: `.svg` or `.png`.
pub fn bode_plot(
    path: &Path,
    title: &str,
    freqs_hz: &[f64],
    curves: &[BodeCurve],
    log_x: bool,
) -> Result<()> {
    let format = Format::of(path)?;
    check_axis("frequency", freqs_hz, log_x)?;
    if curves.is_empty() {
        bail!("bode plot '{title}': no curves to draw");
    }
    let mut mags = Vec::with_capacity(curves.len());
    let mut phases = Vec::with_capacity(curves.len());
    for c in curves {
        check_series(&c.label, "magnitude", &c.magnitude, freqs_hz.len())?;
        check_series(&c.label, "phase", &c.phase_deg, freqs_hz.len())?;
        if let Some(k) = c.magnitude.iter().position(|m| *m < 0.0) {
            bail!("curve '{}': magnitude[{k}] is negative", c.label);
        }
        let db: Vec<f64> = c.magnitude.iter().map(|m| 20.0 * m.log10()).collect();
        mags.push(segments(freqs_hz, &db));
        phases.push(segments(freqs_hz, &c.phase_deg));
    }
    let labels: Vec<&str> = curves.iter().map(|c| c.label.as_str()).collect();
    let fig = Figure {
        title,
        labels: &labels,
        x_desc: "Frequency [Hz]",
        x: freqs_hz,
        log_x,
        panels: vec![
            Panel {
                y_desc: "Magnitude 20·log10|G| [dB]",
                lines: mags,
                y_ticks: None,
            },
            Panel {
                y_desc: "Phase [deg]",
                y_ticks: Some(phase_ticks(&phases)),
                lines: phases,
            },
        ],
        height: 780,
    };
    save(path, format, &fig)
}

/// Time histories on one axis against time in seconds; `y_label` names the quantity
/// and its unit, e.g. "Seat acceleration [m/s^2]".
pub fn time_plot(
    path: &Path,
    title: &str,
    t_s: &[f64],
    series: &[TimeSeries],
    y_label: &str,
) -> Result<()> {
    let format = Format::of(path)?;
    check_axis("time", t_s, false)?;
    if series.is_empty() {
        bail!("time plot '{title}': no series to draw");
    }
    let mut lines = Vec::with_capacity(series.len());
    for s in series {
        check_series(&s.label, "values", &s.values, t_s.len())?;
        lines.push(segments(t_s, &s.values));
    }
    let labels: Vec<&str> = series.iter().map(|s| s.label.as_str()).collect();
    let fig = Figure {
        title,
        labels: &labels,
        x_desc: "Time [s]",
        x: t_s,
        log_x: false,
        panels: vec![Panel {
            y_desc: y_label,
            lines,
            y_ticks: None,
        }],
        height: 500,
    };
    save(path, format, &fig)
}

/// Stacked panels sharing one x axis (linear), each with one curve per label: e.g. the
/// time histories of several runs, or a root locus against gearing. `panels` holds, per
/// panel, its y description and one value vector per label.
pub fn panels_plot(
    path: &Path,
    title: &str,
    x_desc: &str,
    x: &[f64],
    labels: &[String],
    panels: &[(String, Vec<Vec<f64>>)],
) -> Result<()> {
    let format = Format::of(path)?;
    check_axis(x_desc, x, false)?;
    if panels.is_empty() || labels.is_empty() {
        bail!("plot '{title}': no panels or no curves to draw");
    }
    let mut out = Vec::with_capacity(panels.len());
    for (desc, series) in panels {
        if series.len() != labels.len() {
            bail!(
                "plot '{title}', panel '{desc}': {} curves for {} labels",
                series.len(),
                labels.len()
            );
        }
        let mut lines = Vec::with_capacity(series.len());
        for (l, v) in labels.iter().zip(series) {
            check_series(l, desc, v, x.len())?;
            lines.push(segments(x, v));
        }
        out.push(Panel {
            y_desc: desc,
            lines,
            y_ticks: None,
        });
    }
    let label_refs: Vec<&str> = labels.iter().map(|s| s.as_str()).collect();
    let height = 120 + 260 * out.len() as u32;
    let fig = Figure {
        title,
        labels: &label_refs,
        x_desc,
        x,
        log_x: false,
        panels: out,
        height,
    };
    save(path, format, &fig)
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    Svg,
    Png,
}

impl Format {
    fn of(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            other => bail!(
                "{}: unsupported figure format {:?}; use a .svg or .png file name",
                path.display(),
                other.unwrap_or("(no extension)")
            ),
        }
    }
}

fn check_axis(what: &str, x: &[f64], log: bool) -> Result<()> {
    if x.len() < 2 {
        bail!("{what} axis needs at least 2 samples, got {}", x.len());
    }
    for (k, v) in x.iter().enumerate() {
        if !v.is_finite() {
            bail!("{what}[{k}] is {v}: axis values must be finite");
        }
        if log && *v <= 0.0 {
            bail!("{what}[{k}] = {v}: a logarithmic axis needs positive values");
        }
        if k > 0 && *v < x[k - 1] {
            bail!(
                "{what} axis must be non-decreasing: [{k}] = {v} after {}",
                x[k - 1]
            );
        }
    }
    if x[x.len() - 1] <= x[0] {
        bail!(
            "{what} axis spans no range ({} to {})",
            x[0],
            x[x.len() - 1]
        );
    }
    Ok(())
}

fn check_series(label: &str, what: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        bail!(
            "curve '{label}': {what} has {} values for {n} axis samples",
            v.len()
        );
    }
    if let Some(k) = v.iter().position(|x| x.is_nan() || x.is_infinite()) {
        bail!("curve '{label}': {what}[{k}] is {} (must be finite)", v[k]);
    }
    Ok(())
}

/// Splits (x, y) into runs of finite y (the dB of a zero magnitude is −∞).
fn segments(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let (mut out, mut run) = (Vec::new(), Vec::new());
    for (&a, &b) in x.iter().zip(y) {
        if b.is_finite() {
            run.push((a, b));
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// Short tick text: plain decimals trimmed of trailing zeros, scientific outside
/// [1e-3, 1e5) (1e-4, 2.5e6).
fn tick_label(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.3e}");
        let (mant, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mant = mant.trim_end_matches('0').trim_end_matches('.');
        return format!("{mant}e{exp}");
    }
    let s = format!("{v:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Phase ticks on multiples of 45°·2^k, at most 9 of them.
fn phase_ticks(lines: &[Vec<Vec<(f64, f64)>>]) -> Vec<f64> {
    let (lo, hi) = y_extent(lines);
    let mut step = 45.0;
    while (hi - lo) / step > 8.0 {
        step *= 2.0;
    }
    let (a, b) = ((lo / step).floor() as i64, (hi / step).ceil() as i64);
    let (a, b) = if a == b { (a - 1, b + 1) } else { (a, b) };
    (a..=b).map(|k| k as f64 * step).collect()
}

fn y_extent(lines: &[Vec<Vec<(f64, f64)>>]) -> (f64, f64) {
    let ys = lines.iter().flatten().flatten().map(|p| p.1);
    let lo = ys.clone().fold(f64::INFINITY, f64::min);
    let hi = ys.fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() {
        (lo, hi)
    } else {
        (-1.0, 1.0)
    }
}

/// Padded y range; a flat curve gets ±1 (or ±5 % of its level).
fn y_range(lines: &[Vec<Vec<(f64, f64)>>]) -> Range<f64> {
    let (lo, hi) = y_extent(lines);
    let pad = if hi - lo > 0.0 {
        0.05 * (hi - lo)
    } else {
        (0.05 * lo.abs()).max(1.0)
    };
    (lo - pad)..(hi + pad)
}

/// A linear axis with ticks exactly at given values (the phase multiples of 45°),
/// labelled without decimals.
struct TickedAxis {
    inner: RangedCoordf64,
    ticks: Vec<f64>,
}

impl Ranged for TickedAxis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }
    fn key_points<H: KeyPointHint>(&self, _hint: H) -> Vec<f64> {
        self.ticks.clone()
    }
    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
}

impl ValueFormatter<f64> for TickedAxis {
    fn format(value: &f64) -> String {
        format!("{value:.0}")
    }
}

struct Panel<'a> {
    y_desc: &'a str,
    /// Per curve, its finite runs of points.
    lines: Vec<Vec<Vec<(f64, f64)>>>,
    y_ticks: Option<Vec<f64>>,
}

struct Figure<'a> {
    title: &'a str,
    labels: &'a [&'a str],
    x_desc: &'a str,
    x: &'a [f64],
    log_x: bool,
    panels: Vec<Panel<'a>>,
    height: u32,
}

/// Tableau 10: distinguishable, and readable in greyscale order.
const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

const FONT: &str = "sans-serif";
const PLOT_WIDTH: u32 = 960;

fn draw_err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("drawing failed: {e}")
}

impl Figure<'_> {
    /// Legend column width from the measured label widths (needs the font).
    fn legend_width(&self) -> Result<u32> {
        let font: TextStyle = (FONT, 16).into();
        let mut w = 0u32;
        for l in self.labels {
            let (tw, _) = font.font.box_size(l).map_err(|e| {
                anyhow!("cannot measure text with font '{FONT}' (is a system font installed?): {e}")
            })?;
            w = w.max(tw);
        }
        Ok(w + 70)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).map_err(draw_err)?;
        let body = root.titled(self.title, (FONT, 22)).map_err(draw_err)?;
        let (plots, legend) = body.split_horizontally(PLOT_WIDTH);
        self.draw_legend(&legend)?;
        let n = self.panels.len() as u32;
        let h = plots.dim_in_pixel().1 / n;
        let mut rest = plots;
        for (i, p) in self.panels.iter().enumerate() {
            let (area, below) = rest.split_vertically(h);
            rest = below;
            let last = i + 1 == self.panels.len();
            let (x0, x1) = (self.x[0], self.x[self.x.len() - 1]);
            if self.log_x {
                self.draw_panel(&area, (x0..x1).log_scale(), p, last)?;
            } else {
                self.draw_panel(&area, x0..x1, p, last)?;
            }
        }
        Ok(())
    }

    fn draw_panel<DB, X>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: X,
        panel: &Panel,
        show_x_desc: bool,
    ) -> Result<()>
    where
        DB: DrawingBackend,
        X: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
    {
        match &panel.y_ticks {
            Some(t) => {
                let y = TickedAxis {
                    inner: (t[0]..t[t.len() - 1]).into(),
                    ticks: t.clone(),
                };
                self.draw_chart(area, x, y, panel, show_x_desc)
            }
            None => self.draw_chart(area, x, y_range(&panel.lines), panel, show_x_desc),
        }
    }

    fn draw_chart<DB, X, Y>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: X,
        y: Y,
        panel: &Panel,
        show_x_desc: bool,
    ) -> Result<()>
    where
        DB: DrawingBackend,
        X: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y: AsRangedCoord<Value = f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(if show_x_desc { 48 } else { 30 })
            .y_label_area_size(78)
            .build_cartesian_2d(x, y)
            .map_err(draw_err)?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(panel.y_desc)
            .label_style((FONT, 14))
            .x_label_formatter(&|v| tick_label(*v))
            .y_label_formatter(&|v| tick_label(*v));
        if show_x_desc {
            mesh.x_desc(self.x_desc);
        }
        mesh.draw().map_err(draw_err)?;
        for (i, curve) in panel.lines.iter().enumerate() {
            let style = COLORS[i % COLORS.len()].stroke_width(2);
            for run in curve {
                chart
                    .draw_series(LineSeries::new(run.iter().copied(), style))
                    .map_err(draw_err)?;
            }
        }
        Ok(())
    }

    fn draw_legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let font = (FONT, 16).into_font().color(&BLACK);
        for (i, label) in self.labels.iter().enumerate() {
            let y = 24 + 26 * i as i32;
            let color = COLORS[i % COLORS.len()];
            area.draw(&PathElement::new(
                vec![(10, y + 8), (40, y + 8)],
                color.stroke_width(3),
            ))
            .map_err(draw_err)?;
            area.draw(&Text::new(label.to_string(), (48, y), font.clone()))
                .map_err(draw_err)?;
        }
        Ok(())
    }
}

/// Renders `fig` completely, then moves it into place.
fn save(path: &Path, format: Format, fig: &Figure) -> Result<()> {
    let size = (PLOT_WIDTH + fig.legend_width()?, fig.height);
    // plotters should report font failures as errors; a panic inside it must not abort
    // the caller either.
    let guarded = |f: &mut dyn FnMut() -> Result<()>| -> Result<()> {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
            .map_err(|_| anyhow!("plot rendering panicked (font or backend failure)"))?
    };
    match format {
        Format::Svg => {
            let mut svg = String::new();
            guarded(&mut || {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                fig.draw(&root)?;
                root.present().map_err(draw_err)
            })?;
            write_atomic(path, svg.as_bytes())
                .with_context(|| format!("cannot write {}", path.display()))
        }
        Format::Png => {
            // The bitmap encoder picks the format from the extension: keep .png on the
            // temporary name, in the target's directory so the rename is atomic.
            let tmp = temp_sibling(path)?;
            let result = guarded(&mut || {
                let root = BitMapBackend::new(&tmp, size).into_drawing_area();
                fig.draw(&root)?;
                root.present().map_err(draw_err)
            })
            .and_then(|()| {
                std::fs::File::open(&tmp)
                    .and_then(|f| f.sync_all())
                    .and_then(|()| std::fs::rename(&tmp, path))
                    .with_context(|| format!("cannot write {}", path.display()))
            });
            if result.is_err() {
                let _ = std::fs::remove_file(&tmp);
            }
            result
        }
    }
}

fn temp_sibling(path: &Path) -> Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| anyhow!("{}: path has no file name", path.display()))?;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Ok(dir.join(format!(
        ".{}.tmp-{}.png",
        name.to_string_lossy(),
        std::process::id()
    )))
}

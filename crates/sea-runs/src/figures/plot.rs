//! The plotting toolkit every figure of the project is drawn with: one or more subplot
//! rows on a shared x axis (time, or frequency on a log axis), curves downsampled to
//! [`MAX_POINTS`] with their extremes kept ([`downsample`]), saturation intervals shaded,
//! a caption and a legend per row, drawn supersampled and averaged down.
//!
//! Layout: [`WIDTH`] pixels wide, one subplot row of [`ROW_HEIGHT`] pixels per panel under
//! a title strip, the x label under the last row ([`figure_size`]).
//!
//! Text is drawn with a TrueType font read at run time ([`font_path`]: `$SEA_FIGURE_FONT`,
//! else DejaVu Sans or Liberation Sans at their usual places). When none can be read, the
//! figures are still written, with curves, grid, shading and frames but without any text,
//! so that a machine without fonts still gets its figures; [`font_path`] tells which case
//! applies.

use super::envelope::downsample;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Width of every figure \[px\].
pub const WIDTH: u32 = 1200;
/// Height of one subplot row of a run figure \[px\].
pub const ROW_HEIGHT: u32 = 300;
/// Height of the title strip [px].
pub(crate) const TITLE_HEIGHT: u32 = 50;
/// Extra height under the last row for the time axis label [px].
const BOTTOM_HEIGHT: u32 = 25;
/// Height of the plot of an [`overlay`] figure (without title and time label) [px].
const OVERLAY_PLOT_HEIGHT: u32 = 500;
/// Most points drawn per series.
pub const MAX_POINTS: usize = 4000;

/// The family name under which the run-time font is registered with plotters.
const FONT_FAMILY: &str = "sea-figures-sans";
/// A family name never registered: any text drawn with it fails, which the tests use to
/// prove that the figures without a font draw no text.
#[cfg(test)]
pub(crate) const NO_FONT_FAMILY: &str = "sea-figures-no-font";

/// Where the TrueType font is looked for, after `$SEA_FIGURE_FONT`.
const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/local/share/fonts/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation-sans/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Series whose x and y have different lengths, or an overlay without series.
    #[error("figure '{path}': {reason}")]
    InvalidSeries {
        /// The figure.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The output directory could not be created.
    #[error("cannot create the figure directory '{path}': {source}")]
    Directory {
        /// The directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Drawing or encoding the PNG failed (also: the file could not be written).
    #[error("cannot draw figure '{path}': {reason}")]
    Draw {
        /// The figure.
        path: PathBuf,
        /// The plotters error.
        reason: String,
    },
}

/// The font used for the figures' text, read and registered once per process; `None` when
/// none could be read, in which case figures are drawn without text.
pub fn font_path() -> Option<&'static Path> {
    static FONT: OnceLock<Option<PathBuf>> = OnceLock::new();
    FONT.get_or_init(|| {
        let from_env = std::env::var_os("SEA_FIGURE_FONT").map(PathBuf::from);
        from_env
            .into_iter()
            .chain(FONT_CANDIDATES.iter().map(PathBuf::from))
            .find(|path| {
                let Ok(bytes) = std::fs::read(path) else {
                    return false;
                };
                // plotters keeps fonts for the life of the process: leak the bytes once.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, bytes).is_ok()
            })
    })
    .as_deref()
}

/// Size in pixels of a run figure with `rows` subplot rows.
pub fn figure_size(rows: usize) -> (u32, u32) {
    (
        WIDTH,
        TITLE_HEIGHT + ROW_HEIGHT * rows.max(1) as u32 + BOTTOM_HEIGHT,
    )
}

/// Size in pixels of an [`overlay`] figure.
pub fn overlay_size() -> (u32, u32) {
    (WIDTH, TITLE_HEIGHT + OVERLAY_PLOT_HEIGHT + BOTTOM_HEIGHT)
}

/// The x axis of a figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum XAxis {
    /// Time [s], linear.
    Time,
    /// Frequency [Hz] on a logarithmic axis (the series' x values are drawn at log10 f).
    LogFrequency,
}

impl XAxis {
    fn label(self) -> &'static str {
        match self {
            XAxis::Time => "time [s]",
            XAxis::LogFrequency => "frequency [Hz]",
        }
    }
}

/// One curve of a subplot.
pub(crate) struct Line {
    pub(crate) label: String,
    pub(crate) points: Vec<(f64, f64)>,
    pub(crate) color: RGBColor,
    /// Stroke width in pixels of the supersampled drawing ([`SCALE`] per final pixel).
    pub(crate) width: u32,
}

/// One subplot row.
pub(crate) struct Panel {
    pub(crate) caption: String,
    pub(crate) y_label: String,
    pub(crate) lines: Vec<Line>,
    /// Time intervals to shade, and the legend label for them.
    pub(crate) shading: Vec<(f64, f64)>,
    pub(crate) shading_label: String,
    /// Start the y axis at 0 (magnitudes).
    pub(crate) y_from_zero: bool,
}

/// What a figure draws its text with.
#[derive(Clone, Copy)]
pub(crate) struct Style {
    /// Draw any text at all.
    pub(crate) text: bool,
    pub(crate) family: &'static str,
}

impl Style {
    pub(crate) fn current() -> Self {
        Self {
            text: font_path().is_some(),
            family: FONT_FAMILY,
        }
    }

    /// The font at `size` pixels of the final figure.
    pub(crate) fn font(&self, size: u32) -> TextStyle<'static> {
        TextStyle::from((self.family, px(size)).into_font()).color(&BLACK)
    }
}

/// The tab10 palette.
pub(crate) const PALETTE: [RGBColor; 10] = [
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
pub(crate) const BLUE: RGBColor = PALETTE[0];
pub(crate) const ORANGE: RGBColor = PALETTE[1];
pub(crate) const RED: RGBColor = PALETTE[3];

/// The time intervals where a saturation flag is set (> 0.5), closed as the samples
/// arrive: each from its first sample to the next sample after its last, intervals
/// closer than the merge gap merged.
#[derive(Clone, Debug, Default)]
pub(crate) struct IntervalBuilder {
    intervals: Vec<(f64, f64)>,
    start: Option<f64>,
    last_time: f64,
}

impl IntervalBuilder {
    fn close(&mut self, t1: f64, merge_gap: f64) {
        if let Some(t0) = self.start.take() {
            match self.intervals.last_mut() {
                Some(last) if t0 - last.1 <= merge_gap => last.1 = t1,
                _ => self.intervals.push((t0, t1)),
            }
        }
    }

    pub(crate) fn push(&mut self, t: f64, saturated: f64, merge_gap: f64) {
        let on = saturated > 0.5;
        match (self.start, on) {
            (None, true) => self.start = Some(t),
            (Some(_), false) => self.close(t, merge_gap),
            _ => {}
        }
        self.last_time = t;
    }

    pub(crate) fn finish(mut self, merge_gap: f64) -> Vec<(f64, f64)> {
        let t = self.last_time;
        self.close(t, merge_gap);
        self.intervals
    }
}

/// One subplot of a [`stacked`] figure: curves `(label, x = time [s], y)` on one axis,
/// and optionally the time intervals in which `saturated` (0/1 per sample of `time`) is
/// set, shaded and labelled "saturated".
#[derive(Clone, Copy, Debug)]
pub struct PanelSpec<'a> {
    /// Shown at the top left of the subplot ("(a) motor torque", say).
    pub caption: &'a str,
    /// The y-axis label.
    pub y_label: &'a str,
    /// The curves.
    pub series: &'a [(&'a str, &'a [f64], &'a [f64])],
    /// `(time, saturated)` to shade, or `None`.
    pub saturation: Option<(&'a [f64], &'a [f64])>,
}

/// Writes one figure at `path` with all `series` (label, x = time \[s\], y) on one axis,
/// labelled `y_label`, in the colours and style of the run figures: for comparing runs
/// (ideal / SEA high / SEA low / damped, say).
pub fn overlay(
    path: &Path,
    title: &str,
    y_label: &str,
    series: &[(&str, &[f64], &[f64])],
) -> Result<(), FigureError> {
    overlay_styled(path, title, y_label, series, Style::current())
}

pub(crate) fn overlay_styled(
    path: &Path,
    title: &str,
    y_label: &str,
    series: &[(&str, &[f64], &[f64])],
    style: Style,
) -> Result<(), FigureError> {
    let panel = PanelSpec {
        caption: "",
        y_label,
        series,
        saturation: None,
    };
    stacked_styled(
        path,
        title,
        &[panel],
        OVERLAY_PLOT_HEIGHT,
        style,
        XAxis::Time,
    )
}

/// Writes one figure at `path` with `panels` stacked on one time axis, one row of
/// [`ROW_HEIGHT`] pixels each: e.g. a paper figure with parts (a) and (b).
pub fn stacked(path: &Path, title: &str, panels: &[PanelSpec]) -> Result<(), FigureError> {
    stacked_styled(
        path,
        title,
        panels,
        ROW_HEIGHT,
        Style::current(),
        XAxis::Time,
    )
}

/// Writes one figure at `path` with `panels` stacked on one logarithmic frequency axis:
/// each series is `(label, x = frequency [Hz], y)` (points at f ≤ 0 are left out), e.g. a
/// Bode diagram with the magnitude in one panel and the phase in the next.
pub fn frequency_panels(path: &Path, title: &str, panels: &[PanelSpec]) -> Result<(), FigureError> {
    stacked_styled(
        path,
        title,
        panels,
        ROW_HEIGHT,
        Style::current(),
        XAxis::LogFrequency,
    )
}

fn stacked_styled(
    path: &Path,
    title: &str,
    specs: &[PanelSpec],
    row_height: u32,
    style: Style,
    axis: XAxis,
) -> Result<(), FigureError> {
    if specs.is_empty() || specs.iter().any(|p| p.series.is_empty()) {
        return Err(FigureError::InvalidSeries {
            path: path.to_path_buf(),
            reason: "no series to draw".into(),
        });
    }
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut panels = Vec::with_capacity(specs.len());
    for spec in specs {
        let mut lines = Vec::new();
        for (k, (label, x, y)) in spec.series.iter().enumerate() {
            if x.len() != y.len() {
                return Err(FigureError::InvalidSeries {
                    path: path.to_path_buf(),
                    reason: format!(
                        "series '{label}' has {} x values and {} y values",
                        x.len(),
                        y.len()
                    ),
                });
            }
            let (x, y): (Vec<f64>, Vec<f64>) = match axis {
                XAxis::Time => (x.to_vec(), y.to_vec()),
                XAxis::LogFrequency => x
                    .iter()
                    .zip(y.iter())
                    .filter(|(f, _)| **f > 0.0)
                    .map(|(f, v)| (f.log10(), *v))
                    .unzip(),
            };
            let (a, b) = time_range(&x);
            if !x.is_empty() {
                x0 = x0.min(a);
                x1 = x1.max(b);
            }
            lines.push(line(&x, &y, label, PALETTE[k % PALETTE.len()], 4));
        }
        panels.push((spec, lines));
    }
    let x_range = if x0 < x1 { (x0, x1) } else { time_range(&[]) };
    let merge_gap = (x_range.1 - x_range.0) / f64::from(WIDTH);
    let panels: Vec<Panel> = panels
        .into_iter()
        .map(|(spec, lines)| Panel {
            caption: spec.caption.to_string(),
            y_label: spec.y_label.to_string(),
            lines,
            shading: spec
                .saturation
                .map(|(t, s)| saturation_intervals(t, s, merge_gap))
                .unwrap_or_default(),
            shading_label: if spec.saturation.is_some() {
                "saturated".into()
            } else {
                String::new()
            },
            y_from_zero: false,
        })
        .collect();
    draw_figure(path, title, x_range, &panels, row_height, style, axis)
}

fn line(x: &[f64], y: &[f64], label: &str, color: RGBColor, width: u32) -> Line {
    Line {
        label: label.to_string(),
        points: downsample(x, y, MAX_POINTS),
        color,
        width,
    }
}

/// The span of the finite values of `time`, never empty.
pub(crate) fn time_range(time: &[f64]) -> (f64, f64) {
    let (lo, hi) = finite_range(time.iter().copied());
    match (lo, hi) {
        (Some(a), Some(b)) if b > a => (a, b),
        (Some(a), _) => (a, a + 1.0),
        _ => (0.0, 1.0),
    }
}

fn finite_range(values: impl Iterator<Item = f64>) -> (Option<f64>, Option<f64>) {
    values
        .filter(|v| v.is_finite())
        .fold((None, None), |(lo, hi), v| {
            (
                Some(lo.map_or(v, |l: f64| l.min(v))),
                Some(hi.map_or(v, |h: f64| h.max(v))),
            )
        })
}

/// The y span of a panel, padded by 5 % (or ±1 around a constant).
fn y_range(panel: &Panel) -> (f64, f64) {
    let values = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1));
    let (lo, hi) = match finite_range(values) {
        (Some(lo), Some(hi)) => (lo, hi),
        _ => (0.0, 0.0),
    };
    let (lo, hi) = if panel.y_from_zero {
        (lo.min(0.0), hi.max(0.0))
    } else {
        (lo, hi)
    };
    let span = hi - lo;
    if span > 0.0 {
        let pad = 0.05 * span;
        // Magnitudes: a little room under 0, so that the curve at 0 clears the frame.
        let lo = if panel.y_from_zero && lo >= 0.0 {
            -0.02 * span
        } else {
            lo - pad
        };
        (lo, hi + pad)
    } else if panel.y_from_zero {
        let hi = hi.abs().max(1.0);
        (-0.02 * hi, hi)
    } else {
        let pad = (0.1 * lo.abs()).max(1.0);
        (lo - pad, hi + pad)
    }
}

/// The time intervals where `saturated` is set (> 0.5), each from its first sample to the
/// next sample after its last; intervals closer than `merge_gap` are merged.
fn saturation_intervals(time: &[f64], saturated: &[f64], merge_gap: f64) -> Vec<(f64, f64)> {
    let mut intervals = IntervalBuilder::default();
    for (&t, &s) in time.iter().zip(saturated) {
        intervals.push(t, s, merge_gap);
    }
    intervals.finish(merge_gap)
}

/// Figures are drawn at this multiple of their size, then averaged down: smoother lines
/// and text, and half the glyph-placement error of plotters' ab_glyph text.
pub(crate) const SCALE: u32 = 2;
/// Height of a subplot's header line (caption on the left, legend on the right) [px].
const HEADER_HEIGHT: u32 = 28;

/// `v` pixels of the final figure in pixels of the supersampled drawing.
pub(crate) const fn px(v: u32) -> u32 {
    v * SCALE
}

pub(crate) fn draw_figure(
    path: &Path,
    title: &str,
    x_range: (f64, f64),
    panels: &[Panel],
    row_height: u32,
    style: Style,
    axis: XAxis,
) -> Result<(), FigureError> {
    let (w, h) = (
        WIDTH,
        TITLE_HEIGHT + row_height * panels.len().max(1) as u32 + BOTTOM_HEIGHT,
    );
    let draw_error = |e: &dyn std::fmt::Display| FigureError::Draw {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let mut big = vec![0u8; 3 * px(w) as usize * px(h) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut big, (px(w), px(h))).into_drawing_area();
        draw_panels(&root, title, x_range, panels, row_height, style, axis)
            .map_err(|e| draw_error(&e))?;
        root.present().map_err(|e| draw_error(&e))?;
    }
    let small = shrink(&big, px(w) as usize, SCALE as usize);
    let mut file = BitMapBackend::new(path, (w, h));
    file.blit_bitmap((0, 0), (w, h), &small)
        .map_err(|e| draw_error(&e))?;
    file.present().map_err(|e| draw_error(&e))
}

/// An RGB image `width` pixels wide, averaged over blocks of `k`×`k` pixels.
pub(crate) fn shrink(rgb: &[u8], width: usize, k: usize) -> Vec<u8> {
    let height = rgb.len() / (3 * width);
    let (w, h) = (width / k, height / k);
    let mut out = vec![0u8; 3 * w * h];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..k {
                    let row = (y * k + dy) * width;
                    for dx in 0..k {
                        sum += u32::from(rgb[3 * (row + x * k + dx) + c]);
                    }
                }
                let n = (k * k) as u32;
                out[3 * (y * w + x) + c] = ((sum + n / 2) / n) as u8;
            }
        }
    }
    out
}

fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_range: (f64, f64),
    panels: &[Panel],
    row_height: u32,
    style: Style,
    axis: XAxis,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(px(TITLE_HEIGHT));
    if style.text {
        let font = style.font(24).pos(Pos::new(HPos::Center, VPos::Center));
        let centre = (
            px(WIDTH) as i32 / 2,
            px(TITLE_HEIGHT) as i32 / 2 + px(3) as i32,
        );
        top.draw(&Text::new(title.to_string(), centre, font))?;
    }
    let breaks: Vec<u32> = (1..panels.len())
        .map(|k| px(k as u32 * row_height))
        .collect();
    let rows = body.split_by_breakpoints::<u32, u32, _, _>([], breaks);
    for (k, (panel, area)) in panels.iter().zip(&rows).enumerate() {
        draw_panel(area, x_range, panel, k + 1 == panels.len(), style, axis)?;
    }
    Ok(())
}

/// A polyline `width` pixels wide, drawn as `width`² one-pixel polylines side by side (a
/// square brush): plotters' own wide lines join segments with unbounded inner miters,
/// which throw long spikes at the sharp reversals of noisy signals.
fn draw_thick_polyline<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pixels: &[(i32, i32)],
    color: RGBColor,
    width: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let w = width.max(1) as i32;
    let style = ShapeStyle::from(&color).stroke_width(1);
    for dx in 0..w {
        for dy in 0..w {
            let (ox, oy) = (dx - w / 2, dy - w / 2);
            if pixels.len() == 1 {
                let (x, y) = pixels[0];
                area.draw_pixel((x + ox, y + oy), &color)?;
                continue;
            }
            let shifted = pixels
                .iter()
                .map(|&(x, y)| (x + ox, y + oy))
                .collect::<Vec<_>>();
            area.draw(&PathElement::new(shifted, style))?;
        }
    }
    Ok(())
}

/// A tick label of `v` on the axis `lo..hi`: enough digits for the span, trailing zeros
/// and the sign of zero dropped; in exponent form (`2.5e14`) for axes whose values reach
/// 10⁵ or stay under 10⁻³ (a diverged run, a tiny signal).
fn tick_label(v: f64, (lo, hi): (f64, f64)) -> String {
    let span = hi - lo;
    let magnitude = lo.abs().max(hi.abs());
    if v == 0.0 || !v.is_finite() {
        return if v.is_finite() {
            "0".into()
        } else {
            v.to_string()
        };
    }
    if span.is_finite() && span > 0.0 && !(1e-3..1e5).contains(&magnitude) {
        let digits = ((magnitude / span).log10().ceil() + 1.0).clamp(1.0, 6.0) as usize;
        let text = format!("{v:.digits$e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = if mantissa.contains('.') {
            mantissa.trim_end_matches('0').trim_end_matches('.')
        } else {
            mantissa
        };
        return format!("{mantissa}e{exponent}");
    }
    let decimals = if span.is_finite() && span > 0.0 {
        ((-span.log10()).ceil() + 3.0).clamp(0.0, 12.0) as usize
    } else {
        3
    };
    let text = format!("{v:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        &text
    };
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

/// What a legend entry shows before its label.
#[derive(Clone, Copy)]
enum Swatch {
    Line(RGBColor, u32),
    Fill(ShapeStyle),
}

fn shading_fill() -> ShapeStyle {
    RED.mix(0.22).filled()
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x0, x1): (f64, f64),
    panel: &Panel,
    last: bool,
    style: Style,
    axis: XAxis,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (y0, y1) = y_range(panel);
    let bottom = if last { 30 + BOTTOM_HEIGHT } else { 30 };
    let mut builder = ChartBuilder::on(area);
    builder.margin_left(px(10)).margin_right(px(25));
    if style.text {
        builder
            .margin_top(px(HEADER_HEIGHT))
            .x_label_area_size(px(bottom))
            .y_label_area_size(px(78));
    } else {
        builder
            .margin_top(px(HEADER_HEIGHT))
            .margin_bottom(px(bottom))
            .margin_left(px(88));
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;

    let x_fmt = |v: &f64| match axis {
        XAxis::Time => tick_label(*v, (x0, x1)),
        // log10 f → f, three significant digits
        XAxis::LogFrequency => {
            let f = 10f64.powf(*v);
            let decimals = (2.0 - f.log10().floor()).clamp(0.0, 6.0) as usize;
            tick_label(
                format!("{f:.decimals$}").parse().unwrap_or(f),
                (0.0, 10.0 * f),
            )
        }
    };
    let y_fmt = |v: &f64| tick_label(*v, (y0, y1));
    let mut mesh = chart.configure_mesh();
    mesh.bold_line_style(BLACK.mix(0.16).stroke_width(1))
        .light_line_style(BLACK.mix(0.05).stroke_width(1))
        .max_light_lines(1)
        .x_labels(12)
        .y_labels(7)
        .set_all_tick_mark_size(px(4))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt);
    if style.text {
        mesh.label_style(style.font(14))
            .axis_desc_style(style.font(16))
            .y_desc(&panel.y_label);
        if last {
            mesh.x_desc(axis.label());
        }
    }
    mesh.draw()?;

    let mut legend = Vec::new();
    if !panel.shading.is_empty() {
        let fill = shading_fill();
        // At least 2 px wide, so that a single saturated cycle still shows.
        let (xs, _) = chart.plotting_area().get_pixel_range();
        let min_width = 2.0 * f64::from(SCALE) * (x1 - x0) / f64::from((xs.end - xs.start).max(1));
        chart.draw_series(panel.shading.iter().map(|&(t0, t1)| {
            let grow = (min_width - (t1 - t0)).max(0.0) / 2.0;
            Rectangle::new([((t0 - grow).max(x0), y0), ((t1 + grow).min(x1), y1)], fill)
        }))?;
        legend.push((panel.shading_label.as_str(), Swatch::Fill(fill)));
    }
    let plot = chart.plotting_area().strip_coord_spec();
    let origin = plot.get_base_pixel();
    for l in &panel.lines {
        for segment in l
            .points
            .split(|p| !p.1.is_finite())
            .filter(|s| !s.is_empty())
        {
            let mut pixels: Vec<(i32, i32)> = segment
                .iter()
                .map(|p| {
                    let (x, y) = chart.backend_coord(p);
                    (x - origin.0, y - origin.1)
                })
                .collect();
            pixels.dedup();
            draw_thick_polyline(&plot, &pixels, l.color, l.width)?;
        }
        legend.push((l.label.as_str(), Swatch::Line(l.color, l.width.max(4))));
    }
    // A frame round the plotting area.
    chart.draw_series(std::iter::once(Rectangle::new(
        [(x0, y0), (x1, y1)],
        BLACK.mix(0.8).stroke_width(px(1)),
    )))?;
    if style.text {
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        let base = area.get_base_pixel();
        let (left, right, top) = (xs.start - base.0, xs.end - base.0, ys.start - base.1);
        draw_header(area, style, &panel.caption, &legend, (left, right, top))?;
    }
    Ok(())
}

/// The caption at the left of the header line above the plot, the legend entries in one
/// line at its right (in several lines, right-aligned, should one not be wide enough).
fn draw_header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    style: Style,
    caption: &str,
    legend: &[(&str, Swatch)],
    (left, right, top): (i32, i32, i32),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let line_height = px(HEADER_HEIGHT - 6) as i32;
    let centre_y = top - line_height / 2 - px(4) as i32;
    let caption_font = style.font(16).pos(Pos::new(HPos::Left, VPos::Center));
    let mut caption_width = 0;
    if !caption.is_empty() {
        area.draw_text(caption, &caption_font, (left, centre_y))?;
        caption_width = area.estimate_text_size(caption, &caption_font)?.0 as i32 + px(30) as i32;
    }
    let font = style.font(14).pos(Pos::new(HPos::Left, VPos::Center));
    let (swatch_w, gap, spacing) = (px(24) as i32, px(6) as i32, px(20) as i32);
    let mut widths = Vec::with_capacity(legend.len());
    for (label, _) in legend {
        widths.push(swatch_w + gap + area.estimate_text_size(label, &font)?.0 as i32);
    }
    // Lines of entries, each no wider than the space beside the caption (the first) or the
    // plot (the others, drawn inside the plot's top right corner on a white background).
    let mut lines: Vec<Vec<usize>> = vec![Vec::new()];
    let mut used = 0;
    for (k, &w) in widths.iter().enumerate() {
        let room = if lines.len() == 1 {
            right - left - caption_width
        } else {
            right - left
        };
        let extra = if used == 0 { w } else { spacing + w };
        if used > 0 && used + extra > room {
            lines.push(Vec::new());
            used = w;
        } else {
            used += extra;
        }
        lines.last_mut().expect("one line at least").push(k);
    }
    for (n, entries) in lines.iter().enumerate() {
        let y = centre_y + n as i32 * line_height;
        let total: i32 =
            entries.iter().map(|&k| widths[k]).sum::<i32>() + spacing * (entries.len() as i32 - 1);
        let mut x = right - total;
        if n > 0 {
            let pad = px(4) as i32;
            area.draw(&Rectangle::new(
                [
                    (x - pad, y - line_height / 2),
                    (right - 1, y + line_height / 2),
                ],
                WHITE.mix(0.9).filled(),
            ))?;
        }
        for &k in entries {
            let (label, swatch) = legend[k];
            match swatch {
                Swatch::Line(color, width) => area.draw(&PathElement::new(
                    vec![(x, y), (x + swatch_w, y)],
                    color.stroke_width(width),
                ))?,
                Swatch::Fill(fill) => area.draw(&Rectangle::new(
                    [(x, y - px(7) as i32), (x + swatch_w, y + px(7) as i32)],
                    fill,
                ))?,
            }
            area.draw_text(label, &font, (x + swatch_w + gap, y))?;
            x += widths[k] + spacing;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsample_keeps_spikes_and_bounds_the_count() {
        let n = 100_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let mut y = vec![0.0; n];
        y[54_321] = 10.0;
        y[77_777] = -3.0;
        let d = downsample(&x, &y, MAX_POINTS);
        assert!(d.len() <= MAX_POINTS, "{}", d.len());
        assert!(d.contains(&(x[54_321], 10.0)));
        assert!(d.contains(&(x[77_777], -3.0)));
        assert_eq!(d.first(), Some(&(0.0, 0.0)));
        assert_eq!(d.last(), Some(&(x[n - 1], 0.0)));
        assert!(d.windows(2).all(|w| w[0].0 <= w[1].0), "x order kept");
        // Few points: all kept.
        assert_eq!(downsample(&x[..10], &y[..10], MAX_POINTS).len(), 10);
    }

    #[test]
    fn downsample_breaks_at_non_finite_values() {
        let x: Vec<f64> = (0..10_000).map(f64::from).collect();
        let mut y = vec![1.0; 10_000];
        for v in &mut y[5_000..6_000] {
            *v = f64::NAN;
        }
        let d = downsample(&x, &y, 100);
        assert!(d.iter().any(|p| p.1.is_nan()));
        let d = downsample(&x[..5], &[1.0, f64::INFINITY, 2.0, 3.0, 4.0], 100);
        assert!(d[1].1.is_nan());
    }

    #[test]
    fn saturation_intervals_merge_and_close() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let s = [0., 1., 1., 0., 0., 1., 0., 1., 1., 1.];
        assert_eq!(
            saturation_intervals(&t, &s, 0.5),
            vec![(1.0, 3.0), (5.0, 6.0), (7.0, 9.0)]
        );
        assert_eq!(
            saturation_intervals(&t, &s, 1.5),
            vec![(1.0, 3.0), (5.0, 9.0)]
        );
        assert!(saturation_intervals(&t, &[0.0; 10], 0.1).is_empty());
    }

    #[test]
    fn y_range_is_never_empty() {
        let panel = |y: Vec<f64>, zero| Panel {
            caption: String::new(),
            y_label: String::new(),
            lines: vec![line(&vec![0.0; y.len()], &y, "", BLUE, 1)],
            shading: Vec::new(),
            shading_label: String::new(),
            y_from_zero: zero,
        };
        assert_eq!(y_range(&panel(vec![0.0, 0.0], false)), (-1.0, 1.0));
        assert_eq!(y_range(&panel(vec![0.0, 0.0], true)), (-0.02, 1.0));
        assert_eq!(y_range(&panel(vec![f64::NAN], false)), (-1.0, 1.0));
        let (lo, hi) = y_range(&panel(vec![0.0, 10.0], true));
        assert!((-0.5..0.0).contains(&lo), "{lo}");
        assert!(hi > 10.0);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(0.15000000000000002, (-0.3, 0.1)), "0.15");
        assert_eq!(tick_label(-1e-17, (-0.3, 0.1)), "0");
        assert_eq!(tick_label(-0.0, (-1.0, 1.0)), "0");
        assert_eq!(tick_label(50.0, (-100.0, 100.0)), "50");
        assert_eq!(tick_label(2.5, (0.0, 10.0)), "2.5");
        assert_eq!(tick_label(1.2e14, (0.0, 1.3e14)), "1.2e14");
        assert_eq!(tick_label(-4e13, (-1e14, 1e14)), "-4e13");
        assert_eq!(tick_label(3.5e-5, (0.0, 5e-5)), "3.5e-5");
        assert_eq!(tick_label(0.0, (0.0, 5e-5)), "0");
    }
}

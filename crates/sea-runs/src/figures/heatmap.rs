//! Heat maps (PNG): one value per cell of a 2-D grid of parameter values, e.g. a metric of
//! a sweep over two scenario keys. Numeric axes are continuous (log-scaled when asked),
//! cells reach halfway to their neighbours; a cell without a value is grey with a cross,
//! a cell whose run failed gets a small cross over its value; marks (operating points)
//! are drawn as labelled rings. Text as in the other figures ([`super::font_path`]).

use super::plot::{px, shrink, FigureError, Style, SCALE};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

const WIDTH: u32 = 900;
const HEIGHT: u32 = 700;

/// One axis of a heat map: a name and the grid values (numbers, in any order).
#[derive(Clone, Debug, PartialEq)]
pub struct HeatAxis {
    /// The label.
    pub label: String,
    /// The value of every grid column (x) or row (y).
    pub values: Vec<f64>,
    /// Drawn on a log scale (all values positive).
    pub log: bool,
}

/// A labelled point on the map.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatMark {
    /// x, in the units of the x axis.
    pub x: f64,
    /// y, in the units of the y axis.
    pub y: f64,
    /// Shown beside the ring.
    pub label: String,
}

/// Colours for the values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Palette {
    /// Low dark blue to high yellow (viridis-like).
    Sequential,
    /// 0 red to 1 green (a share of stable runs).
    Verdict,
}

/// What to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatMapSpec {
    /// Above the map.
    pub title: String,
    /// Columns.
    pub x: HeatAxis,
    /// Rows.
    pub y: HeatAxis,
    /// `values[iy * x.values.len() + ix]`; `None`: no value.
    pub values: Vec<Option<f64>>,
    /// Cells whose run failed (same indexing).
    pub failed: Vec<bool>,
    /// Colours.
    pub palette: Palette,
    /// Operating points.
    pub marks: Vec<HeatMark>,
}

fn color(palette: Palette, t: f64) -> RGBColor {
    let stops: &[(f64, (f64, f64, f64))] = match palette {
        Palette::Sequential => &[
            (0.0, (68.0, 1.0, 84.0)),
            (0.25, (59.0, 82.0, 139.0)),
            (0.5, (33.0, 145.0, 140.0)),
            (0.75, (94.0, 201.0, 98.0)),
            (1.0, (253.0, 231.0, 37.0)),
        ],
        Palette::Verdict => &[
            (0.0, (200.0, 55.0, 45.0)),
            (0.5, (240.0, 220.0, 120.0)),
            (1.0, (40.0, 150.0, 70.0)),
        ],
    };
    let t = t.clamp(0.0, 1.0);
    let k = stops
        .iter()
        .position(|s| s.0 >= t)
        .unwrap_or(stops.len() - 1)
        .max(1);
    let (a, b) = (stops[k - 1], stops[k]);
    let u = (t - a.0) / (b.0 - a.0);
    let mix = |x: f64, y: f64| (x + u * (y - x)).round() as u8;
    RGBColor(
        mix(a.1 .0, b.1 .0),
        mix(a.1 .1, b.1 .1),
        mix(a.1 .2, b.1 .2),
    )
}

/// The cell edges of `values` (sorted with their grid positions): halfway between
/// neighbours (geometrically on a log axis), half a step beyond the ends.
fn edges(axis: &HeatAxis) -> Vec<(usize, f64, f64)> {
    let f = |x: f64| if axis.log { x.ln() } else { x };
    let g = |x: f64| if axis.log { x.exp() } else { x };
    let mut sorted: Vec<(usize, f64)> = axis.values.iter().copied().enumerate().collect();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
    let t: Vec<f64> = sorted.iter().map(|s| f(s.1)).collect();
    let step = |i: usize| match t.len() {
        1 => 1.0,
        _ if i + 1 < t.len() => t[i + 1] - t[i],
        _ => t[i] - t[i - 1],
    };
    (0..t.len())
        .map(|i| {
            let lo = if i == 0 {
                t[0] - step(0) / 2.0
            } else {
                (t[i - 1] + t[i]) / 2.0
            };
            let hi = if i + 1 == t.len() {
                t[i] + step(i) / 2.0
            } else {
                (t[i] + t[i + 1]) / 2.0
            };
            (sorted[i].0, g(lo), g(hi))
        })
        .collect()
}

/// Draws `spec` at `path`.
pub fn heat_map(path: &Path, spec: &HeatMapSpec) -> Result<(), FigureError> {
    let (nx, ny) = (spec.x.values.len(), spec.y.values.len());
    if nx == 0 || ny == 0 || spec.values.len() != nx * ny || spec.failed.len() != nx * ny {
        return Err(FigureError::InvalidSeries {
            path: path.to_path_buf(),
            reason: format!(
                "a {nx} × {ny} grid needs {} values and failure flags, got {} and {}",
                nx * ny,
                spec.values.len(),
                spec.failed.len()
            ),
        });
    }
    let draw_error = |e: &dyn std::fmt::Display| FigureError::Draw {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let mut big = vec![0u8; 3 * px(WIDTH) as usize * px(HEIGHT) as usize];
    {
        let root =
            BitMapBackend::with_buffer(&mut big, (px(WIDTH), px(HEIGHT))).into_drawing_area();
        draw(&root, spec, Style::current()).map_err(|e| draw_error(&e))?;
        root.present().map_err(|e| draw_error(&e))?;
    }
    let small = shrink(&big, px(WIDTH) as usize, SCALE as usize);
    let mut file = BitMapBackend::new(path, (WIDTH, HEIGHT));
    file.blit_bitmap((0, 0), (WIDTH, HEIGHT), &small)
        .map_err(|e| draw_error(&e))?;
    file.present().map_err(|e| draw_error(&e))
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &HeatMapSpec,
    style: Style,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (plot, bar) = root.split_horizontally(px(WIDTH - 130));
    let xs = edges(&spec.x);
    let ys = edges(&spec.y);
    let (x0, x1) = (xs.first().unwrap().1, xs.last().unwrap().2);
    let (y0, y1) = (ys.first().unwrap().1, ys.last().unwrap().2);
    let finite: Vec<f64> = spec
        .values
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = match spec.palette {
        Palette::Verdict => (0.0, 1.0),
        Palette::Sequential => (
            finite.iter().copied().fold(f64::INFINITY, f64::min),
            finite.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ),
    };
    let scale = |v: f64| if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    let mut builder = ChartBuilder::on(&plot);
    builder.margin(px(12));
    if style.text {
        builder
            .caption(&spec.title, style.font(20))
            .x_label_area_size(px(55))
            .y_label_area_size(px(75));
    } else {
        builder.x_label_area_size(px(20)).y_label_area_size(px(20));
    }
    macro_rules! body {
        ($chart:expr, $fx:expr, $fy:expr) => {{
            let mut chart = $chart;
            let mut mesh = chart.configure_mesh();
            mesh.disable_mesh();
            if style.text {
                mesh.x_desc(spec.x.label.as_str())
                    .y_desc(spec.y.label.as_str())
                    .label_style(style.font(14))
                    .axis_desc_style(style.font(16));
            } else {
                mesh.x_labels(0).y_labels(0);
            }
            mesh.draw()?;
            for &(iy, ya, yb) in &ys {
                for &(ix, xa, xb) in &xs {
                    let k = iy * spec.x.values.len() + ix;
                    let fill = match spec.values[k] {
                        Some(v) if v.is_finite() => color(spec.palette, scale(v)),
                        _ => RGBColor(190, 190, 190),
                    };
                    chart.draw_series(std::iter::once(Rectangle::new(
                        [($fx(xa), $fy(ya)), ($fx(xb), $fy(yb))],
                        fill.filled(),
                    )))?;
                    if spec.failed[k] || spec.values[k].is_none() {
                        let (xc, yc) = (($fx(xa) + $fx(xb)) / 2.0, ($fy(ya) + $fy(yb)) / 2.0);
                        let size = if spec.values[k].is_none() { 7 } else { 4 };
                        chart.draw_series(std::iter::once(Cross::new(
                            (xc, yc),
                            px(size),
                            BLACK.stroke_width(px(1)),
                        )))?;
                    }
                }
            }
            for m in &spec.marks {
                let p = ($fx(m.x), $fy(m.y));
                chart.draw_series(std::iter::once(Circle::new(
                    p,
                    px(9),
                    WHITE.stroke_width(px(4)),
                )))?;
                chart.draw_series(std::iter::once(Circle::new(
                    p,
                    px(9),
                    BLACK.stroke_width(px(2)),
                )))?;
                if style.text {
                    chart.draw_series(std::iter::once(Text::new(
                        m.label.clone(),
                        p,
                        style.font(14).pos(Pos::new(HPos::Left, VPos::Bottom)),
                    )))?;
                }
            }
        }};
    }
    let id = |v: f64| v;
    match (spec.x.log, spec.y.log) {
        (true, true) => body!(
            builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?,
            id,
            id
        ),
        (true, false) => body!(
            builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?,
            id,
            id
        ),
        (false, true) => body!(
            builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?,
            id,
            id
        ),
        (false, false) => body!(builder.build_cartesian_2d(x0..x1, y0..y1)?, id, id),
    }
    // The colour bar.
    let (top, bottom) = (px(70) as i32, px(HEIGHT - 90) as i32);
    let left = px(25) as i32;
    let steps = 100;
    for i in 0..steps {
        let t = 1.0 - i as f64 / steps as f64;
        let y = top + (bottom - top) * i / steps;
        let y2 = top + (bottom - top) * (i + 1) / steps;
        bar.draw(&Rectangle::new(
            [(left, y), (left + px(25) as i32, y2 + 1)],
            color(spec.palette, t).filled(),
        ))?;
    }
    if style.text && lo.is_finite() && hi.is_finite() {
        for (t, v) in [(0.0, lo), (0.5, (lo + hi) / 2.0), (1.0, hi)] {
            let y = bottom - ((bottom - top) as f64 * t) as i32;
            bar.draw(&Text::new(
                format!("{v:.3}"),
                (left + px(30) as i32, y),
                style.font(14).pos(Pos::new(HPos::Left, VPos::Center)),
            ))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cells reach halfway to their neighbours, geometrically on a log axis, and keep
    /// their grid positions when the values come unsorted.
    #[test]
    fn cell_edges() {
        let e = edges(&HeatAxis {
            label: "x".into(),
            values: vec![0.2, 0.0, 0.1],
            log: false,
        });
        assert_eq!(e.iter().map(|c| c.0).collect::<Vec<_>>(), [1, 2, 0]);
        assert!((e[0].1 + 0.05).abs() < 1e-12 && (e[0].2 - 0.05).abs() < 1e-12);
        assert!((e[2].2 - 0.25).abs() < 1e-12);
        let e = edges(&HeatAxis {
            label: "x".into(),
            values: vec![10.0, 1000.0],
            log: true,
        });
        assert!((e[0].2 - 100.0).abs() < 1e-9 && (e[0].1 - 1.0).abs() < 1e-9);
    }
}

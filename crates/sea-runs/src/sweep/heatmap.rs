//! The heat maps of a sweep over a 2-D grid: one PNG per metric that varies over the grid
//! (the mean over the seeds of each cell) and one of stability (the share of stable seeds),
//! with operating points marked.

use crate::figures::FigureError;
use crate::figures::{heat_map, HeatAxis, HeatMapSpec, HeatMark, Palette};
use crate::sweep::plan::{Spacing, SweepPlan};
use crate::sweep::results::{ResultsLayout, ERROR_COLUMN};
use sea_sim::SimError;
use std::path::{Path, PathBuf};

/// An operating point to mark on the heat maps: its values of the two swept keys (in the
/// order of the axes) and a label.
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    /// Value of the first swept key.
    pub x: f64,
    /// Value of the second swept key.
    pub y: f64,
    /// Shown beside it.
    pub label: String,
}

impl Mark {
    /// Parses `X,Y` or `X,Y,LABEL`.
    pub fn parse(text: &str) -> Result<Self, SimError> {
        let mut parts = text.splitn(3, ',');
        let mut number = || {
            parts
                .next()
                .and_then(|p| p.trim().parse::<f64>().ok())
                .filter(|x| x.is_finite())
        };
        match (number(), number()) {
            (Some(x), Some(y)) => Ok(Self {
                x,
                y,
                label: parts.next().unwrap_or("").trim().to_string(),
            }),
            _ => Err(SimError::InvalidConfig {
                field: format!("mark '{text}'"),
                reason: "needs X,Y or X,Y,LABEL with finite numbers X and Y".into(),
            }),
        }
    }
}

fn number(field: &str) -> Option<f64> {
    match field {
        "true" => Some(1.0),
        "false" => Some(0.0),
        f => f.parse::<f64>().ok(),
    }
}

/// Draws the heat maps of a complete sweep into `dir` when its plan has exactly two axes of
/// more than one value (the first across, the second up) and returns their paths; none
/// for any other plan. `rows` are the rows of `results.csv` in plan order.
pub fn heat_maps<'r>(
    plan: &SweepPlan,
    layout: &ResultsLayout,
    rows: impl Iterator<Item = &'r [String]>,
    marks: &[Mark],
    dir: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let axes = plan.axes();
    let swept: Vec<usize> = (0..axes.len())
        .filter(|&a| axes[a].values.len() > 1)
        .collect();
    let [ax, ay] = swept[..] else {
        return Ok(Vec::new());
    };
    let rows: Vec<&[String]> = rows.collect();
    let seeds = plan.seed_count().unwrap_or(1) as usize;
    let (nx, ny) = (axes[ax].values.len(), axes[ay].values.len());
    // Grid cell of row r: decompose its plan index (last axis fastest, seed fastest).
    let cell = |r: usize| {
        let mut rest = r / seeds;
        let mut at = vec![0; axes.len()];
        for a in (0..axes.len()).rev() {
            at[a] = rest % axes[a].values.len();
            rest /= axes[a].values.len();
        }
        at[ay] * nx + at[ax]
    };
    let heat_axis = |a: usize| {
        let values: Option<Vec<f64>> = axes[a]
            .values
            .iter()
            .map(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
            .collect();
        match values {
            Some(values) => HeatAxis {
                label: axes[a].key.clone(),
                log: axes[a].spacing == Spacing::Log,
                values,
            },
            None => HeatAxis {
                label: format!("{} (value number)", axes[a].key),
                log: false,
                values: (0..axes[a].values.len()).map(|i| i as f64).collect(),
            },
        }
    };
    let (x, y) = (heat_axis(ax), heat_axis(ay));
    let error_column = layout.header().len() - 1;
    let mut failed = vec![false; nx * ny];
    for (r, row) in rows.iter().enumerate() {
        failed[cell(r)] |= !row[error_column].is_empty();
    }
    let marks: Vec<HeatMark> = marks
        .iter()
        .map(|m| HeatMark {
            x: m.x,
            y: m.y,
            label: m.label.clone(),
        })
        .collect();
    let mut written = Vec::new();
    let mut drawn: Vec<Vec<Option<f64>>> = Vec::new();
    let first_metric = layout.parameters.len();
    for (m, name) in layout.metrics.iter().enumerate() {
        let column = first_metric + m;
        let mut sum = vec![0.0; nx * ny];
        let mut count = vec![0usize; nx * ny];
        let mut flag = true;
        for (r, row) in rows.iter().enumerate() {
            if let Some(v) = number(&row[column]) {
                sum[cell(r)] += v;
                count[cell(r)] += 1;
            }
            flag &= matches!(row[column].as_str(), "true" | "false" | "");
        }
        let values: Vec<Option<f64>> = sum
            .iter()
            .zip(&count)
            .map(|(&s, &c)| (c > 0).then(|| s / c as f64))
            .collect();
        let present: Vec<f64> = values.iter().flatten().copied().collect();
        let constant = present.windows(2).all(|w| w[0] == w[1]);
        // A constant metric says nothing on a map; one equal to a metric drawn already (a
        // robot's one joint's torque error) would be the same figure twice.
        if (name != "stable" && constant) || drawn.contains(&values) {
            continue;
        }
        drawn.push(values.clone());
        let what = if flag {
            format!("{name} (share of runs)")
        } else if seeds > 1 {
            format!("{name} (mean of {seeds} seeds)")
        } else {
            name.clone()
        };
        let file = format!(
            "heatmap_{}.png",
            name.replace(['[', ']', '/', ' '], "_")
                .trim_end_matches('_')
        );
        let path = dir.join(file);
        heat_map(
            &path,
            &HeatMapSpec {
                title: what,
                x: x.clone(),
                y: y.clone(),
                values,
                failed: failed.clone(),
                palette: if flag {
                    Palette::Verdict
                } else {
                    Palette::Sequential
                },
                marks: marks.clone(),
            },
        )?;
        written.push(path);
    }
    debug_assert!(layout.header()[error_column] == ERROR_COLUMN);
    Ok(written)
}

//! The figures of one run, as PNG files: joint positions, torque tracking, motor torque
//! with the saturation intervals shaded, and contact forces — gathered row by row
//! ([`RunFigures`], a [`RowSink`]) in memory that does not grow with the run, drawn with
//! the [plotting toolkit](super::plot).

use super::envelope::Envelope;
use super::plot::{
    draw_figure, time_range, FigureError, IntervalBuilder, Line, Panel, Style, XAxis, BLUE,
    MAX_POINTS, ORANGE, PALETTE, RED, ROW_HEIGHT, WIDTH,
};
use plotters::style::RGBColor;
use sea_sim::{Channel, Channels, JointSignal, Recording, RowSink, SimError};
use std::path::{Path, PathBuf};

/// One curve of a per-joint panel of the run figures: the joint's channel of `signal`.
#[derive(Debug)]
struct JointCurve {
    signal: JointSignal,
    label: &'static str,
    color: RGBColor,
    width: u32,
}

impl JointCurve {
    const fn new(signal: JointSignal, label: &'static str, color: RGBColor, width: u32) -> Self {
        Self {
            signal,
            label,
            color,
            width,
        }
    }
}

/// The joint curves of the run figures, per figure: (file, title, quantity, curves,
/// saturation shading).
const JOINT_FIGURES: [(&str, &str, &str, &[JointCurve], bool); 3] = [
    (
        "joint_positions.png",
        "joint positions",
        "position",
        &[
            JointCurve::new(JointSignal::LinkPosition, "q (link)", BLUE, 4),
            JointCurve::new(JointSignal::MotorPosition, "θ (motor)", ORANGE, 3),
        ],
        false,
    ),
    (
        "torque_tracking.png",
        "joint torque tracking",
        "torque",
        &[
            JointCurve::new(JointSignal::JointTorque, "τ_j (spring)", BLUE, 4),
            JointCurve::new(JointSignal::DesiredTorque, "τ_d (desired)", RED, 3),
        ],
        false,
    ),
    (
        "motor_torque.png",
        "motor torque",
        "torque",
        &[JointCurve::new(
            JointSignal::MotorTorque,
            "τ_m (motor command)",
            BLUE,
            3,
        )],
        true,
    ),
];

/// The figures of a run, gathered row by row ([`RowSink`]) in memory that does not grow
/// with the run: every curve is reduced as it arrives ([`Envelope`], at most
/// [`MAX_POINTS`] points), every saturation shading merged at the figure's resolution.
/// [`RunFigures::write`] draws them; [`write_run_figures`] does both for a [`Recording`].
#[derive(Clone, Debug)]
pub struct RunFigures {
    rows: usize,
    time_span: (f64, f64),
    merge_gap: f64,
    channels: Channels,
    /// Per figure of [`JOINT_FIGURES`], per joint, per curve.
    curves: Vec<Vec<Vec<Envelope>>>,
    saturation: Vec<IntervalBuilder>,
    contacts: Vec<Envelope>,
    time: (Option<f64>, Option<f64>),
}

impl RunFigures {
    /// For a run of `rows` rows spanning the times `time_span` (first, last) \[s\]; the layout
    /// comes with [`RowSink::begin`].
    pub fn new(rows: usize, time_span: (f64, f64)) -> Self {
        let span = time_range(&[time_span.0, time_span.1]);
        Self {
            rows,
            time_span: span,
            merge_gap: (span.1 - span.0) / f64::from(WIDTH),
            channels: Channels::default(),
            curves: Vec::new(),
            saturation: Vec::new(),
            contacts: Vec::new(),
            time: (None, None),
        }
    }

    /// Draws the figures into `dir` (created if missing) and returns their paths:
    /// `joint_positions.png` (q and θ), `torque_tracking.png` (τ_j and τ_d),
    /// `motor_torque.png` (τ_m, saturation intervals shaded) and, when the run records
    /// contact forces, `contact_forces.png` (|F| per link). `title` heads every figure (the
    /// scenario name, say). Units come from the channels (rad or m, N·m or N).
    pub fn write(self, title: &str, dir: &Path) -> Result<Vec<PathBuf>, FigureError> {
        self.write_styled(title, dir, Style::current())
    }

    fn write_styled(
        self,
        title: &str,
        dir: &Path,
        style: Style,
    ) -> Result<Vec<PathBuf>, FigureError> {
        std::fs::create_dir_all(dir).map_err(|source| FigureError::Directory {
            path: dir.to_path_buf(),
            source,
        })?;
        let x_range = match self.time {
            (Some(a), Some(b)) if b > a => (a, b),
            (Some(a), _) => (a, a + 1.0),
            _ => self.time_span,
        };
        let joints = self.channels.joints().to_vec();
        let mut saturation: Vec<Vec<(f64, f64)>> = self
            .saturation
            .into_iter()
            .map(|s| s.finish(self.merge_gap))
            .collect();
        let mut written = Vec::new();
        for ((file, what, quantity, curves, shaded), envelopes) in
            JOINT_FIGURES.iter().zip(self.curves)
        {
            let path = dir.join(file);
            let mut panels = Vec::new();
            for (j, (name, joint_envelopes)) in joints.iter().zip(envelopes).enumerate() {
                let lines = curves
                    .iter()
                    .zip(joint_envelopes)
                    .map(|(c, e)| Line {
                        label: c.label.to_string(),
                        points: e.finish(),
                        color: c.color,
                        width: c.width,
                    })
                    .collect();
                let unit = self.channels.unit(Channel::Joint(curves[0].signal, j));
                panels.push(Panel {
                    caption: name.clone(),
                    y_label: format!("{quantity} [{unit}]"),
                    lines,
                    shading: if *shaded {
                        std::mem::take(&mut saturation[j])
                    } else {
                        Vec::new()
                    },
                    shading_label: if *shaded {
                        "saturated".into()
                    } else {
                        String::new()
                    },
                    y_from_zero: false,
                });
            }
            draw_figure(
                &path,
                &format!("{title}: {what}"),
                x_range,
                &panels,
                ROW_HEIGHT,
                style,
                XAxis::Time,
            )?;
            written.push(path);
        }
        let links = self.channels.contact_links();
        if !links.is_empty() {
            let path = dir.join("contact_forces.png");
            let panels: Vec<Panel> = links
                .iter()
                .zip(self.contacts)
                .enumerate()
                .map(|(k, (link, e))| Panel {
                    caption: format!("contact on {link}"),
                    y_label: "contact force [N]".into(),
                    lines: vec![Line {
                        label: "|F|".into(),
                        points: e.finish(),
                        color: PALETTE[(k + 2) % PALETTE.len()],
                        width: 4,
                    }],
                    shading: Vec::new(),
                    shading_label: String::new(),
                    y_from_zero: true,
                })
                .collect();
            draw_figure(
                &path,
                &format!("{title}: contact forces"),
                x_range,
                &panels,
                ROW_HEIGHT,
                style,
                XAxis::Time,
            )?;
            written.push(path);
        }
        Ok(written)
    }
}

impl RowSink for RunFigures {
    fn begin(&mut self, channels: &Channels) -> Result<(), SimError> {
        if self.curves.is_empty() || self.channels != *channels {
            let n = channels.joints().len();
            let envelope = || Envelope::new(self.rows, MAX_POINTS);
            self.curves = JOINT_FIGURES
                .iter()
                .map(|(_, _, _, curves, _)| {
                    (0..n)
                        .map(|_| curves.iter().map(|_| envelope()).collect())
                        .collect()
                })
                .collect();
            self.saturation = vec![IntervalBuilder::default(); n];
            self.contacts = channels
                .contact_links()
                .iter()
                .map(|_| envelope())
                .collect();
            self.channels = channels.clone();
        }
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), SimError> {
        let t = row[0];
        if t.is_finite() {
            self.time.0 = Some(self.time.0.map_or(t, |a: f64| a.min(t)));
            self.time.1 = Some(self.time.1.map_or(t, |b: f64| b.max(t)));
        }
        let index = |c| self.channels.index(c).expect("a channel of the layout");
        for ((_, _, _, curves, _), figure) in JOINT_FIGURES.iter().zip(&mut self.curves) {
            for (j, joint) in figure.iter_mut().enumerate() {
                for (c, envelope) in curves.iter().zip(joint) {
                    envelope.push(t, row[index(Channel::Joint(c.signal, j))]);
                }
            }
        }
        for (j, s) in self.saturation.iter_mut().enumerate() {
            s.push(
                t,
                row[index(Channel::Joint(JointSignal::Saturated, j))],
                self.merge_gap,
            );
        }
        for (k, e) in self.contacts.iter_mut().enumerate() {
            e.push(t, row[index(Channel::ContactForce(k))].abs());
        }
        Ok(())
    }
}

/// Writes the figures of a recorded run into `dir` ([`RunFigures::write`]).
pub fn write_run_figures(
    recording: &Recording,
    title: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    write_run_figures_styled(recording, title, dir, Style::current())
}

fn write_run_figures_styled(
    recording: &Recording,
    title: &str,
    dir: &Path,
    style: Style,
) -> Result<Vec<PathBuf>, FigureError> {
    let span = time_range(recording.time());
    let mut figures = RunFigures::new(recording.len(), span);
    let mut row = vec![0.0; recording.channels().len()];
    figures
        .begin(recording.channels())
        .expect("the figure sink does not fail");
    for r in 0..recording.len() {
        for (i, x) in row.iter_mut().enumerate() {
            *x = recording.column_at(i)[r];
        }
        figures.push(&row).expect("the figure sink does not fail");
    }
    figures.write_styled(title, dir, style)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::plot::{overlay_styled, NO_FONT_FAMILY};

    /// Without a font the figures are still written, and no text is drawn: the family used
    /// is never registered, so any text would fail the drawing.
    #[test]
    fn figures_without_a_font_have_no_text() {
        let channels = Channels::new(vec!["a".into()], vec![true], vec!["l".into()]);
        let mut r = Recording::new(channels, 100);
        for i in 0..100 {
            let t = f64::from(i) * 0.01;
            let s = f64::from(u8::from((30..40).contains(&i)));
            // time, q, θ, q̇, θ̇, τ_j, τ_j measured, τ_d, τ_m, saturated, τ_f, τ_ext, contact
            r.push_row(&[
                t,
                t.sin(),
                t.cos(),
                0.0,
                0.0,
                t,
                t,
                -t,
                2.0 * t,
                s,
                0.0,
                0.0,
                t * t,
            ]);
        }
        let dir = std::env::temp_dir().join(format!("sea-figures-no-font-{}", std::process::id()));
        let style = Style {
            text: false,
            family: NO_FONT_FAMILY,
        };
        let written = write_run_figures_styled(&r, "no font", &dir, style).unwrap();
        assert_eq!(written.len(), 4);
        let path = dir.join("overlay.png");
        let x = [0.0, 1.0];
        overlay_styled(&path, "no font", "y", &[("a", &x, &x)], style).unwrap();
        for p in written.iter().chain([&path]) {
            assert!(
                std::fs::metadata(p).unwrap().len() > 1000,
                "{}",
                p.display()
            );
        }
        // The same with text fails, which shows the test above would catch drawn text.
        let with_text = Style {
            text: true,
            family: NO_FONT_FAMILY,
        };
        assert!(matches!(
            overlay_styled(&path, "no font", "y", &[("a", &x, &x)], with_text),
            Err(FigureError::Draw { .. })
        ));
        std::fs::remove_dir_all(&dir).ok();
    }
}

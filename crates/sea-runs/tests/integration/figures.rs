//! Figures of a run: the expected PNG files, of the expected size, not blank, with the
//! saturation shading and (where a font was found) text; the overlay and the stacked figures.

use sea_runs::figures::{self, FigureError, RunFigures};
use sea_sim::{Channels, Recording, RowSink};
use std::path::{Path, PathBuf};

/// The first and third colours of the palette (tab10).
const BLUE: [u8; 3] = [31, 119, 180];
const GREEN: [u8; 3] = [44, 160, 44];
const JOINTS: [&str; 2] = ["shoulder", "elbow"];
const SIGNALS: [&str; 11] = [
    "q",
    "theta",
    "qd",
    "thetad",
    "tau_j",
    "tau_j_measured",
    "tau_d",
    "tau_m",
    "saturated",
    "tau_f",
    "tau_ext",
];

/// 2 joints, 10 s at 1 kHz (more rows than the figures draw points), sines, the first joint
/// saturated from 2 s to 3 s, one contact column with a spike.
fn recording() -> Recording {
    let rows = 10_001;
    let mut r = Recording::new(channels(true), rows);
    assert_eq!(
        r.names()[1..=2 * SIGNALS.len()],
        SIGNALS
            .iter()
            .flat_map(|s| JOINTS.iter().map(move |j| format!("{s}[{j}]")))
            .collect::<Vec<_>>()[..]
    );
    let mut row = Vec::new();
    for k in 0..rows {
        let t = k as f64 * 1e-3;
        row.clear();
        row.push(t);
        for (g, _) in SIGNALS.iter().enumerate() {
            for j in 0..JOINTS.len() {
                let phase = j as f64 + 0.3 * g as f64;
                let value = match SIGNALS[g] {
                    "saturated" => f64::from(u8::from(j == 0 && (2.0..3.0).contains(&t))),
                    "tau_m" if j == 0 && (2.0..3.0).contains(&t) => 40.0,
                    _ => (1.0 + j as f64) * 10.0 * (2.0 * t + phase).sin(),
                };
                row.push(value);
            }
        }
        row.push(if (5.0..5.002).contains(&t) {
            250.0
        } else {
            0.0
        });
        r.push_row(&row);
    }
    r
}

/// The two revolute joints, with the contact link `tool` or without.
fn channels(contact: bool) -> Channels {
    Channels::new(
        JOINTS.iter().map(|j| j.to_string()).collect(),
        vec![true; JOINTS.len()],
        if contact { vec!["tool".into()] } else { vec![] },
    )
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sea-figures-{name}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    dir
}

/// Width and height from the PNG signature and IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(bytes.len() > 33, "too short for a PNG");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "IHDR first");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

/// Pixels that are nowhere near white.
fn ink(image: &image::RgbImage) -> usize {
    image
        .pixels()
        .filter(|p| p.0.iter().any(|&c| c < 200))
        .count()
}

/// Pixels close to `rgb`.
fn near(image: &image::RgbImage, rgb: [u8; 3], tolerance: u8) -> usize {
    image
        .pixels()
        .filter(|p| {
            p.0.iter()
                .zip(rgb)
                .all(|(&a, b)| a.abs_diff(b) <= tolerance)
        })
        .count()
}

/// Checks the PNG at `path`: size, not blank, a curve in `colour`, a title if a font was
/// found; returns the decoded image.
fn check_png(path: &Path, size: (u32, u32), colour: [u8; 3]) -> image::RgbImage {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(png_size(&bytes), size, "{}", path.display());
    let image = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert_eq!(image.dimensions(), size);
    // Frames, grid and curves: well over 1 % of the pixels are ink.
    let total = (size.0 * size.1) as usize;
    assert!(
        ink(&image) > total / 100,
        "{} looks blank: {} of {total} pixels inked",
        path.display(),
        ink(&image)
    );
    assert!(
        near(&image, colour, 30) > 500,
        "{}: no curve",
        path.display()
    );
    if figures::font_path().is_some() {
        // Text in the title strip.
        let title_ink = (0..50)
            .flat_map(|y| (0..size.0).map(move |x| (x, y)))
            .filter(|&(x, y)| image.get_pixel(x, y).0.iter().all(|&c| c < 100))
            .count();
        assert!(title_ink > 100, "{}: no title", path.display());
    }
    image
}

#[test]
fn run_figures_are_written_with_the_expected_size_and_content() {
    if figures::font_path().is_none() {
        eprintln!("no font found: the figures are drawn without text");
    }
    let dir = temp_dir("run");
    let written = figures::write_run_figures(&recording(), "test run", &dir).unwrap();
    let names: Vec<_> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_str().unwrap().to_string())
        .collect();
    assert_eq!(
        names,
        [
            "joint_positions.png",
            "torque_tracking.png",
            "motor_torque.png",
            "contact_forces.png"
        ]
    );
    for path in &written {
        assert_eq!(path.parent(), Some(dir.as_path()));
        let rows = if path.ends_with("contact_forces.png") {
            1
        } else {
            2
        };
        let colour = if rows == 1 { GREEN } else { BLUE };
        let image = check_png(path, figures::figure_size(rows), colour);
        // The saturation interval, shaded light red, only in the motor torque figure.
        let shading = near(&image, [246, 208, 208], 6);
        if path.ends_with("motor_torque.png") {
            assert!(shading > 5_000, "saturation shading: {shading} pixels");
        } else {
            assert!(
                shading < 500,
                "{}: {shading} shading pixels",
                path.display()
            );
        }
    }
    assert_eq!(figures::figure_size(2), (1200, 675));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn no_contact_figure_without_contact_columns() {
    let full = recording();
    let channels = channels(false);
    let names: Vec<String> = channels.names().collect();
    let mut r = Recording::new(channels, full.len());
    for k in 0..200 {
        let row: Vec<f64> = names.iter().map(|n| full.column(n).unwrap()[k]).collect();
        r.push_row(&row);
    }
    let dir = temp_dir("no-contact");
    let written = figures::write_run_figures(&r, "no contact", &dir).unwrap();
    assert_eq!(written.len(), 3);
    assert!(!dir.join("contact_forces.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_empty_recording_still_gives_figures() {
    let r = Recording::new(channels(true), 0);
    let dir = temp_dir("empty");
    let written = figures::write_run_figures(&r, "empty", &dir).unwrap();
    assert_eq!(written.len(), 4);
    for path in &written {
        let bytes = std::fs::read(path).unwrap();
        let rows = if path.ends_with("contact_forces.png") {
            1
        } else {
            2
        };
        assert_eq!(png_size(&bytes), figures::figure_size(rows));
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The figures of a run streamed row by row (`sea simulate`: [`RunFigures`] fed as the rows
/// are made, knowing only the planned length and time span) are the same files, byte for
/// byte, as those drawn from the whole recording in memory.
#[test]
fn streamed_figures_equal_the_in_memory_ones() {
    let recording = recording();
    let (memory, streamed) = (temp_dir("in-memory"), temp_dir("streamed"));
    let from_memory = figures::write_run_figures(&recording, "run", &memory).unwrap();
    let time = recording.time();
    let mut sink = RunFigures::new(recording.len(), (time[0], time[time.len() - 1]));
    sink.begin(recording.channels()).unwrap();
    let mut row = vec![0.0; recording.channels().len()];
    for r in 0..recording.len() {
        for (i, x) in row.iter_mut().enumerate() {
            *x = recording.column_at(i)[r];
        }
        sink.push(&row).unwrap();
    }
    let from_stream = sink.write("run", &streamed).unwrap();
    assert_eq!(from_memory.len(), from_stream.len());
    for (a, b) in from_memory.iter().zip(&from_stream) {
        assert_eq!(a.file_name(), b.file_name());
        assert!(
            std::fs::read(a).unwrap() == std::fs::read(b).unwrap(),
            "{} differs",
            a.display()
        );
    }
    std::fs::remove_dir_all(&memory).ok();
    std::fs::remove_dir_all(&streamed).ok();
}

#[test]
fn overlay_writes_one_figure_of_several_runs() {
    let dir = temp_dir("overlay");
    std::fs::create_dir_all(&dir).unwrap();
    let t: Vec<f64> = (0..5_000).map(|k| k as f64 * 1e-3).collect();
    let runs: Vec<Vec<f64>> = (0..4)
        .map(|c| {
            t.iter()
                .map(|t| (1.0 + c as f64) * (-t).exp() * (20.0 * t).sin())
                .collect()
        })
        .collect();
    let labels = ["ideal", "SEA high", "SEA low", "damped"];
    let series: Vec<(&str, &[f64], &[f64])> = labels
        .iter()
        .zip(&runs)
        .map(|(l, y)| (*l, t.as_slice(), y.as_slice()))
        .collect();
    let path = dir.join("overlay.png");
    figures::overlay(&path, "four cases", "joint torque τ_j [N·m]", &series).unwrap();
    let image = check_png(&path, figures::overlay_size(), BLUE);
    // The four palette colours.
    for rgb in [[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40]] {
        assert!(near(&image, rgb, 30) > 300, "colour {rgb:?}");
    }
    let short = [0.0];
    let err = figures::overlay(&path, "bad", "y", &[("bad", &t, &short)]).unwrap_err();
    assert!(matches!(err, FigureError::InvalidSeries { .. }), "{err:?}");
    assert!(figures::overlay(&path, "none", "y", &[]).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

/// A stacked figure (a paper figure with parts (a) and (b)): one row per panel, the size
/// of a run figure with that many rows, the saturation shading only where asked for, and
/// the same typed errors as the overlay.
#[test]
fn stacked_writes_panels_with_optional_shading() {
    let dir = temp_dir("stacked");
    std::fs::create_dir_all(&dir).unwrap();
    let t: Vec<f64> = (0..2_000).map(|k| k as f64 * 1e-3).collect();
    let y: Vec<f64> = t.iter().map(|t| (10.0 * t).sin()).collect();
    let saturated: Vec<f64> = t
        .iter()
        .map(|t| f64::from(u8::from((0.5..1.0).contains(t))))
        .collect();
    let top = [("τ_m", t.as_slice(), y.as_slice())];
    let bottom = [
        ("τ_d", t.as_slice(), y.as_slice()),
        ("τ_j", t.as_slice(), t.as_slice()),
    ];
    let panel = |caption, series, saturation| figures::PanelSpec {
        caption,
        y_label: "torque [N·m]",
        series,
        saturation,
    };
    let path = dir.join("stacked.png");
    let panels = [
        panel("(a)", &top[..], Some((t.as_slice(), saturated.as_slice()))),
        panel("(b)", &bottom[..], None),
    ];
    figures::stacked(&path, "two panels", &panels).unwrap();
    let image = check_png(&path, figures::figure_size(2), BLUE);
    let shading = near(&image, [246, 208, 208], 6);
    assert!(shading > 5_000, "saturation shading: {shading} pixels");
    // Without the shading request, no shading.
    let unshaded = [panel("(a)", &top[..], None), panels[1]];
    figures::stacked(&path, "two panels", &unshaded).unwrap();
    let image = check_png(&path, figures::figure_size(2), BLUE);
    assert!(near(&image, [246, 208, 208], 6) < 500);
    let short = [("bad", t.as_slice(), &y[..3])];
    let err = figures::stacked(&path, "bad", &[panel("(a)", &short[..], None)]).unwrap_err();
    assert!(matches!(err, FigureError::InvalidSeries { .. }), "{err:?}");
    assert!(figures::stacked(&path, "none", &[]).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

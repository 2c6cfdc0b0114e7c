//! Bode diagrams (PNG) in the style of sea-sim's run figures: the magnitude of every curve
//! in one panel, its phase in the next, on one logarithmic frequency axis, and below them
//! any further panels on the same axis (a coherence, a real part).

use super::frequency::BodeData;
use sea_runs::figures::{frequency_panels, FigureError, PanelSpec};
use std::path::Path;

/// Writes the Bode diagram of `curves` (label, data) at `path`, with `extra` panels
/// (their x values frequencies \[Hz\]) under the phase.
pub fn bode_figure(
    path: &Path,
    title: &str,
    curves: &[(&str, &BodeData)],
    extra: &[PanelSpec],
) -> Result<(), FigureError> {
    let magnitude: Vec<(&str, &[f64], &[f64])> = curves
        .iter()
        .map(|(label, d)| (*label, d.frequency_hz.as_slice(), d.magnitude_db.as_slice()))
        .collect();
    let phase: Vec<(&str, &[f64], &[f64])> = curves
        .iter()
        .map(|(label, d)| (*label, d.frequency_hz.as_slice(), d.phase_deg.as_slice()))
        .collect();
    let mut panels = vec![
        PanelSpec {
            caption: "(a) magnitude",
            y_label: "magnitude [dB]",
            series: &magnitude,
            saturation: None,
        },
        PanelSpec {
            caption: "(b) phase",
            y_label: "phase [deg]",
            series: &phase,
            saturation: None,
        },
    ];
    panels.extend_from_slice(extra);
    frequency_panels(path, title, &panels)
}

//! Figures (PNG): the plotting toolkit ([`overlay`], [`stacked`], [`frequency_panels`] and
//! their [`PanelSpec`]s), the figures of a run ([`RunFigures`], [`write_run_figures`]) and
//! the heat maps of a sweep ([`heat_map`]).

mod envelope;
mod heatmap;
mod plot;
mod run;

pub use envelope::{downsample, Envelope};
pub use heatmap::{heat_map, HeatAxis, HeatMapSpec, HeatMark, Palette};
pub use plot::{
    figure_size, font_path, frequency_panels, overlay, overlay_size, stacked, FigureError,
    PanelSpec, MAX_POINTS, ROW_HEIGHT, WIDTH,
};
pub use run::{write_run_figures, RunFigures};

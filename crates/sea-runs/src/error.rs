//! The failures of an application run: the engine's ([`SimError`]) and those of what the
//! run leaves behind.

use sea_sim::SimError;

/// Why a run could not be made or its outputs could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The simulation could not be set up or could not go on.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] crate::output::dir::OutputError),
    /// A figure could not be drawn.
    #[cfg(feature = "figures")]
    #[error(transparent)]
    Figure(#[from] crate::figures::FigureError),
    /// Run metrics could not be computed.
    #[error(transparent)]
    Metrics(#[from] crate::metrics::MetricsError),
}

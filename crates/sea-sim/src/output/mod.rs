//! What a run leaves behind: the recording, its metrics and its figures.

pub(crate) mod figures;
pub(crate) mod metrics;
pub(crate) mod recording;

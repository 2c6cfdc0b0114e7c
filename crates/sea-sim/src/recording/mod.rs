//! What a run records: the typed channels of its rows ([`channel`]) and the rows
//! themselves, taken by any [`rows::RowSink`] — the in-memory [`rows::Recording`], or the
//! files, metrics and figures of an application (sea-runs).

pub(crate) mod channel;
pub(crate) mod rows;

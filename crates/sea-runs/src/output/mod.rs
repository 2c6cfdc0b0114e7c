//! The files a run leaves behind: its output directory, CSV, JSON, and the files of one run.

pub(crate) mod csv;
pub(crate) mod dir;
pub(crate) mod json;
pub(crate) mod run_files;

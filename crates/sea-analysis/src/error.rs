//! What can go wrong when identifying from a log: every error names the column, the row,
//! the joint or the parameter at fault.

use std::path::PathBuf;

/// An identification that cannot be done, and why.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    /// The log file could not be read.
    #[error("cannot read the log '{path}': {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The log is not valid CSV.
    #[error("the log is not valid CSV: {0}")]
    Csv(String),
    /// A column the identification needs is not in the log.
    #[error("the log has no column '{column}' ({what}); its columns: {available}")]
    MissingColumn {
        /// The column's name.
        column: String,
        /// What it was to hold.
        what: String,
        /// The log's header, comma-separated.
        available: String,
    },
    /// A cell is not a finite number.
    #[error("column '{column}', row {row}: '{text}' is not a finite number")]
    NotANumber {
        /// The column.
        column: String,
        /// The data row (1 = the first line after the header).
        row: usize,
        /// The cell as written.
        text: String,
    },
    /// A row has a different number of fields from the header.
    #[error("row {row} has {found} fields, the header {expected}")]
    RaggedRow {
        /// The data row.
        row: usize,
        /// Fields in the header.
        expected: usize,
        /// Fields in the row.
        found: usize,
    },
    /// The time column does not increase at a uniform rate.
    #[error("the time column is not uniformly sampled at row {row} (t = {time} s): step {step} s against the median step {median} s")]
    NonUniformTime {
        /// The data row where the step is off.
        row: usize,
        /// Its time.
        time: f64,
        /// The step that ends there.
        step: f64,
        /// The median step of the log.
        median: f64,
    },
    /// Too few samples to fit anything.
    #[error("the log is too short: {rows} rows{detail}, at least {needed} are needed")]
    TooShort {
        /// Rows available.
        rows: usize,
        /// At least this many.
        needed: usize,
        /// What limited them (empty, or e.g. " moving faster than 0.01 rad/s for joint 'a1'").
        detail: String,
    },
    /// A joint of the spec or the model is not what the identification expects.
    #[error("joint '{joint}': {reason}")]
    Joint {
        /// The joint.
        joint: String,
        /// Why.
        reason: String,
    },
    /// The log does not excite a parameter: its regressor is (nearly) zero or a combination
    /// of the others, so the data cannot tell its value.
    #[error("joint '{joint}': the log does not excite {parameter} ({reason})")]
    NotExcited {
        /// The joint.
        joint: String,
        /// The parameter, e.g. "B (motor inertia)".
        parameter: String,
        /// What was measured.
        reason: String,
    },
    /// A fitted parameter that must be positive came out non-positive: the data do not fit
    /// the model (wrong columns, units, sign convention, or an unmodelled effect).
    #[error("joint '{joint}': the fit gives {parameter} = {value:.6e} ± {half_width:.2e} (95 %), which must be positive; check the columns' units and signs")]
    Implausible {
        /// The joint.
        joint: String,
        /// The parameter.
        parameter: String,
        /// The estimate.
        value: f64,
        /// Its 95 % half-width.
        half_width: f64,
    },
    /// An option is out of range.
    #[error("option {option}: {reason}")]
    InvalidOption {
        /// The option.
        option: &'static str,
        /// Why.
        reason: String,
    },
    /// The link-side dynamics could not be evaluated.
    #[error("link-side dynamics: {0}")]
    Dynamics(String),
}

/// A frequency analysis that cannot be done, and why: every error names the scenario key,
/// the joint or the option at fault.
#[derive(Debug, thiserror::Error)]
pub enum AnalyzeError {
    /// The scenario does not load or build (the message names the key).
    #[error("scenario: {0}")]
    Scenario(#[from] sea_sim::SimError),
    /// The scenario is valid but has nothing this analysis can linearise.
    #[error("{key}: {reason}")]
    Unsupported {
        /// The scenario key.
        key: &'static str,
        /// Why.
        reason: String,
    },
    /// An analysis option is out of range.
    #[error("option {option}: {reason}")]
    InvalidOption {
        /// The option.
        option: &'static str,
        /// Why.
        reason: String,
    },
    /// A joint that is not in the model.
    #[error("joint '{joint}': {reason}")]
    Joint {
        /// The joint.
        joint: String,
        /// Why.
        reason: String,
    },
    /// The link-side dynamics could not be evaluated at the linearisation point.
    #[error("link-side dynamics at the initial state: {0}")]
    Dynamics(String),
    /// A matrix the loop model must invert is singular; `what` names the matrix and where
    /// it enters the model.
    #[error("{what} is singular: {reason}")]
    Singular {
        /// The matrix.
        what: String,
        /// Where it is needed, and what makes it singular.
        reason: String,
    },
    /// A field of a hand-built [`crate::response::LoopSetup`] that does not fit the others
    /// (wrong size, not finite, out of range); one built from a scenario always fits.
    #[error("loop setup {field}: {reason}")]
    Setup {
        /// The field.
        field: &'static str,
        /// Why.
        reason: String,
    },
    /// A computed quantity is not finite (e.g. a pole on the unit circle at a frequency of
    /// the grid): never written as a number.
    #[error("{what} is not finite ({value})")]
    NotFinite {
        /// What was computed.
        what: String,
        /// The value.
        value: f64,
    },
}

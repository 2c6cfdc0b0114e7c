//! Typed errors of the simulator. A diverging run names the time and the joint or body.

use thiserror::Error;

/// Why a simulation could not be set up or could not go on.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// The state became NaN/∞ or left its plausible range.
    #[error("simulation diverged at t = {time:.6} s: {signal} of joint '{joint}' is {value}")]
    Diverged {
        /// Simulated time \[s\].
        time: f64,
        /// The joint.
        joint: String,
        /// What diverged.
        signal: &'static str,
        /// Its value.
        value: f64,
    },
    /// A body went deeper into an obstacle than the allowed bound.
    #[error("simulation diverged at t = {time:.6} s: body '{body}' penetrates '{obstacle}' by {depth} m (bound {bound} m)")]
    Penetration {
        /// Simulated time \[s\].
        time: f64,
        /// The robot link.
        body: String,
        /// The obstacle.
        obstacle: String,
        /// The penetration \[m\].
        depth: f64,
        /// The allowed depth \[m\].
        bound: f64,
    },
    /// An input of the wrong size (also a dynamics call's, [`sea_dynamics::DimensionError`]).
    #[error("{what} has size {got}, expected {expected}")]
    Dimension {
        /// The input.
        what: &'static str,
        /// The size it must have.
        expected: usize,
        /// The size it has.
        got: usize,
    },
    /// A setting out of range.
    #[error("invalid {field}: {reason}")]
    InvalidConfig {
        /// The setting (a TOML key where there is one).
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A collision mesh file that exists but cannot be read or parsed, or whose vertices
    /// span no volume (no convex hull).
    #[error("collision mesh {} of link '{link}': {reason}", file.display())]
    Mesh {
        /// The link of the `<collision>`.
        link: String,
        /// The mesh file.
        file: std::path::PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The SEA spec does not fit.
    #[error(transparent)]
    Spec(#[from] sea_dynamics::SeaSpecError),
    /// The URDF could not be loaded.
    #[error(transparent)]
    Urdf(#[from] sea_dynamics::UrdfError),
    /// The run was stopped from outside (an interrupt, a progress callback) before this
    /// time.
    #[error("interrupted at t = {time:.6} s")]
    Interrupted {
        /// The time of the first cycle not made \[s\].
        time: f64,
    },
    /// A step was asked of a simulation that had already failed.
    #[error("the simulation stopped earlier ({reason}); build a new one to run again")]
    Stopped {
        /// The error that stopped it.
        reason: String,
    },
    /// An in-memory recording would be too large.
    #[error(
        "the recording of {rows} rows × {columns} channels would take {bytes:.3e} bytes in \
         memory, over the bound of {limit} bytes; stream the rows instead \
         (Simulation::run_into with a CSV or metrics sink, as `sea simulate` does)"
    )]
    RecordingTooLarge {
        /// Rows of the run.
        rows: u64,
        /// Channels per row.
        columns: usize,
        /// Bytes the rows would take.
        bytes: f64,
        /// The bound \[bytes\].
        limit: usize,
    },
    /// A [`crate::RowSink`] could not take a row (a file that cannot be written, a metric
    /// that cannot be computed): the sink's own error, which names the file or the channel.
    #[error(transparent)]
    Sink(Box<dyn std::error::Error + Send + Sync>),
    /// A controller refused a cycle.
    #[error("controller at t = {time:.6} s: {source}")]
    Control {
        /// Simulated time \[s\].
        time: f64,
        /// The controller's error.
        #[source]
        source: sea_control::ControlError,
    },
}

impl From<sea_dynamics::DimensionError> for SimError {
    fn from(e: sea_dynamics::DimensionError) -> Self {
        SimError::Dimension {
            what: e.argument,
            expected: e.expected,
            got: e.got,
        }
    }
}

impl SimError {
    /// A [`crate::RowSink`]'s own error, as the run reports it ([`SimError::Sink`]).
    pub fn sink(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        SimError::Sink(Box::new(error))
    }
}

/// The first non-finite entry of `v`, named. Inlined (it runs several times in every
/// physics step); the error path is not.
#[inline]
pub(crate) fn check_finite(
    time: f64,
    signal: &'static str,
    v: &nalgebra::DVector<f64>,
    joint_names: &[String],
) -> Result<(), SimError> {
    if v.as_slice().iter().all(|x| x.is_finite()) {
        return Ok(());
    }
    Err(diverged(time, signal, v, joint_names))
}

#[cold]
#[inline(never)]
fn diverged(
    time: f64,
    signal: &'static str,
    v: &nalgebra::DVector<f64>,
    joint_names: &[String],
) -> SimError {
    let i = v
        .as_slice()
        .iter()
        .position(|x| !x.is_finite())
        .expect("called with a non-finite entry");
    SimError::Diverged {
        time,
        joint: joint_names[i].clone(),
        signal,
        value: v[i],
    }
}

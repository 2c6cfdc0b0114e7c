//! Typed errors of the controllers. A failed call leaves the controller's state as it was.

use thiserror::Error;

/// Why a controller could not be built or could not run one cycle.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A measurement or reference entry is NaN or infinite.
    #[error(
        "{signal} of joint '{joint}' is not finite ({value}); the controller state is unchanged"
    )]
    NotFinite {
        /// The signal ("link velocity", "desired torque", …).
        signal: &'static str,
        /// The joint whose entry it is.
        joint: String,
        /// The value.
        value: f64,
    },
    /// A vector or matrix of the wrong size.
    #[error("{what} has size {got}, expected {expected}")]
    Dimension {
        /// The vector or matrix.
        what: &'static str,
        /// The size it must have.
        expected: usize,
        /// The size it has.
        got: usize,
    },
    /// A configuration value out of its range.
    #[error("invalid {field}{}: {reason}", joint.as_ref().map(|j| format!(" of joint '{j}'")).unwrap_or_default())]
    InvalidConfig {
        /// The setting.
        field: &'static str,
        /// The joint, for a per-joint setting.
        joint: Option<String>,
        /// What is wrong.
        reason: String,
    },
    /// The SEA spec cannot serve this controller (e.g. D_j singular for the damped-SEA loop).
    #[error(transparent)]
    Spec(#[from] sea_dynamics::SeaSpecError),
    /// The model-based link acceleration was asked for but the estimator has no model.
    #[error("{user} asks for the model-based link acceleration, but the estimator was built without a model")]
    NoModelAcceleration {
        /// The stage that asked.
        user: &'static str,
    },
    /// Time did not advance between two measurements.
    #[error("measurement time {time} s does not advance past the previous {previous} s")]
    TimeNotAdvancing {
        /// The new measurement's time \[s\].
        time: f64,
        /// The previous one's \[s\].
        previous: f64,
    },
    /// A dynamics call failed (wrong dimensions between model and controller).
    #[error(transparent)]
    Dynamics(#[from] sea_dynamics::DimensionError),
    /// Forward dynamics failed (wrong dimensions, or a coordinate that moves no mass).
    #[error(transparent)]
    ForwardDynamics(#[from] sea_dynamics::DynamicsError),
}

/// Checks that every entry of `v` is finite, naming the signal and joint of the first that is not.
#[inline]
pub(crate) fn check_finite(
    signal: &'static str,
    v: &nalgebra::DVector<f64>,
    joint_names: &[String],
) -> Result<(), ControlError> {
    // The common case inline, over the contiguous slice (the per-cycle hot path); the
    // error is built out of line.
    if v.as_slice().iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(not_finite(signal, v, joint_names))
    }
}

/// The error of [`check_finite`] for a `v` with a non-finite entry.
#[cold]
#[inline(never)]
fn not_finite(
    signal: &'static str,
    v: &nalgebra::DVector<f64>,
    joint_names: &[String],
) -> ControlError {
    let i = v
        .as_slice()
        .iter()
        .position(|x| !x.is_finite())
        .unwrap_or(0);
    ControlError::NotFinite {
        signal,
        joint: joint_names
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("#{i}")),
        value: v[i],
    }
}

/// Checks a vector's length.
#[inline]
pub(crate) fn check_len(
    what: &'static str,
    v: &nalgebra::DVector<f64>,
    expected: usize,
) -> Result<(), ControlError> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(ControlError::Dimension {
            what,
            expected,
            got: v.len(),
        })
    }
}

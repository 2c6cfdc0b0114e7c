//! # sea-analysis
//!
//! What an SEA designer asks of a robot before and after building it.
//!
//! **Frequency analysis** ([`response`]): the sampled-data loop of a scenario as it runs
//! (control and physics rates, the estimator's filters, the sensor delay, the zero-order
//! hold, the DOB of (20)–(21) or (29)–(30)), linearised at its initial state: the torque
//! tracking τ_j/τ_d and the disturbance responses per joint, the −3 dB bandwidth, the
//! resonance peak, gain and phase margins and the largest stable L_dob ([`analyze`]).
//!
//! **Identification** ([`identify`]): the spring-damper K_j, D_j (27), the reflected motor
//! inertia B and the motor friction τ_f (25), and the link-side damping D_l (22) of each
//! joint, fitted by linear least squares from a log of θ, q and τ_m (τ_j when it is
//! measured), with the link-side dynamics M(q) q̈ + C q̇ + g from the URDF:
//!
//! 1. [`JointLog`] reads the log (a CSV file whose column names [`LogColumns`] gives,
//!    run.csv's by default) and checks it: every column present, every number finite, the
//!    time increasing at a uniform rate;
//! 2. [`identify`] differentiates what is not logged, filters both sides of every equation
//!    with the same zero-phase low-pass (so the filter changes no parameter), and fits
//!    each joint ([`Identification`], with 95 % confidence intervals and residuals);
//! 3. [`Identification::to_spec`] writes the fit as a SEA spec (sea-dynamics' format).

#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod error;
mod identify;
pub mod response;

pub use error::{AnalyzeError, IdentifyError};
pub use identify::log::{
    ColumnTemplate, JointLog, LogColumns, OptionalColumn, TIME_STEP_TOLERANCE,
};
pub use identify::{
    identify, Estimate, FitResidual, Identification, IdentifyOptions, JointIdentification,
};
pub use response::{analyze, Analysis, AnalyzeOptions, LinkCondition, LoopSetup};

//! [`SeaSpecError`], why a SEA spec could not be read or resolved ([`crate::sea_spec`]),
//! and the pieces of its messages: quoted joint lists, numbers, the hint for a missing
//! field and the nearest known joint for an unknown one.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use thiserror::Error;

use super::suggestion::closest;

/// Why a SEA spec could not be read or resolved. Every message names the joint(s) and the
/// field, and the file when known.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SeaSpecError {
    /// The file could not be read.
    #[error("cannot read SEA spec '{}': {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        #[source]
        /// The cause.
        source: std::io::Error,
    },
    /// Not valid TOML, a wrong type, or an unknown (misspelled) field; `message` is toml's,
    /// with line and column.
    #[error("invalid SEA spec{}: {message}", in_path(path.as_deref()))]
    Parse {
        /// The file.
        path: Option<PathBuf>,
        /// The parser's message.
        message: String,
    },
    /// A resolution error of a spec read from `path`.
    #[error("SEA spec '{}': {error}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// The error.
        error: Box<SeaSpecError>,
    },
    /// The model lists a joint twice (joint names must be unique).
    #[error("the model's joint list names joint '{joint}' twice")]
    DuplicateModelJoint {
        /// The joint.
        joint: String,
    },
    /// A `[joints.NAME]` table for a joint the model does not have (or that is not movable).
    #[error("{}", unknown_joint_message(joint, known))]
    UnknownJoint {
        /// The joint.
        joint: String,
        /// The names it could be.
        known: Vec<String>,
    },
    /// Model joints with no value for a required field, after defaults.
    #[error(
        "no {field} for joint(s) {}: {}",
        quote_list(joints),
        missing_hint(field)
    )]
    MissingJoints {
        /// The joints.
        joints: Vec<String>,
        /// The field.
        field: String,
    },
    /// NaN or infinite.
    #[error("joint '{joint}': {field} = {value} is not a finite number")]
    NotFinite {
        /// The joint.
        joint: String,
        /// The field.
        field: String,
        /// The value.
        value: f64,
    },
    /// A value that must be ≥ 0.
    #[error("joint '{joint}': {field} = {value} must not be negative")]
    Negative {
        /// The joint.
        joint: String,
        /// The field.
        field: String,
        /// The value.
        value: f64,
    },
    /// A value that must be > 0.
    #[error("joint '{joint}': {field} = {value} must be positive (> 0)")]
    NonPositive {
        /// The joint.
        joint: String,
        /// The field.
        field: String,
        /// The value.
        value: f64,
    },
    /// Inconsistent friction parameters.
    #[error("joint '{joint}': invalid friction: {reason}")]
    InvalidFriction {
        /// The joint.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// Inconsistent end stops.
    #[error("joint '{joint}': invalid end_stops: {reason}")]
    InvalidEndStop {
        /// The joint.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// A matrix of the wrong size (or with ragged rows: `got` is then the row count and the
    /// length of the first bad row).
    #[error(
        "{field}: expected a {}×{} matrix (rows and columns in the order of matrices.joints), got {}×{}",
        expected.0, expected.1, got.0, got.1
    )]
    MatrixShape {
        /// The field.
        field: String,
        /// The size it must have.
        expected: (usize, usize),
        /// The size it has.
        got: (usize, usize),
    },
    /// `matrices.joints` is not a permutation of the model's movable joints.
    #[error("matrices.joints: {reason}")]
    MatrixJoints {
        /// What is wrong.
        reason: String,
    },
    /// `K_j` or `B` not symmetric positive definite, or `D_j` not symmetric positive
    /// semi-definite, over `joints`.
    #[error(
        "{field} matrix over joint(s) {} is not symmetric positive {}: {reason}",
        quote_list(joints),
        if field.contains("damping") { "semi-definite" } else { "definite" }
    )]
    NotSymmetricPositiveDefinite {
        /// The field.
        field: String,
        /// The joints.
        joints: Vec<String>,
        /// What is wrong.
        reason: String,
    },
    /// `D_j` is singular over `joints`, so the damped-SEA controller (20) cannot be used.
    #[error(
        "damping D_j is singular over joint(s) {}: the damped-SEA controller (20) needs D_j⁻¹ \
         (joints without a damper, damping = 0, need the standard-SEA controller (29))",
        quote_list(joints)
    )]
    SingularDamping {
        /// The joints.
        joints: Vec<String>,
    },
}

impl SeaSpecError {
    /// The error without the file context ([`SeaSpecError::InFile`] unwrapped), for matching.
    pub fn detail(&self) -> &SeaSpecError {
        match self {
            SeaSpecError::InFile { error, .. } => error.detail(),
            other => other,
        }
    }

    /// The file the error is about, when known.
    pub fn path(&self) -> Option<&Path> {
        match self {
            SeaSpecError::Io { path, .. } | SeaSpecError::InFile { path, .. } => Some(path),
            SeaSpecError::Parse { path, .. } => path.as_deref(),
            _ => None,
        }
    }
}

fn in_path(path: Option<&Path>) -> String {
    path.map(|p| format!(" '{}'", p.display()))
        .unwrap_or_default()
}

/// A number for a message: plain, or in exponent form when very small or large.
pub(crate) fn fmt_num(x: f64) -> String {
    if x == 0.0 || (1e-4..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:.3e}")
    }
}

pub(crate) fn quote_list(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("'{n}'"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn missing_hint(field: &str) -> String {
    if let Some(sub) = field.strip_prefix("end_stops.") {
        format!(
            "a joint with end stops needs `{sub}` in its [joints.<name>.end_stops] table or in \
             [defaults.end_stops]"
        )
    } else if matches!(field, "stiffness" | "damping" | "motor_inertia") {
        format!(
            "set `{field}` in each [joints.<name>] table, once in [defaults], or give \
             matrices.{field}"
        )
    } else {
        format!("set `{field}` in each [joints.<name>] table or once in [defaults]")
    }
}

fn unknown_joint_message(joint: &str, known: &[String]) -> String {
    const SHOWN: usize = 8;
    let mut msg = format!("[joints.{joint}]: the model has no movable joint named '{joint}'");
    if let Some(best) = closest(joint, known) {
        let _ = write!(msg, " (did you mean '{best}'?)");
    }
    if known.is_empty() {
        msg.push_str("; the model has no movable joints");
    } else {
        let _ = write!(
            msg,
            "; model joints: {}",
            quote_list(&known[..known.len().min(SHOWN)])
        );
        if known.len() > SHOWN {
            let _ = write!(msg, " and {} more", known.len() - SHOWN);
        }
    }
    msg
}

//! Typed errors of model loading ([`UrdfError`]), of the algorithms ([`DimensionError`],
//! [`DynamicsError`]) and of SEA specs ([`SeaSpecError`]). Every message names the
//! offending file, link, joint, field or argument; a SEA spec error also suggests the
//! nearest known joint for a misspelt one.

use std::path::PathBuf;
use thiserror::Error;

mod sea_spec;
mod suggestion;

pub use sea_spec::SeaSpecError;
pub(crate) use sea_spec::{fmt_num, quote_list};
pub(crate) use suggestion::closest;

/// Why a URDF could not be turned into a [`crate::Model`]. `source_name` is the file path,
/// or `<string>` for text passed directly.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file could not be read.
    #[error("cannot read URDF file '{}': {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        #[source]
        /// The cause.
        source: std::io::Error,
    },
    /// The text is not well-formed XML, or not a URDF robot.
    #[error("malformed URDF in {source_name}: {message}")]
    Malformed {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The parser's message.
        message: String,
    },
    /// A number that does not parse, or is NaN/∞ where a finite value is required.
    #[error("invalid number in {source_name}: {element} {attribute}=\"{text}\"")]
    InvalidNumber {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The XML element.
        element: String,
        /// The attribute.
        attribute: String,
        /// The text that is not a number.
        text: String,
    },
    /// A joint type that URDF does not define.
    #[error(
        "unknown joint type '{joint_type}' of joint '{joint}' in {source_name} \
         (expected revolute, continuous, prismatic or fixed)"
    )]
    UnknownJointType {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The joint.
        joint: String,
        /// The joint's `type` attribute.
        joint_type: String,
    },
    /// A floating or planar joint anywhere but at the root, or a planar root.
    #[error("joint '{joint}' in {source_name} is of type '{joint_type}': {reason}")]
    FloatingBase {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The joint.
        joint: String,
        /// The joint's `type` attribute.
        joint_type: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A spherical joint.
    #[error("joint '{joint}' in {source_name} is spherical, which is not supported")]
    UnsupportedJoint {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The joint.
        joint: String,
    },
    /// A joint refers to a link that does not exist.
    #[error(
        "joint '{joint}' in {source_name} refers to {role} link '{link}', which is not defined"
    )]
    MissingLink {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The joint.
        joint: String,
        /// "parent" or "child".
        role: &'static str,
        /// The link.
        link: String,
    },
    /// Two links or two joints share a name.
    #[error("{source_name} defines the {kind} '{name}' twice")]
    DuplicateName {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// "link" or "joint".
        kind: &'static str,
        /// The name used twice.
        name: String,
    },
    /// The joints do not form a tree: a link with two parents, or a cycle.
    #[error("kinematic loop in {source_name} at link '{link}': {detail}")]
    Loop {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The link.
        link: String,
        /// Which: two parents, or the cycle.
        detail: String,
    },
    /// More than one link has no parent.
    #[error("{source_name} has several root links ({}): a robot is one tree with one fixed base", roots.join(", "))]
    MultipleRoots {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The root links.
        roots: Vec<String>,
    },
    /// The URDF defines no links.
    #[error("{source_name} defines no links")]
    NoLinks {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
    },
    /// A joint axis of (near) zero length.
    #[error("joint '{joint}' in {source_name} has a zero axis")]
    ZeroAxis {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The joint.
        joint: String,
    },
    /// A negative mass, or a moving body without mass.
    #[error("link '{link}' in {source_name} has mass {mass}: {reason}")]
    InvalidMass {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The link.
        link: String,
        /// The mass \[kg\].
        mass: f64,
        /// What is wrong.
        reason: String,
    },
    /// A rotational inertia that is not symmetric positive definite.
    #[error(
        "link '{link}' in {source_name}: inertia is not positive definite \
         (principal moments {moments:?})"
    )]
    InertiaNotPositiveDefinite {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The link.
        link: String,
        /// The principal moments of inertia [kg·m²].
        moments: [f64; 3],
    },
    /// Principal moments that no rigid body can have (one exceeds the sum of the others).
    #[error(
        "link '{link}' in {source_name}: inertia breaks the triangle inequality \
         (principal moments {moments:?}; each must be at most the sum of the other two)"
    )]
    TriangleInequality {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The link.
        link: String,
        /// The principal moments of inertia [kg·m²].
        moments: [f64; 3],
    },
    /// A revolute or prismatic joint without `<limit>` (urdfdom refuses it too).
    #[error("joint '{joint}' in {source_name} is {joint_type} but has no <limit> (required for revolute and prismatic joints)")]
    MissingLimit {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The joint.
        joint: String,
        /// The joint's `type` attribute.
        joint_type: &'static str,
    },
    /// `<limit lower>` above `upper` (strict loading only; a warning otherwise).
    #[error("joint '{joint}' in {source_name}: <limit> lower {lower} is above upper {upper}")]
    LimitsReversed {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The joint.
        joint: String,
        /// The lower limit.
        lower: f64,
        /// The upper limit.
        upper: f64,
    },
    /// A `<mimic>` of a missing joint or of itself (strict loading only; a warning otherwise).
    #[error("joint '{joint}' in {source_name} mimics joint '{mimicked}', which {reason}")]
    InvalidMimic {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The joint.
        joint: String,
        /// The joint it mimics.
        mimicked: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// The document nests elements deeper than any URDF does.
    #[error("{source_name} nests elements more than {limit} deep (at <{element}>): not a URDF")]
    TooDeep {
        /// The file the URDF was read from (`<string>` for text).
        source_name: String,
        /// The XML element.
        element: String,
        /// The deepest nesting accepted.
        limit: usize,
    },
    /// A `package://` or relative mesh path that is not found on the search path.
    #[error("mesh '{filename}' not found (searched {})", searched.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "))]
    MeshNotFound {
        /// The mesh file name as written in the URDF.
        filename: String,
        /// The directories searched.
        searched: Vec<PathBuf>,
    },
}

/// A vector or matrix argument of the wrong size.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error(
    "argument '{argument}' has length {got}, expected {expected} (the model's number of {counted})"
)]
pub struct DimensionError {
    /// Name of the argument.
    pub argument: &'static str,
    /// Expected size.
    pub expected: usize,
    /// Size received.
    pub got: usize,
    /// What `expected` counts: configuration coordinates (nq), velocity coordinates (nv)
    /// or bodies.
    pub counted: &'static str,
}

impl DimensionError {
    /// Ok if `got == expected`, a vector of coordinates (nq long for `q`, nv otherwise).
    #[inline]
    pub fn check(
        argument: &'static str,
        expected: usize,
        got: usize,
    ) -> Result<(), DimensionError> {
        let counted = if argument == "q" {
            "configuration coordinates"
        } else {
            "velocity coordinates"
        };
        Self::check_counting(argument, expected, got, counted)
    }

    /// Ok if `got == expected`, one entry per body.
    #[inline]
    pub fn check_bodies(
        argument: &'static str,
        expected: usize,
        got: usize,
    ) -> Result<(), DimensionError> {
        Self::check_counting(argument, expected, got, "bodies")
    }

    #[inline]
    fn check_counting(
        argument: &'static str,
        expected: usize,
        got: usize,
        counted: &'static str,
    ) -> Result<(), DimensionError> {
        if got == expected {
            Ok(())
        } else {
            Err(DimensionError {
                argument,
                expected,
                got,
                counted,
            })
        }
    }
}

/// Why forward dynamics has no answer.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum DynamicsError {
    /// An argument of the wrong size.
    #[error(transparent)]
    Dimension(#[from] DimensionError),
    /// M(q) is singular: the coordinate moves no mass (see
    /// [`crate::ModelWarning::MasslessCoordinate`]).
    #[error(
        "the mass matrix is singular at the coordinate of joint '{joint}' (it moves no mass), \
         so forward dynamics is undefined; give its link mass and inertia"
    )]
    SingularMassMatrix {
        /// The joint.
        joint: String,
    },
}

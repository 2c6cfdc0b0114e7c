//! What a loaded model may be doubtful about: values a rigid body cannot quite have, or a
//! structure that leaves some algorithm undefined. Loading accepts them (as urdfdom and
//! Pinocchio do) and lists them in [`crate::Model::warnings`]; with
//! [`crate::LoadOptions::strict`] each is the [`crate::UrdfError`] given by
//! [`ModelWarning::into_error`].

use crate::error::UrdfError;
use thiserror::Error;

/// One doubtful part of a model, naming the link or joint.
#[derive(Clone, Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum ModelWarning {
    /// A moving link's rotational inertia has a zero (or rounding-level negative, then
    /// clamped to zero) principal moment: a point mass (sensor and camera frames) or a thin
    /// rod. Its dynamics are well defined.
    #[error(
        "link '{link}': inertia is only positive semi-definite (principal moments {moments:?}; \
         a point mass or a thin rod), accepted{}",
        if *clamped { " with the rounding-level negative moment set to zero" } else { "" }
    )]
    SingularInertia {
        /// The link.
        link: String,
        /// The principal moments of inertia [kg·m²].
        moments: [f64; 3],
        /// Whether rounding-level negatives were set to zero.
        clamped: bool,
    },
    /// Principal moments that no rigid body has (one exceeds the sum of the other two).
    #[error(
        "link '{link}': inertia breaks the triangle inequality (principal moments {moments:?}; \
         each should be at most the sum of the other two), accepted"
    )]
    TriangleInequality {
        /// The link.
        link: String,
        /// The principal moments of inertia [kg·m²].
        moments: [f64; 3],
    },
    /// A moving body without mass whose joint still moves mass further out (the "virtual"
    /// links of multi-axis hips and wrists).
    #[error(
        "link '{link}' moved by joint '{joint}' has no mass; accepted, since the links \
         further out give its coordinate inertia"
    )]
    MasslessBody {
        /// The link.
        link: String,
        /// The joint.
        joint: String,
    },
    /// A coordinate that moves no mass at all: the mass matrix is singular, so forward
    /// dynamics (and simulation) is undefined; RNEA, gravity, M and C are not.
    #[error(
        "joint '{joint}' moves no mass (link '{link}' and everything beyond it are massless): \
         the mass matrix is singular, so forward dynamics will refuse this model"
    )]
    MasslessCoordinate {
        /// The joint.
        joint: String,
        /// The link.
        link: String,
    },
    /// `<limit lower>` above `upper`.
    #[error("joint '{joint}': <limit> lower {lower} is above upper {upper}")]
    LimitsReversed {
        /// The joint.
        joint: String,
        /// The lower limit.
        lower: f64,
        /// The upper limit.
        upper: f64,
    },
    /// A `<mimic>` of a joint that does not exist, or of the joint itself. Mimic joints
    /// keep their own coordinate, so nothing depends on it.
    #[error("joint '{joint}' mimics joint '{mimicked}', which {reason}")]
    InvalidMimic {
        /// The joint.
        joint: String,
        /// The joint it mimics.
        mimicked: String,
        /// What is wrong.
        reason: &'static str,
    },
}

impl ModelWarning {
    /// The error this warning is under [`crate::LoadOptions::strict`].
    pub fn into_error(self, source_name: &str) -> UrdfError {
        let source_name = source_name.to_string();
        match self {
            ModelWarning::SingularInertia { link, moments, .. } => {
                UrdfError::InertiaNotPositiveDefinite {
                    source_name,
                    link,
                    moments,
                }
            }
            ModelWarning::TriangleInequality { link, moments } => UrdfError::TriangleInequality {
                source_name,
                link,
                moments,
            },
            ModelWarning::MasslessBody { link, joint }
            | ModelWarning::MasslessCoordinate { joint, link } => UrdfError::InvalidMass {
                source_name,
                link,
                mass: 0.0,
                reason: format!(
                    "it is moved by joint '{joint}' and, with the links fixed to it, has no \
                     mass; a moving link needs mass > 0"
                ),
            },
            ModelWarning::LimitsReversed {
                joint,
                lower,
                upper,
            } => UrdfError::LimitsReversed {
                source_name,
                joint,
                lower,
                upper,
            },
            ModelWarning::InvalidMimic {
                joint,
                mimicked,
                reason,
            } => UrdfError::InvalidMimic {
                source_name,
                joint,
                mimicked,
                reason,
            },
        }
    }
}

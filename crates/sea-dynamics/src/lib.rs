//! # sea-dynamics
//!
//! The robot: a URDF loaded into an immutable [`Model`] — fixed base, or a free-flyer
//! root as in Pinocchio ([`LoadOptions::floating`]) — and the rigid-body algorithms that run
//! on it with a preallocated [`Workspace`] (the Model/Data split of Pinocchio):
//!
//! | algorithm | function | result |
//! |---|---|---|
//! | forward kinematics | [`forward_kinematics`] | world placement of every body and frame |
//! | joint Jacobians | [`joint_jacobians`] | world motion axis of every joint |
//! | frame Jacobian | [`frame_jacobian`] | 6×n Jacobian of one frame, world / local / local-world-aligned |
//! | inverse dynamics | [`rnea`], [`rnea_with_external_forces`] | τ = M q̈ + C q̇ + g − Σ Jᵀ f_ext |
//! | gravity | [`gravity`] | g(q) |
//! | gravity and its rate | [`gravity_and_rate`] | g(q) and ġ = (∂g/∂q) q̇ in one pass |
//! | nonlinear effects | [`nonlinear_effects`] | C(q, q̇) q̇ + g(q) |
//! | Coriolis matrix | [`coriolis_matrix`] | C(q, q̇) with Ṁ − 2C skew-symmetric |
//! | mass matrix | [`mass_matrix`] | M(q) by the composite-rigid-body algorithm |
//! | forward dynamics | [`forward_dynamics`] | q̈ = M⁻¹(τ − C q̇ − g) |
//!
//! Series-elastic joint specs (stiffness K_j, damping D_j, reflected motor inertia B, …) are
//! attached by joint name with [`SeaSpec`] (see [`sea_spec`]); [`scaled_sea_spec`] builds one
//! for any fixed-base robot, scaled to its link inertias (the spec of `sea bench`). Spec
//! files are TOML, read with the default feature `toml` ([`SeaSpec::from_file`]); without
//! it a spec is built in code or deserialized from any serde format.
//!
//! Conventions: SI units, `f64`, one generalized coordinate per movable joint in
//! [`Model::joint_names`] order (a continuous joint is one angle). A free-flyer comes first,
//! in Pinocchio's layout: q = [x, y, z, quaternion x, y, z, w, joints] (nq = nv + 1),
//! v = [base linear velocity, base angular velocity (both in the base frame), joints];
//! [`Model::integrate`], [`Model::difference`], [`Model::neutral_configuration`] and
//! [`Model::random_configuration`] move on that space. Spatial vectors are Plücker
//! coordinates ([`spatial`]); 6-row Jacobians put the linear part first, then the angular
//! part (as Pinocchio does); rotations' log and left Jacobian are in [`so3`].
//!
//! Loading is lenient by default and lists what is doubtful in [`Model::warnings`]
//! ([`ModelWarning`]); [`LoadOptions::strict`] refuses it instead.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod configuration;
// The dense SPD solve of the simulator's steps and the Cartesian law: shared by the
// workspace's crates, not user API (see its module docs).
#[doc(hidden)]
pub mod dense;
pub mod error;
pub mod inertia;
mod joint;
pub mod model;
pub mod placement;
mod scaled_spec;
pub mod sea_spec;
pub mod so3;
pub mod spatial;
pub mod urdf;
pub mod warning;
pub mod workspace;

mod coriolis;
mod crba;
mod forward_dynamics;
mod gravity_rate;
mod kinematics;
mod rnea;

pub use coriolis::coriolis_matrix;
pub use crba::mass_matrix;
pub use error::{DimensionError, DynamicsError, SeaSpecError, UrdfError};
pub use forward_dynamics::{forward_dynamics, mass_matrix_and_nonlinear_effects};
pub use gravity_rate::gravity_and_rate;
pub use inertia::Inertia;
pub use kinematics::{
    forward_kinematics, frame_jacobian, frame_placements, joint_jacobians, JacobianFrame,
};
pub use model::{
    CollisionShape, Frame, FrameKind, Geometry, JointInfo, JointKind, JointLimits, Mimic, Model,
};
pub use placement::Placement;
pub use rnea::{gravity, nonlinear_effects, rnea, rnea_with_external_forces};
pub use scaled_spec::{scaled_sea_spec, SCALED_END_STOP_HZ, SCALED_SPRING_HZ};
pub use sea_spec::{
    EndStop, EndStopSpec, FrictionSpec, JointSpec, MatricesSpec, MotorFriction, SeaJoints, SeaSpec,
};
pub use spatial::{Force, Motion};
pub use urdf::{resolve_package_path, LoadOptions, RootJoint};
pub use warning::ModelWarning;
pub use workspace::Workspace;

//! The link-side interface: how the links move under the joint torques, whatever computes
//! it (reduced coordinates with our own dynamics, or a rapier3d multibody with contacts).
//!
//! The joints the trait's vectors (q, q̇, τ_j, τ_ext) run over are the actuated ones, each
//! driven by one SEA; a free-flying base (a legged robot's trunk) is part of the link side
//! but has no actuator, and is read and set on its own ([`LinkBackend::base`]).

pub(crate) mod base;
#[cfg(feature = "rapier")]
pub(crate) mod rapier;
pub(crate) mod reduced;

use crate::contact::collision::SkippedMesh;
use crate::error::{check_finite, SimError};
use crate::links::base::BaseState;
use nalgebra::{DMatrix, DVector, Vector3};
use sea_dynamics::SeaJoints;

/// What drives the joints during one physics step.
#[derive(Clone, Copy, Debug)]
pub enum JointDrive<'a> {
    /// The SEA coupling (27), τ_j = K_j (θ − q) + D_j (θ̇ − q̇), towards the motor state at the
    /// end of the step; the backend treats it implicitly in the link velocity.
    Spring {
        /// K_j and D_j (and [`SeaJoints::coupling_torque`], the coupling's one definition).
        sea: &'a SeaJoints,
        /// θ⁺, the motor position at the end of the step.
        motor_position: &'a DVector<f64>,
        /// θ̇⁺, the motor velocity at the end of the step.
        motor_velocity: &'a DVector<f64>,
    },
    /// Joint torques applied directly (the ideal torque source, τ_j ≡ τ_d).
    Torque(&'a DVector<f64>),
}

/// The joint torque of an implicit-midpoint plant step
/// ([`crate::Integrator::ImplicitMidpoint`]), affine in the links' midpoint velocity
/// q̇̄ = (q̇ + q̇⁺)/2: τ̄_j = a − R q̇̄. It is the SEA coupling (27) with the motor side
/// eliminated ([`crate::SeaPlant`] builds it), or the ideal torque source (R = 0).
#[derive(Clone, Copy, Debug)]
pub struct MidpointDrive<'a> {
    /// a [N·m].
    pub torque: &'a DVector<f64>,
    /// R [N·m·s/rad], symmetric positive semi-definite.
    pub rate: &'a DMatrix<f64>,
}

/// A contact of a robot body with the world in the last step.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactForce {
    /// The robot link in contact.
    pub link: String,
    /// The obstacle touched.
    pub obstacle: String,
    /// Total contact force on the link, world frame \[N\].
    pub force: Vector3<f64>,
    /// Deepest penetration \[m\].
    pub depth: f64,
}

/// The link side of the plant, M(q) q̈ + C q̇ + g + D_l q̇ = τ_j + τ_stop + τ_ext.
pub trait LinkBackend {
    /// Number of (actuated) joints.
    fn dof(&self) -> usize;

    /// Link positions q of the joints.
    fn position(&self) -> &DVector<f64>;

    /// Link velocities q̇ of the joints.
    fn velocity(&self) -> &DVector<f64>;

    /// Sets the joints' state (q, q̇); a free-flying base keeps its own.
    fn set_state(
        &mut self,
        position: &DVector<f64>,
        velocity: &DVector<f64>,
    ) -> Result<(), SimError>;

    /// Advances by `dt` under `drive`, with extra joint torques `external` (e.g. a
    /// disturbance; zeros for none). Returns the joint torque τ_j the drive applied over the
    /// step.
    fn step(
        &mut self,
        drive: JointDrive<'_>,
        external: &DVector<f64>,
        dt: f64,
    ) -> Result<&DVector<f64>, SimError>;

    /// Whether the backend implements [`LinkBackend::step_midpoint`] (default: no).
    fn supports_midpoint(&self) -> bool {
        false
    }

    /// One implicit-midpoint step of length `dt` under `drive` and the extra joint torques
    /// `external` (held over the step): M (q̇⁺ − q̇) = dt (τ̄_j − C q̇ − g − D_l q̇̄ + τ_stop + τ_ext)
    /// at the midpoint, q⁺ = q + dt q̇̄ (the plant's module `midpoint`). Returns the midpoint
    /// velocity q̇̄. The default refuses: the backend integrates its link side its own way.
    fn step_midpoint(
        &mut self,
        drive: MidpointDrive<'_>,
        external: &DVector<f64>,
        dt: f64,
    ) -> Result<&DVector<f64>, SimError> {
        let _ = (drive, external, dt);
        Err(SimError::InvalidConfig {
            field: "integrator".into(),
            reason: "this link backend has no implicit-midpoint step".into(),
        })
    }

    /// The free-flying base's pose and twist (`None`, the default: the base is fixed).
    fn base(&self) -> Option<BaseState> {
        None
    }

    /// Sets the free-flying base's pose and twist; the joints keep their state. The
    /// default refuses: the base is fixed.
    fn set_base(&mut self, base: &BaseState) -> Result<(), SimError> {
        let _ = base;
        Err(fixed_base(None))
    }

    /// Contacts with the world in the last step (none for a backend without obstacles).
    fn contacts(&self) -> &[ContactForce];

    /// The links that can report contacts (those with a collision shape, when there are
    /// obstacles), in body order.
    fn contact_links(&self) -> &[String];

    /// Collision meshes that were not turned into colliders (their files are not on the
    /// search path), when there are obstacles.
    fn skipped_meshes(&self) -> &[SkippedMesh];
}

/// The error of [`LinkBackend::set_base`] for a robot with a fixed base (`robot`: its
/// name, if known).
pub(crate) fn fixed_base(robot: Option<&str>) -> SimError {
    let robot = robot.map_or_else(|| "the robot".to_string(), |name| format!("robot '{name}'"));
    SimError::InvalidConfig {
        field: "robot.base".into(),
        reason: format!(
            "{robot} has a fixed base (load it with a free-flyer root, base = \"floating\")"
        ),
    }
}

/// Checks a state given to [`LinkBackend::set_state`]: one finite entry per joint.
pub(crate) fn check_state(
    time: f64,
    joint_names: &[String],
    position: &DVector<f64>,
    velocity: &DVector<f64>,
) -> Result<(), SimError> {
    for (what, v) in [("position", position), ("velocity", velocity)] {
        if v.len() != joint_names.len() {
            return Err(SimError::Dimension {
                what,
                expected: joint_names.len(),
                got: v.len(),
            });
        }
    }
    check_finite(time, "initial link position", position, joint_names)?;
    check_finite(time, "initial link velocity", velocity, joint_names)
}

impl<B: LinkBackend + ?Sized> LinkBackend for Box<B> {
    fn dof(&self) -> usize {
        (**self).dof()
    }

    fn position(&self) -> &DVector<f64> {
        (**self).position()
    }

    fn velocity(&self) -> &DVector<f64> {
        (**self).velocity()
    }

    fn set_state(
        &mut self,
        position: &DVector<f64>,
        velocity: &DVector<f64>,
    ) -> Result<(), SimError> {
        (**self).set_state(position, velocity)
    }

    fn step(
        &mut self,
        drive: JointDrive<'_>,
        external: &DVector<f64>,
        dt: f64,
    ) -> Result<&DVector<f64>, SimError> {
        (**self).step(drive, external, dt)
    }

    fn supports_midpoint(&self) -> bool {
        (**self).supports_midpoint()
    }

    fn step_midpoint(
        &mut self,
        drive: MidpointDrive<'_>,
        external: &DVector<f64>,
        dt: f64,
    ) -> Result<&DVector<f64>, SimError> {
        (**self).step_midpoint(drive, external, dt)
    }

    fn base(&self) -> Option<BaseState> {
        (**self).base()
    }

    fn set_base(&mut self, base: &BaseState) -> Result<(), SimError> {
        (**self).set_base(base)
    }

    fn contacts(&self) -> &[ContactForce] {
        (**self).contacts()
    }

    fn contact_links(&self) -> &[String] {
        (**self).contact_links()
    }

    fn skipped_meshes(&self) -> &[SkippedMesh] {
        (**self).skipped_meshes()
    }
}

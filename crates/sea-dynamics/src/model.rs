//! The robot model: an immutable kinematic tree of rigid bodies, one per movable joint,
//! with named frames, joint metadata and collision geometry.
//!
//! Fixed joints are merged into their parent body (the child's inertia lumped into the
//! parent) and kept as named frames. The URDF root link is the fixed base ("world"), or,
//! with a free-flyer root ([`crate::RootJoint::FreeFlyer`]), the first body, moved by a
//! 6-DOF joint with 7 configuration numbers (position, unit quaternion x y z w).

use crate::inertia::Inertia;
use crate::joint::JointModel;
use crate::placement::Placement;
use crate::urdf::RootJoint;
use crate::warning::ModelWarning;
use nalgebra::{DVector, Vector3};

/// How a movable joint moves its body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, within position limits.
    Revolute,
    /// Rotation about the axis without limits (one angle, not cos/sin).
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// The URDF spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }

    /// True for revolute and continuous joints.
    pub fn is_rotational(&self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }
}

/// URDF `<limit>` of a joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit [rad or m] (−∞ for a continuous joint).
    pub lower: f64,
    /// Upper position limit [rad or m] (+∞ for a continuous joint).
    pub upper: f64,
    /// Effort limit [N·m or N].
    pub effort: f64,
    /// Velocity limit [rad/s or m/s].
    pub velocity: f64,
}

/// URDF `<mimic>`: reported, not enforced. As in Pinocchio's default, a mimic joint keeps an
/// independent coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    /// The joint that is mimicked.
    pub joint: String,
    /// q = multiplier · q_joint + offset.
    pub multiplier: f64,
    /// See `multiplier`.
    pub offset: f64,
}

/// Everything the URDF says about one movable joint, beyond its kinematics.
#[derive(Clone, Debug, PartialEq)]
pub struct JointInfo {
    /// Joint name (also the name of its coordinate).
    pub name: String,
    /// Kind of motion.
    pub kind: JointKind,
    /// Unit axis in the joint (= child body) frame.
    pub axis: Vector3<f64>,
    /// Parent link in the URDF.
    pub parent_link: String,
    /// Child link in the URDF (the body this joint moves).
    pub child_link: String,
    /// `<limit>`.
    pub limits: JointLimits,
    /// `<dynamics damping>` [N·m·s/rad], 0 when absent.
    pub damping: f64,
    /// `<dynamics friction>` [N·m], 0 when absent.
    pub friction: f64,
    /// `<mimic>`, if any.
    pub mimic: Option<Mimic>,
}

/// What a [`Frame`] stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// A URDF link (including links merged into their parent by fixed joints).
    Link,
    /// A movable joint (coincides with its child body frame).
    Joint,
    /// A fixed joint (coincides with its child link frame).
    FixedJoint,
}

/// A named frame rigidly attached to a body (or to the fixed base).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Link or joint name.
    pub name: String,
    /// What it stands for.
    pub kind: FrameKind,
    /// The body it is attached to; `None` for the fixed base.
    pub body: Option<usize>,
    /// Placement of the frame in the body frame.
    pub placement: Placement,
}

/// URDF collision geometry.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// Box with full side lengths \[m\].
    Box {
        /// Full side lengths \[m\].
        size: Vector3<f64>,
    },
    /// Cylinder along its local z axis.
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
    },
    /// Capsule along its local z axis (cylinder length, without the caps).
    Capsule {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// Mesh file, as written in the URDF (resolve with [`crate::urdf::resolve_package_path`]).
    Mesh {
        /// The mesh file name as written in the URDF.
        filename: String,
        /// Scale per axis.
        scale: Vector3<f64>,
    },
}

/// One `<collision>` element, attached to a body.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionShape {
    /// The URDF link that declared it.
    pub link: String,
    /// The body it moves with; `None` for the fixed base.
    pub body: Option<usize>,
    /// Placement of the geometry in the body frame.
    pub placement: Placement,
    /// The shape.
    pub geometry: Geometry,
}

/// A kinematic tree of rigid bodies, one per movable joint, in topological order (a
/// body's parent comes before it). Body `i` is moved by joint `i`: for a fixed base the
/// joint is [`Model::joints`]`[i]` and its coordinate `q[i]`; with a free-flyer root, body
/// 0 is the base (coordinates `q[0..7]`, `v[0..6]`) and body `i + 1` is moved by
/// `joints()[i]` (see [`Model::velocity_index`], [`Model::configuration_index`]).
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) root_link: String,
    pub(crate) root_joint: RootJoint,
    pub(crate) parents: Vec<Option<usize>>,
    /// The movable one-coordinate joints, in body order.
    pub(crate) joints: Vec<JointInfo>,
    /// Name of the joint that moves each body ("root_joint" for an added free-flyer).
    pub(crate) body_joint_names: Vec<String>,
    pub(crate) joint_models: Vec<JointModel>,
    /// Placement of joint `i`'s frame in its parent body frame at q = 0.
    pub(crate) joint_placements: Vec<Placement>,
    /// Inertia of body `i` (with its fixed-attached links) in its own frame.
    pub(crate) inertias: Vec<Inertia>,
    /// First configuration and first velocity index of each body's joint.
    pub(crate) idx_q: Vec<usize>,
    pub(crate) idx_v: Vec<usize>,
    /// The tree over velocity coordinates (a multi-DOF joint is a chain of its DOFs): the
    /// parent DOF of each DOF, as Featherstone's λ for the sparse factorization (RBDA §6.5).
    pub(crate) dof_parent: Vec<Option<usize>>,
    pub(crate) nq: usize,
    pub(crate) frames: Vec<Frame>,
    pub(crate) collisions: Vec<CollisionShape>,
    pub(crate) gravity: Vector3<f64>,
    /// For each body, the last body of its subtree (bodies are in depth-first order, so the
    /// subtree of `i` is `i..=subtree_end[i]`).
    pub(crate) subtree_end: Vec<usize>,
    pub(crate) warnings: Vec<ModelWarning>,
}

impl Model {
    /// Robot name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The URDF root link (the fixed base, or the free-flying base body).
    pub fn root_link(&self) -> &str {
        &self.root_link
    }

    /// How the root link is attached to the world.
    pub fn root_joint(&self) -> RootJoint {
        self.root_joint
    }

    /// True with a free-flyer root.
    pub fn is_floating(&self) -> bool {
        self.root_joint == RootJoint::FreeFlyer
    }

    /// Number of velocity coordinates (= movable joints for a fixed base, + 6 for a
    /// free-flyer).
    pub fn nv(&self) -> usize {
        self.dof_parent.len()
    }

    /// Number of configuration coordinates (= nv for a fixed base, nv + 1 with a
    /// free-flyer, whose orientation is a unit quaternion).
    pub fn nq(&self) -> usize {
        self.nq
    }

    /// Number of moving bodies (one per movable joint, the free-flyer included).
    pub fn nbodies(&self) -> usize {
        self.parents.len()
    }

    /// The movable one-coordinate joints' names, in coordinate order (the free-flyer, which
    /// is not one of [`Model::joints`], comes before them).
    pub fn joint_names(&self) -> impl ExactSizeIterator<Item = &str> + '_ {
        self.joints.iter().map(|j| j.name.as_str())
    }

    /// Index of a movable joint in [`Model::joints`]; for a fixed base this is its
    /// coordinate index (in general: [`Model::velocity_index`]).
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index in v (and in τ, rows of M) of a movable joint's coordinate.
    pub fn velocity_index(&self, name: &str) -> Option<usize> {
        self.joint_index(name)
            .map(|k| k + self.nv() - self.joints.len())
    }

    /// Index in q of a movable joint's coordinate.
    pub fn configuration_index(&self, name: &str) -> Option<usize> {
        self.joint_index(name)
            .map(|k| k + self.nq - self.joints.len())
    }

    /// The name of the joint that velocity coordinate `k` belongs to ("root_joint" for a
    /// free-flyer the URDF does not name).
    pub fn dof_joint_name(&self, k: usize) -> &str {
        let body = self.idx_v.partition_point(|&start| start <= k) - 1;
        &self.body_joint_names[body]
    }

    /// The velocity coordinates of body `i`'s own joint (six for a free-flyer, one for
    /// every other body): the columns of its motion subspace in v, τ and M.
    pub fn body_velocity_range(&self, i: usize) -> std::ops::Range<usize> {
        let start = self.idx_v[i];
        start..start + self.joint_models[i].nv()
    }

    /// The URDF link that body `i` is (the root link for a free-flying base, else its
    /// joint's child link).
    pub fn body_link(&self, i: usize) -> &str {
        let offset = self.nbodies() - self.joints.len();
        if i < offset {
            &self.root_link
        } else {
            &self.joints[i - offset].child_link
        }
    }

    /// The movable one-coordinate joints, in coordinate order.
    pub fn joints(&self) -> &[JointInfo] {
        &self.joints
    }

    /// What was accepted although doubtful (see [`crate::LoadOptions`]), naming link or
    /// joint.
    pub fn warnings(&self) -> &[ModelWarning] {
        &self.warnings
    }

    /// Parent body of body `i` (`None`: the fixed base).
    pub fn parent(&self, i: usize) -> Option<usize> {
        self.parents[i]
    }

    /// Placement of joint `i`'s frame in its parent body frame at q = 0.
    pub fn joint_placement(&self, i: usize) -> &Placement {
        &self.joint_placements[i]
    }

    /// Inertia of body `i` in its own frame, with the links fixed to it lumped in.
    pub fn body_inertia(&self, i: usize) -> &Inertia {
        &self.inertias[i]
    }

    /// Total mass of the moving bodies.
    pub fn total_mass(&self) -> f64 {
        self.inertias.iter().map(|i| i.mass).sum()
    }

    /// All named frames (links and joints).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Index of a frame by name; a link frame is preferred when a joint has the same name.
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames
            .iter()
            .position(|f| f.name == name && f.kind == FrameKind::Link)
            .or_else(|| self.frames.iter().position(|f| f.name == name))
    }

    /// Collision geometry of all links.
    pub fn collisions(&self) -> &[CollisionShape] {
        &self.collisions
    }

    /// Gravity acceleration in the world frame (default (0, 0, −9.81) m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The same model with another gravity vector.
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Self {
        self.gravity = gravity;
        self
    }

    /// True if body `ancestor` is `body` or on the path from `body` to the base.
    pub fn is_ancestor(&self, ancestor: usize, body: usize) -> bool {
        ancestor <= body && body <= self.subtree_end[ancestor]
    }

    /// Lower position limits, one per configuration coordinate (a free-flyer's seven are
    /// −∞ for the position and −1 for the quaternion).
    pub fn lower_limits(&self) -> DVector<f64> {
        self.limits(|l| l.lower, f64::NEG_INFINITY, -1.0)
    }

    /// Upper position limits, one per configuration coordinate (+∞ and +1 for a
    /// free-flyer).
    pub fn upper_limits(&self) -> DVector<f64> {
        self.limits(|l| l.upper, f64::INFINITY, 1.0)
    }

    fn limits(
        &self,
        bound: fn(&JointLimits) -> f64,
        position: f64,
        quaternion: f64,
    ) -> DVector<f64> {
        let base = self.nq - self.joints.len();
        let base_bounds = (0..base).map(|k| if k < 3 { position } else { quaternion });
        DVector::from_iterator(
            self.nq,
            base_bounds.chain(self.joints.iter().map(|j| bound(&j.limits))),
        )
    }
}

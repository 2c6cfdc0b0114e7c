//! The rapier3d link side: the robot as one rapier multibody (reduced coordinates) with
//! contacts against world obstacles.
//!
//! Built from the same [`Model`] and [`SeaJoints`] as [`crate::ReducedLinks`]:
//!
//! - a fixed root rigid body for the base (world frame = URDF root-link frame), carrying the
//!   base's collision shapes; or, for a model with a free-flyer root
//!   ([`Model::is_floating`]), a dynamic root: the base is model body 0, the multibody's
//!   root link, which rapier moves with a free joint (six more dofs before the joints'). Its
//!   rigid-body frame is the base frame moved to the base's centre of mass (see [`FreeRoot`]);
//! - one dynamic rigid body per model body, whose rigid-body frame *is* the model's body
//!   (joint) frame, with the URDF mass, centre of mass and inertia about the centre of mass
//!   (diagonalised into principal moments and a principal frame, as rapier stores it); the
//!   colliders have density 0, so only the URDF sets the mass;
//! - one multibody joint per model joint, revolute or prismatic along the model's joint axis:
//!   rapier's joint axis is the local x axis of its two joint frames, so with `R_a` the
//!   rotation taking x to the axis `a` (given in the joint frame), the frame on the parent is
//!   `joint_placement(i) ∘ R_a` and the frame on the child is `R_a`; then rapier's
//!   `body_to_parent = joint_placement(i) ∘ R_a ∘ Rot_x(q) ∘ R_a⁻¹ = joint_placement(i) ∘ Rot_a(q)`,
//!   exactly sea-dynamics' joint model (a translation `q a` for a prismatic joint).
//!
//! One [`LinkBackend::step`] of length h:
//!
//! - the SEA coupling τ_j = K_j (θ⁺ − q⁺) + D_j (θ̇⁺ − q̇⁺) is the multibody's own implicit
//!   joint spring and damping, which rapier puts into the augmented mass matrix it factorises
//!   anyway: with q⁺ = q + h q̇⁺ it solves (M + h d + h² k) q̈ = f − k (q − rest) − k h q̇ − d q̇,
//!   i.e. the force −k (q⁺ − rest) − d q̇⁺ exactly. So per joint: spring stiffness k = K_jj
//!   towards rest = θ⁺, damping d = D_jj added to the link damping, and the pull D_jj θ̇⁺ of the
//!   damper (known at the start of the step) as a generalized force. The step is one exact
//!   linear solve, no constraint iterations (an earlier version used rapier's force-based
//!   joint motors, solved by Gauss–Seidel: 18 % more instructions per step and about 3× the
//!   discretisation difference to [`crate::ReducedLinks`]). K_j and D_j must be diagonal
//!   (uncoupled SEAs);
//! - an end stop that is penetrated at the start of the step is folded into the same spring
//!   and damper, as one spring-damper equivalent to the two in parallel: stiffness K + k_s
//!   towards (K θ⁺ + k_s·bound)/(K + k_s), damping D + d_s with the pull D θ̇⁺; so the stiff
//!   stop is implicit too;
//! - the link damping D_l (and, if [`RapierOptions::urdf_joint_damping`], the URDF
//!   `<dynamics damping>`) is rapier's multibody joint damping, implicit in q̇⁺;
//! - [`JointDrive::Torque`] and the `external` torques are generalized joint forces: for a
//!   revolute joint a torque τ·a_world on the child body and −τ·a_world on the parent body,
//!   for a prismatic joint a force pair along the axis at the joint origin;
//! - gravity is [`Model::gravity`].
//!
//! Contacts between bodies of the robot are off (multibody self-contacts disabled, and the
//! robot's colliders only collide with obstacle colliders); contacts between the robot and the
//! [`Obstacle`]s are on, conditioned by [`ContactConditioning`] (contacts that no joint can
//! resolve are carried by the joints; initial penetrations are pushed out gently). A
//! collision mesh collides as its convex hull (see [`crate::contact::collision`]); one whose file is
//! not on the search path is listed in [`LinkBackend::skipped_meshes`].

use crate::contact::collision::{
    CollisionWorld, ContactLog, Obstacle, SkippedMesh, DEFAULT_PENETRATION_BOUND,
};
use crate::convert;
use crate::error::{check_finite, SimError};
use crate::links::base::BaseState;
use crate::links::{check_state, fixed_base, ContactForce, JointDrive, LinkBackend};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rapier3d_f64::prelude::{
    CCDSolver, ColliderSet, ContactModificationContext, DefaultBroadPhase, Group, ImpulseJointSet,
    IntegrationParameters, IslandManager, MultibodyIndex, MultibodyJointSet, NarrowPhase,
    PhysicsHooks, PhysicsPipeline, RigidBodyHandle, RigidBodySet, SoftBodySet,
};
use sea_dynamics::{EndStop, Model, Placement, SeaJoints};
use std::path::PathBuf;
use std::sync::Arc;

mod assembly;
use assembly::{integration_parameters, Assembly};

/// Settings of [`RapierLinks`].
#[derive(Clone, Debug, PartialEq)]
pub struct RapierOptions {
    /// A robot body deeper than this in an obstacle stops the run with
    /// [`SimError::Penetration`] \[m\].
    pub penetration_bound: f64,
    /// Solver substeps per step (rapier's `num_solver_iterations`, default 1): each substep
    /// rebuilds and factorises the multibody mass matrix (the bulk of a step's cost) and the
    /// contact constraints. One substep makes the link side one implicit step of the same
    /// length as the plant's motor half step (the splitting [`crate::ReducedLinks`] uses);
    /// more substeps resolve the link side finer within the step, which changes the result by
    /// O(h ω) for stiff SEA modes.
    pub substeps: usize,
    /// Projected Gauss–Seidel sweeps per substep (rapier's `num_internal_pgs_iterations`,
    /// default 8, plus rapier's one stabilisation sweep) over the contacts. The SEA coupling,
    /// link damping and end stops are not constraints (they are solved exactly with the mass
    /// matrix), so without contacts this costs nothing.
    pub pgs_iterations: usize,
    /// Add the URDF `<dynamics damping>` of each joint to the link damping D_l.
    /// [`crate::ReducedLinks`] ignores it, so leave it off to compare the two.
    pub urdf_joint_damping: bool,
    /// Coulomb friction coefficient of the robot/obstacle contacts (combined by rapier's
    /// default rule, the average).
    pub contact_friction: f64,
}

impl Default for RapierOptions {
    fn default() -> Self {
        Self {
            penetration_bound: DEFAULT_PENETRATION_BOUND,
            substeps: 1,
            pgs_iterations: 8,
            urdf_joint_damping: false,
            contact_friction: 0.5,
        }
    }
}

/// Who owns a collider (its `user_data`): the base, robot body `i` (stored as `i + 1`), or
/// obstacle `j` (stored as `OBSTACLE_TAG | j`).
const OBSTACLE_TAG: u128 = 1 << 64;

/// Index of a revolute (angular x) and a prismatic (linear x) joint's coordinate in rapier's
/// spatial joint layout (linear x, y, z, then angular x, y, z), as
/// `MultibodyJoint::set_spring` takes it.
const SPRING_LINEAR_X: usize = 0;
const SPRING_ANGULAR_X: usize = 3;

const ROBOT_GROUP: Group = Group::GROUP_1;
const OBSTACLE_GROUP: Group = Group::GROUP_2;

/// A robot/obstacle contact point whose normal is this close to perpendicular to the motion
/// every joint gives the point (the cosine) is carried by the joints' bearings: see
/// [`ContactConditioning`].
const DEGENERATE_COSINE: f64 = 1e-6;

/// The largest joint speed (rad/s, m/s) that the correction of one contact point's
/// penetration may ask for: see [`ContactConditioning`].
const MAX_RECOVERY_JOINT_SPEED: f64 = 1.0;

/// Conditions the robot/obstacle contacts before rapier solves them.
///
/// Rapier solves a contact point with the impulse `r (b − J q̇)`, where `J` is the row of the
/// multibody's contact Jacobian (the motion of the point along the normal n̂ per unit joint
/// velocity: n̂ · (a_k × (p − o_k)) for a revolute joint k with world axis a_k through o_k,
/// n̂ · a_k for a prismatic one), `r = 1 / (J M⁻¹ Jᵀ)`, and `b` the penetration correction
/// (rapier's contact spring, at most its `max_corrective_velocity`). A contact whose normal
/// no joint can move along (a disc turning about its axis, pressed radially or axially) has
/// `J = 0` up to rounding, so `r` is ~10³⁰ and the impulses are nonsense (≈ 10¹⁹ N on the
/// 1-DOF rig started 3 mm into a box, the disc turning by 10³ rad in one step); a small but
/// non-zero `J` makes the correction turn the joints at `b / |J|`. So, per contact point:
///
/// - if the normal is perpendicular, to [`DEGENERATE_COSINE`], to the motion each joint gives
///   the point (max_k |J_k| / |p − o_k| for revolute joints, |J_k| for prismatic ones), the
///   point is dropped from the solver: the rigid joints carry that load (the contact is still
///   reported with its depth, at zero force);
/// - otherwise its penetration is clipped, for the correction only, to the depth that
///   rapier's contact spring (`erp_inv_dt`, [1/s]) resolves at joint speed
///   [`MAX_RECOVERY_JOINT_SPEED`] or less: `depth ≤ v_max · max_k |J_k| / erp_inv_dt`. With a
///   lever of centimetres or more (the usual contact) the clip is a centimetre or more, beyond
///   the contacts' working depths, so only ill-conditioned contacts are affected; an initial
///   penetration is then pushed out gently, not in one violent step (the cap is per point: a
///   manifold of several points can ask for a few times it).
struct ContactConditioning {
    /// Per joint: the rapier body of its child (whose frame is the joint frame), the joint
    /// axis in that frame, revolute or prismatic.
    joints: Vec<(RigidBodyHandle, Vector3<f64>, bool)>,
    /// Per body: the joints that move it (its own and its ancestors').
    chains: Vec<Vec<usize>>,
    /// The free root's rigid body, which moves every body (`None`: a fixed base).
    free_root: Option<RigidBodyHandle>,
    /// Rapier's contact-spring rate for robot/obstacle contacts at the current substep [1/s].
    erp_inv_dt: f64,
}

impl ContactConditioning {
    /// max_k |J_k| of the point `p` of `body` along `normal` (world frame), and max_k of
    /// |J_k| / |p − o_k| (revolute) or |J_k| (prismatic): the cosine between the normal and
    /// the fastest motion of the point, scale-free. A free root's dofs count as three
    /// prismatic joints along the world axes and three revolute ones about them through the
    /// root's origin.
    fn lever(
        &self,
        bodies: &RigidBodySet,
        body: usize,
        normal: &Vector3<f64>,
        p: &Vector3<f64>,
    ) -> (f64, f64) {
        let joints = self.chains[body].iter().map(|&k| {
            let (handle, axis, rotational) = &self.joints[k];
            let pose = bodies[*handle].position();
            (
                convert::rotate(pose, axis),
                convert::translation(pose),
                *rotational,
            )
        });
        let free = self.free_root.into_iter().flat_map(|root| {
            let origin = convert::translation(bodies[root].position());
            (0..6).map(move |k| (Vector3::ith(k % 3, 1.0), origin, k >= 3))
        });
        joints
            .chain(free)
            .map(|(a, origin, rotational)| {
                if rotational {
                    let r = p - origin;
                    let j = normal.dot(&a.cross(&r)).abs();
                    (j, j / r.norm().max(f64::MIN_POSITIVE))
                } else {
                    let j = normal.dot(&a).abs();
                    (j, j)
                }
            })
            .fold((0.0, 0.0), |(l, c), (j, cj)| (l.max(j), c.max(cj)))
    }
}

impl PhysicsHooks for ContactConditioning {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let tag = |h| context.colliders.get(h).map_or(0, |c| c.user_data);
        let (t1, t2) = (tag(context.collider1), tag(context.collider2));
        let (body_tag, robot_first) = if t2 & OBSTACLE_TAG != 0 {
            (t1, true)
        } else if t1 & OBSTACLE_TAG != 0 {
            (t2, false)
        } else {
            return;
        };
        if body_tag == 0 || body_tag & OBSTACLE_TAG != 0 {
            return; // a fixed base, or two obstacles
        }
        let body = (body_tag - 1) as usize;
        let bodies = context.bodies;
        let Some(rigid) = context.rigid_mut() else {
            return;
        };
        let normal = convert::vector_from(*rigid.normal);
        rigid.solver_contacts.retain_mut(|c| {
            // inside the hook the anchors are world points
            let p = convert::vector_from(if robot_first { c.anchor1 } else { c.anchor2 });
            let (lever, cosine) = self.lever(bodies, body, &normal, &p);
            if cosine < DEGENERATE_COSINE {
                return false;
            }
            c.dist = c
                .dist
                .max(-MAX_RECOVERY_JOINT_SPEED * lever / self.erp_inv_dt);
            true
        });
    }
}

/// Per joint: what moves it and how it is read back.
#[derive(Clone, Copy, Debug)]
struct JointSlot {
    /// Rapier rigid body of the model body.
    body: RigidBodyHandle,
    /// Rigid body of the parent (the base for a root body).
    parent: RigidBodyHandle,
    /// Multibody link id.
    link: usize,
    /// Index in the multibody's generalized velocity.
    dof: usize,
    /// Revolute (angular x) or prismatic (linear x).
    rotational: bool,
    /// Joint axis in the child body frame (= joint frame).
    axis: Vector3<f64>,
    /// Link damping (D_l, plus the URDF damping if asked for).
    damping: f64,
}

/// A free-flying base as the multibody's dynamic root.
///
/// Rapier's free joint treats its linear velocity as the velocity of the root body's
/// centre of mass (the mass matrix is built with rigid-body velocities at the centre of
/// mass) but integrates it as the velocity of the rigid-body frame's origin, about which it
/// also turns the body. The two agree only if that origin is the centre of mass, so the
/// root's rigid-body frame is the base frame translated to the base's centre of mass `c`:
/// base pose = root pose ∘ T(−c); its twist is (v_c − ω × R c, ω).
#[derive(Clone, Copy, Debug)]
struct FreeRoot {
    /// The base's rigid body.
    body: RigidBodyHandle,
    /// The base's centre of mass in the base frame [m].
    com: Vector3<f64>,
}

impl FreeRoot {
    /// The rapier frame of a base with centre of mass `com`, in the base frame: T(c).
    fn frame_at(com: Vector3<f64>) -> Placement {
        Placement::new(Matrix3::identity(), com)
    }

    fn frame(&self) -> Placement {
        Self::frame_at(self.com)
    }
}

/// Links as a rapier3d multibody, with world obstacles and contacts.
pub struct RapierLinks {
    model: Arc<Model>,
    joint_names: Vec<String>,
    obstacle_names: Vec<String>,
    slots: Vec<JointSlot>,
    /// The rigid body of each model body.
    body_handles: Vec<RigidBodyHandle>,
    free_root: Option<FreeRoot>,
    end_stops: Vec<Option<EndStop>>,
    /// The robot's multibody (`None` for a model without joints).
    multibody: Option<MultibodyIndex>,
    options: RapierOptions,
    skipped: Vec<SkippedMesh>,
    // rapier
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    gravity: Vector3<f64>,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    hooks: ContactConditioning,
    // state
    time: f64,
    position: DVector<f64>,
    velocity: DVector<f64>,
    joint_torque: DVector<f64>,
    generalized_force: DVector<f64>,
    /// A displacement of every multibody dof (the free root's first), for `set_state`.
    displacement: Vec<f64>,
    contacts: ContactLog,
    contact_links: Vec<String>,
}

impl std::fmt::Debug for RapierLinks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RapierLinks")
            .field("model", &self.model.name())
            .field("time", &self.time)
            .field("position", &self.position)
            .field("velocity", &self.velocity)
            .field("obstacles", &self.obstacle_names)
            .field("skipped_meshes", &self.skipped)
            .finish_non_exhaustive()
    }
}

impl RapierLinks {
    /// The links of `model` with the link damping and end stops of `sea`, no obstacles and
    /// default options, at rest at q = 0.
    pub fn new(model: Arc<Model>, sea: &SeaJoints) -> Result<Self, SimError> {
        Self::with_obstacles(model, sea, &[], RapierOptions::default(), &[])
    }

    /// The links of `model` with the link damping and end stops of `sea`, among `obstacles`,
    /// at rest at q = 0. Collision meshes resolve against `mesh_search_path` (those not
    /// found are reported in [`LinkBackend::skipped_meshes`]).
    pub fn with_obstacles(
        model: Arc<Model>,
        sea: &SeaJoints,
        obstacles: &[Obstacle],
        options: RapierOptions,
        mesh_search_path: &[PathBuf],
    ) -> Result<Self, SimError> {
        let n = model.joints().len();
        if sea.dof() != n {
            return Err(SimError::Dimension {
                what: "SEA spec",
                expected: n,
                got: sea.dof(),
            });
        }
        let joint_names: Vec<String> = model.joint_names().map(String::from).collect();
        check_diagonal("stiffness K_j", sea.stiffness(), &joint_names)?;
        check_diagonal("damping D_j", sea.damping(), &joint_names)?;
        check_options(&options)?;
        let mut robot = Assembly::bodies(&model)?;
        let link_damping = robot.joints(sea, &options)?;
        let collision = CollisionWorld::new(&model, obstacles, mesh_search_path)?;
        robot.colliders(&collision, &options);
        let multibody = robot.multibody()?;
        let slots = robot.slots(multibody, &link_damping);
        let free_root = robot.free_root();
        let hooks = robot.contact_conditioning(&slots, free_root);
        let contacts =
            ContactLog::new(&model, &collision.obstacle_names, options.penetration_bound);
        let Assembly {
            bodies,
            colliders,
            multibody_joints,
            handles,
            ..
        } = robot;
        Ok(Self {
            gravity: model.gravity(),
            joint_names,
            obstacle_names: collision.obstacle_names,
            slots,
            body_handles: handles,
            free_root,
            end_stops: sea.end_stops().to_vec(),
            multibody,
            params: integration_parameters(&options),
            options,
            skipped: collision.skipped,
            contact_links: collision.contact_links,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            hooks,
            time: 0.0,
            position: DVector::zeros(n),
            velocity: DVector::zeros(n),
            joint_torque: DVector::zeros(n),
            generalized_force: DVector::zeros(n),
            displacement: vec![0.0; model.nv()],
            contacts,
            model,
        })
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The options the backend was built with.
    pub fn options(&self) -> &RapierOptions {
        &self.options
    }

    /// World placement of body `i`'s frame (the joint frame, or a free-flying base's frame)
    /// as rapier has it.
    ///
    /// # Panics
    /// If `i` is not a body index.
    pub fn body_placement(&self, i: usize) -> Placement {
        let pose = convert::placement(self.bodies[self.body_handles[i]].position());
        match &self.free_root {
            Some(root) if i == 0 => pose.compose(&root.frame().inverse()),
            _ => pose,
        }
    }

    /// Simulation time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Reads q, q̇ back from the multibody.
    fn read_state(&mut self) {
        let Some(mb) = self
            .multibody
            .and_then(|m| self.multibody_joints.get_multibody(m))
        else {
            return;
        };
        let v = mb.generalized_velocity();
        for (i, s) in self.slots.iter().enumerate() {
            let link = mb.link(s.link).expect("link of body");
            let coords = link.joint().coords();
            self.position[i] = if s.rotational { coords[3] } else { coords[0] };
            self.velocity[i] = v[s.dof];
        }
    }

    /// Applies the generalized joint forces in `self.generalized_force` as force/torque pairs
    /// on the rigid bodies (after clearing the previous ones).
    fn apply_generalized_forces(&mut self) {
        for &b in &self.body_handles {
            self.bodies[b].reset_forces(false);
            self.bodies[b].reset_torques(false);
        }
        for (i, s) in self.slots.iter().enumerate() {
            let tau = self.generalized_force[i];
            if tau == 0.0 {
                continue;
            }
            let pose = *self.bodies[s.body].position();
            let axis = convert::rotate(&pose, &s.axis);
            if s.rotational {
                self.bodies[s.body].add_torque(convert::vector(&(axis * tau)), false);
                if let Some(parent) = self.bodies.get_mut(s.parent) {
                    parent.add_torque(convert::vector(&(-axis * tau)), false);
                }
            } else {
                let point = convert::vector(&convert::translation(&pose));
                self.bodies[s.body].add_force_at_point(
                    convert::vector(&(axis * tau)),
                    point,
                    false,
                );
                if let Some(parent) = self.bodies.get_mut(s.parent) {
                    parent.add_force_at_point(convert::vector(&(-axis * tau)), point, false);
                }
            }
        }
    }

    /// Sets each joint's implicit spring-damper for this step: the SEA coupling (if any) and
    /// the end stop penetrated at the start of the step (if any), folded into one spring
    /// (stiffness k towards `rest`) and one damper (damping d towards `v`) in the multibody's
    /// own implicit joint terms: the spring as stiffness k with rest position `rest`, the
    /// damper as damping D_l + d, and its pull towards `v` as the generalized force d·v added
    /// to `self.generalized_force` (known at the start of the step, so exact as a constant).
    fn set_springs(&mut self, drive: &JointDrive<'_>, h_substep: f64) {
        let Some(mb) = self
            .multibody
            .and_then(|m| self.multibody_joints.get_multibody_mut(m))
        else {
            return;
        };
        for (i, s) in self.slots.iter().enumerate() {
            let (mut k, mut d, mut k_target, d_target) = match drive {
                JointDrive::Spring {
                    sea,
                    motor_position,
                    motor_velocity,
                } => {
                    let (k, d) = (sea.stiffness()[(i, i)], sea.damping()[(i, i)]);
                    (k, d, k * motor_position[i], d * motor_velocity[i])
                }
                JointDrive::Torque(_) => (0.0, 0.0, 0.0, 0.0),
            };
            if let Some(stop) = &self.end_stops[i] {
                let q = self.position[i];
                let bound = if q > stop.upper {
                    Some(stop.upper)
                } else if q < stop.lower {
                    Some(stop.lower)
                } else {
                    None
                };
                // The stop only pushes: as in `ReducedLinks`, it is left out of a step whose
                // implicit stop torque −k(e + h q̇⁺) − d q̇⁺, predicted with q̇⁺ ≈ q̇, would pull.
                let pushes = |b: f64| {
                    let (e, qd) = (q - b, self.velocity[i]);
                    (-stop.stiffness * e - (stop.damping + h_substep * stop.stiffness) * qd) * e
                        <= 0.0
                };
                if let Some(b) = bound.filter(|&b| pushes(b)) {
                    k += stop.stiffness;
                    d += stop.damping;
                    k_target += stop.stiffness * b;
                    // the stop's damper pulls towards zero velocity: no d_target term
                }
            }
            mb.damping_mut()[s.dof] = s.damping + d;
            self.generalized_force[i] += d_target;
            let rest = if k > 0.0 { k_target / k } else { 0.0 };
            let axis = if s.rotational {
                SPRING_ANGULAR_X
            } else {
                SPRING_LINEAR_X
            };
            mb.link_mut(s.link)
                .expect("link of body")
                .joint
                .set_spring(axis, k, rest);
        }
    }

    /// Contact forces and depths of the last step, per (body, obstacle) pair; the first
    /// penetration beyond the bound as an error.
    fn collect_contacts(&mut self, dt: f64) -> Result<(), SimError> {
        if self.obstacle_names.is_empty() {
            return Ok(());
        }
        self.contacts.clear();
        for pair in self.narrow_phase.contact_pairs() {
            let (Some(c1), Some(c2)) = (
                self.colliders.get(pair.collider1),
                self.colliders.get(pair.collider2),
            ) else {
                continue;
            };
            let (t1, t2) = (c1.user_data, c2.user_data);
            // sign: the impulses push collider 2 along +normal (normal from 1 to 2)
            let (body_tag, obstacle_tag, sign) = if t2 & OBSTACLE_TAG != 0 {
                (t1, t2, -1.0)
            } else if t1 & OBSTACLE_TAG != 0 {
                (t2, t1, 1.0)
            } else {
                continue;
            };
            if body_tag == 0 || body_tag & OBSTACLE_TAG != 0 {
                continue;
            }
            let body = (body_tag - 1) as usize;
            let obstacle = (obstacle_tag & !OBSTACLE_TAG) as usize;
            let mut depth = 0.0_f64;
            let mut touching = false;
            for m in pair.manifolds() {
                for c in m.points.iter() {
                    if c.dist <= 0.0 {
                        touching = true;
                        depth = depth.max(-c.dist);
                    }
                }
            }
            let impulse = convert::vector_from(pair.total_impulse());
            if impulse.norm() > 0.0 {
                touching = true;
            }
            if !touching {
                continue;
            }
            self.contacts
                .add(body, obstacle, impulse * (sign / dt), depth);
        }
        self.contacts.finish(self.time)
    }

    fn check_drive(&self, drive: &JointDrive<'_>, external: &DVector<f64>) -> Result<(), SimError> {
        let n = self.dof();
        let dim = |what: &'static str, got: usize| {
            if got == n {
                Ok(())
            } else {
                Err(SimError::Dimension {
                    what,
                    expected: n,
                    got,
                })
            }
        };
        dim("external torque", external.len())?;
        match drive {
            JointDrive::Spring {
                sea,
                motor_position,
                motor_velocity,
            } => {
                dim("SEA spec", sea.dof())?;
                dim("motor position", motor_position.len())?;
                dim("motor velocity", motor_velocity.len())?;
                check_diagonal("stiffness K_j", sea.stiffness(), &self.joint_names)?;
                check_diagonal("damping D_j", sea.damping(), &self.joint_names)?;
            }
            JointDrive::Torque(t) => dim("joint torque", t.len())?,
        }
        Ok(())
    }
}

/// K_j and D_j must be diagonal: one spring-damper per joint.
fn check_diagonal(field: &str, m: &DMatrix<f64>, names: &[String]) -> Result<(), SimError> {
    // one pass over the column-major storage (this runs every step)
    let rows = m.nrows().max(1);
    let off_diagonal = m
        .as_slice()
        .chunks_exact(rows)
        .enumerate()
        .find_map(|(c, column)| {
            column
                .iter()
                .enumerate()
                .position(|(r, &x)| r != c && x != 0.0)
                .map(|r| (r, c))
        });
    let Some((r, c)) = off_diagonal else {
        return Ok(());
    };
    Err(SimError::InvalidConfig {
        field: field.into(),
        reason: format!(
            "the rapier backend needs uncoupled SEAs (diagonal matrices), but entry ({r}, {c}) \
             coupling joints '{}' and '{}' is {}",
            names.get(r).map_or("?", |s| s.as_str()),
            names.get(c).map_or("?", |s| s.as_str()),
            m[(r, c)]
        ),
    })
}

fn check_options(o: &RapierOptions) -> Result<(), SimError> {
    let bad = |field: &str, reason: String| {
        Err(SimError::InvalidConfig {
            field: field.into(),
            reason,
        })
    };
    if !(o.penetration_bound.is_finite() && o.penetration_bound > 0.0) {
        return bad(
            "penetration bound",
            format!("must be positive, got {}", o.penetration_bound),
        );
    }
    if o.substeps == 0 {
        return bad("substeps", "must be at least 1".into());
    }
    if o.pgs_iterations == 0 {
        return bad("pgs_iterations", "must be at least 1".into());
    }
    if !(o.contact_friction.is_finite() && o.contact_friction >= 0.0) {
        return bad(
            "contact friction",
            format!("must be ≥ 0, got {}", o.contact_friction),
        );
    }
    Ok(())
}

impl LinkBackend for RapierLinks {
    fn dof(&self) -> usize {
        self.position.len()
    }

    fn position(&self) -> &DVector<f64> {
        &self.position
    }

    fn velocity(&self) -> &DVector<f64> {
        &self.velocity
    }

    fn set_state(
        &mut self,
        position: &DVector<f64>,
        velocity: &DVector<f64>,
    ) -> Result<(), SimError> {
        check_state(self.time, &self.joint_names, position, velocity)?;
        let Some(mb) = self
            .multibody
            .and_then(|m| self.multibody_joints.get_multibody_mut(m))
        else {
            return Ok(());
        };
        // Displacements in the multibody's dof order (its coordinates are only changed by
        // displacements); a free root is not displaced.
        let disp = self.displacement.as_mut_slice();
        for (i, s) in self.slots.iter().enumerate() {
            let coords = mb.link(s.link).expect("link of body").joint().coords();
            let current = if s.rotational { coords[3] } else { coords[0] };
            disp[s.dof] = position[i] - current;
        }
        mb.apply_displacements(disp);
        {
            let mut v = mb.generalized_velocity_mut();
            for (i, s) in self.slots.iter().enumerate() {
                v[s.dof] = velocity[i];
            }
        }
        mb.forward_kinematics(&self.bodies, false);
        mb.update_rigid_bodies(&mut self.bodies, true);
        self.read_state();
        // exact values (the displacement round trip is within an ulp)
        self.position.copy_from(position);
        Ok(())
    }

    fn step(
        &mut self,
        drive: JointDrive<'_>,
        external: &DVector<f64>,
        dt: f64,
    ) -> Result<&DVector<f64>, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidConfig {
                field: "time step".into(),
                reason: format!("must be positive, got {dt}"),
            });
        }
        self.check_drive(&drive, external)?;
        self.params.dt = dt;
        let h_substep = dt / self.params.num_solver_iterations as f64;
        self.generalized_force.copy_from(external);
        if let JointDrive::Torque(t) = drive {
            self.generalized_force += t;
        }
        self.hooks.erp_inv_dt = self.params.static_contact_softness.erp_inv_dt(h_substep);
        self.set_springs(&drive, h_substep);
        self.apply_generalized_forces();
        self.pipeline.step(
            convert::vector(&self.gravity),
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &self.hooks,
            &(),
        );
        self.time += dt;
        self.read_state();
        check_finite(
            self.time,
            "link velocity",
            &self.velocity,
            &self.joint_names,
        )?;
        check_finite(
            self.time,
            "link position",
            &self.position,
            &self.joint_names,
        )?;
        match drive {
            JointDrive::Spring {
                sea,
                motor_position,
                motor_velocity,
            } => sea.coupling_torque(
                motor_position.as_slice(),
                motor_velocity.as_slice(),
                self.position.as_slice(),
                self.velocity.as_slice(),
                self.joint_torque.as_mut_slice(),
            ),
            JointDrive::Torque(t) => self.joint_torque.copy_from(t),
        }
        self.collect_contacts(dt)?;
        Ok(&self.joint_torque)
    }

    fn base(&self) -> Option<BaseState> {
        let root = self.free_root.as_ref()?;
        let mb = self
            .multibody
            .and_then(|m| self.multibody_joints.get_multibody(m))?;
        let pose = self.bodies[root.body].position();
        let orientation = convert::orientation(pose.rotation);
        let lever = orientation * root.com;
        let v = mb.generalized_velocity();
        let (linear, angular) = (
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
        );
        Some(BaseState {
            position: convert::translation(pose) - lever,
            orientation,
            linear_velocity: linear - angular.cross(&lever),
            angular_velocity: angular,
        })
    }

    fn set_base(&mut self, base: &BaseState) -> Result<(), SimError> {
        let (Some(root), Some(mb)) = (
            self.free_root,
            self.multibody
                .and_then(|m| self.multibody_joints.get_multibody_mut(m)),
        ) else {
            return Err(fixed_base(Some(self.model.name())));
        };
        base.check("initial.base")?;
        let lever = base.orientation * root.com;
        let pose = convert::pose_from(&(base.position + lever), &base.orientation);
        self.bodies[root.body].set_position(pose, true);
        // the free joint takes the root's pose from its rigid body
        mb.forward_kinematics(&self.bodies, true);
        let mut v = mb.generalized_velocity_mut();
        let linear = base.linear_velocity + base.angular_velocity.cross(&lever);
        v.rows_mut(0, 3).copy_from(&linear);
        v.rows_mut(3, 3).copy_from(&base.angular_velocity);
        mb.update_rigid_bodies(&mut self.bodies, true);
        Ok(())
    }

    fn contacts(&self) -> &[ContactForce] {
        self.contacts.active()
    }

    fn contact_links(&self) -> &[String] {
        &self.contact_links
    }

    fn skipped_meshes(&self) -> &[SkippedMesh] {
        &self.skipped
    }
}

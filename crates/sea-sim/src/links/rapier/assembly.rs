//! How a model becomes one rapier multibody, step by step ([`RapierLinks::with_obstacles`]):
//! the bodies at the neutral configuration with the URDF's mass properties
//! ([`Assembly::bodies`]), the joints in topological order ([`Assembly::joints`]), the
//! robot's and the obstacles' colliders ([`Assembly::colliders`]), the multibody read back
//! and checked ([`Assembly::multibody`]), the joints' slots in it with their damping
//! ([`Assembly::slots`]), and what the contact hooks need ([`Assembly::contact_conditioning`]).

#[cfg(doc)]
use super::RapierLinks;
use super::{
    ContactConditioning, FreeRoot, JointSlot, RapierOptions, OBSTACLE_GROUP, OBSTACLE_TAG,
    ROBOT_GROUP,
};
use crate::contact::collision::CollisionWorld;
use crate::convert;
use crate::error::SimError;
use nalgebra::Vector3;
use rapier3d_f64::prelude::{
    ActiveHooks, ColliderBuilder, ColliderSet, GenericJointBuilder, IntegrationParameters,
    InteractionGroups, InteractionTestMode, JointAxesMask, MultibodyIndex, MultibodyJointSet,
    RigidBodyBuilder, RigidBodyHandle, RigidBodySet,
};
use sea_dynamics::{forward_kinematics, JointKind, Model, Placement, SeaJoints, Workspace};

/// The rapier sets of a robot being built, and where its bodies went.
pub(super) struct Assembly<'m> {
    model: &'m Model,
    /// Body b ≥ `offset` is moved by joint b − `offset` (body 0 is a free-flying base, if
    /// any).
    offset: usize,
    /// A free root's centre of mass in the base frame: its rigid-body frame ([`FreeRoot`]).
    free_root_com: Option<Vector3<f64>>,
    pub(super) bodies: RigidBodySet,
    pub(super) colliders: ColliderSet,
    pub(super) multibody_joints: MultibodyJointSet,
    /// The fixed world body.
    world: RigidBodyHandle,
    /// The rigid body of every model body.
    pub(super) handles: Vec<RigidBodyHandle>,
}

impl<'m> Assembly<'m> {
    /// Every body of `model` at the neutral configuration (sea-dynamics' forward
    /// kinematics) with the URDF's mass properties, and the fixed world.
    pub(super) fn bodies(model: &'m Model) -> Result<Self, SimError> {
        let n = model.joints().len();
        let offset = model.nbodies() - n;
        if offset > 0 && n == 0 {
            return Err(SimError::InvalidConfig {
                field: "model".into(),
                reason: format!(
                    "robot '{}' is a free-flying base without joints, which the rapier \
                     backend does not simulate (use the reduced backend)",
                    model.name()
                ),
            });
        }
        let mut ws = Workspace::new(model);
        forward_kinematics(model, &mut ws, &model.neutral_configuration())?;
        let mut bodies = RigidBodySet::new();
        let world =
            bodies.insert(RigidBodyBuilder::fixed().pose(convert::pose(&Placement::identity())));
        let mut assembly = Self {
            model,
            offset,
            free_root_com: (offset > 0).then(|| model.body_inertia(0).com()),
            bodies,
            colliders: ColliderSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            world,
            handles: Vec::with_capacity(model.nbodies()),
        };
        for b in 0..model.nbodies() {
            let inertia = model.body_inertia(b);
            let frame = assembly.frame(b);
            let props = convert::mass_properties(
                inertia.mass,
                &(inertia.com() - frame.translation),
                &inertia.inertia_at_com(),
            );
            let rb = RigidBodyBuilder::dynamic()
                .pose(convert::pose(&ws.body_placement(b).compose(&frame)))
                .additional_mass_properties(props)
                .can_sleep(false)
                .ccd_enabled(false)
                .linear_damping(0.0)
                .angular_damping(0.0);
            let handle = assembly.bodies.insert(rb);
            assembly.handles.push(handle);
        }
        Ok(assembly)
    }

    /// The rapier frame of body `b` in its model frame: the model's, except a free root's.
    fn frame(&self, b: usize) -> Placement {
        match self.free_root_com {
            Some(com) if b == 0 => FreeRoot::frame_at(com),
            _ => Placement::identity(),
        }
    }

    /// The rigid body of body `b`'s parent (the world for a root body).
    fn parent_of(&self, b: usize) -> RigidBodyHandle {
        self.model.parent(b).map_or(self.world, |p| self.handles[p])
    }

    /// The joints, in topological order (a parent is in the multibody before its
    /// children); returns each joint's link damping: `sea`'s D_l, plus the URDF's joint
    /// damping when `options` ask for it.
    pub(super) fn joints(
        &mut self,
        sea: &SeaJoints,
        options: &RapierOptions,
    ) -> Result<Vec<f64>, SimError> {
        let model = self.model;
        let mut link_damping = Vec::with_capacity(model.joints().len());
        for (i, info) in model.joints().iter().enumerate() {
            let b = i + self.offset;
            // the joint frame in the parent's rapier frame
            let on_parent = model
                .parent(b)
                .map_or_else(Placement::identity, |p| self.frame(p).inverse())
                .compose(model.joint_placement(b));
            let (frame1, frame2) = convert::joint_frames(&on_parent, &info.axis);
            let locked = if info.kind == JointKind::Prismatic {
                JointAxesMask::LOCKED_PRISMATIC_AXES
            } else {
                JointAxesMask::LOCKED_REVOLUTE_AXES
            };
            let joint = GenericJointBuilder::new(locked)
                .local_frame1(frame1)
                .local_frame2(frame2)
                .contacts_enabled(false)
                .build();
            let parent = self.parent_of(b);
            self.multibody_joints
                .insert(parent, self.handles[b], joint, true)
                .ok_or_else(|| SimError::InvalidConfig {
                    field: format!("joint '{}'", info.name),
                    reason: "rapier refused the multibody joint".into(),
                })?;
            let urdf = if options.urdf_joint_damping {
                info.damping
            } else {
                0.0
            };
            link_damping.push(sea.link_damping()[i] + urdf);
        }
        Ok(link_damping)
    }

    /// The robot's collision shapes on their bodies, and the obstacles as fixed colliders in
    /// the world; robot shapes touch obstacles only.
    pub(super) fn colliders(&mut self, collision: &CollisionWorld, options: &RapierOptions) {
        let robot_groups =
            InteractionGroups::new(ROBOT_GROUP, OBSTACLE_GROUP, InteractionTestMode::And);
        let obstacle_groups =
            InteractionGroups::new(OBSTACLE_GROUP, ROBOT_GROUP, InteractionTestMode::And);
        for shape in &collision.robot {
            let (parent, tag, local) = match shape.body {
                Some(b) => (
                    self.handles[b],
                    b as u128 + 1,
                    convert::pose(&self.frame(b).inverse()) * shape.local,
                ),
                None => (self.world, 0, shape.local),
            };
            let collider = ColliderBuilder::new(shape.shape.clone())
                .position(local)
                .density(0.0)
                .friction(options.contact_friction)
                .restitution(0.0)
                .collision_groups(robot_groups)
                .user_data(tag)
                .build();
            self.colliders
                .insert_with_parent(collider, parent, &mut self.bodies);
        }
        for (j, obstacle) in collision.obstacles.iter().enumerate() {
            let collider = ColliderBuilder::new(obstacle.shape.clone())
                .position(obstacle.pose)
                .friction(options.contact_friction)
                .restitution(0.0)
                .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                .collision_groups(obstacle_groups)
                .user_data(OBSTACLE_TAG | j as u128)
                .build();
            self.colliders.insert(collider);
        }
    }

    /// The multibody (none for a robot without bodies): its root is the world (a fixed
    /// base; the first joint attaches body 0) or the free-flying base (dynamic: rapier gives
    /// it a free joint). Its kinematics updated, self-contacts off, and its dofs checked
    /// against the model's.
    pub(super) fn multibody(&mut self) -> Result<Option<MultibodyIndex>, SimError> {
        let Some(&first) = self.handles.first() else {
            return Ok(None);
        };
        let index = self
            .multibody_joints
            .rigid_body_link(first)
            .ok_or_else(|| SimError::InvalidConfig {
                field: "model".into(),
                reason: "the first body is not in a multibody".into(),
            })?
            .multibody;
        let mb = self
            .multibody_joints
            .get_multibody_mut(index)
            .expect("multibody just built");
        mb.forward_kinematics(&self.bodies, true);
        mb.update_rigid_bodies(&mut self.bodies, true);
        mb.set_self_contacts_enabled(false);
        if mb.ndofs() != self.model.nv() {
            return Err(SimError::InvalidConfig {
                field: "model".into(),
                reason: format!(
                    "rapier multibody has {} dofs, the model {}",
                    mb.ndofs(),
                    self.model.nv()
                ),
            });
        }
        Ok(Some(index))
    }

    /// Every joint's link and dof in the multibody, with its `link_damping`, which becomes
    /// the multibody's damping (rapier's default is 0.1 on angular dofs, the free joint's
    /// included: every other dof gets 0).
    pub(super) fn slots(
        &mut self,
        multibody: Option<MultibodyIndex>,
        link_damping: &[f64],
    ) -> Vec<JointSlot> {
        let model = self.model;
        let mut slots = Vec::with_capacity(model.joints().len());
        for (i, info) in model.joints().iter().enumerate() {
            let b = i + self.offset;
            let link = self
                .multibody_joints
                .rigid_body_link(self.handles[b])
                .expect("inserted");
            let link_id = link.id;
            let mb = self
                .multibody_joints
                .get_multibody(link.multibody)
                .expect("multibody just built");
            let dof = mb.link(link_id).expect("link of body").assembly_id();
            slots.push(JointSlot {
                body: self.handles[b],
                parent: self.parent_of(b),
                link: link_id,
                dof,
                rotational: info.kind.is_rotational(),
                axis: info.axis,
                damping: link_damping[i],
            });
        }
        if let Some(index) = multibody {
            let mb = self
                .multibody_joints
                .get_multibody_mut(index)
                .expect("multibody just built");
            mb.damping_mut().fill(0.0);
            for s in &slots {
                mb.damping_mut()[s.dof] = s.damping;
            }
        }
        slots
    }

    /// The free-flying base, if the model has one.
    pub(super) fn free_root(&self) -> Option<FreeRoot> {
        self.free_root_com.map(|com| FreeRoot {
            body: self.handles[0],
            com,
        })
    }

    /// What the contact hooks need: every joint's body and axis, the joints above every
    /// body (a free root's dofs are not joints), and the free root's body.
    pub(super) fn contact_conditioning(
        &self,
        slots: &[JointSlot],
        free_root: Option<FreeRoot>,
    ) -> ContactConditioning {
        let model = self.model;
        ContactConditioning {
            joints: slots
                .iter()
                .map(|s| (s.body, s.axis, s.rotational))
                .collect(),
            chains: (0..model.nbodies())
                .map(|b| {
                    std::iter::successors(Some(b), |&k| model.parent(k))
                        .filter_map(|k| k.checked_sub(self.offset))
                        .collect()
                })
                .collect(),
            free_root: free_root.map(|r| r.body),
            erp_inv_dt: 1.0,
        }
    }
}

/// rapier's integration parameters for `options`.
pub(super) fn integration_parameters(options: &RapierOptions) -> IntegrationParameters {
    IntegrationParameters {
        num_solver_iterations: options.substeps,
        num_internal_pgs_iterations: options.pgs_iterations,
        // No CCD: it would clamp the motion of the links; at the small steps an SEA plant
        // needs nothing tunnels.
        max_ccd_substeps: 0,
        // Read the impulses from the plain manifolds.
        contact_clustering: false,
        // Contact points recomputed every step (no stale depths).
        contact_recycling: false,
        ..IntegrationParameters::default()
    }
}

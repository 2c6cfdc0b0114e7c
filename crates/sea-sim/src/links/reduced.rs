//! The reduced-coordinate link side: sea-dynamics' M(q) and C q̇ + g, joint end stops as
//! spring-dampers (Table I: 10000 N·m/rad, 10 N·m·s/rad), link damping D_l, compliant
//! contacts ([`ContactLaw`](crate::ContactLaw)).
//!
//! A step of length h solves one symmetric positive-definite system for one velocity u, at
//! which it takes everything that is linear in the velocity (the joint drive, the link
//! damping, the end stops and contacts active in the step); the positions there are
//! q + w u; M and C q̇ + g are evaluated at a predicted configuration q̂ = q + w₀ v̂ with
//! velocity v̂. With the end stops' K_s, D_s and penetration e_s:
//!
//! ```text
//!   (α M(q̂) + h (D_l + D_s + w K_s + drive)) u = α M(q̂) q̇ + h (τ_drive − C q̇ − g |(q̂, v̂) − K_s e_s + τ_ext)
//! ```
//!
//! plus the contacts' h JᵀAJ and h k d Jᵀn̂. The plant's two schemes ([`crate::Integrator`]):
//!
//! - split Euler ([`LinkBackend::step`], the link half step): α = 1, u = q̇⁺, w = h,
//!   q̂ = q, v̂ = q̇; the drive is the SEA coupling towards the motor state at the end of the
//!   step, τ_j = K_j (θ⁺ − q − h q̇⁺) + D_j (θ̇⁺ − q̇⁺), i.e. G = h K_j + D_j in the matrix.
//!   Semi-implicit Euler, first order; for the conservative rest not exactly symplectic
//!   (M depends on q): on a passive xArm7 the energy error is first order in h, 2.5 % of
//!   the peak kinetic energy over 2 s at h = 1e-4 s (crates/sea-sim/tests/plant.rs), and
//!   the implicit coupling damps an undamped spring numerically;
//! - implicit midpoint ([`LinkBackend::step_midpoint`]): α = 2, u = q̇̄ = (q̇ + q̇⁺)/2,
//!   w = h/2, v̂ = q̇ + (h/2) a with a the acceleration of the previous step (zero after
//!   [`LinkBackend::set_state`]), q̂ = q + (h/2) v̂, the drive τ̄_j = a − R q̇̄ with the
//!   motors eliminated ([`MidpointDrive`]); then q⁺ = q + h q̇̄, q̇⁺ = 2 q̇̄ − q̇. Second
//!   order (the plant's module `midpoint`).
//!
//! An end stop is in the step when it is penetrated at q̂ and its implicit torque, predicted
//! with u ≈ v̂, pushes; likewise each contact point (found at q̂).
//!
//! A free-flying base (a model loaded with a free-flyer root, [`sea_dynamics::RootJoint`])
//! adds its six velocity coordinates in front of the joints': the system is then
//! (6 + n) × (6 + n), the drive, link damping, end stops and τ_ext act on the joint block
//! only (the base has no actuator), and every "q + w u" above is a step on the
//! configuration manifold, [`Model::integrate_into`] (the base moves by exp of its body
//! twist on SE(3), its quaternion renormalised every step), of which q + w u is the
//! one-coordinate case. The contacts' Jacobians get the base's columns like any joint's.

use crate::contact::collision::{CollisionWorld, Obstacle, SkippedMesh};
use crate::contact::compliant::{CompliantContacts, ContactLaw};
use crate::error::{check_finite, SimError};
use crate::links::base::BaseState;
use crate::links::{check_state, fixed_base, ContactForce, JointDrive, LinkBackend, MidpointDrive};
use nalgebra::{DMatrix, DVector};
use sea_dynamics::dense::{cholesky_solve_in_place, column, column_mut, specialised};
use sea_dynamics::{mass_matrix_and_nonlinear_effects, EndStop, Model, SeaJoints, Workspace};
use std::path::PathBuf;
use std::sync::Arc;

/// Links in reduced coordinates, integrated with sea-dynamics: a fixed base, or a
/// free-flying one (module doc).
#[derive(Clone, Debug)]
pub struct ReducedLinks {
    model: Arc<Model>,
    ws: Workspace,
    joint_names: Vec<String>,
    /// One name per velocity coordinate (the base's six, then the joints).
    coordinate_names: Vec<String>,
    /// Where the joints start in v (6 with a free-flying base, else 0) and in q (7 or 0).
    velocity_offset: usize,
    configuration_offset: usize,
    link_damping: DVector<f64>,
    end_stops: Vec<Option<EndStop>>,
    time: f64,
    /// The whole configuration (nq) and velocity (nv), the base's coordinates first.
    configuration: DVector<f64>,
    generalized_velocity: DVector<f64>,
    /// The joints' part of them.
    position: DVector<f64>,
    velocity: DVector<f64>,
    /// (q̇⁺ − q̇)/h of the last step (zero after `set_state`): the midpoint step's velocity
    /// predictor.
    acceleration: DVector<f64>,
    /// q̂ and v̂ of the step (module doc).
    predicted_position: DVector<f64>,
    predicted_velocity: DVector<f64>,
    /// The configuration after the step (a step on the manifold cannot be taken in place).
    next_configuration: DVector<f64>,
    /// q̇̄ of the last midpoint step, and its joints' part.
    midpoint_velocity: DVector<f64>,
    midpoint_joint_velocity: DVector<f64>,
    /// τ_ext of the step over all coordinates (zero on the base's).
    external: DVector<f64>,
    joint_torque: DVector<f64>,
    system: DMatrix<f64>,
    rhs: DVector<f64>,
    /// Contacts with world obstacles (`None`: no obstacles).
    contacts: Option<CompliantContacts>,
}

/// The time discretisation of one step (module doc): α, w and w₀.
#[derive(Clone, Copy, Debug)]
struct Discretisation {
    /// α, the factor of M (u − q̇).
    inertia: f64,
    /// w: the positions at which the step takes its springs are q + w u.
    spring: f64,
    /// w₀: M and C q̇ + g are evaluated at q̂ = q + w₀ v̂.
    prediction: f64,
}

impl Discretisation {
    /// Backward Euler in the velocity (u = q̇⁺).
    fn euler(h: f64) -> Self {
        Self {
            inertia: 1.0,
            spring: h,
            prediction: 0.0,
        }
    }

    /// The implicit midpoint rule (u = q̇̄).
    fn midpoint(h: f64) -> Self {
        Self {
            inertia: 2.0,
            spring: 0.5 * h,
            prediction: 0.5 * h,
        }
    }
}

impl ReducedLinks {
    /// The links of `model`, with the link damping and end stops of `sea`, at rest at q = 0.
    pub fn new(model: Arc<Model>, sea: &SeaJoints) -> Result<Self, SimError> {
        Self::with_obstacles(model, sea, &[], ContactLaw::default(), &[])
    }

    /// The links of `model` with the link damping and end stops of `sea`, among `obstacles`
    /// touched under the compliant contact `law` ([`ContactLaw`](crate::ContactLaw)), at rest at
    /// q = 0. Collision meshes resolve against `mesh_search_path`.
    pub fn with_obstacles(
        model: Arc<Model>,
        sea: &SeaJoints,
        obstacles: &[Obstacle],
        law: ContactLaw,
        mesh_search_path: &[PathBuf],
    ) -> Result<Self, SimError> {
        let (nv, n) = (model.nv(), model.joints().len());
        if sea.dof() != n {
            return Err(SimError::Dimension {
                what: "SEA spec",
                expected: n,
                got: sea.dof(),
            });
        }
        let contacts = if obstacles.is_empty() {
            None
        } else {
            let world = CollisionWorld::new(&model, obstacles, mesh_search_path)?;
            Some(CompliantContacts::new(&model, world, law)?)
        };
        let velocity_offset = nv - n;
        let base_axes = ["vx", "vy", "vz", "wx", "wy", "wz"];
        let coordinate_names = (0..nv)
            .map(|k| match k < velocity_offset {
                true => format!("{}.{}", model.dof_joint_name(k), base_axes[k]),
                false => model.dof_joint_name(k).to_string(),
            })
            .collect();
        let configuration = model.neutral_configuration();
        Ok(Self {
            ws: Workspace::new(&model),
            joint_names: model.joint_names().map(String::from).collect(),
            coordinate_names,
            velocity_offset,
            configuration_offset: model.nq() - n,
            link_damping: sea.link_damping().clone(),
            end_stops: sea.end_stops().to_vec(),
            time: 0.0,
            predicted_position: configuration.clone(),
            next_configuration: configuration.clone(),
            configuration,
            generalized_velocity: DVector::zeros(nv),
            position: DVector::zeros(n),
            velocity: DVector::zeros(n),
            acceleration: DVector::zeros(nv),
            predicted_velocity: DVector::zeros(nv),
            midpoint_velocity: DVector::zeros(nv),
            midpoint_joint_velocity: DVector::zeros(n),
            external: DVector::zeros(nv),
            joint_torque: DVector::zeros(n),
            system: DMatrix::zeros(nv, nv),
            rhs: DVector::zeros(nv),
            contacts,
            model,
        })
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The whole configuration (nq numbers: a free-flying base's seven, then the joints).
    pub fn configuration(&self) -> &DVector<f64> {
        &self.configuration
    }

    /// The whole velocity (nv numbers: a free-flying base's six in its own frame, then the
    /// joints).
    pub fn generalized_velocity(&self) -> &DVector<f64> {
        &self.generalized_velocity
    }

    /// End-stop torque on joint `joint` at the current state: a signed joint torque, ≤ 0 at
    /// the upper stop and ≥ 0 at the lower one (the stop only pushes), 0 out of contact.
    pub fn end_stop_torque(&self, joint: usize) -> f64 {
        match &self.end_stops[joint] {
            Some(stop) => match penetrated_bound(stop, self.position[joint]) {
                Some(bound) => {
                    let e = self.position[joint] - bound;
                    let torque = -stop.stiffness * e - stop.damping * self.velocity[joint];
                    if torque * e <= 0.0 {
                        torque
                    } else {
                        0.0
                    }
                }
                None => 0.0,
            },
            None => 0.0,
        }
    }

    /// `out` = the configuration moved from the current one by `velocity` for `dt` (on the
    /// manifold with a free-flying base, q + dt v otherwise).
    fn moved(
        model: &Model,
        floating: bool,
        from: &DVector<f64>,
        velocity: &DVector<f64>,
        dt: f64,
        out: &mut DVector<f64>,
    ) -> Result<(), SimError> {
        if floating {
            model.integrate_into(from, velocity, dt, out)?;
        } else {
            out.copy_from(from);
            out.axpy(dt, velocity, 1.0);
        }
        Ok(())
    }

    /// Fills `system` and `rhs` with the link side of a step (module doc): α M(q̂), the link
    /// damping, the end stops and contacts in the step, α M(q̂) q̇ + h (τ_ext − C q̇ − g), for
    /// the velocity v̂ already in `predicted_velocity` and τ_ext in `external`. The joint
    /// drive is added by the caller.
    fn assemble(&mut self, scheme: Discretisation, h: f64) -> Result<(), SimError> {
        let nv = self.generalized_velocity.len();
        let floating = self.velocity_offset > 0;
        Self::moved(
            &self.model,
            floating,
            &self.configuration,
            &self.predicted_velocity,
            scheme.prediction,
            &mut self.predicted_position,
        )?;
        let (m, nle) = mass_matrix_and_nonlinear_effects(
            &self.model,
            &mut self.ws,
            &self.predicted_position,
            &self.predicted_velocity,
        )?;
        // system = α M; rhs = α M q̇ + h (τ_ext − C q̇ − g), one pass over the columns
        let (system, rhs) = (&mut self.system, self.rhs.as_mut_slice());
        let qd = self.generalized_velocity.as_slice();
        let (external, nle) = (self.external.as_slice(), nle.as_slice());
        let alpha = scheme.inertia;
        specialised(
            nv,
            #[inline(always)]
            |n| {
                let (rhs, qd) = (&mut rhs[..n], &qd[..n]);
                for i in 0..n {
                    rhs[i] = h * (external[i] - nle[i]);
                }
                for (j, &v) in qd.iter().enumerate() {
                    let (mj, v) = (column(m, j, n), alpha * v);
                    let sj = column_mut(system, j, n);
                    for i in 0..n {
                        sj[i] = alpha * mj[i];
                        rhs[i] += mj[i] * v;
                    }
                }
            },
        );
        let w = scheme.spring;
        let (o, oq) = (self.velocity_offset, self.configuration_offset);
        for i in 0..self.position.len() {
            let k = o + i;
            self.system[(k, k)] += h * self.link_damping[i];
            let Some(stop) = &self.end_stops[i] else {
                continue;
            };
            let predicted_q = self.predicted_position[oq + i];
            let Some(bound) = penetrated_bound(stop, predicted_q) else {
                continue;
            };
            // The implicit stop torque −k (e + w u) − d u, e = q − bound; the stop only
            // pushes: leave it out of this step when, predicted with u ≈ v̂, it would pull.
            let (stiffness, d, e) = (stop.stiffness, stop.damping, self.position[i] - bound);
            let v_hat = self.predicted_velocity[k];
            let predicted = -stiffness * (e + w * v_hat) - d * v_hat;
            if predicted * (predicted_q - bound) > 0.0 {
                continue;
            }
            self.system[(k, k)] += h * (d + w * stiffness);
            self.rhs[k] -= h * stiffness * e;
        }
        if let Some(contacts) = &mut self.contacts {
            contacts.assemble(
                &self.ws,
                &self.predicted_velocity,
                w,
                scheme.prediction,
                h,
                &mut self.system,
                &mut self.rhs,
            )?;
        }
        Ok(())
    }

    /// τ_ext of the step into `external` (the joints' block; the base's stays zero).
    fn set_external(&mut self, external: &DVector<f64>) -> Result<(), SimError> {
        let n = self.position.len();
        if external.len() != n {
            return Err(SimError::Dimension {
                what: "external torque",
                expected: n,
                got: external.len(),
            });
        }
        self.external
            .rows_mut(self.velocity_offset, n)
            .copy_from(external);
        Ok(())
    }

    /// Solves the assembled system for u (into `rhs`).
    fn solve(&mut self, h: f64) -> Result<(), SimError> {
        if !cholesky_solve_in_place(&mut self.system, &mut self.rhs) {
            return Err(SimError::Diverged {
                time: self.time,
                joint: self.coordinate_names.first().cloned().unwrap_or_default(),
                signal: "link-side system matrix (not positive definite)",
                value: f64::NAN,
            });
        }
        check_finite(
            self.time + h,
            "link velocity",
            &self.rhs,
            &self.coordinate_names,
        )
    }

    /// Ends a step whose new velocity q̇⁺ is in `rhs` and whose positions advance by h u,
    /// u = q̇̄ (in `midpoint_velocity`) for a midpoint step and q̇⁺ otherwise: the state, the
    /// acceleration estimate, the time and the contact report (forces at u).
    fn advance(&mut self, midpoint: bool, h: f64) -> Result<(), SimError> {
        let u = if midpoint {
            &self.midpoint_velocity
        } else {
            &self.rhs
        };
        if self.velocity_offset > 0 {
            self.model
                .integrate_into(&self.configuration, u, h, &mut self.next_configuration)?;
            std::mem::swap(&mut self.configuration, &mut self.next_configuration);
        } else {
            self.configuration.axpy(h, u, 1.0);
        }
        self.acceleration.copy_from(&self.rhs);
        self.acceleration
            .axpy(-1.0 / h, &self.generalized_velocity, 1.0 / h);
        self.generalized_velocity.copy_from(&self.rhs);
        let n = self.position.len();
        self.position
            .copy_from(&self.configuration.rows(self.configuration_offset, n));
        self.velocity
            .copy_from(&self.generalized_velocity.rows(self.velocity_offset, n));
        self.time += h;
        match &mut self.contacts {
            Some(contacts) => contacts.report(&self.ws, u, self.time),
            None => Ok(()),
        }
    }

    /// The joints' q and q̇ from the whole configuration and velocity.
    fn sync_joints(&mut self) {
        let n = self.position.len();
        self.position
            .copy_from(&self.configuration.rows(self.configuration_offset, n));
        self.velocity
            .copy_from(&self.generalized_velocity.rows(self.velocity_offset, n));
    }
}

/// The bound of `stop` that `q` is beyond, if any.
#[inline]
fn penetrated_bound(stop: &EndStop, q: f64) -> Option<f64> {
    if q > stop.upper {
        Some(stop.upper)
    } else if q < stop.lower {
        Some(stop.lower)
    } else {
        None
    }
}

impl LinkBackend for ReducedLinks {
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
        let n = self.position.len();
        self.configuration
            .rows_mut(self.configuration_offset, n)
            .copy_from(position);
        self.generalized_velocity
            .rows_mut(self.velocity_offset, n)
            .copy_from(velocity);
        self.sync_joints();
        self.acceleration.fill(0.0);
        Ok(())
    }

    fn step(
        &mut self,
        drive: JointDrive<'_>,
        external: &DVector<f64>,
        h: f64,
    ) -> Result<&DVector<f64>, SimError> {
        let (nv, n, o) = (self.rhs.len(), self.dof(), self.velocity_offset);
        self.set_external(external)?;
        self.predicted_velocity
            .copy_from(&self.generalized_velocity);
        self.assemble(Discretisation::euler(h), h)?;
        match drive {
            JointDrive::Spring {
                sea,
                motor_position,
                motor_velocity,
            } => {
                let (stiffness, damping) = (sea.stiffness(), sea.damping());
                // + h (K (θ⁺ − q) + D θ̇⁺) on the joints' rows, system + h G on their block,
                // G = h K + D; one pass over the columns
                let (system, rhs) = (&mut self.system, &mut self.rhs.as_mut_slice()[o..]);
                let q = self.position.as_slice();
                let (theta, theta_dot) = (motor_position.as_slice(), motor_velocity.as_slice());
                specialised(
                    n,
                    #[inline(always)]
                    |n| {
                        let (rhs, q) = (&mut rhs[..n], &q[..n]);
                        let (theta, theta_dot) = (&theta[..n], &theta_dot[..n]);
                        for j in 0..n {
                            let (e, w) = (theta[j] - q[j], theta_dot[j]);
                            let (kj, dj) = (column(stiffness, j, n), column(damping, j, n));
                            let sj = &mut column_mut(system, o + j, nv)[o..][..n];
                            for i in 0..n {
                                sj[i] += h * (h * kj[i] + dj[i]);
                                rhs[i] += h * (kj[i] * e + dj[i] * w);
                            }
                        }
                    },
                );
            }
            JointDrive::Torque(torque) => self.rhs.rows_mut(o, n).axpy(h, torque, 1.0),
        }
        self.solve(h)?;
        self.advance(false, h)?;
        // τ_j over the step: K (θ⁺ − q⁺) + D (θ̇⁺ − q̇⁺)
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
            JointDrive::Torque(torque) => self.joint_torque.copy_from(torque),
        }
        Ok(&self.joint_torque)
    }

    fn supports_midpoint(&self) -> bool {
        true
    }

    fn step_midpoint(
        &mut self,
        drive: MidpointDrive<'_>,
        external: &DVector<f64>,
        h: f64,
    ) -> Result<&DVector<f64>, SimError> {
        let (n, o) = (self.dof(), self.velocity_offset);
        for (what, got) in [
            ("midpoint drive torque", drive.torque.len()),
            ("midpoint drive rate", drive.rate.nrows()),
            ("midpoint drive rate", drive.rate.ncols()),
        ] {
            if got != n {
                return Err(SimError::Dimension {
                    what,
                    expected: n,
                    got,
                });
            }
        }
        self.set_external(external)?;
        // v̂ = q̇ + (h/2) a
        self.predicted_velocity
            .copy_from(&self.generalized_velocity);
        self.predicted_velocity
            .axpy(0.5 * h, &self.acceleration, 1.0);
        self.assemble(Discretisation::midpoint(h), h)?;
        // the drive on the joints' block
        for j in 0..n {
            for i in 0..n {
                self.system[(o + i, o + j)] += h * drive.rate[(i, j)];
            }
        }
        self.rhs.rows_mut(o, n).axpy(h, drive.torque, 1.0);
        self.solve(h)?;
        // u = q̇̄; q̇⁺ = 2 q̇̄ − q̇ into rhs
        self.midpoint_velocity.copy_from(&self.rhs);
        self.rhs.axpy(-1.0, &self.generalized_velocity, 2.0);
        self.advance(true, h)?;
        self.midpoint_joint_velocity
            .copy_from(&self.midpoint_velocity.rows(o, n));
        Ok(&self.midpoint_joint_velocity)
    }

    fn base(&self) -> Option<BaseState> {
        (self.velocity_offset > 0)
            .then(|| BaseState::read(&self.configuration, &self.generalized_velocity))
    }

    fn set_base(&mut self, base: &BaseState) -> Result<(), SimError> {
        if self.velocity_offset == 0 {
            return Err(fixed_base(Some(self.model.name())));
        }
        base.check("initial.base")?;
        base.write(&mut self.configuration, &mut self.generalized_velocity);
        self.acceleration.fill(0.0);
        Ok(())
    }

    fn contacts(&self) -> &[ContactForce] {
        self.contacts.as_ref().map_or(&[], |c| c.active())
    }

    fn contact_links(&self) -> &[String] {
        self.contacts.as_ref().map_or(&[], |c| c.links())
    }

    fn skipped_meshes(&self) -> &[SkippedMesh] {
        self.contacts.as_ref().map_or(&[], |c| c.skipped_meshes())
    }
}

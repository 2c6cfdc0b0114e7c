//! The reduced-coordinate link side: sea-dynamics' M(q) and C q̇ + g, joint end stops as
//! spring-dampers (Table I: 10000 N·m/rad, 10 N·m·s/rad), link damping D_l.
//!
//! One step of length h is semi-implicit (symplectic) Euler with everything that is linear
//! in the velocity taken at the end of the step: the SEA coupling
//! τ_j = K_j (θ⁺ − q − h q̇⁺) + D_j (θ̇⁺ − q̇⁺), the link damping, and the end stops active at
//! the start of the step.
//! With G = h K_j + D_j this is one symmetric positive-definite solve:
//!
//! ```text
//!   (M + h (G + D_l + D_s + h K_s)) q̇⁺ = M q̇ + h (K_j (θ⁺ − q) + D_j θ̇⁺ − C q̇ − g − K_s e_s + τ_ext),
//!   q⁺ = q + h q̇⁺,
//! ```
//!
//! with C q̇ + g at the start of the step. The step is first-order accurate, unconditionally
//! stable in the stiff linear terms (spring-damper coupling, end stops, damping). For the
//! conservative rest it is not exactly symplectic (M depends on q): on a passive xArm7 the
//! energy error is first order in h, 2.5 % of the peak kinetic energy over 2 s at
//! h = 1e-4 s (crates/sea-sim/tests/plant.rs). The implicit coupling adds a numerical
//! damping of about ½ h K_j to an undamped spring.

use crate::contact::collision::{CollisionWorld, Obstacle, SkippedMesh};
use crate::contact::compliant::{CompliantContacts, ContactLaw};
use crate::dense::{cholesky_solve_in_place, column, column_mut, specialised};
use crate::error::{check_finite, SimError};
use crate::links::{check_state, ContactForce, JointDrive, LinkBackend};
use nalgebra::{DMatrix, DVector};
use sea_dynamics::{mass_matrix_and_nonlinear_effects, EndStop, Model, SeaJoints, Workspace};
use std::path::PathBuf;
use std::sync::Arc;

/// Links in reduced coordinates, integrated with sea-dynamics.
#[derive(Clone, Debug)]
pub struct ReducedLinks {
    model: Arc<Model>,
    ws: Workspace,
    joint_names: Vec<String>,
    link_damping: DVector<f64>,
    end_stops: Vec<Option<EndStop>>,
    time: f64,
    position: DVector<f64>,
    velocity: DVector<f64>,
    joint_torque: DVector<f64>,
    system: DMatrix<f64>,
    rhs: DVector<f64>,
    /// Contacts with world obstacles (`None`: no obstacles).
    contacts: Option<CompliantContacts>,
}

impl ReducedLinks {
    /// The links of `model`, with the link damping and end stops of `sea`, at rest at q = 0.
    pub fn new(model: Arc<Model>, sea: &SeaJoints) -> Result<Self, SimError> {
        Self::with_obstacles(model, sea, &[], ContactLaw::default(), &[])
    }

    /// The links of `model` with the link damping and end stops of `sea`, among `obstacles`
    /// touched under the compliant contact `law` ([`crate::contact::compliant`]), at rest at
    /// q = 0. Collision meshes resolve against `mesh_search_path`.
    pub fn with_obstacles(
        model: Arc<Model>,
        sea: &SeaJoints,
        obstacles: &[Obstacle],
        law: ContactLaw,
        mesh_search_path: &[PathBuf],
    ) -> Result<Self, SimError> {
        let n = model.nv();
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
        Ok(Self {
            ws: Workspace::new(&model),
            joint_names: model.joint_names().map(String::from).collect(),
            model,
            link_damping: sea.link_damping().clone(),
            end_stops: sea.end_stops().to_vec(),
            time: 0.0,
            position: DVector::zeros(n),
            velocity: DVector::zeros(n),
            joint_torque: DVector::zeros(n),
            system: DMatrix::zeros(n, n),
            rhs: DVector::zeros(n),
            contacts,
        })
    }

    /// The model.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// End-stop torque on joint `joint` at the current state: a signed joint torque, ≤ 0 at
    /// the upper stop and ≥ 0 at the lower one (the stop only pushes), 0 out of contact.
    pub fn end_stop_torque(&self, joint: usize) -> f64 {
        match &self.end_stops[joint] {
            Some(stop) => end_stop(stop, self.position[joint], self.velocity[joint]).0,
            None => 0.0,
        }
    }
}

/// The end-stop spring-damper at (q, q̇): torque, and (stiffness, damping, penetration) if
/// in contact. The stop only pushes.
#[inline]
fn end_stop(stop: &EndStop, q: f64, qd: f64) -> (f64, Option<(f64, f64, f64)>) {
    let e = if q > stop.upper {
        q - stop.upper
    } else if q < stop.lower {
        q - stop.lower
    } else {
        return (0.0, None);
    };
    let torque = -stop.stiffness * e - stop.damping * qd;
    let pushes = torque * e <= 0.0;
    (
        if pushes { torque } else { 0.0 },
        Some((stop.stiffness, stop.damping, e)),
    )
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
        self.position.copy_from(position);
        self.velocity.copy_from(velocity);
        Ok(())
    }

    fn step(
        &mut self,
        drive: JointDrive<'_>,
        external: &DVector<f64>,
        h: f64,
    ) -> Result<&DVector<f64>, SimError> {
        let n = self.dof();
        let (m, nle) = mass_matrix_and_nonlinear_effects(
            &self.model,
            &mut self.ws,
            &self.position,
            &self.velocity,
        )?;
        // system = M + h (G + D_l + D_s + h K_s); rhs = M q̇ + h (a − C q̇ − g − K_s e + τ_ext)
        for i in 0..n {
            self.rhs[i] = h * (external[i] - nle[i]);
        }
        match drive {
            JointDrive::Spring {
                sea,
                motor_position,
                motor_velocity,
            } => {
                let (stiffness, damping) = (sea.stiffness(), sea.damping());
                // a = K (θ⁺ − q) + D θ̇⁺,  G = h K + D; one pass over the columns
                let (system, rhs) = (&mut self.system, self.rhs.as_mut_slice());
                let (q, qd) = (self.position.as_slice(), self.velocity.as_slice());
                let (theta, theta_dot) = (motor_position.as_slice(), motor_velocity.as_slice());
                specialised(
                    n,
                    #[inline(always)]
                    |n| {
                        let (rhs, q, qd) = (&mut rhs[..n], &q[..n], &qd[..n]);
                        let (theta, theta_dot) = (&theta[..n], &theta_dot[..n]);
                        for j in 0..n {
                            let (v, e, w) = (qd[j], theta[j] - q[j], theta_dot[j]);
                            let (mj, kj, dj) = (
                                column(m, j, n),
                                column(stiffness, j, n),
                                column(damping, j, n),
                            );
                            let sj = column_mut(system, j, n);
                            for i in 0..n {
                                sj[i] = mj[i] + h * (h * kj[i] + dj[i]);
                                rhs[i] += mj[i] * v + h * (kj[i] * e + dj[i] * w);
                            }
                        }
                    },
                );
            }
            JointDrive::Torque(torque) => {
                self.system.copy_from(m);
                self.rhs.gemv(1.0, m, &self.velocity, 1.0);
                self.rhs.axpy(h, torque, 1.0);
            }
        }
        for i in 0..n {
            self.system[(i, i)] += h * self.link_damping[i];
            if let Some(stop) = &self.end_stops[i] {
                if let (_, Some((k, d, e))) = end_stop(stop, self.position[i], self.velocity[i]) {
                    // The stop only pushes: leave it out of this step when its implicit
                    // torque −k(e + h q̇⁺) − d q̇⁺, predicted with q̇⁺ ≈ q̇, would pull.
                    if (-k * e - (d + h * k) * self.velocity[i]) * e > 0.0 {
                        continue;
                    }
                    self.system[(i, i)] += h * (d + h * k);
                    self.rhs[i] -= h * k * e;
                }
            }
        }
        if let Some(contacts) = &mut self.contacts {
            contacts.assemble(&self.ws, &self.velocity, h, &mut self.system, &mut self.rhs)?;
        }
        if !cholesky_solve_in_place(&mut self.system, &mut self.rhs) {
            return Err(SimError::Diverged {
                time: self.time,
                joint: self.joint_names.first().cloned().unwrap_or_default(),
                signal: "link-side system matrix (not positive definite)",
                value: f64::NAN,
            });
        }
        check_finite(self.time + h, "link velocity", &self.rhs, &self.joint_names)?;
        self.velocity.copy_from(&self.rhs);
        self.position.axpy(h, &self.rhs, 1.0);
        self.time += h;
        if let Some(contacts) = &mut self.contacts {
            contacts.report(&self.ws, &self.velocity, self.time)?;
        }
        // τ_j over the step: a − G q̇⁺ = K (θ⁺ − q⁺) + D (θ̇⁺ − q̇⁺)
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

//! The SEA plant of n joints: motor side, spring-damper coupling and a link-side backend.
//!
//! ```text
//! motor side  B θ̈ + τ_j = τ_m + τ_f(θ̇)             (25), matrix B, friction per joint
//! coupling    τ_j = K_j (θ − q) + D_j (θ̇ − q̇)       (27), matrices K_j, D_j
//! link side   M(q) q̈ + C q̇ + g + D_l q̇ = τ_j + τ_ext (26)/(22), in a [`LinkBackend`]
//! ```
//!
//! One physics step of length h: the motor side first, semi-implicit in the motor velocity
//! (coupling and friction linearised at the end of the step, link velocity from the start),
//!
//! ```text
//!   (B + h G − h F′) θ̇⁺ = B θ̇ + h (τ_m + τ_f − F′ θ̇ − K_j (θ − q) + G q̇),  G = h K_j + D_j,
//!   θ⁺ = θ + h θ̇⁺,
//! ```
//!
//! (F′ = min(dτ_f/dθ̇, 0), the dissipative part of the friction slope), then the link side towards (θ⁺, θ̇⁺), implicit in the link velocity. Each
//! half is implicit in its own velocity, so the relative velocity across a pure damper
//! decays by 1/((1 + hD/B)(1 + hD/M)) per step whatever the stiffness: the split is stable
//! for any K_j, D_j and is first-order accurate. The ideal torque source replaces the motor
//! and the coupling by τ_j ≡ τ_m.
//!
//! Cost: G and B + h G are computed once per step length; per step only the friction slope
//! F′ changes the diagonal. With diagonal B, K_j and D_j (every spec without a `[matrices]`
//! table) the motor step is one scalar equation per joint; otherwise it is one dense
//! Cholesky solve (the private `dense` module), as is the reduced-coordinate link step.

pub(crate) mod friction;

use crate::dense::{cholesky_solve_in_place, columns};
use crate::error::{check_finite, SimError};
use crate::links::{JointDrive, LinkBackend};
use crate::plant::friction::{friction_torque, DEFAULT_REGULARIZATION_VELOCITY};
use nalgebra::{DMatrix, DVector};
use sea_dynamics::SeaJoints;

/// How the motor torque reaches the links.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Actuation {
    /// Through the motor inertia and the spring-damper (the real SEA).
    Sea,
    /// Directly, τ_j ≡ τ_m (the ideal torque source of section III-B).
    IdealTorque,
}

/// Motors, springs and dampers of n joints driving a link backend.
#[derive(Clone, Debug)]
pub struct SeaPlant<L> {
    sea: SeaJoints,
    links: L,
    actuation: Actuation,
    friction_regularization: f64,
    time: f64,
    motor_position: DVector<f64>,
    motor_velocity: DVector<f64>,
    motor_torque: DVector<f64>,
    friction: DVector<f64>,
    joint_torque: DVector<f64>,
    /// Which joints' commands the plant clamped in the last step.
    saturated: Vec<bool>,
    external: DVector<f64>,
    system: DMatrix<f64>,
    rhs: DVector<f64>,
    /// G = h K_j + D_j and B + h G for the step length `prepared_step` (NaN: none yet).
    coupling_rate: DMatrix<f64>,
    motor_system: DMatrix<f64>,
    prepared_step: f64,
    /// B, K_j and D_j are all diagonal: the motor half step is one scalar equation per joint.
    uncoupled: bool,
}

impl<L: LinkBackend> SeaPlant<L> {
    /// A plant with the SEAs of `sea` driving `links`, motors at rest with zero deflection.
    pub fn new(sea: SeaJoints, links: L, actuation: Actuation) -> Result<Self, SimError> {
        let n = links.dof();
        if sea.dof() != n {
            return Err(SimError::Dimension {
                what: "SEA spec",
                expected: n,
                got: sea.dof(),
            });
        }
        let mut plant = Self {
            actuation,
            friction_regularization: DEFAULT_REGULARIZATION_VELOCITY,
            time: 0.0,
            motor_position: links.position().clone(),
            motor_velocity: links.velocity().clone(),
            motor_torque: DVector::zeros(n),
            friction: DVector::zeros(n),
            joint_torque: DVector::zeros(n),
            saturated: vec![false; n],
            external: DVector::zeros(n),
            system: DMatrix::zeros(n, n),
            rhs: DVector::zeros(n),
            coupling_rate: DMatrix::zeros(n, n),
            motor_system: DMatrix::zeros(n, n),
            prepared_step: f64::NAN,
            uncoupled: sea.is_uncoupled(),
            sea,
            links,
        };
        plant.update_joint_torque();
        Ok(plant)
    }

    /// Sets the friction regularisation velocity ω_ε [rad/s] (see [`crate::plant::friction`]).
    pub fn set_friction_regularization(&mut self, velocity: f64) -> Result<(), SimError> {
        if !(velocity.is_finite() && velocity > 0.0) {
            return Err(SimError::InvalidConfig {
                field: "friction regularization velocity".into(),
                reason: format!("must be positive, got {velocity}"),
            });
        }
        self.friction_regularization = velocity;
        Ok(())
    }

    /// Sets link and motor state. The motor is placed so that the spring carries
    /// `joint_torque` (θ = q + K_j⁻¹ τ_j, θ̇ = q̇), e.g. a gravity-compensating preload.
    pub fn set_state(
        &mut self,
        position: &DVector<f64>,
        velocity: &DVector<f64>,
        joint_torque: &DVector<f64>,
    ) -> Result<(), SimError> {
        let n = self.links.dof();
        if joint_torque.len() != n {
            return Err(SimError::Dimension {
                what: "initial joint torque",
                expected: n,
                got: joint_torque.len(),
            });
        }
        check_finite(
            self.time,
            "initial joint torque",
            joint_torque,
            self.sea.joint_names(),
        )?;
        let deflection = self.sea.stiffness_inverse()? * joint_torque;
        self.links.set_state(position, velocity)?;
        self.motor_position.copy_from(&(position + deflection));
        self.motor_velocity.copy_from(velocity);
        self.update_joint_torque();
        Ok(())
    }

    fn update_joint_torque(&mut self) {
        match self.actuation {
            Actuation::IdealTorque => self.joint_torque.copy_from(&self.motor_torque),
            Actuation::Sea => self.sea.coupling_torque(
                self.motor_position.as_slice(),
                self.motor_velocity.as_slice(),
                self.links.position().as_slice(),
                self.links.velocity().as_slice(),
                self.joint_torque.as_mut_slice(),
            ),
        }
    }

    /// Advances by `dt` with motor torque command `motor_torque` (clamped at ±τ_max) and
    /// external joint torques `external` (`None`: zero).
    pub fn step(
        &mut self,
        motor_torque: &DVector<f64>,
        external: Option<&DVector<f64>>,
        dt: f64,
    ) -> Result<(), SimError> {
        let n = self.links.dof();
        if motor_torque.len() != n {
            return Err(SimError::Dimension {
                what: "motor torque",
                expected: n,
                got: motor_torque.len(),
            });
        }
        check_finite(
            self.time,
            "motor torque command",
            motor_torque,
            self.sea.joint_names(),
        )?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidConfig {
                field: "time step".into(),
                reason: format!("must be positive and finite, got {dt}"),
            });
        }
        if let Some(e) = external {
            if e.len() != n {
                return Err(SimError::Dimension {
                    what: "external torque",
                    expected: n,
                    got: e.len(),
                });
            }
            check_finite(self.time, "external torque", e, self.sea.joint_names())?;
        }
        self.motor_torque.copy_from(motor_torque);
        self.sea
            .saturate_motor_torque(self.motor_torque.as_mut_slice(), &mut self.saturated);
        match external {
            Some(e) => self.external.copy_from(e),
            None => self.external.fill(0.0),
        }
        let torque = match self.actuation {
            Actuation::IdealTorque => {
                self.friction.fill(0.0);
                self.links
                    .step(JointDrive::Torque(&self.motor_torque), &self.external, dt)?
            }
            Actuation::Sea => {
                self.step_motors(dt)?;
                self.links.step(
                    JointDrive::Spring {
                        sea: &self.sea,
                        motor_position: &self.motor_position,
                        motor_velocity: &self.motor_velocity,
                    },
                    &self.external,
                    dt,
                )?
            }
        };
        self.joint_torque.copy_from(torque);
        self.time += dt;
        check_finite(
            self.time,
            "link position",
            self.links.position(),
            self.sea.joint_names(),
        )?;
        Ok(())
    }

    /// G = h K_j + D_j and B + h G for step length `h`: they change only with `h`, so they
    /// are recomputed only when it does (the runner keeps it fixed).
    fn prepare_motor_system(&mut self, h: f64) {
        if self.prepared_step == h {
            return;
        }
        self.coupling_rate.copy_from(self.sea.damping());
        self.coupling_rate
            .zip_apply(self.sea.stiffness(), |g, k| *g += h * k);
        self.motor_system.copy_from(self.sea.motor_inertia());
        self.motor_system
            .zip_apply(&self.coupling_rate, |s, g| *s += h * g);
        self.prepared_step = h;
    }

    /// The motor half step (see the module doc).
    fn step_motors(&mut self, h: f64) -> Result<(), SimError> {
        self.prepare_motor_system(h);
        let n = self.rhs.len();
        let (q, qd) = (self.links.position(), self.links.velocity());
        let (b, k, g) = (
            &self.sea.motor_inertia(),
            &self.sea.stiffness(),
            &self.coupling_rate,
        );
        let uncoupled = self.uncoupled;
        if !uncoupled {
            self.system.copy_from(&self.motor_system);
        }
        let mut singular = false;
        for i in 0..n {
            let v = self.motor_velocity[i];
            let friction = &self.sea.friction()[i];
            let (tf, slope) = if friction.is_zero() {
                (0.0, 0.0)
            } else {
                let (tf, slope) = friction_torque(friction, v, self.friction_regularization);
                // Only the dissipative part of the slope is taken implicitly; the falling
                // Stribeck branch (slope > 0) stays explicit so the system matrix stays
                // positive definite.
                (tf, slope.min(0.0))
            };
            self.friction[i] = tf;
            let rhs = h * (self.motor_torque[i] + tf - slope * v);
            if uncoupled {
                // one scalar equation per joint: B, K_j, D_j (so G) are diagonal
                let pivot = self.motor_system[(i, i)] - h * slope;
                let e = self.motor_position[i] - q[i];
                singular |= pivot.is_nan() || pivot <= 0.0;
                self.rhs[i] =
                    (rhs + b[(i, i)] * v + h * (g[(i, i)] * qd[i] - k[(i, i)] * e)) / pivot;
            } else {
                self.system[(i, i)] -= h * slope;
                self.rhs[i] = rhs;
            }
        }
        if !uncoupled {
            // rhs += B θ̇ + h (G q̇ − K (θ − q)), one pass over the columns
            for (j, ((bj, kj), gj)) in columns(b).zip(columns(k)).zip(columns(g)).enumerate() {
                let (v, e, w) = (self.motor_velocity[j], self.motor_position[j] - q[j], qd[j]);
                for (((r, bij), kij), gij) in
                    self.rhs.as_mut_slice().iter_mut().zip(bj).zip(kj).zip(gj)
                {
                    *r += bij * v + h * (gij * w - kij * e);
                }
            }
            singular = !cholesky_solve_in_place(&mut self.system, &mut self.rhs);
        }
        if singular {
            return Err(SimError::Diverged {
                time: self.time,
                joint: self.sea.joint_names().first().cloned().unwrap_or_default(),
                signal: "motor-side system matrix (not positive definite)",
                value: f64::NAN,
            });
        }
        check_finite(
            self.time + h,
            "motor velocity",
            &self.rhs,
            self.sea.joint_names(),
        )?;
        self.motor_velocity.copy_from(&self.rhs);
        self.motor_position.axpy(h, &self.rhs, 1.0);
        Ok(())
    }

    /// Simulation time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The link backend.
    pub fn links(&self) -> &L {
        &self.links
    }

    /// θ.
    pub fn motor_position(&self) -> &DVector<f64> {
        &self.motor_position
    }

    /// θ̇.
    pub fn motor_velocity(&self) -> &DVector<f64> {
        &self.motor_velocity
    }

    /// τ_j over the last step.
    pub fn joint_torque(&self) -> &DVector<f64> {
        &self.joint_torque
    }

    /// τ_m applied in the last step (after the plant's own clamp).
    pub fn motor_torque(&self) -> &DVector<f64> {
        &self.motor_torque
    }

    /// Which joints' commands were beyond ±τ_max in the last step (and were clamped;
    /// [`SeaJoints::saturate_motor_torque`]).
    pub fn saturated(&self) -> &[bool] {
        &self.saturated
    }

    /// τ_f at the start of the last step.
    pub fn friction_torque(&self) -> &DVector<f64> {
        &self.friction
    }

    /// The SEA parameters.
    pub fn sea(&self) -> &SeaJoints {
        &self.sea
    }

    /// How the motor drives the links.
    pub fn actuation(&self) -> Actuation {
        self.actuation
    }
}

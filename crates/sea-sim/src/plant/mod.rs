//! The SEA plant of n joints: motor side, spring-damper coupling and a link-side backend.
//!
//! ```text
//! motor side  B θ̈ + τ_j = τ_m + τ_f(θ̇)             (25), matrix B, friction per joint
//! coupling    τ_j = K_j (θ − q) + D_j (θ̇ − q̇)       (27), matrices K_j, D_j
//! link side   M(q) q̈ + C q̇ + g + D_l q̇ = τ_j + τ_ext (26)/(22), in a [`LinkBackend`]
//! ```
//!
//! One physics step of length h, by one of two schemes ([`Integrator`]):
//!
//! - [`Integrator::ImplicitMidpoint`] (the default on the reduced backend, module
//!   `midpoint`): the implicit midpoint rule on the coupled system. Everything linear in
//!   the state (the coupling, link damping, end stops, compliant contacts, the friction
//!   linearised about θ̇) is taken at the midpoint state exactly, M(q) and C q̇ + g at a
//!   predicted midpoint; the motors are eliminated so that the step is one n × n
//!   symmetric positive-definite solve, as before. Second order in h; an undamped spring
//!   keeps its energy; A-stable, so bounded for any K_j, D_j, B and link inertia.
//! - [`Integrator::SplitEuler`] (module `split_euler`; the rapier backend's only scheme):
//!   the motor half step, then the link half step towards the new motor state, each
//!   implicit (backward Euler) in its own velocity. First order; damps an undamped spring
//!   by about ½ h ω² per unit time; L-stable in its stiff linear terms.
//!
//! The ideal torque source replaces the motor and the coupling by τ_j ≡ τ_m under either
//! scheme. Measured orders, errors and costs: `docs/integrators.md`.

pub(crate) mod friction;
mod midpoint;
mod split_euler;

use crate::error::{check_finite, SimError};
use crate::links::LinkBackend;
use crate::plant::friction::{friction_torque, DEFAULT_REGULARIZATION_VELOCITY};
use nalgebra::DVector;
use sea_dynamics::SeaJoints;
use serde::{Deserialize, Serialize};

/// How the motor torque reaches the links.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Actuation {
    /// Through the motor inertia and the spring-damper (the real SEA).
    Sea,
    /// Directly, τ_j ≡ τ_m (the ideal torque source of section III-B).
    IdealTorque,
}

/// The time-stepping scheme of one physics step (the scenario key `integrator`; see the
/// module doc of `plant` and `docs/integrators.md` for the measured orders and costs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// The implicit midpoint rule on the coupled motor, spring-damper and link dynamics:
    /// second order, no numerical damping of an undamped spring. Needs a backend that
    /// assembles its link side as one linear system ([`LinkBackend::supports_midpoint`]:
    /// the reduced backend).
    ImplicitMidpoint,
    /// Motor half step, then link half step, each backward Euler in its own velocity:
    /// first order, numerically damped. Any backend.
    SplitEuler,
}

/// Motors, springs and dampers of n joints driving a link backend.
#[derive(Clone, Debug)]
pub struct SeaPlant<L> {
    sea: SeaJoints,
    links: L,
    actuation: Actuation,
    integrator: Integrator,
    friction_regularization: f64,
    time: f64,
    motor_position: DVector<f64>,
    motor_velocity: DVector<f64>,
    motor_torque: DVector<f64>,
    friction: DVector<f64>,
    /// dτ_f/dθ̇ as the step takes it implicitly (clamped; see each scheme).
    friction_slope: DVector<f64>,
    joint_torque: DVector<f64>,
    /// Which joints' commands the plant clamped in the last step.
    saturated: Vec<bool>,
    external: DVector<f64>,
    split: split_euler::MotorHalfStep,
    midpoint: midpoint::MotorElimination,
}

impl<L: LinkBackend> SeaPlant<L> {
    /// A plant with the SEAs of `sea` driving `links`, motors at rest with zero deflection,
    /// stepped by [`Integrator::ImplicitMidpoint`] if the backend supports it and by
    /// [`Integrator::SplitEuler`] otherwise ([`SeaPlant::set_integrator`] to choose).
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
            integrator: if links.supports_midpoint() {
                Integrator::ImplicitMidpoint
            } else {
                Integrator::SplitEuler
            },
            friction_regularization: DEFAULT_REGULARIZATION_VELOCITY,
            time: 0.0,
            motor_position: links.position().clone(),
            motor_velocity: links.velocity().clone(),
            motor_torque: DVector::zeros(n),
            friction: DVector::zeros(n),
            friction_slope: DVector::zeros(n),
            joint_torque: DVector::zeros(n),
            saturated: vec![false; n],
            external: DVector::zeros(n),
            split: split_euler::MotorHalfStep::new(&sea),
            midpoint: midpoint::MotorElimination::new(&sea),
            sea,
            links,
        };
        plant.update_joint_torque();
        Ok(plant)
    }

    /// Chooses the time-stepping scheme. [`Integrator::ImplicitMidpoint`] needs a backend
    /// that supports it ([`LinkBackend::supports_midpoint`]); otherwise an error naming the
    /// `integrator` setting.
    pub fn set_integrator(&mut self, integrator: Integrator) -> Result<(), SimError> {
        if integrator == Integrator::ImplicitMidpoint && !self.links.supports_midpoint() {
            return Err(SimError::InvalidConfig {
                field: "integrator".into(),
                reason: "\"implicit_midpoint\" needs the reduced backend (this link backend \
                         integrates its own link side; use \"split_euler\")"
                    .into(),
            });
        }
        self.integrator = integrator;
        Ok(())
    }

    /// The time-stepping scheme.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Sets the friction regularisation velocity ω_ε [rad/s] (see [`crate::friction_torque`]).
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
    /// external joint torques `external` (`None`: zero), both held over the step. A refused
    /// or failed step leaves the motor state as it was.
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
        match self.integrator {
            Integrator::ImplicitMidpoint => self.step_midpoint(dt)?,
            Integrator::SplitEuler => self.step_split_euler(dt)?,
        }
        self.time += dt;
        check_finite(
            self.time,
            "link position",
            self.links.position(),
            self.sea.joint_names(),
        )?;
        Ok(())
    }

    /// Simulation time \[s\].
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

    /// τ_j at the end of the last step.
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

/// τ_f of every motor at its velocity θ̇ (into `torque`) and the slope dτ_f/dθ̇ a step
/// takes implicitly, clamped from above at `slope_limit(i)` (into `slope`): a positive slope
/// (the falling branch of the Stribeck curve) taken implicitly in full could make the
/// step's system matrix indefinite.
fn evaluate_friction(
    sea: &SeaJoints,
    regularization: f64,
    velocity: &DVector<f64>,
    torque: &mut DVector<f64>,
    slope: &mut DVector<f64>,
    slope_limit: impl Fn(usize) -> f64,
) {
    for (i, friction) in sea.friction().iter().enumerate() {
        let (t, s) = if friction.is_zero() {
            (0.0, 0.0)
        } else {
            friction_torque(friction, velocity[i], regularization)
        };
        torque[i] = t;
        slope[i] = s.min(slope_limit(i));
    }
}

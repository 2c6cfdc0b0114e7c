//! The outer-loop interface: from the joint state to the desired joint torque τ_d and its
//! derivatives, which the torque loop tracks (Fig. 2).

use crate::error::ControlError;
use crate::state::{JointState, TorqueReference};

/// A link-side controller designed for the rigid-body dynamics (26), e.g. compliance.
pub trait OuterLoop {
    /// τ_d, τ̇_d and τ̈_d for this cycle. On error nothing in the loop changes.
    fn desired_torque(&mut self, state: &JointState) -> Result<&TorqueReference, ControlError>;

    /// Restarts internal states (reference filters) from the next cycle.
    fn reset(&mut self);

    /// Whether the torque loop reads τ̈_d ([`crate::TorqueLoop::uses_torque_acceleration`]);
    /// a law for which τ̈_d costs extra work may skip it (and leave it zero) when not.
    /// [`crate::ControlCycle::new`] tells it. Default: ignored (τ̈_d always computed).
    fn set_torque_acceleration_needed(&mut self, _needed: bool) {}
}

impl<L: OuterLoop + ?Sized> OuterLoop for Box<L> {
    fn desired_torque(&mut self, state: &JointState) -> Result<&TorqueReference, ControlError> {
        (**self).desired_torque(state)
    }

    fn reset(&mut self) {
        (**self).reset()
    }

    fn set_torque_acceleration_needed(&mut self, needed: bool) {
        (**self).set_torque_acceleration_needed(needed)
    }
}

/// How the target of a compliance law enters τ_d when it jumps (ERRATA: a step in q_d puts
/// an impulse into τ̇_d).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ReferenceStep {
    /// The target is used as given and treated as piecewise constant: τ_d jumps, and the
    /// impulse in τ̇_d (and τ̈_d) at the switch instant is dropped. The torque loop's
    /// integrator absorbs the jump. This is what the paper's simulation does.
    Ignore,
    /// The target passes through a critically damped second-order filter with time
    /// constant `time_constant` [s]: τ_d stays continuous and τ̇_d, τ̈_d include the
    /// filtered reference's velocity and acceleration.
    Filter {
        /// T [s].
        time_constant: f64,
    },
}

/// A critically damped second-order reference filter r̈ = ω²(r_target − r) − 2ω ṙ, ω = 1/T,
/// integrated with semi-implicit Euler at the control period.
#[derive(Clone, Debug)]
pub(crate) struct ReferenceFilter {
    pub mode: ReferenceStep,
    pub position: nalgebra::DVector<f64>,
    pub velocity: nalgebra::DVector<f64>,
    pub acceleration: nalgebra::DVector<f64>,
    primed: bool,
}

impl ReferenceFilter {
    pub fn new(n: usize, mode: ReferenceStep) -> Result<Self, ControlError> {
        if let ReferenceStep::Filter { time_constant } = mode {
            if !(time_constant.is_finite() && time_constant > 0.0) {
                return Err(ControlError::InvalidConfig {
                    field: "reference filter time_constant",
                    joint: None,
                    reason: format!("must be positive, got {time_constant} s"),
                });
            }
        }
        Ok(Self {
            mode,
            position: nalgebra::DVector::zeros(n),
            velocity: nalgebra::DVector::zeros(n),
            acceleration: nalgebra::DVector::zeros(n),
            primed: false,
        })
    }

    /// Starts the filter at rest at `target` on the next update.
    pub fn reset(&mut self) {
        self.primed = false;
    }

    /// Advances by `dt` towards `target`.
    pub fn update(&mut self, target: &nalgebra::DVector<f64>, dt: f64) {
        match self.mode {
            ReferenceStep::Ignore => {
                self.position.copy_from(target);
            }
            ReferenceStep::Filter { .. } if !self.primed => {
                self.position.copy_from(target);
                self.velocity.fill(0.0);
                self.acceleration.fill(0.0);
            }
            ReferenceStep::Filter { time_constant } => {
                let w = 1.0 / time_constant;
                for i in 0..target.len() {
                    self.acceleration[i] =
                        w * w * (target[i] - self.position[i]) - 2.0 * w * self.velocity[i];
                    self.velocity[i] += dt * self.acceleration[i];
                    self.position[i] += dt * self.velocity[i];
                }
            }
        }
        self.primed = true;
    }
}

//! The torque-loop interface, and what the three torque loops share: the actuator
//! matrices, the link-motion compensation B q̈ of (5)/(20)/(29), and the motor torque
//! saturation.

use crate::error::{check_finite, check_len, ControlError};
use crate::joint_matrix::JointMatrix;
use crate::state::{AccelerationSource, JointState, TorqueReference};
use nalgebra::{DMatrix, DVector};
use sea_dynamics::SeaJoints;

/// A joint torque controller: from the joint state and the torque reference of one cycle
/// to the motor torque command τ_m, saturated at ±τ_max per joint.
pub trait TorqueLoop {
    /// Computes τ_m for this cycle. On error nothing in the loop changes.
    fn motor_torque(
        &mut self,
        state: &JointState,
        reference: &TorqueReference,
    ) -> Result<&DVector<f64>, ControlError>;

    /// Which joints were at their torque limit in the last cycle.
    fn saturated(&self) -> &[bool];

    /// Restarts the internal states (observer, integrator) from the next measurement.
    fn reset(&mut self);

    /// Whether the law reads τ̈_d ([`TorqueReference::torque_acceleration`]): the standard
    /// SEA's (30) does, the damped SEA's (20)–(21) does not. Default: true.
    fn uses_torque_acceleration(&self) -> bool {
        true
    }
}

impl<L: TorqueLoop + ?Sized> TorqueLoop for Box<L> {
    fn motor_torque(
        &mut self,
        state: &JointState,
        reference: &TorqueReference,
    ) -> Result<&DVector<f64>, ControlError> {
        (**self).motor_torque(state, reference)
    }

    fn saturated(&self) -> &[bool] {
        (**self).saturated()
    }

    fn reset(&mut self) {
        (**self).reset()
    }

    fn uses_torque_acceleration(&self) -> bool {
        (**self).uses_torque_acceleration()
    }
}

/// The B q̈ feed-forward that removes link motion from the torque dynamics (section
/// II-D-1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LinkMotionCompensation {
    /// No compensation.
    Off,
    /// B q̈ with q̈ from numerical differentiation of the encoder.
    #[default]
    Numeric,
    /// B q̈ with q̈ = M⁻¹(τ_j − C q̇ − g) from the model.
    Model,
}

/// The actuator parameters of the n joints and the per-cycle buffers the loops share.
#[derive(Clone, Debug)]
pub(crate) struct Actuators {
    /// K_j, B, τ_max and the joint names.
    pub sea: SeaJoints,
    /// B, and B⁻¹.
    pub motor_inertia: JointMatrix,
    pub motor_inertia_inverse: DMatrix<f64>,
    /// K_j.
    pub stiffness: JointMatrix,
    pub compensation: LinkMotionCompensation,
    /// B q̈ of this cycle.
    pub link_compensation: DVector<f64>,
    pub motor_torque: DVector<f64>,
    pub saturated: Vec<bool>,
    scratch: DVector<f64>,
}

impl Actuators {
    pub fn new(
        sea: &SeaJoints,
        compensation: LinkMotionCompensation,
    ) -> Result<Self, ControlError> {
        let n = sea.joint_names().len();
        let motor_inertia_inverse = sea.motor_inertia().clone().try_inverse().ok_or_else(|| {
            ControlError::InvalidConfig {
                field: "motor_inertia",
                joint: None,
                reason: "B is singular".into(),
            }
        })?;
        Ok(Self {
            sea: sea.clone(),
            motor_inertia: JointMatrix::new(sea.motor_inertia().clone()),
            motor_inertia_inverse,
            stiffness: JointMatrix::new(sea.stiffness().clone()),
            compensation,
            link_compensation: DVector::zeros(n),
            motor_torque: DVector::zeros(n),
            saturated: vec![false; n],
            scratch: DVector::zeros(n),
        })
    }

    pub fn dof(&self) -> usize {
        self.sea.dof()
    }

    /// Checks a cycle's inputs before anything is changed: sizes, finiteness of the signals
    /// the loop reads (τ̇_j only if `uses_torque_rate`), and availability of the model
    /// acceleration if it is asked for.
    pub fn check_inputs(
        &self,
        state: &JointState,
        reference: &TorqueReference,
        user: &'static str,
        uses_torque_rate: bool,
    ) -> Result<(), ControlError> {
        let names = self.sea.joint_names();
        for (signal, v) in [
            ("joint torque", &state.joint_torque),
            ("motor velocity", &state.motor_velocity),
            ("link velocity", &state.link_velocity),
        ] {
            check_len(signal, v, names.len())?;
            check_finite(signal, v, names)?;
        }
        if uses_torque_rate {
            check_len("joint torque rate", &state.joint_torque_rate, names.len())?;
            check_finite("joint torque rate", &state.joint_torque_rate, names)?;
        }
        match self.compensation {
            LinkMotionCompensation::Off => {}
            LinkMotionCompensation::Numeric => {
                check_len("link acceleration", &state.link_acceleration, names.len())?;
                check_finite("link acceleration", &state.link_acceleration, names)?;
            }
            LinkMotionCompensation::Model => {
                let a = state.acceleration(AccelerationSource::Model, user)?;
                check_len("model link acceleration", a, names.len())?;
                check_finite("model link acceleration", a, names)?;
            }
        }
        reference.validate(names)
    }

    /// `link_compensation` ← B q̈ (or 0).
    pub fn update_link_compensation(&mut self, state: &JointState) {
        let qdd = match self.compensation {
            LinkMotionCompensation::Off => {
                self.link_compensation.fill(0.0);
                return;
            }
            LinkMotionCompensation::Numeric => &state.link_acceleration,
            LinkMotionCompensation::Model => &state.link_acceleration_model,
        };
        self.motor_inertia
            .gemv(&mut self.link_compensation, 1.0, qdd, 0.0);
    }

    /// The common last step of the SEA laws (20) and (29): τ_m = τ_j + B q̈ + G c for a
    /// command `c` and gain `G` (B D_j⁻¹ or B K_j⁻¹), clamped to ±τ_max per joint. When a
    /// joint saturates, `c` is replaced by the command that the clamped τ_m realises,
    /// G⁻¹ (τ_m − τ_j − B q̈), for the observers' anti-windup. Needs
    /// [`Actuators::update_link_compensation`] first.
    pub fn apply(
        &mut self,
        state: &JointState,
        gain: &JointMatrix,
        gain_inverse: &JointMatrix,
        command: &mut DVector<f64>,
    ) {
        self.motor_torque.copy_from(&state.joint_torque);
        self.motor_torque += &self.link_compensation;
        gain.gemv(&mut self.motor_torque, 1.0, command, 1.0);
        if self.saturate() {
            self.scratch.copy_from(&self.motor_torque);
            self.scratch -= &state.joint_torque;
            self.scratch -= &self.link_compensation;
            gain_inverse.gemv(command, 1.0, &self.scratch, 0.0);
        }
    }

    /// Clamps `motor_torque` to ±τ_max ([`SeaJoints::saturate_motor_torque`]); returns
    /// true if any joint was clamped.
    pub fn saturate(&mut self) -> bool {
        self.sea
            .saturate_motor_torque(self.motor_torque.as_mut_slice(), &mut self.saturated)
    }
}

/// Checks a per-joint gain vector: n entries, finite, ≥ 0.
pub(crate) fn check_gains(
    field: &'static str,
    gains: &DVector<f64>,
    joint_names: &[String],
) -> Result<(), ControlError> {
    check_len(field, gains, joint_names.len())?;
    for (i, g) in gains.iter().enumerate() {
        if !(g.is_finite() && *g >= 0.0) {
            return Err(ControlError::InvalidConfig {
                field,
                joint: Some(joint_names[i].clone()),
                reason: format!("a gain must be finite and non-negative, got {g}"),
            });
        }
    }
    Ok(())
}

//! What the controllers read each cycle: the raw [`Measurement`] from the sensors and the
//! [`JointState`] the estimator derives from it, and the [`TorqueReference`] the outer
//! loop hands to the torque loop.

use crate::error::{check_finite, check_len, ControlError};
use nalgebra::DVector;

/// One sample of the sensors of an n-joint SEA robot, in the model's joint order. Filled
/// in place by a driver or simulator each cycle (allocate once with [`Measurement::zeros`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Sample time \[s\].
    pub time: f64,
    /// Motor positions θ behind the gear \[rad\].
    pub motor_position: DVector<f64>,
    /// Motor velocities θ̇ [rad/s] (used only with [`crate::VelocitySource::Measured`]).
    pub motor_velocity: DVector<f64>,
    /// Link positions q \[rad\].
    pub link_position: DVector<f64>,
    /// Link velocities q̇ [rad/s] (used only with [`crate::VelocitySource::Measured`]).
    pub link_velocity: DVector<f64>,
    /// Joint torques τ_j from the torque sensors [N·m].
    pub joint_torque: DVector<f64>,
}

impl Measurement {
    /// All zeros, for `n` joints.
    pub fn zeros(n: usize) -> Self {
        Self {
            time: 0.0,
            motor_position: DVector::zeros(n),
            motor_velocity: DVector::zeros(n),
            link_position: DVector::zeros(n),
            link_velocity: DVector::zeros(n),
            joint_torque: DVector::zeros(n),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.link_position.len()
    }

    /// Every signal has `n` entries and is finite; the error names the signal and the joint.
    pub fn validate(&self, joint_names: &[String]) -> Result<(), ControlError> {
        let n = joint_names.len();
        if !self.time.is_finite() {
            return Err(ControlError::NotFinite {
                signal: "time",
                joint: "(all)".into(),
                value: self.time,
            });
        }
        for (signal, v) in [
            ("motor position", &self.motor_position),
            ("motor velocity", &self.motor_velocity),
            ("link position", &self.link_position),
            ("link velocity", &self.link_velocity),
            ("joint torque", &self.joint_torque),
        ] {
            check_len(signal, v, n)?;
            check_finite(signal, v, joint_names)?;
        }
        Ok(())
    }
}

/// The estimated state of the joints in one cycle, from which the loops compute.
#[derive(Clone, Debug, PartialEq)]
pub struct JointState {
    /// Time \[s\].
    pub time: f64,
    /// Control period since the previous cycle \[s\] (0 on the first cycle).
    pub period: f64,
    /// θ \[rad\].
    pub motor_position: DVector<f64>,
    /// θ̇ [rad/s].
    pub motor_velocity: DVector<f64>,
    /// q \[rad\].
    pub link_position: DVector<f64>,
    /// q̇ [rad/s].
    pub link_velocity: DVector<f64>,
    /// q̈ by numerical differentiation of q̇ (low-pass filtered) [rad/s²].
    pub link_acceleration: DVector<f64>,
    /// q̈ = M(q)⁻¹ (τ_j − C q̇ − g) from the model (section II-D-1, τ_ext taken as 0), when
    /// the estimator has a model; otherwise zeros and `has_model_acceleration` false.
    pub link_acceleration_model: DVector<f64>,
    /// Whether `link_acceleration_model` was computed.
    pub has_model_acceleration: bool,
    /// q⃛ by numerical differentiation of q̈ (filtered) [rad/s³], for τ̈_d of the SEA baseline.
    pub link_jerk: DVector<f64>,
    /// τ_j [N·m].
    pub joint_torque: DVector<f64>,
    /// τ̇_j by numerical differentiation of τ_j (filtered) [N·m/s].
    pub joint_torque_rate: DVector<f64>,
}

impl JointState {
    /// All zeros, for `n` joints.
    pub fn zeros(n: usize) -> Self {
        Self {
            time: 0.0,
            period: 0.0,
            motor_position: DVector::zeros(n),
            motor_velocity: DVector::zeros(n),
            link_position: DVector::zeros(n),
            link_velocity: DVector::zeros(n),
            link_acceleration: DVector::zeros(n),
            link_acceleration_model: DVector::zeros(n),
            has_model_acceleration: false,
            link_jerk: DVector::zeros(n),
            joint_torque: DVector::zeros(n),
            joint_torque_rate: DVector::zeros(n),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.link_position.len()
    }

    /// The link acceleration from `source`.
    pub fn acceleration(
        &self,
        source: AccelerationSource,
        user: &'static str,
    ) -> Result<&DVector<f64>, ControlError> {
        match source {
            AccelerationSource::Numeric => Ok(&self.link_acceleration),
            AccelerationSource::Model if self.has_model_acceleration => {
                Ok(&self.link_acceleration_model)
            }
            AccelerationSource::Model => Err(ControlError::NoModelAcceleration { user }),
        }
    }
}

/// Where a loop takes q̈ from (a choice the paper leaves open, see docs/paper.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AccelerationSource {
    /// Numerical differentiation of the encoder, low-pass filtered.
    #[default]
    Numeric,
    /// The model, q̈ = M⁻¹(τ_j − C q̇ − g) (section II-D-1).
    Model,
}

/// The desired joint torque and its time derivatives, from an outer loop.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueReference {
    /// τ_d [N·m].
    pub torque: DVector<f64>,
    /// τ̇_d [N·m/s] (feed-forward of the damped-SEA loop (21)).
    pub torque_rate: DVector<f64>,
    /// τ̈_d [N·m/s²] (feed-forward of the SEA baseline (30)).
    pub torque_acceleration: DVector<f64>,
}

impl TorqueReference {
    /// All zeros, for `n` joints.
    pub fn zeros(n: usize) -> Self {
        Self {
            torque: DVector::zeros(n),
            torque_rate: DVector::zeros(n),
            torque_acceleration: DVector::zeros(n),
        }
    }

    /// Copies `other` into `self` without allocating (same size).
    pub fn copy_from(&mut self, other: &TorqueReference) {
        self.torque.copy_from(&other.torque);
        self.torque_rate.copy_from(&other.torque_rate);
        self.torque_acceleration
            .copy_from(&other.torque_acceleration);
    }

    /// Every entry finite; the error names the signal and joint.
    pub fn validate(&self, joint_names: &[String]) -> Result<(), ControlError> {
        let n = joint_names.len();
        for (signal, v) in [
            ("desired torque", &self.torque),
            ("desired torque rate", &self.torque_rate),
            ("desired torque acceleration", &self.torque_acceleration),
        ] {
            check_len(signal, v, n)?;
            check_finite(signal, v, joint_names)?;
        }
        Ok(())
    }
}

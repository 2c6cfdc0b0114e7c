//! Estimation of the quantities the loops need but sensors do not give directly: q̇ and θ̇
//! (measured, or differentiated from the encoders), q̈ (differentiated, and optionally from
//! the model, section II-D-1), q⃛ and τ̇_j (differentiated), each with its own low-pass.

use crate::error::ControlError;
use crate::filter::FilteredDerivative;
use crate::state::{JointState, Measurement};
use sea_dynamics::{forward_dynamics, Model, Workspace};
use std::sync::Arc;

/// Where θ̇ and q̇ come from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VelocitySource {
    /// The measurement's velocity fields (e.g. a driver's own estimate).
    Measured,
    /// Differences of the encoder positions, low-pass filtered.
    Differentiate {
        /// The first-order low-pass's cut-off \[Hz\] (`None`: raw differences).
        cutoff_hz: Option<f64>,
    },
}

/// Filter settings of the [`StateEstimator`]. Cut-offs in Hz; `None` means unfiltered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    /// θ̇ and q̇.
    pub velocity: VelocitySource,
    /// q̈ from differences of q̇.
    pub acceleration_cutoff_hz: Option<f64>,
    /// q⃛ from differences of q̈.
    pub jerk_cutoff_hz: Option<f64>,
    /// τ̇_j from differences of τ_j.
    pub torque_rate_cutoff_hz: Option<f64>,
}

impl Default for EstimatorConfig {
    /// Encoder differentiation at 1 kHz-loop-friendly cut-offs: velocities 200 Hz,
    /// acceleration 100 Hz, jerk 50 Hz, torque rate 200 Hz.
    fn default() -> Self {
        Self {
            velocity: VelocitySource::Differentiate {
                cutoff_hz: Some(200.0),
            },
            acceleration_cutoff_hz: Some(100.0),
            jerk_cutoff_hz: Some(50.0),
            torque_rate_cutoff_hz: Some(200.0),
        }
    }
}

/// Turns each [`Measurement`] into a [`JointState`]. Allocation-free per cycle.
#[derive(Clone, Debug)]
pub struct StateEstimator {
    config: EstimatorConfig,
    joint_names: Vec<String>,
    model: Option<(Arc<Model>, Workspace)>,
    state: JointState,
    motor_velocity: FilteredDerivative,
    link_velocity: FilteredDerivative,
    link_acceleration: FilteredDerivative,
    link_jerk: FilteredDerivative,
    torque_rate: FilteredDerivative,
    previous_time: Option<f64>,
}

impl StateEstimator {
    /// An estimator for joints named `joint_names` (in coordinate order), without a model.
    pub fn new(joint_names: Vec<String>, config: EstimatorConfig) -> Result<Self, ControlError> {
        for (field, cutoff) in [
            ("acceleration_cutoff_hz", config.acceleration_cutoff_hz),
            ("jerk_cutoff_hz", config.jerk_cutoff_hz),
            ("torque_rate_cutoff_hz", config.torque_rate_cutoff_hz),
            (
                "velocity cutoff_hz",
                match config.velocity {
                    VelocitySource::Differentiate { cutoff_hz } => cutoff_hz,
                    VelocitySource::Measured => None,
                },
            ),
        ] {
            if let Some(fc) = cutoff {
                if !(fc.is_finite() && fc > 0.0) {
                    return Err(ControlError::InvalidConfig {
                        field,
                        joint: None,
                        reason: format!(
                            "a cut-off frequency must be positive and finite, got {fc}"
                        ),
                    });
                }
            }
        }
        let n = joint_names.len();
        let velocity_cutoff = match config.velocity {
            VelocitySource::Differentiate { cutoff_hz } => cutoff_hz,
            VelocitySource::Measured => None,
        };
        Ok(Self {
            config,
            joint_names,
            model: None,
            state: JointState::zeros(n),
            motor_velocity: FilteredDerivative::new(n, velocity_cutoff),
            link_velocity: FilteredDerivative::new(n, velocity_cutoff),
            link_acceleration: FilteredDerivative::new(n, config.acceleration_cutoff_hz),
            link_jerk: FilteredDerivative::new(n, config.jerk_cutoff_hz),
            torque_rate: FilteredDerivative::new(n, config.torque_rate_cutoff_hz),
            previous_time: None,
        })
    }

    /// An estimator for `model`'s joints that also computes the model-based q̈.
    pub fn with_model(model: Arc<Model>, config: EstimatorConfig) -> Result<Self, ControlError> {
        let mut estimator = Self::new(model.joint_names().map(String::from).collect(), config)?;
        let ws = Workspace::new(&model);
        estimator.model = Some((model, ws));
        Ok(estimator)
    }

    /// Joint names, in coordinate order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The last estimate.
    pub fn state(&self) -> &JointState {
        &self.state
    }

    /// Forgets the history (derivatives restart from zero).
    pub fn reset(&mut self) {
        self.previous_time = None;
        for d in [
            &mut self.motor_velocity,
            &mut self.link_velocity,
            &mut self.link_acceleration,
            &mut self.link_jerk,
            &mut self.torque_rate,
        ] {
            d.reset();
        }
    }

    /// Takes one measurement. A non-finite entry, a wrong size or a time that does not
    /// advance is an error, and then nothing is changed.
    pub fn update(&mut self, m: &Measurement) -> Result<&JointState, ControlError> {
        m.validate(&self.joint_names)?;
        let dt = match self.previous_time {
            Some(previous) if m.time <= previous => {
                return Err(ControlError::TimeNotAdvancing {
                    time: m.time,
                    previous,
                });
            }
            Some(previous) => m.time - previous,
            None => 0.0,
        };
        self.previous_time = Some(m.time);
        let s = &mut self.state;
        s.time = m.time;
        s.period = dt;
        s.motor_position.copy_from(&m.motor_position);
        s.link_position.copy_from(&m.link_position);
        s.joint_torque.copy_from(&m.joint_torque);
        match self.config.velocity {
            VelocitySource::Measured => {
                s.motor_velocity.copy_from(&m.motor_velocity);
                s.link_velocity.copy_from(&m.link_velocity);
            }
            VelocitySource::Differentiate { .. } => {
                s.motor_velocity
                    .copy_from(self.motor_velocity.update(&m.motor_position, dt));
                s.link_velocity
                    .copy_from(self.link_velocity.update(&m.link_position, dt));
            }
        }
        s.link_acceleration
            .copy_from(self.link_acceleration.update(&s.link_velocity, dt));
        s.link_jerk
            .copy_from(self.link_jerk.update(&s.link_acceleration, dt));
        s.joint_torque_rate
            .copy_from(self.torque_rate.update(&m.joint_torque, dt));
        if let Some((model, ws)) = &mut self.model {
            // (26) with τ_ext unknown and taken as zero: M q̈ = τ_j − C q̇ − g.
            let qdd = forward_dynamics(
                model,
                ws,
                &s.link_position,
                &s.link_velocity,
                &s.joint_torque,
            )?;
            s.link_acceleration_model.copy_from(qdd);
            s.has_model_acceleration = true;
        }
        Ok(&self.state)
    }
}

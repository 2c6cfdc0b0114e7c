//! The ideal torque source τ_j ≡ τ_d, the reference case of the paper's comparisons.

use crate::error::ControlError;
use crate::state::{JointState, TorqueReference};
use crate::torque_loop::{Actuators, LinkMotionCompensation, TorqueLoop};
use nalgebra::DVector;
use sea_dynamics::SeaJoints;

/// Passes τ_d through, saturated at ±τ_max. A plant driven by it applies the command as the
/// joint torque directly (no motor, spring or damper): the "ideal torque source" of
/// section III-B.
#[derive(Clone, Debug)]
pub struct IdealTorqueSource {
    actuators: Actuators,
}

impl IdealTorqueSource {
    /// With the torque limits of `sea`.
    pub fn new(sea: &SeaJoints) -> Result<Self, ControlError> {
        Ok(Self {
            actuators: Actuators::new(sea, LinkMotionCompensation::Off)?,
        })
    }
}

impl TorqueLoop for IdealTorqueSource {
    fn motor_torque(
        &mut self,
        state: &JointState,
        reference: &TorqueReference,
    ) -> Result<&DVector<f64>, ControlError> {
        self.actuators
            .check_inputs(state, reference, "IdealTorqueSource", false)?;
        self.actuators.motor_torque.copy_from(&reference.torque);
        self.actuators.saturate();
        Ok(&self.actuators.motor_torque)
    }

    fn saturated(&self) -> &[bool] {
        &self.actuators.saturated
    }

    /// τ_d only.
    fn uses_torque_acceleration(&self) -> bool {
        false
    }

    fn reset(&mut self) {}
}

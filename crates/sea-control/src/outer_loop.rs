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

//! Outer loops driven by time signals, for scenarios: a joint-compliance law and a
//! Cartesian-compliance law whose targets follow signals, and a prescribed torque reference τ_d(t) with exact derivatives (for
//! torque-tracking runs such as the paper's chirp, Fig. 4).

use crate::run::signal::Signal;
use nalgebra::{DVector, Matrix3, Vector3};
use sea_control::{
    CartesianCompliance, ControlError, JointCompliance, JointState, OuterLoop, TorqueReference,
};
use sea_dynamics::Placement;

/// Evaluates one signal per joint at `t` into (value, rate, acceleration).
fn evaluate_all(
    signals: &[Signal],
    t: f64,
    value: &mut DVector<f64>,
    rate: &mut DVector<f64>,
    acceleration: &mut DVector<f64>,
) {
    for (i, s) in signals.iter().enumerate() {
        let (v, d, dd) = s.evaluate(t);
        value[i] = v;
        rate[i] = d;
        acceleration[i] = dd;
    }
}

/// [`JointCompliance`] whose target q_d follows one [`Signal`] per joint.
#[derive(Clone, Debug)]
pub struct ScheduledJointCompliance {
    compliance: JointCompliance,
    targets: Vec<Signal>,
    target: DVector<f64>,
    unused_rate: DVector<f64>,
    unused_acceleration: DVector<f64>,
}

impl ScheduledJointCompliance {
    /// `targets` has one signal per joint.
    pub fn new(compliance: JointCompliance, targets: Vec<Signal>) -> Self {
        let n = targets.len();
        Self {
            compliance,
            targets,
            target: DVector::zeros(n),
            unused_rate: DVector::zeros(n),
            unused_acceleration: DVector::zeros(n),
        }
    }
}

impl OuterLoop for ScheduledJointCompliance {
    fn desired_torque(&mut self, state: &JointState) -> Result<&TorqueReference, ControlError> {
        evaluate_all(
            &self.targets,
            state.time,
            &mut self.target,
            &mut self.unused_rate,
            &mut self.unused_acceleration,
        );
        self.compliance.set_target(&self.target)?;
        self.compliance.desired_torque(state)
    }

    fn reset(&mut self) {
        self.compliance.reset();
    }
}

/// [`CartesianCompliance`] whose target position (world x, y, z of the frame origin)
/// follows three [`Signal`]s, at a fixed target orientation. The signals are read as
/// piecewise constant targets: the compliance law's [`sea_control::ReferenceStep`] decides
/// what a jump does (the same convention as [`ScheduledJointCompliance`]).
#[derive(Clone, Debug)]
pub struct ScheduledCartesianCompliance {
    compliance: CartesianCompliance,
    position: [Signal; 3],
    rotation: Matrix3<f64>,
}

impl ScheduledCartesianCompliance {
    /// Target position `position(t)` and orientation `rotation` (world).
    pub fn new(
        compliance: CartesianCompliance,
        position: [Signal; 3],
        rotation: Matrix3<f64>,
    ) -> Self {
        Self {
            compliance,
            position,
            rotation,
        }
    }
}

impl OuterLoop for ScheduledCartesianCompliance {
    fn desired_torque(&mut self, state: &JointState) -> Result<&TorqueReference, ControlError> {
        let p = &self.position;
        let t = state.time;
        let target = Vector3::new(p[0].evaluate(t).0, p[1].evaluate(t).0, p[2].evaluate(t).0);
        self.compliance
            .set_target(Placement::new(self.rotation, target))?;
        self.compliance.desired_torque(state)
    }

    fn reset(&mut self) {
        self.compliance.reset();
    }

    fn set_torque_acceleration_needed(&mut self, needed: bool) {
        self.compliance.set_torque_acceleration_needed(needed);
    }
}

/// τ_d(t) given directly by one [`Signal`] per joint, τ̇_d and τ̈_d exact.
#[derive(Clone, Debug)]
pub struct PrescribedTorque {
    signals: Vec<Signal>,
    reference: TorqueReference,
}

impl PrescribedTorque {
    /// `signals` has one signal per joint.
    pub fn new(signals: Vec<Signal>) -> Self {
        let n = signals.len();
        Self {
            signals,
            reference: TorqueReference::zeros(n),
        }
    }
}

impl OuterLoop for PrescribedTorque {
    fn desired_torque(&mut self, state: &JointState) -> Result<&TorqueReference, ControlError> {
        let r = &mut self.reference;
        evaluate_all(
            &self.signals,
            state.time,
            &mut r.torque,
            &mut r.torque_rate,
            &mut r.torque_acceleration,
        );
        Ok(&self.reference)
    }

    fn reset(&mut self) {}
}

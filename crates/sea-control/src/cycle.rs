//! One whole control cycle: estimator → outer loop → torque loop, the unit a robot driver
//! (or the simulator) calls once per sample.

use crate::error::ControlError;
use crate::estimator::StateEstimator;
use crate::outer_loop::OuterLoop;
use crate::state::{JointState, Measurement, TorqueReference};
use crate::torque_loop::TorqueLoop;
use nalgebra::DVector;

/// The controller of one robot: a [`StateEstimator`], an [`OuterLoop`] and a
/// [`TorqueLoop`]. [`ControlCycle::step`] turns one [`Measurement`] into the motor torque
/// command, allocation-free.
///
/// ```
/// # use sea_control::*;
/// # use sea_dynamics::{Model, SeaSpec};
/// # use std::sync::Arc;
/// # use nalgebra::DVector;
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// # let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/sea_1dof");
/// let model = Arc::new(Model::from_urdf_file(format!("{root}/sea_1dof.urdf"))?);
/// let names: Vec<&str> = model.joint_names().collect();
/// let sea = SeaSpec::from_file(format!("{root}/sea_damped.toml").as_ref())?.resolve(&names)?;
/// let period = 1e-3;
/// let estimator = StateEstimator::with_model(model.clone(), EstimatorConfig::default())?;
/// let compliance = JointCompliance::new(
///     model.clone(),
///     JointComplianceConfig {
///         stiffness: DVector::from_element(1, 100.0), // K_d, Table II
///         damping: DVector::from_element(1, 20.0),    // D_d, Table II
///         gravity: GravityCompensation::AtTarget,
///         step: ReferenceStep::Ignore,
///         acceleration: AccelerationSource::Numeric,
///     },
///     DVector::from_element(1, -std::f64::consts::PI / 12.0),
/// )?;
/// let dob = DampedSeaDob::new(&sea, DampedSeaDobGains::uniform(1, 10.0, 1000.0), LinkMotionCompensation::Numeric, period)?;
/// let mut controller = ControlCycle::new(estimator, compliance, dob);
///
/// let mut measurement = Measurement::zeros(1); // filled by the driver every cycle
/// for k in 0..3 {
///     measurement.time = k as f64 * period;
///     let motor_torque = controller.step(&measurement)?; // send to the motor drivers
///     assert!(motor_torque[0].abs() <= 100.0);
/// }
/// # Ok(()) }
/// ```
#[derive(Clone, Debug)]
pub struct ControlCycle<O, T> {
    estimator: StateEstimator,
    outer: O,
    torque: T,
    reference: TorqueReference,
}

impl<O: OuterLoop, T: TorqueLoop> ControlCycle<O, T> {
    /// Puts the three stages together, telling the outer loop whether the torque loop
    /// reads τ̈_d ([`OuterLoop::set_torque_acceleration_needed`]).
    pub fn new(estimator: StateEstimator, mut outer: O, torque: T) -> Self {
        outer.set_torque_acceleration_needed(torque.uses_torque_acceleration());
        let n = estimator.joint_names().len();
        Self {
            estimator,
            outer,
            torque,
            reference: TorqueReference::zeros(n),
        }
    }

    /// One cycle: the saturated motor torque τ_m for measurement `m`. A bad measurement
    /// (wrong size, NaN, time not advancing) is an error that changes nothing.
    pub fn step(&mut self, m: &Measurement) -> Result<&DVector<f64>, ControlError> {
        let state = self.estimator.update(m)?;
        let reference = self.outer.desired_torque(state)?;
        self.reference.copy_from(reference);
        self.torque.motor_torque(state, &self.reference)
    }

    /// The torque reference (τ_d, τ̇_d, τ̈_d) of the last cycle.
    pub fn reference(&self) -> &TorqueReference {
        &self.reference
    }

    /// The state estimate of the last cycle.
    pub fn state(&self) -> &JointState {
        self.estimator.state()
    }

    /// The outer loop (e.g. to change its target between cycles).
    pub fn outer_loop(&mut self) -> &mut O {
        &mut self.outer
    }

    /// The torque loop (e.g. to read its saturation flags).
    pub fn torque_loop(&self) -> &T {
        &self.torque
    }

    /// Restarts every stage from the next measurement.
    pub fn reset(&mut self) {
        self.estimator.reset();
        self.outer.reset();
        self.torque.reset();
    }
}

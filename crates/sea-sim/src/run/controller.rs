//! The controller of a simulation: a [`Measurement`] in, the motor torque command out,
//! plus what the controller wants recorded. sea-control's [`ControlCycle`] is one; a
//! user's own law is another (`examples/custom_controller.rs`).

use crate::error::SimError;
use crate::recording::channel::CustomChannel;
use crate::run::signal::Signal;
use nalgebra::DVector;
use sea_control::{ControlCycle, ControlError, Measurement, OuterLoop, TorqueLoop};

/// What computes the motor torque each control cycle.
///
/// The simulation calls [`Controller::motor_torque`] once per control period with what the
/// sensors report, applies the command (clamped to ±τ_max by
/// [`sea_dynamics::SeaJoints::saturate_motor_torque`]) over the next period, and records
/// [`Controller::desired_torque`], [`Controller::saturated`] and the
/// [`Controller::custom_channels`] in every row.
pub trait Controller {
    /// The motor torque command τ_m for `measurement`, one entry per joint. An error stops
    /// the run (it is reported with the time).
    fn motor_torque(&mut self, measurement: &Measurement) -> Result<&DVector<f64>, ControlError>;

    /// The desired joint torque τ_d of the last cycle, recorded as `tau_d` (the torque
    /// tracking metrics compare τ_j with it). `None` (the default): the command τ_m is
    /// recorded there.
    fn desired_torque(&self) -> Option<&DVector<f64>> {
        None
    }

    /// Which joints the controller found at their torque limit in the last cycle, before
    /// its own clamp (recorded as `saturated`, together with the simulation's own clamp of
    /// the command). `None` (the default): the simulation's clamp alone decides.
    fn saturated(&self) -> Option<&[bool]> {
        None
    }

    /// Further channels to record (names and units), asked once when the simulation is
    /// built.
    fn custom_channels(&self) -> Vec<CustomChannel> {
        Vec::new()
    }

    /// The values of the [`Controller::custom_channels`] for the last cycle, one per
    /// channel, written into `values`.
    fn record(&self, values: &mut [f64]) {
        values.fill(0.0);
    }
}

/// Estimator → outer loop → torque loop: τ_d and the torque loop's saturation flags are
/// recorded.
impl<O: OuterLoop, T: TorqueLoop> Controller for ControlCycle<O, T> {
    fn motor_torque(&mut self, measurement: &Measurement) -> Result<&DVector<f64>, ControlError> {
        self.step(measurement)
    }

    fn desired_torque(&self) -> Option<&DVector<f64>> {
        Some(&self.reference().torque)
    }

    fn saturated(&self) -> Option<&[bool]> {
        Some(self.torque_loop().saturated())
    }
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn motor_torque(&mut self, measurement: &Measurement) -> Result<&DVector<f64>, ControlError> {
        (**self).motor_torque(measurement)
    }

    fn desired_torque(&self) -> Option<&DVector<f64>> {
        (**self).desired_torque()
    }

    fn saturated(&self) -> Option<&[bool]> {
        (**self).saturated()
    }

    fn custom_channels(&self) -> Vec<CustomChannel> {
        (**self).custom_channels()
    }

    fn record(&self, values: &mut [f64]) {
        (**self).record(values)
    }
}

/// τ_m(t) given directly, one [`Signal`] per joint (identification, comparison with other
/// simulators).
#[derive(Clone, Debug)]
pub struct OpenLoop {
    signals: Vec<Signal>,
    torque: DVector<f64>,
}

impl OpenLoop {
    /// One signal per joint; each is checked ([`Signal::validate`]).
    pub fn new(signals: Vec<Signal>) -> Result<Self, SimError> {
        for (i, s) in signals.iter().enumerate() {
            s.validate(&format!("open-loop motor torque [{i}]"))
                .map_err(|reason| SimError::InvalidConfig {
                    field: "motor torque signal".into(),
                    reason,
                })?;
        }
        let n = signals.len();
        Ok(Self {
            signals,
            torque: DVector::zeros(n),
        })
    }
}

impl Controller for OpenLoop {
    fn motor_torque(&mut self, measurement: &Measurement) -> Result<&DVector<f64>, ControlError> {
        for (tau, s) in self.torque.iter_mut().zip(&self.signals) {
            *tau = s.evaluate(measurement.time).0;
        }
        Ok(&self.torque)
    }
}

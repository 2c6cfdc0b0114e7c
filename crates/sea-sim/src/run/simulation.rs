//! The scenario runner: sensors → controller → several physics steps of the plant per
//! control step, recording every signal at the control rate.

use crate::error::SimError;
use crate::links::LinkBackend;
use crate::output::recording::Recording;
use crate::plant::SeaPlant;
use crate::run::sensors::Sensors;
use crate::run::signal::Signal;
use nalgebra::DVector;
use sea_control::{ControlCycle, OuterLoop, TorqueLoop};

/// What computes the motor torque each control cycle.
pub enum Controller {
    /// Estimator, outer loop and torque loop.
    Closed(Box<ControlCycle<Box<dyn OuterLoop + Send>, Box<dyn TorqueLoop + Send>>>),
    /// τ_m(t) given directly, one signal per joint (identification, comparison with other
    /// simulators).
    OpenLoop(Vec<Signal>),
}

/// Control and physics rates. The physics rate must be a whole multiple of the control
/// rate (defaults 1 kHz and 10 kHz).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// Control rate [Hz].
    pub control_hz: f64,
    /// Physics rate [Hz].
    pub physics_hz: f64,
}

impl Default for Rates {
    fn default() -> Self {
        Self {
            control_hz: 1000.0,
            physics_hz: 10_000.0,
        }
    }
}

impl Rates {
    /// Physics steps per control step, checked.
    pub fn substeps(&self) -> Result<usize, SimError> {
        let ratio = self.physics_hz / self.control_hz;
        let substeps = ratio.round();
        if !(self.control_hz.is_finite()
            && self.control_hz > 0.0
            && substeps >= 1.0
            && (ratio - substeps).abs() < 1e-9)
        {
            return Err(SimError::InvalidConfig {
                field: "rates".into(),
                reason: format!(
                    "physics_hz ({}) must be a whole multiple (≥ 1) of control_hz ({})",
                    self.physics_hz, self.control_hz
                ),
            });
        }
        Ok(substeps as usize)
    }
}

/// The result of a run: everything recorded, and the error that stopped it early, if any.
#[derive(Debug)]
pub struct RunOutcome {
    /// One row per control cycle until the end or the error.
    pub recording: Recording,
    /// Why the run stopped before `duration`.
    pub error: Option<SimError>,
    /// Names of the links whose contact forces were recorded (`contact_force[link]`).
    pub contact_links: Vec<String>,
}

/// A plant, its sensors and its controller, ready to run.
pub struct Simulation {
    pub(crate) plant: SeaPlant<Box<dyn LinkBackend + Send>>,
    pub(crate) sensors: Sensors,
    pub(crate) controller: Controller,
    pub(crate) rates: Rates,
    pub(crate) duration: f64,
    pub(crate) disturbance: Option<Vec<Signal>>,
    /// A run whose link speed exceeds this [rad/s or m/s] is declared diverged.
    pub(crate) speed_bound: f64,
}

/// Column names of a recording for `joints` and `contact_links`.
fn columns(joints: &[String], contact_links: &[String]) -> Vec<String> {
    let mut names = vec!["time".to_string()];
    for signal in [
        "q",
        "theta",
        "qd",
        "thetad",
        "tau_j",
        "tau_j_measured",
        "tau_d",
        "tau_m",
        "saturated",
        "tau_f",
        "tau_ext",
    ] {
        names.extend(joints.iter().map(|j| format!("{signal}[{j}]")));
    }
    names.extend(contact_links.iter().map(|l| format!("contact_force[{l}]")));
    names
}

impl Simulation {
    /// Joint names in coordinate order.
    pub fn joint_names(&self) -> &[String] {
        &self.plant.sea().joint_names
    }

    /// Collision meshes whose files were not found (the robot collides without them).
    pub fn skipped_meshes(&self) -> &[crate::SkippedMesh] {
        self.plant.links().skipped_meshes()
    }

    /// Duration [s].
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Runs to the end, calling `progress(fraction)` now and then. An error stops the run
    /// and is returned with everything recorded up to it.
    pub fn run(&mut self, mut progress: impl FnMut(f64)) -> RunOutcome {
        let joints = self.joint_names().to_vec();
        let cycles = (self.duration * self.rates.control_hz).round() as usize + 1;
        let contact_links = self.plant.links().contact_links().to_vec();
        let mut recording = Recording::new(columns(&joints, &contact_links), cycles);
        let error = self.run_into(&mut recording, cycles, &mut progress).err();
        RunOutcome {
            recording,
            error,
            contact_links,
        }
    }

    fn run_into(
        &mut self,
        recording: &mut Recording,
        cycles: usize,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(), SimError> {
        let substeps = self.rates.substeps()?;
        let n = self.joint_names().len();
        let control_period = 1.0 / self.rates.control_hz;
        let h = control_period / substeps as f64;
        let mut command = DVector::zeros(n);
        let mut reference = DVector::zeros(n);
        let mut saturated = vec![false; n];
        let mut external = DVector::zeros(n);
        let mut measured_torque = DVector::zeros(n);
        let mut row = vec![0.0; recording.names().len()];
        let report_every = (cycles / 100).max(1);
        for k in 0..cycles {
            let t = k as f64 * control_period;
            let plant = &self.plant;
            let links = plant.links();
            let measurement = self.sensors.sample(
                t,
                plant.motor_position(),
                plant.motor_velocity(),
                links.position(),
                links.velocity(),
                plant.joint_torque(),
            );
            measured_torque.copy_from(&measurement.joint_torque);
            match &mut self.controller {
                Controller::Closed(cycle) => {
                    let tau = cycle
                        .step(measurement)
                        .map_err(|source| SimError::Control { time: t, source })?;
                    command.copy_from(tau);
                    saturated.copy_from_slice(cycle.torque_loop().saturated());
                    reference.copy_from(&cycle.reference().torque);
                }
                Controller::OpenLoop(signals) => {
                    for (i, s) in signals.iter().enumerate() {
                        command[i] = s.evaluate(t).0;
                        let limit = self.plant.sea().motor_torque_limit[i];
                        saturated[i] = command[i].abs() >= limit;
                    }
                    reference.copy_from(&command);
                }
            }
            // One row: the state at t and what the controller did with it.
            let plant = &self.plant;
            let links = plant.links();
            row[0] = t;
            let groups: [&dyn Fn(usize) -> f64; 11] = [
                &|i| links.position()[i],
                &|i| plant.motor_position()[i],
                &|i| links.velocity()[i],
                &|i| plant.motor_velocity()[i],
                &|i| plant.joint_torque()[i],
                &|i| measured_torque[i],
                &|i| reference[i],
                &|i| command[i],
                &|i| f64::from(u8::from(saturated[i])),
                &|i| plant.friction_torque()[i],
                &|i| external[i],
            ];
            for (g, value) in groups.iter().enumerate() {
                for i in 0..n {
                    row[1 + g * n + i] = value(i);
                }
            }
            let base = 1 + groups.len() * n;
            for (c, link) in links.contact_links().iter().enumerate() {
                row[base + c] = links
                    .contacts()
                    .iter()
                    .filter(|f| &f.link == link)
                    .map(|f| f.force.norm())
                    .sum();
            }
            recording.push(&row);
            if k + 1 == cycles {
                break;
            }
            for s in 0..substeps {
                if let Some(signals) = &self.disturbance {
                    let ts = t + s as f64 * h;
                    for (i, sig) in signals.iter().enumerate() {
                        external[i] = sig.evaluate(ts).0;
                    }
                }
                self.plant.step(&command, Some(&external), h)?;
            }
            self.check_bounds()?;
            if k % report_every == 0 {
                progress(k as f64 / cycles as f64);
            }
        }
        progress(1.0);
        Ok(())
    }

    /// Diverged if a link moves implausibly fast.
    fn check_bounds(&self) -> Result<(), SimError> {
        let v = self.plant.links().velocity();
        match v.iter().position(|x| x.abs() > self.speed_bound) {
            None => Ok(()),
            Some(i) => Err(SimError::Diverged {
                time: self.plant.time(),
                joint: self.joint_names()[i].clone(),
                signal: "link velocity (beyond the divergence bound)",
                value: v[i],
            }),
        }
    }
}

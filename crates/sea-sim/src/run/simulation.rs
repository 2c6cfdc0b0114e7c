//! The simulation of one robot: sensors → controller → several physics steps of the plant
//! per control step, one recorded row per control cycle.
//!
//! Cycle k at t_k = k T (T the control period): the sensors sample the plant, the
//! controller turns the measurement into τ_m, the row of t_k is made (the state at t_k and
//! what the controller did with it), then the plant advances by T in whole physics steps
//! under τ_m and the disturbance. A run of duration D = N T has the N + 1 rows
//! t_0 = 0, …, t_N = D; the last cycle only records.

use crate::error::SimError;
use crate::links::{ContactForce, LinkBackend};
use crate::plant::SeaPlant;
use crate::recording::channel::{Channel, Channels, JointSignal, BASE_CHANNELS};
use crate::recording::rows::{Recording, RowSink};
use crate::run::controller::Controller;
use crate::run::rates::Rates;
use crate::run::sensors::Sensors;
use crate::run::signal::Signal;
use nalgebra::DVector;
use sea_dynamics::{Model, SeaJoints};
use std::ops::ControlFlow;
use std::sync::Arc;

/// The largest in-memory recording [`Simulation::run`] makes (1 GiB of f64s); a longer run
/// streams its rows instead ([`Simulation::run_into`]).
pub const MAX_IN_MEMORY_RECORDING_BYTES: usize = 1 << 30;

/// The result of [`Simulation::run`]: everything recorded, and the error that stopped the
/// run early, if any.
#[derive(Debug)]
pub struct RunOutcome {
    /// One row per control cycle until the end or the error.
    pub recording: Recording,
    /// Why the run stopped before its duration.
    pub error: Option<SimError>,
}

/// A plant, its sensors and its controller, ready to run (built by
/// [`Simulation::builder`], or from a scenario file by sea-runs' `Scenario::build`).
pub struct Simulation {
    pub(crate) model: Arc<Model>,
    pub(crate) plant: SeaPlant<Box<dyn LinkBackend + Send>>,
    pub(crate) sensors: Sensors,
    pub(crate) controller: Box<dyn Controller + Send>,
    pub(crate) rates: Rates,
    pub(crate) substeps: usize,
    /// Index of the last cycle (the duration in control periods); `None`: no end.
    pub(crate) last_cycle: Option<u64>,
    pub(crate) next_cycle: u64,
    pub(crate) disturbance: Option<Vec<Signal>>,
    /// A run whose link speed exceeds this [rad/s or m/s] is declared diverged.
    pub(crate) speed_bound: f64,
    pub(crate) channels: Channels,
    pub(crate) buffers: CycleBuffers,
    /// Why an earlier step failed (no step runs after that).
    pub(crate) failure: Option<String>,
}

/// What one cycle fills in, allocated at set-up.
pub(crate) struct CycleBuffers {
    pub row: Vec<f64>,
    pub command: DVector<f64>,
    pub saturated: Vec<bool>,
    pub saturated_flags: DVector<f64>,
    pub measured_torque: DVector<f64>,
    pub external: DVector<f64>,
    pub custom: Vec<f64>,
}

impl CycleBuffers {
    pub fn new(channels: &Channels) -> Self {
        let n = channels.joints().len();
        Self {
            row: vec![0.0; channels.len()],
            command: DVector::zeros(n),
            saturated: vec![false; n],
            saturated_flags: DVector::zeros(n),
            measured_torque: DVector::zeros(n),
            external: DVector::zeros(n),
            custom: vec![0.0; channels.custom().len()],
        }
    }
}

impl Simulation {
    /// The robot.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The SEA parameters of its joints.
    pub fn sea_joints(&self) -> &SeaJoints {
        self.plant.sea()
    }

    /// Joint names in coordinate order.
    pub fn joint_names(&self) -> &[String] {
        self.plant.sea().joint_names()
    }

    /// The plant: motor state θ, θ̇, joint torque τ_j, friction, and the link side
    /// ([`SeaPlant::links`]: q, q̇, contacts).
    pub fn plant(&self) -> &SeaPlant<Box<dyn LinkBackend + Send>> {
        &self.plant
    }

    /// The contacts with the world in the last physics step.
    pub fn contacts(&self) -> &[ContactForce] {
        self.plant.links().contacts()
    }

    /// Collision meshes whose files were not found (the robot collides without them).
    pub fn skipped_meshes(&self) -> &[crate::SkippedMesh] {
        self.plant.links().skipped_meshes()
    }

    /// The controller.
    pub fn controller(&self) -> &(dyn Controller + Send) {
        self.controller.as_ref()
    }

    /// Control and physics rates.
    pub fn rates(&self) -> Rates {
        self.rates
    }

    /// The layout of the rows it records.
    pub fn channels(&self) -> &Channels {
        &self.channels
    }

    /// The time of the next cycle \[s\] (0 before the first).
    pub fn time(&self) -> f64 {
        self.next_cycle as f64 * self.rates.control_period()
    }

    /// The duration \[s\], if the simulation has one.
    pub fn duration(&self) -> Option<f64> {
        self.last_cycle
            .map(|c| c as f64 * self.rates.control_period())
    }

    /// Rows a whole run records (`None` without a duration).
    pub fn rows(&self) -> Option<u64> {
        self.last_cycle.map(|c| c + 1)
    }

    /// True once the last cycle (at the duration) has been made.
    pub fn is_finished(&self) -> bool {
        self.last_cycle.is_some_and(|last| self.next_cycle > last)
    }

    /// The row of the last cycle (zeros before the first).
    pub fn last_row(&self) -> &[f64] {
        &self.buffers.row
    }

    /// One control cycle: samples the sensors, runs the controller, makes the row of this
    /// time ([`Simulation::last_row`]) and advances the plant by one control period (the
    /// cycle at the duration only records). `Ok(None)` once the run is finished. An error
    /// (the controller refused, the plant diverged) ends the simulation: the row of the
    /// failed cycle is still in [`Simulation::last_row`], and every later step returns
    /// [`SimError::Stopped`].
    pub fn step(&mut self) -> Result<Option<&[f64]>, SimError> {
        let done = self.cycle(&mut ())?;
        Ok((!done).then_some(self.buffers.row.as_slice()))
    }

    /// Cycles until every cycle up to time `until` \[s\] is made (or the run is finished),
    /// handing each row to `sink` (a [`Recording`], a CSV stream, sea-runs' `MetricsSink`,
    /// a list of them). `sink.begin` is called first with [`Simulation::channels`].
    pub fn run_until(&mut self, until: f64, sink: &mut dyn RowSink) -> Result<(), SimError> {
        sink.begin(&self.channels)?;
        let period = self.rates.control_period();
        while !self.is_finished() && self.next_cycle as f64 * period <= until + 1e-9 * period {
            self.cycle(sink)?;
        }
        Ok(())
    }

    /// Runs to the end, handing every row to `sink` as it is made, so the memory a run
    /// needs does not grow with its duration. `progress(fraction)` is called every 1 % of
    /// the run, and at least every 1000 cycles; returning [`ControlFlow::Break`] stops the
    /// run with [`SimError::Interrupted`] (what was handed to `sink` stays there).
    pub fn run_into(
        &mut self,
        sink: &mut dyn RowSink,
        mut progress: impl FnMut(f64) -> ControlFlow<()>,
    ) -> Result<(), SimError> {
        let rows = self.rows().ok_or_else(|| SimError::InvalidConfig {
            field: "duration".into(),
            reason: "a whole run needs a duration (SimulationBuilder::duration)".into(),
        })?;
        sink.begin(&self.channels)?;
        let report_every = (rows / 100).clamp(1, 1000);
        while !self.is_finished() {
            if self.next_cycle.is_multiple_of(report_every) {
                if let ControlFlow::Break(()) = progress(self.next_cycle as f64 / rows as f64) {
                    return Err(SimError::Interrupted { time: self.time() });
                }
            }
            self.cycle(sink)?;
        }
        let _ = progress(1.0);
        Ok(())
    }

    /// Runs to the end in memory, calling `progress(fraction)` now and then. An error stops
    /// the run and is returned with everything recorded up to it. A run whose recording
    /// would exceed [`MAX_IN_MEMORY_RECORDING_BYTES`] does not start (stream it with
    /// [`Simulation::run_into`]).
    pub fn run(&mut self, mut progress: impl FnMut(f64)) -> RunOutcome {
        self.run_with(|f| {
            progress(f);
            ControlFlow::Continue(())
        })
    }

    /// [`Simulation::run`] whose `progress(fraction)` can stop the run by returning
    /// [`ControlFlow::Break`] (the outcome's error is then [`SimError::Interrupted`]).
    pub fn run_with(&mut self, progress: impl FnMut(f64) -> ControlFlow<()>) -> RunOutcome {
        let rows = self.rows().unwrap_or(0).saturating_sub(self.next_cycle);
        let columns = self.channels.len();
        let bytes = rows as f64 * columns as f64 * 8.0;
        let mut recording = Recording::new(self.channels.clone(), 0);
        if bytes > MAX_IN_MEMORY_RECORDING_BYTES as f64 {
            return RunOutcome {
                recording,
                error: Some(SimError::RecordingTooLarge {
                    rows,
                    columns,
                    bytes,
                    limit: MAX_IN_MEMORY_RECORDING_BYTES,
                }),
            };
        }
        recording = Recording::new(self.channels.clone(), rows as usize);
        let error = self.run_into(&mut recording, progress).err();
        RunOutcome { recording, error }
    }

    /// One cycle into `sink`; `Ok(true)` when the run was already finished.
    fn cycle(&mut self, sink: &mut dyn RowSink) -> Result<bool, SimError> {
        if self.is_finished() {
            return Ok(true);
        }
        if let Some(reason) = &self.failure {
            return Err(SimError::Stopped {
                reason: reason.clone(),
            });
        }
        let result = self.control().and_then(|()| {
            sink.push(&self.buffers.row)?;
            if Some(self.next_cycle) == self.last_cycle {
                Ok(())
            } else {
                self.advance()
            }
        });
        self.next_cycle += 1;
        if let Err(e) = &result {
            self.failure = Some(e.to_string());
        }
        result.map(|()| false)
    }

    /// Sensors, controller and the row of the current cycle.
    fn control(&mut self) -> Result<(), SimError> {
        let t = self.time();
        let n = self.joint_names().len();
        let b = &mut self.buffers;
        if let Some(signals) = &self.disturbance {
            for (x, s) in b.external.iter_mut().zip(signals) {
                *x = s.evaluate(t).0;
            }
        }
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
        b.measured_torque.copy_from(&measurement.joint_torque);
        let tau = self
            .controller
            .motor_torque(measurement)
            .map_err(|source| SimError::Control { time: t, source })?;
        if tau.len() != n {
            return Err(SimError::Dimension {
                what: "controller's motor torque",
                expected: n,
                got: tau.len(),
            });
        }
        b.command.copy_from(tau);
        let sea = self.plant.sea();
        sea.saturate_motor_torque(b.command.as_mut_slice(), &mut b.saturated);
        if let Some(flags) = self.controller.saturated() {
            for (s, &f) in b.saturated.iter_mut().zip(flags) {
                *s |= f;
            }
        }
        for (x, &s) in b.saturated_flags.iter_mut().zip(&b.saturated) {
            *x = f64::from(u8::from(s));
        }
        self.controller.record(&mut b.custom);
        let desired = self.controller.desired_torque().unwrap_or(&b.command);
        let plant = &self.plant;
        let links = plant.links();
        let row = &mut b.row;
        row[0] = t;
        for (s, signal) in JointSignal::ALL.into_iter().enumerate() {
            let values = match signal {
                JointSignal::LinkPosition => links.position(),
                JointSignal::MotorPosition => plant.motor_position(),
                JointSignal::LinkVelocity => links.velocity(),
                JointSignal::MotorVelocity => plant.motor_velocity(),
                JointSignal::JointTorque => plant.joint_torque(),
                JointSignal::MeasuredJointTorque => &b.measured_torque,
                JointSignal::DesiredTorque => desired,
                JointSignal::MotorTorque => &b.command,
                JointSignal::Saturated => &b.saturated_flags,
                JointSignal::FrictionTorque => plant.friction_torque(),
                JointSignal::ExternalTorque => &b.external,
            };
            debug_assert_eq!(
                self.channels.index(Channel::Joint(signal, 0)),
                (n > 0).then_some(1 + s * n)
            );
            row[1 + s * n..][..n].copy_from_slice(values.as_slice());
        }
        let base = 1 + JointSignal::ALL.len() * n;
        let contacts = links.contacts();
        for (c, link) in links.contact_links().iter().enumerate() {
            row[base + c] = contacts
                .iter()
                .filter(|f| &f.link == link)
                .map(|f| f.force.norm())
                .sum();
        }
        let mut custom = base + links.contact_links().len();
        if let Some(state) = links.base().filter(|_| self.channels.has_base()) {
            let values = row[custom..][..BASE_CHANNELS.len()].iter_mut();
            let quaternion = state.orientation.as_ref().coords;
            let sources = state
                .position
                .iter()
                .chain(quaternion.iter())
                .chain(state.linear_velocity.iter())
                .chain(state.angular_velocity.iter());
            for (x, &v) in values.zip(sources) {
                *x = v;
            }
            custom += BASE_CHANNELS.len();
        }
        row[custom..].copy_from_slice(&b.custom);
        Ok(())
    }

    /// The plant over one control period under the current command and the disturbance.
    fn advance(&mut self) -> Result<(), SimError> {
        let t = self.time();
        let h = self.rates.control_period() / self.substeps as f64;
        let b = &mut self.buffers;
        for s in 0..self.substeps {
            if let Some(signals) = &self.disturbance {
                let ts = t + s as f64 * h;
                for (x, sig) in b.external.iter_mut().zip(signals) {
                    *x = sig.evaluate(ts).0;
                }
            }
            self.plant.step(&b.command, Some(&b.external), h)?;
        }
        self.check_bounds()
    }

    /// Diverged if a link (or a free-flying base) moves implausibly fast.
    fn check_bounds(&self) -> Result<(), SimError> {
        if let Some(base) = self.plant.links().base() {
            let speed = base
                .linear_velocity
                .norm()
                .max(base.angular_velocity.norm());
            if speed.is_nan() || speed > self.speed_bound {
                return Err(SimError::Diverged {
                    time: self.plant.time(),
                    joint: self.model.body_link(0).to_string(),
                    signal: "base velocity (beyond the divergence bound)",
                    value: speed,
                });
            }
        }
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

/// A sink that keeps nothing (for [`Simulation::step`]).
impl RowSink for () {
    fn begin(&mut self, _: &Channels) -> Result<(), SimError> {
        Ok(())
    }

    fn push(&mut self, _: &[f64]) -> Result<(), SimError> {
        Ok(())
    }
}

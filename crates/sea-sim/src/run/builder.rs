//! [`SimulationBuilder`]: a simulation put together in code, setting by setting, every
//! setting checked when it is built. The TOML scenario ([`crate::Scenario`]) is a layer on
//! top of it.

use crate::contact::collision::Obstacle;
use crate::contact::compliant::ContactLaw;
use crate::error::SimError;
use crate::links::base::BaseState;
#[cfg(feature = "rapier")]
use crate::links::rapier::{RapierLinks, RapierOptions};
use crate::links::reduced::ReducedLinks;
use crate::links::LinkBackend;
use crate::plant::{Actuation, Integrator, SeaPlant};
use crate::recording::channel::Channels;
use crate::run::controller::Controller;
use crate::run::rates::Rates;
use crate::run::sensors::{SensorConfig, Sensors};
use crate::run::signal::Signal;
use crate::run::simulation::{CycleBuffers, Simulation};
use nalgebra::DVector;
use sea_dynamics::{gravity, Model, ModelWarning, SeaJoints, Workspace};
use std::path::PathBuf;
use std::sync::Arc;

/// The link side of a simulation.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Backend {
    /// [`ReducedLinks`]: sea-dynamics in reduced coordinates with joint end stops, and
    /// compliant contacts with the obstacles under this law.
    Reduced(ContactLaw),
    /// [`RapierLinks`]: a rapier3d-f64 multibody with rigid contacts.
    #[cfg(feature = "rapier")]
    Rapier(RapierOptions),
}

impl Default for Backend {
    /// The reduced-coordinate backend with the default contact law.
    fn default() -> Self {
        Backend::Reduced(ContactLaw::default())
    }
}

/// The spring preload τ_j(0) the motors start with (θ(0) = q(0) + K_j⁻¹ τ_j(0)).
#[derive(Clone, Debug, Default, PartialEq)]
pub enum InitialJointTorque {
    /// g(q(0)): the springs hold the links still against gravity. With a free-flying base,
    /// the joints' rows of g at the whole initial configuration: what holds the limbs with
    /// the base held (a robot standing on its feet needs other torques, e.g.
    /// [`InitialJointTorque::Values`] from a contact-force balance).
    #[default]
    Gravity,
    /// No deflection.
    Zero,
    /// These joint torques.
    Values(DVector<f64>),
}

/// Builds a [`Simulation`] ([`Simulation::builder`]). Every setting has a default but the
/// controller and, for [`Simulation::run`], the duration.
///
/// ```
/// # use sea_sim::*;
/// # use sea_dynamics::{Model, SeaSpec};
/// # use std::sync::Arc;
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// # let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/sea_1dof");
/// let model = Arc::new(Model::from_urdf_file(format!("{root}/sea_1dof.urdf"))?);
/// let names: Vec<&str> = model.joint_names().collect();
/// let sea = SeaSpec::from_file(format!("{root}/sea_damped.toml").as_ref())?.resolve(&names)?;
/// let mut simulation = Simulation::builder(model, sea)
///     .duration(0.1)
///     .controller(OpenLoop::new(vec![Signal::Constant { value: 5.0 }])?)
///     .build()?;
/// let outcome = simulation.run(|_| {});
/// assert!(outcome.error.is_none());
/// assert_eq!(outcome.recording.len(), 101);
/// # Ok(()) }
/// ```
pub struct SimulationBuilder {
    model: Arc<Model>,
    sea: SeaJoints,
    backend: Backend,
    obstacles: Vec<Obstacle>,
    mesh_search_path: Vec<PathBuf>,
    rates: Rates,
    sensors: SensorConfig,
    actuation: Actuation,
    position: Option<DVector<f64>>,
    velocity: Option<DVector<f64>>,
    base: Option<BaseState>,
    joint_torque: InitialJointTorque,
    disturbance: Option<Vec<Signal>>,
    duration: Option<f64>,
    controller: Option<Box<dyn Controller + Send>>,
    friction_regularization: Option<f64>,
    integrator: Option<Integrator>,
    divergence_speed: f64,
}

/// The default link speed beyond which a run is declared diverged [rad/s or m/s].
pub const DEFAULT_DIVERGENCE_SPEED: f64 = 1e3;

impl Simulation {
    /// A builder for `model` driven by the SEAs `sea` (resolved for the model's joints, in
    /// the model's order).
    pub fn builder(model: Arc<Model>, sea: SeaJoints) -> SimulationBuilder {
        SimulationBuilder {
            model,
            sea,
            backend: Backend::default(),
            obstacles: Vec::new(),
            mesh_search_path: Vec::new(),
            rates: Rates::default(),
            sensors: SensorConfig::default(),
            actuation: Actuation::Sea,
            position: None,
            velocity: None,
            base: None,
            joint_torque: InitialJointTorque::Gravity,
            disturbance: None,
            duration: None,
            controller: None,
            friction_regularization: None,
            integrator: None,
            divergence_speed: DEFAULT_DIVERGENCE_SPEED,
        }
    }
}

fn invalid(field: &str, reason: impl Into<String>) -> SimError {
    SimError::InvalidConfig {
        field: field.into(),
        reason: reason.into(),
    }
}

/// `v` has `n` finite entries.
fn check_vector(field: &str, v: &DVector<f64>, n: usize) -> Result<(), SimError> {
    if v.len() != n || !v.iter().all(|x| x.is_finite()) {
        return Err(invalid(
            field,
            format!("needs {n} finite values, got {:?}", v.as_slice()),
        ));
    }
    Ok(())
}

impl SimulationBuilder {
    /// The link side (default: reduced coordinates with the default contact law).
    pub fn backend(mut self, backend: Backend) -> Self {
        self.backend = backend;
        self
    }

    /// Fixed obstacles of the world (default: none).
    pub fn obstacles(mut self, obstacles: Vec<Obstacle>) -> Self {
        self.obstacles = obstacles;
        self
    }

    /// Directories `package://` and relative collision mesh names resolve against, in
    /// order (default: none; a mesh not found is skipped and reported).
    pub fn mesh_search_path(mut self, path: Vec<PathBuf>) -> Self {
        self.mesh_search_path = path;
        self
    }

    /// Control and physics rates (default 1 kHz and 10 kHz).
    pub fn rates(mut self, rates: Rates) -> Self {
        self.rates = rates;
        self
    }

    /// The sensor models (default [`SensorConfig::default`]).
    pub fn sensors(mut self, sensors: SensorConfig) -> Self {
        self.sensors = sensors;
        self
    }

    /// How the motor torque reaches the links (default: through the SEA).
    pub fn actuation(mut self, actuation: Actuation) -> Self {
        self.actuation = actuation;
        self
    }

    /// The initial link state q(0), q̇(0) (default: zeros, at rest).
    pub fn initial_state(mut self, position: DVector<f64>, velocity: DVector<f64>) -> Self {
        self.position = Some(position);
        self.velocity = Some(velocity);
        self
    }

    /// The initial pose and twist of a free-flying base (a model loaded with a free-flyer
    /// root; default: at the origin, aligned with the world, at rest). An error at
    /// [`SimulationBuilder::build`] for a fixed base.
    pub fn initial_base(mut self, base: BaseState) -> Self {
        self.base = Some(base);
        self
    }

    /// The initial spring preload (default: gravity at q(0)).
    pub fn initial_joint_torque(mut self, torque: InitialJointTorque) -> Self {
        self.joint_torque = torque;
        self
    }

    /// External joint torques τ_ext(t), one signal per joint (default: none).
    pub fn disturbance(mut self, signals: Vec<Signal>) -> Self {
        self.disturbance = Some(signals);
        self
    }

    /// The simulated time \[s\]: a whole number of control periods (default: none, then
    /// only [`Simulation::step`] and [`Simulation::run_until`] run).
    pub fn duration(mut self, duration: f64) -> Self {
        self.duration = Some(duration);
        self
    }

    /// What computes the motor torque (required).
    pub fn controller(mut self, controller: impl Controller + Send + 'static) -> Self {
        self.controller = Some(Box::new(controller));
        self
    }

    /// The friction regularisation velocity ω_ε [rad/s] ([`crate::friction_torque`]).
    pub fn friction_regularization(mut self, velocity: f64) -> Self {
        self.friction_regularization = Some(velocity);
        self
    }

    /// The plant's time-stepping scheme (default: [`Integrator::ImplicitMidpoint`] on the
    /// reduced backend, [`Integrator::SplitEuler`] on rapier, which supports only that one;
    /// [`SeaPlant::set_integrator`]).
    pub fn integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = Some(integrator);
        self
    }

    /// The link speed beyond which the run is declared diverged (default
    /// [`DEFAULT_DIVERGENCE_SPEED`]).
    pub fn divergence_speed(mut self, speed: f64) -> Self {
        self.divergence_speed = speed;
        self
    }

    /// Checks every setting and builds the simulation; the error names the first bad one.
    pub fn build(self) -> Result<Simulation, SimError> {
        let model = self.model;
        // The plant needs M⁻¹: a coordinate that moves no mass makes M singular.
        if let Some(ModelWarning::MasslessCoordinate { joint, .. }) = model
            .warnings()
            .iter()
            .find(|w| matches!(w, ModelWarning::MasslessCoordinate { .. }))
        {
            return Err(invalid(
                "robot",
                format!(
                    "joint '{joint}' moves no mass, so the mass matrix is singular and the \
                     robot cannot be simulated"
                ),
            ));
        }
        let n = model.joints().len();
        let names: Vec<&str> = model.joint_names().collect();
        if self.sea.joint_names() != names.as_slice() {
            return Err(invalid(
                "SEA joints",
                format!(
                    "must be the model's joints in its order ({}), got ({})",
                    names.join(", "),
                    self.sea.joint_names().join(", ")
                ),
            ));
        }
        let substeps = self.rates.substeps()?;
        let last_cycle = self.duration.map(|d| self.rates.periods(d)).transpose()?;
        if !(self.divergence_speed.is_finite() && self.divergence_speed > 0.0) {
            return Err(invalid(
                "divergence_speed",
                format!("must be positive and finite, got {}", self.divergence_speed),
            ));
        }
        let controller = self
            .controller
            .ok_or_else(|| invalid("controller", "is required (SimulationBuilder::controller)"))?;
        if let Some(signals) = &self.disturbance {
            if signals.len() != n {
                return Err(invalid(
                    "disturbance",
                    format!("has {} signals, the robot has {n} joints", signals.len()),
                ));
            }
            for (i, s) in signals.iter().enumerate() {
                s.validate(&format!("disturbance[{i}]"))
                    .map_err(|reason| invalid("disturbance", reason))?;
            }
        }
        let mut links: Box<dyn LinkBackend + Send> = match self.backend {
            Backend::Reduced(law) => Box::new(ReducedLinks::with_obstacles(
                model.clone(),
                &self.sea,
                &self.obstacles,
                law,
                &self.mesh_search_path,
            )?),
            #[cfg(feature = "rapier")]
            Backend::Rapier(options) => Box::new(RapierLinks::with_obstacles(
                model.clone(),
                &self.sea,
                &self.obstacles,
                options,
                &self.mesh_search_path,
            )?),
        };
        let q0 = self.position.unwrap_or_else(|| DVector::zeros(n));
        let qd0 = self.velocity.unwrap_or_else(|| DVector::zeros(n));
        check_vector("initial.q", &q0, n)?;
        check_vector("initial.qd", &qd0, n)?;
        // the whole configuration (a free-flying base's seven numbers first)
        let mut configuration = model.neutral_configuration();
        let offset = model.nq() - n;
        configuration.rows_mut(offset, n).copy_from(&q0);
        match (model.is_floating(), self.base) {
            (true, base) => {
                let base = base.unwrap_or_default();
                links.set_base(&base)?;
                base.write(&mut configuration, &mut DVector::zeros(model.nv()));
            }
            (false, Some(base)) => links.set_base(&base)?,
            (false, None) => {}
        }
        let tau0 = match self.joint_torque {
            InitialJointTorque::Gravity => {
                let mut ws = Workspace::new(&model);
                let g = gravity(&model, &mut ws, &configuration)?;
                g.rows(model.nv() - n, n).into_owned()
            }
            InitialJointTorque::Zero => DVector::zeros(n),
            InitialJointTorque::Values(v) => {
                check_vector("initial.joint_torque", &v, n)?;
                v
            }
        };
        let mut plant = SeaPlant::new(self.sea, links, self.actuation)?;
        if let Some(v) = self.friction_regularization {
            plant.set_friction_regularization(v)?;
        }
        if let Some(integrator) = self.integrator {
            plant.set_integrator(integrator)?;
        }
        plant.set_state(&q0, &qd0, &tau0)?;
        let rotational = model
            .joints()
            .iter()
            .map(|j| j.kind.is_rotational())
            .collect();
        let channels = Channels::new(
            plant.sea().joint_names().to_vec(),
            rotational,
            plant.links().contact_links().to_vec(),
        )
        .with_base(model.is_floating())
        .with_custom(controller.custom_channels());
        Ok(Simulation {
            sensors: Sensors::new(n, self.sensors)?,
            buffers: CycleBuffers::new(&channels),
            channels,
            model,
            plant,
            controller,
            rates: self.rates,
            substeps,
            last_cycle,
            next_cycle: 0,
            disturbance: self.disturbance,
            speed_bound: self.divergence_speed,
            failure: None,
        })
    }
}

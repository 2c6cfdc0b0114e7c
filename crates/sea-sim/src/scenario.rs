//! Scenario files (TOML): a robot with its SEA spec, a link-side backend, rates, sensors, a
//! controller (or open-loop motor torques), the initial state, disturbances and the
//! duration. See `docs/scenarios.md` for the schema and `examples/scenarios/` for files.

use crate::collision::Obstacle;
use crate::compliant_contact::ContactLaw;
use crate::error::SimError;
use crate::link_backend::LinkBackend;
use crate::plant::{Actuation, SeaPlant};
use crate::rapier::{RapierLinks, RapierOptions};
use crate::reduced::ReducedLinks;
use crate::runner::{Controller, Rates, Simulation};
use crate::schedule::{PrescribedTorque, ScheduledCartesianCompliance, ScheduledJointCompliance};
use crate::sensors::{SensorConfig, Sensors};
use crate::signal::Signal;
use nalgebra::{DVector, Vector3, Vector6};
use sea_control::{
    AccelerationSource, CartesianCompliance, CartesianComplianceConfig, ControlCycle, DampedSeaDob,
    DampedSeaDobGains, EstimatorConfig, GravityCompensation, IdealTorqueSource, JointCompliance,
    JointComplianceConfig, LinkMotionCompensation, OuterLoop, ReferenceStep, SeaPdDob,
    SeaPdDobGains, StateEstimator, TorqueLoop, VelocitySource,
};
use sea_dynamics::{
    frame_placements, gravity, LoadOptions, Model, ModelWarning, Placement, SeaJoints, SeaSpec,
    Workspace,
};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A whole scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Shown in reports.
    #[serde(default)]
    pub name: String,
    /// Simulated time [s].
    pub duration: f64,
    /// The robot.
    pub robot: RobotSection,
    /// Link-side backend.
    #[serde(default)]
    pub backend: BackendKind,
    /// Control and physics rates.
    #[serde(default)]
    pub rates: RatesSection,
    /// Sensor models.
    #[serde(default)]
    pub sensors: SensorConfig,
    /// Initial state.
    #[serde(default)]
    pub initial: InitialSection,
    /// Controller or open-loop input.
    pub control: ControlSection,
    /// Extra joint torques τ_ext(t), one signal per joint (e.g. a push).
    #[serde(default)]
    pub disturbance: Option<PerJointSignal>,
    /// Friction regularisation velocity ω_ε [rad/s] (see `sea_sim::friction`).
    #[serde(default)]
    pub friction_regularization: Option<f64>,
    /// Link speed beyond which the run is declared diverged [rad/s].
    #[serde(default = "default_speed_bound")]
    pub divergence_speed: f64,
    /// World obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSection>,
    /// Robot/obstacle contacts.
    #[serde(default)]
    pub contact: ContactSection,
}

/// `[[obstacles]]`: `kind = "box"` (`name`, `size` full lengths [m], `position`, `rpy`) or
/// `kind = "plane"` (`name`, `normal` pointing into free space, `offset` [m]: the solid is
/// n̂·x ≤ offset).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSection {
    /// A fixed box.
    Box {
        name: String,
        size: [f64; 3],
        position: [f64; 3],
        #[serde(default)]
        rpy: [f64; 3],
    },
    /// A fixed half-space.
    Plane {
        name: String,
        normal: [f64; 3],
        offset: f64,
    },
}

/// `[contact]`: robot/obstacle contacts. `penetration_bound`, `friction` and
/// `mesh_search_path` apply to both backends; `stiffness`, `damping` and `stiction_speed` are
/// the reduced backend's compliant contact law ([`ContactLaw`]; rapier's contacts are rigid
/// constraints).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSection {
    /// Deepest allowed penetration before the run is declared diverged [m].
    pub penetration_bound: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Normal stiffness per contact point [N/m] (reduced backend).
    pub stiffness: f64,
    /// Normal damping per contact point [N·s/m] (reduced backend).
    pub damping: f64,
    /// Tangential speed below which friction is viscous [m/s] (reduced backend).
    pub stiction_speed: f64,
    /// Directories `package://` and relative mesh paths resolve against (relative to the
    /// scenario), before the URDF's own directory.
    pub mesh_search_path: Vec<PathBuf>,
}

impl Default for ContactSection {
    fn default() -> Self {
        let law = ContactLaw::default();
        Self {
            penetration_bound: law.penetration_bound,
            friction: law.friction,
            stiffness: law.stiffness,
            damping: law.damping,
            stiction_speed: law.stiction_speed,
            mesh_search_path: Vec::new(),
        }
    }
}

impl ContactSection {
    /// An error naming the first bad setting, or a compliant-law setting (`stiffness`,
    /// `damping`, `stiction_speed`) changed for the rapier backend, whose contacts are rigid
    /// and would silently ignore it.
    fn check(&self, backend: BackendKind) -> Result<(), SimError> {
        self.law().check()?;
        if backend == BackendKind::Rapier {
            let default = Self::default();
            for (key, value, unchanged) in [
                ("stiffness", self.stiffness, default.stiffness),
                ("damping", self.damping, default.damping),
                (
                    "stiction_speed",
                    self.stiction_speed,
                    default.stiction_speed,
                ),
            ] {
                if value != unchanged {
                    return Err(invalid(
                        &format!("contact.{key}"),
                        "applies to backend = \"reduced\" (compliant contacts); the rapier \
                         backend's contacts are rigid constraints",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The reduced backend's contact law.
    fn law(&self) -> ContactLaw {
        ContactLaw {
            stiffness: self.stiffness,
            damping: self.damping,
            friction: self.friction,
            stiction_speed: self.stiction_speed,
            penetration_bound: self.penetration_bound,
        }
    }
}

impl ObstacleSection {
    fn to_obstacle(&self) -> Result<Obstacle, SimError> {
        let finite = |field: &str, xs: &[f64]| {
            if xs.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(invalid(field, format!("must be finite, got {xs:?}")))
            }
        };
        match self {
            ObstacleSection::Box {
                name,
                size,
                position,
                rpy,
            } => {
                finite(
                    &format!("obstacles '{name}'"),
                    &[size.as_slice(), position, rpy].concat(),
                )?;
                if size.iter().any(|s| *s <= 0.0) {
                    return Err(invalid(
                        &format!("obstacles '{name}'.size"),
                        "every side must be positive",
                    ));
                }
                Ok(Obstacle::Box {
                    name: name.clone(),
                    size: (*size).into(),
                    placement: Placement::from_xyz_rpy(*position, *rpy),
                })
            }
            ObstacleSection::Plane {
                name,
                normal,
                offset,
            } => {
                finite(
                    &format!("obstacles '{name}'"),
                    &[normal.as_slice(), &[*offset]].concat(),
                )?;
                if normal.iter().all(|x| *x == 0.0) {
                    return Err(invalid(
                        &format!("obstacles '{name}'.normal"),
                        "must not be zero",
                    ));
                }
                Ok(Obstacle::Plane {
                    name: name.clone(),
                    normal: (*normal).into(),
                    offset: *offset,
                })
            }
        }
    }
}

fn default_speed_bound() -> f64 {
    1e3
}

/// `[robot]`: files relative to the scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// URDF file.
    pub urdf: PathBuf,
    /// SEA spec file (see `docs/sea-spec.md`).
    pub sea: PathBuf,
    /// Accepted for older scenario files: inertias that break the triangle inequality are
    /// accepted (with a warning) by default now.
    #[serde(default)]
    pub allow_nonphysical_inertia: bool,
    /// Gravity [m/s²], default (0, 0, −9.81).
    #[serde(default)]
    pub gravity: Option<[f64; 3]>,
}

/// `backend = "reduced"` (default) or `"rapier"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BackendKind {
    /// sea-dynamics forward dynamics with joint end stops.
    #[default]
    Reduced,
    /// rapier3d-f64 multibody with contacts.
    Rapier,
}

/// `[rates]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RatesSection {
    /// [Hz], default 1000.
    pub control_hz: f64,
    /// [Hz], a whole multiple of `control_hz`, default 10000.
    pub physics_hz: f64,
}

impl Default for RatesSection {
    fn default() -> Self {
        let r = Rates::default();
        Self {
            control_hz: r.control_hz,
            physics_hz: r.physics_hz,
        }
    }
}

/// `[initial]`: link state and joint-torque preload (the motors are placed accordingly).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct InitialSection {
    /// q(0), default zeros.
    pub q: Option<Vec<f64>>,
    /// q̇(0), default zeros.
    pub qd: Option<Vec<f64>>,
    /// τ_j(0): "gravity" (holds the links still, the default), "zero", or a vector.
    pub joint_torque: InitialTorque,
}

/// Initial spring preload.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(untagged)]
pub enum InitialTorque {
    /// "gravity" or "zero".
    Named(InitialTorqueName),
    /// One value per joint.
    Values(Vec<f64>),
    /// Gravity.
    #[default]
    #[serde(skip)]
    Default,
}

/// Named preloads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialTorqueName {
    /// τ_j(0) = g(q(0)).
    Gravity,
    /// τ_j(0) = 0.
    Zero,
}

/// One number for all joints, or one per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same for every joint.
    All(f64),
    /// One per joint.
    Each(Vec<f64>),
}

/// One signal for all joints, or one per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJointSignal {
    /// The same for every joint.
    All(Signal),
    /// One per joint.
    Each(Vec<Signal>),
}

/// `[control]`: `mode = "open_loop"` with `motor_torque`, or `mode = "closed_loop"` with
/// `[control.estimator]`, `[control.outer_loop]` and `[control.torque_loop]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControlSection {
    /// τ_m(t) given directly.
    OpenLoop { motor_torque: PerJointSignal },
    /// Estimator → outer loop → torque loop.
    ClosedLoop {
        #[serde(default)]
        estimator: EstimatorSection,
        outer_loop: Box<OuterLoopSection>,
        torque_loop: TorqueLoopSection,
    },
}

/// `[control.estimator]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorSection {
    /// "measured" or "differentiate".
    pub velocity: VelocityChoice,
    /// Low-pass of differentiated velocities [Hz] (`velocity = "differentiate"`).
    pub velocity_cutoff_hz: Option<f64>,
    /// Low-pass of q̈ [Hz].
    pub acceleration_cutoff_hz: Option<f64>,
    /// Low-pass of q⃛ [Hz].
    pub jerk_cutoff_hz: Option<f64>,
    /// Low-pass of τ̇_j [Hz].
    pub torque_rate_cutoff_hz: Option<f64>,
}

impl Default for EstimatorSection {
    fn default() -> Self {
        let d = EstimatorConfig::default();
        Self {
            velocity: VelocityChoice::Differentiate,
            velocity_cutoff_hz: match d.velocity {
                VelocitySource::Differentiate { cutoff_hz } => cutoff_hz,
                VelocitySource::Measured => None,
            },
            acceleration_cutoff_hz: d.acceleration_cutoff_hz,
            jerk_cutoff_hz: d.jerk_cutoff_hz,
            torque_rate_cutoff_hz: d.torque_rate_cutoff_hz,
        }
    }
}

/// Velocity source.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocityChoice {
    /// The sensors' velocities.
    Measured,
    /// Differences of the encoders.
    Differentiate,
}

/// `[control.outer_loop]`, `kind = "joint_compliance"`, `"cartesian_compliance"` or
/// `"torque_reference"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum OuterLoopSection {
    /// (31): τ_d = K_d (q_d − q) − D_d q̇ + g.
    JointCompliance {
        stiffness: PerJoint,
        damping: PerJoint,
        /// q_d(t).
        target: PerJointSignal,
        #[serde(default = "default_gravity")]
        gravity: GravityChoice,
        /// Reference-step handling: absent = ignore; a number = filter time constant [s].
        #[serde(default)]
        step_filter: Option<f64>,
        #[serde(default)]
        acceleration: AccelerationChoice,
    },
    /// Cartesian compliance of one frame (`sea_control::CartesianCompliance`):
    /// τ_d = Jᵀ (K_x e_x − D_x ẋ) + g(q) − N D_n N q̇.
    CartesianCompliance {
        /// The controlled frame (a link or joint name of the URDF).
        frame: String,
        /// Diagonal of K_x: x, y, z [N/m], then rx, ry, rz [N·m/rad].
        stiffness: [f64; 6],
        /// Diagonal of D_x: [N·s/m], then [N·m·s/rad].
        damping: [f64; 6],
        /// D_n, damping of the self-motion [N·m·s/rad]: one number or one per joint.
        #[serde(default)]
        null_space_damping: Option<PerJoint>,
        /// World x, y, z of the frame origin's target [m]: three signals.
        target_position: Vec<Signal>,
        /// Target orientation (URDF roll, pitch, yaw [rad], world); absent = the frame's
        /// orientation at `initial.q`.
        #[serde(default)]
        target_rpy: Option<[f64; 3]>,
        /// Add g(q).
        #[serde(default = "default_true")]
        gravity: bool,
        /// Reference-step handling: absent = ignore; a number = filter time constant [s].
        #[serde(default)]
        step_filter: Option<f64>,
        #[serde(default)]
        acceleration: AccelerationChoice,
    },
    /// τ_d(t) given directly (torque-tracking tests).
    TorqueReference { torque: PerJointSignal },
}

fn default_true() -> bool {
    true
}

fn default_gravity() -> GravityChoice {
    GravityChoice::Target
}

/// Where the gravity compensation is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GravityChoice {
    /// None.
    Off,
    /// g(q_d).
    Target,
    /// g(q).
    Measured,
}

/// Where q̈ comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AccelerationChoice {
    /// Differentiated encoder.
    #[default]
    Numeric,
    /// The model.
    Model,
}

impl From<AccelerationChoice> for AccelerationSource {
    fn from(choice: AccelerationChoice) -> Self {
        match choice {
            AccelerationChoice::Numeric => AccelerationSource::Numeric,
            AccelerationChoice::Model => AccelerationSource::Model,
        }
    }
}

/// What the outer loops do with a step of their target: `step_filter = T` passes it through
/// the critically damped filter of time constant T, none drops the impulse (ERRATA, (31)).
fn reference_step(step_filter: Option<f64>) -> ReferenceStep {
    match step_filter {
        None => ReferenceStep::Ignore,
        Some(time_constant) => ReferenceStep::Filter { time_constant },
    }
}

/// `[control.torque_loop]`, `kind = "damped_dob"`, `"sea_pd_dob"` or `"ideal"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TorqueLoopSection {
    /// (20)–(21).
    DampedDob {
        nominal: PerJoint,
        observer: PerJoint,
        #[serde(default)]
        compensation: CompensationChoice,
    },
    /// (29)–(30).
    SeaPdDob {
        nominal_velocity: PerJoint,
        nominal_position: PerJoint,
        observer: PerJoint,
        #[serde(default)]
        compensation: CompensationChoice,
    },
    /// τ_j ≡ τ_d.
    Ideal,
}

/// Link-motion compensation B q̈.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CompensationChoice {
    /// None.
    Off,
    /// Numeric q̈.
    #[default]
    Numeric,
    /// Model q̈.
    Model,
}

fn invalid(field: &str, reason: impl Into<String>) -> SimError {
    SimError::InvalidConfig {
        field: field.to_string(),
        reason: reason.into(),
    }
}

impl PerJoint {
    fn expand(&self, field: &str, n: usize) -> Result<DVector<f64>, SimError> {
        let v = match self {
            PerJoint::All(x) => DVector::from_element(n, *x),
            PerJoint::Each(xs) if xs.len() == n => DVector::from_column_slice(xs),
            PerJoint::Each(xs) => {
                return Err(invalid(
                    field,
                    format!("has {} values, the robot has {n} joints", xs.len()),
                ))
            }
        };
        Ok(v)
    }
}

impl PerJointSignal {
    fn expand(&self, field: &str, n: usize) -> Result<Vec<Signal>, SimError> {
        let signals = match self {
            PerJointSignal::All(s) => vec![s.clone(); n],
            PerJointSignal::Each(v) if v.len() == n => v.clone(),
            PerJointSignal::Each(v) => {
                return Err(invalid(
                    field,
                    format!("has {} signals, the robot has {n} joints", v.len()),
                ))
            }
        };
        for (i, s) in signals.iter().enumerate() {
            s.validate(&format!("{field}[{i}]"))
                .map_err(|reason| invalid(field, reason))?;
        }
        Ok(signals)
    }
}

fn vector_or_zeros(field: &str, v: &Option<Vec<f64>>, n: usize) -> Result<DVector<f64>, SimError> {
    match v {
        None => Ok(DVector::zeros(n)),
        Some(xs) if xs.len() == n && xs.iter().all(|x| x.is_finite()) => {
            Ok(DVector::from_column_slice(xs))
        }
        Some(xs) => Err(invalid(
            field,
            format!("needs {n} finite values, got {xs:?}"),
        )),
    }
}

impl Scenario {
    /// Parses TOML text.
    pub fn from_toml_str(text: &str) -> Result<Scenario, SimError> {
        toml::from_str(text).map_err(|e| invalid("scenario", e.to_string()))
    }

    /// Reads a file; relative paths inside it are resolved against its directory by
    /// [`Scenario::build`].
    pub fn from_file(path: &Path) -> Result<Scenario, SimError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            invalid(
                "scenario file",
                format!("cannot read '{}': {e}", path.display()),
            )
        })?;
        toml::from_str(&text)
            .map_err(|e| invalid("scenario file", format!("'{}': {e}", path.display())))
    }

    /// Builds the simulation; `base` is the directory relative paths start from.
    pub fn build(&self, base: &Path) -> Result<Simulation, SimError> {
        self.build_with(base, |_| {})
    }

    /// [`Scenario::build`], with `edit` applied to the resolved SEA spec first (e.g. to
    /// scale the motor friction in a sensitivity study without another spec file). The
    /// edited spec is used as it is: `edit` must keep it valid (non-negative friction,
    /// static ≥ Coulomb, the matrices' definiteness), it is not checked again.
    pub fn build_with(
        &self,
        base: &Path,
        edit: impl FnOnce(&mut SeaJoints),
    ) -> Result<Simulation, SimError> {
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(invalid(
                "duration",
                format!("must be positive, got {}", self.duration),
            ));
        }
        let mut model =
            Model::from_urdf_file_with(base.join(&self.robot.urdf), LoadOptions::default())?;
        // The plant needs M⁻¹.
        if let Some(ModelWarning::MasslessCoordinate { joint, .. }) = model
            .warnings()
            .iter()
            .find(|w| matches!(w, ModelWarning::MasslessCoordinate { .. }))
        {
            return Err(invalid(
                "robot.urdf",
                format!("joint '{joint}' moves no mass, so its mass matrix is singular and it cannot be simulated"),
            ));
        }
        if let Some(g) = self.robot.gravity {
            model = model.with_gravity(g.into());
        }
        let model = Arc::new(model);
        let names: Vec<&str> = model.joint_names().collect();
        let n = names.len();
        let mut sea = SeaSpec::from_file(&base.join(&self.robot.sea))?.resolve(&names)?;
        edit(&mut sea);
        let rates = Rates {
            control_hz: self.rates.control_hz,
            physics_hz: self.rates.physics_hz,
        };
        rates.substeps()?;
        let (controller, actuation) = self.controller(&model, &sea, rates)?;
        self.contact.check(self.backend)?;
        let obstacles = self
            .obstacles
            .iter()
            .map(ObstacleSection::to_obstacle)
            .collect::<Result<Vec<_>, _>>()?;
        // The URDF's directory last: relative mesh names resolve against it.
        let urdf_dir = base.join(&self.robot.urdf).parent().map(Path::to_path_buf);
        let mesh_search_path: Vec<PathBuf> = self
            .contact
            .mesh_search_path
            .iter()
            .map(|p| base.join(p))
            .chain(urdf_dir)
            .collect();
        let links: Box<dyn LinkBackend + Send> = match self.backend {
            BackendKind::Reduced => Box::new(ReducedLinks::with_obstacles(
                model.clone(),
                &sea,
                &obstacles,
                self.contact.law(),
                &mesh_search_path,
            )?),
            BackendKind::Rapier => {
                let options = RapierOptions {
                    penetration_bound: self.contact.penetration_bound,
                    contact_friction: self.contact.friction,
                    mesh_search_path,
                    ..RapierOptions::default()
                };
                Box::new(RapierLinks::with_obstacles(
                    model.clone(),
                    &sea,
                    &obstacles,
                    options,
                )?)
            }
        };
        let mut plant = SeaPlant::new(sea, links, actuation)?;
        if let Some(v) = self.friction_regularization {
            plant.set_friction_regularization(v)?;
        }
        let q0 = vector_or_zeros("initial.q", &self.initial.q, n)?;
        let qd0 = vector_or_zeros("initial.qd", &self.initial.qd, n)?;
        let tau0 = match &self.initial.joint_torque {
            InitialTorque::Named(InitialTorqueName::Zero) => DVector::zeros(n),
            InitialTorque::Values(v) => {
                vector_or_zeros("initial.joint_torque", &Some(v.clone()), n)?
            }
            InitialTorque::Named(InitialTorqueName::Gravity) | InitialTorque::Default => {
                gravity(&model, &mut Workspace::new(&model), &q0)?.clone()
            }
        };
        plant.set_state(&q0, &qd0, &tau0)?;
        let disturbance = match &self.disturbance {
            Some(d) => Some(d.expand("disturbance", n)?),
            None => None,
        };
        if !(self.divergence_speed.is_finite() && self.divergence_speed > 0.0) {
            return Err(invalid("divergence_speed", "must be positive"));
        }
        Ok(Simulation {
            plant,
            sensors: Sensors::new(n, self.sensors.clone())?,
            controller,
            rates,
            duration: self.duration,
            disturbance,
            speed_bound: self.divergence_speed,
        })
    }

    fn controller(
        &self,
        model: &Arc<Model>,
        sea: &SeaJoints,
        rates: Rates,
    ) -> Result<(Controller, Actuation), SimError> {
        let n = model.nv();
        let period = 1.0 / rates.control_hz;
        let control = |e: sea_control::ControlError| SimError::Control {
            time: 0.0,
            source: e,
        };
        match &self.control {
            ControlSection::OpenLoop { motor_torque } => Ok((
                Controller::OpenLoop(motor_torque.expand("control.motor_torque", n)?),
                Actuation::Sea,
            )),
            ControlSection::ClosedLoop {
                estimator,
                outer_loop,
                torque_loop,
            } => {
                let config = EstimatorConfig {
                    velocity: match estimator.velocity {
                        VelocityChoice::Measured => VelocitySource::Measured,
                        VelocityChoice::Differentiate => VelocitySource::Differentiate {
                            cutoff_hz: estimator.velocity_cutoff_hz,
                        },
                    },
                    acceleration_cutoff_hz: estimator.acceleration_cutoff_hz,
                    jerk_cutoff_hz: estimator.jerk_cutoff_hz,
                    torque_rate_cutoff_hz: estimator.torque_rate_cutoff_hz,
                };
                let estimator =
                    StateEstimator::with_model(model.clone(), config).map_err(control)?;
                let outer: Box<dyn OuterLoop + Send> = match outer_loop.as_ref() {
                    OuterLoopSection::JointCompliance {
                        stiffness,
                        damping,
                        target,
                        gravity,
                        step_filter,
                        acceleration,
                    } => {
                        let targets = target.expand("control.outer_loop.target", n)?;
                        let q0 =
                            DVector::from_iterator(n, targets.iter().map(|s| s.evaluate(0.0).0));
                        let compliance = JointCompliance::new(
                            model.clone(),
                            JointComplianceConfig {
                                stiffness: stiffness.expand("control.outer_loop.stiffness", n)?,
                                damping: damping.expand("control.outer_loop.damping", n)?,
                                gravity: match gravity {
                                    GravityChoice::Off => GravityCompensation::Off,
                                    GravityChoice::Target => GravityCompensation::AtTarget,
                                    GravityChoice::Measured => GravityCompensation::AtMeasured,
                                },
                                step: reference_step(*step_filter),
                                acceleration: (*acceleration).into(),
                            },
                            q0,
                        )
                        .map_err(control)?;
                        Box::new(ScheduledJointCompliance::new(compliance, targets))
                    }
                    OuterLoopSection::CartesianCompliance {
                        frame,
                        stiffness,
                        damping,
                        null_space_damping,
                        target_position,
                        target_rpy,
                        gravity,
                        step_filter,
                        acceleration,
                    } => Box::new(self.cartesian_compliance(
                        model,
                        CartesianSection {
                            frame,
                            null_space_damping,
                            target_position,
                            target_rpy,
                        },
                        CartesianComplianceConfig {
                            gravity_compensation: *gravity,
                            step: reference_step(*step_filter),
                            acceleration: (*acceleration).into(),
                            ..CartesianComplianceConfig::diagonal(
                                n,
                                Vector6::from_row_slice(stiffness),
                                Vector6::from_row_slice(damping),
                            )
                        },
                    )?),
                    OuterLoopSection::TorqueReference { torque } => Box::new(
                        PrescribedTorque::new(torque.expand("control.outer_loop.torque", n)?),
                    ),
                };
                let compensation = |c: &CompensationChoice| match c {
                    CompensationChoice::Off => LinkMotionCompensation::Off,
                    CompensationChoice::Numeric => LinkMotionCompensation::Numeric,
                    CompensationChoice::Model => LinkMotionCompensation::Model,
                };
                let (torque, actuation): (Box<dyn TorqueLoop + Send>, Actuation) = match torque_loop
                {
                    TorqueLoopSection::DampedDob {
                        nominal,
                        observer,
                        compensation: c,
                    } => (
                        Box::new(
                            DampedSeaDob::new(
                                sea,
                                DampedSeaDobGains {
                                    nominal: nominal.expand("control.torque_loop.nominal", n)?,
                                    observer: observer.expand("control.torque_loop.observer", n)?,
                                },
                                compensation(c),
                                period,
                            )
                            .map_err(control)?,
                        ),
                        Actuation::Sea,
                    ),
                    TorqueLoopSection::SeaPdDob {
                        nominal_velocity,
                        nominal_position,
                        observer,
                        compensation: c,
                    } => (
                        Box::new(
                            SeaPdDob::new(
                                sea,
                                SeaPdDobGains {
                                    nominal_velocity: nominal_velocity
                                        .expand("control.torque_loop.nominal_velocity", n)?,
                                    nominal_position: nominal_position
                                        .expand("control.torque_loop.nominal_position", n)?,
                                    observer: observer.expand("control.torque_loop.observer", n)?,
                                },
                                compensation(c),
                                period,
                            )
                            .map_err(control)?,
                        ),
                        Actuation::Sea,
                    ),
                    TorqueLoopSection::Ideal => (
                        Box::new(IdealTorqueSource::new(sea).map_err(control)?),
                        Actuation::IdealTorque,
                    ),
                };
                Ok((
                    Controller::Closed(Box::new(ControlCycle::new(estimator, outer, torque))),
                    actuation,
                ))
            }
        }
    }

    /// The Cartesian-compliance outer loop of `[control.outer_loop]`.
    fn cartesian_compliance(
        &self,
        model: &Arc<Model>,
        section: CartesianSection<'_>,
        mut config: CartesianComplianceConfig,
    ) -> Result<ScheduledCartesianCompliance, SimError> {
        let n = model.nv();
        let field = "control.outer_loop";
        if let Some(d) = section.null_space_damping {
            config.null_space_damping = d.expand("control.outer_loop.null_space_damping", n)?;
        }
        let position: [Signal; 3] =
            section
                .target_position
                .to_vec()
                .try_into()
                .map_err(|v: Vec<Signal>| {
                    invalid(
                        "control.outer_loop.target_position",
                        format!("needs 3 signals (x, y, z), got {}", v.len()),
                    )
                })?;
        for (axis, s) in ["x", "y", "z"].iter().zip(&position) {
            s.validate(&format!("control.outer_loop.target_position.{axis}"))
                .map_err(|reason| invalid("control.outer_loop.target_position", reason))?;
        }
        let frame = model.frame_index(section.frame).ok_or_else(|| {
            invalid(
                &format!("{field}.frame"),
                format!("the robot has no frame '{}'", section.frame),
            )
        })?;
        let rotation = match section.target_rpy {
            Some(rpy) => Placement::from_xyz_rpy([0.0; 3], *rpy).rotation,
            None => {
                let q0 = vector_or_zeros("initial.q", &self.initial.q, n)?;
                let mut ws = Workspace::new(model);
                frame_placements(model, &mut ws, &q0)?;
                ws.frame_placement(frame).rotation
            }
        };
        let start = Vector3::new(
            position[0].evaluate(0.0).0,
            position[1].evaluate(0.0).0,
            position[2].evaluate(0.0).0,
        );
        let compliance = CartesianCompliance::new(
            model.clone(),
            section.frame,
            config,
            Placement::new(rotation, start),
        )
        .map_err(|source| SimError::Control { time: 0.0, source })?;
        Ok(ScheduledCartesianCompliance::new(
            compliance, position, rotation,
        ))
    }
}

/// The parts of `kind = "cartesian_compliance"` that are not its controller settings.
struct CartesianSection<'a> {
    frame: &'a str,
    null_space_damping: &'a Option<PerJoint>,
    target_position: &'a [Signal],
    target_rpy: &'a Option<[f64; 3]>,
}

//! The TOML schema of a scenario file, one type per table (see `docs/scenarios.md`).

use crate::metrics::Stability;
use sea_control::EstimatorConfig;
use sea_sim::{Integrator, Rates, SensorConfig, Signal, DEFAULT_DIVERGENCE_SPEED};
use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::PathBuf;

/// A whole scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Shown in reports.
    #[serde(default)]
    pub name: String,
    /// Simulated time \[s\].
    pub duration: f64,
    /// The robot.
    pub robot: RobotSection,
    /// Link-side backend.
    #[serde(default)]
    pub backend: BackendKind,
    /// The plant's time-stepping scheme (`"implicit_midpoint"` or `"split_euler"`; absent:
    /// the backend's default, [`sea_sim::SeaPlant::new`]).
    #[serde(default)]
    pub integrator: Option<Integrator>,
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
    /// Friction regularisation velocity ω_ε [rad/s] (see `sea_sim::friction_torque`).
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
    /// When the run counts as stable (the `stable` metric); absent: not judged.
    #[serde(default)]
    pub stability: Option<Stability>,
    /// The directory the relative paths of the scenario (URDF, SEA spec) resolve against:
    /// the file's own for a scenario read from a file, else the current directory (an
    /// empty path). Not part of the file.
    #[serde(skip)]
    pub(crate) directory: PathBuf,
}

/// `[[obstacles]]`: `kind = "box"` (`name`, `size` full lengths \[m\], `position`, `rpy`) or
/// `kind = "plane"` (`name`, `normal` pointing into free space, `offset` \[m\]: the solid is
/// n̂·x ≤ offset).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSection {
    /// A fixed box.
    Box {
        /// Shown in contact reports.
        name: String,
        /// Full side lengths \[m\].
        size: [f64; 3],
        /// Centre (world) \[m\].
        position: [f64; 3],
        /// Orientation, URDF roll, pitch, yaw \[rad\] (default 0).
        #[serde(default)]
        rpy: [f64; 3],
    },
    /// A fixed half-space.
    Plane {
        /// Shown in contact reports.
        name: String,
        /// Out of the solid, into free space.
        normal: [f64; 3],
        /// The solid is n̂·x ≤ offset \[m\].
        offset: f64,
    },
}

/// `[contact]`: robot/obstacle contacts. `penetration_bound`, `friction` and
/// `mesh_search_path` apply to both backends; `stiffness`, `damping` and `stiction_speed` are
/// the reduced backend's compliant contact law ([`sea_sim::ContactLaw`]; rapier's contacts are rigid
/// constraints).
///
/// A key that is absent takes the default of [`sea_sim::ContactLaw`]; a key that is present but does
/// not apply (a compliant-law key with the rapier backend, any key without obstacles) is an
/// error whatever its value.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactSection {
    /// Deepest allowed penetration before the run is declared diverged \[m\].
    pub penetration_bound: Option<f64>,
    /// Coulomb friction coefficient μ.
    pub friction: Option<f64>,
    /// Normal stiffness per contact point [N/m] (reduced backend).
    pub stiffness: Option<f64>,
    /// Normal damping per contact point [N·s/m] (reduced backend).
    pub damping: Option<f64>,
    /// Tangential speed below which friction is viscous [m/s] (reduced backend).
    pub stiction_speed: Option<f64>,
    /// Directories `package://` and relative mesh paths resolve against (relative to the
    /// scenario), before the URDF's own directory.
    pub mesh_search_path: Option<Vec<PathBuf>>,
}

fn default_speed_bound() -> f64 {
    DEFAULT_DIVERGENCE_SPEED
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
    /// Factor on every motor friction level of the SEA spec
    /// ([`sea_dynamics::SeaJoints::with_friction_scaled`]).
    #[serde(default)]
    pub friction_scale: Option<f64>,
    /// Factor on the damper D_j of the SEA spec
    /// ([`sea_dynamics::SeaJoints::with_damping_scaled`]).
    #[serde(default)]
    pub damping_scale: Option<f64>,
    /// D_j = this × K_j \[s\], replacing the spec's damper
    /// ([`sea_dynamics::SeaJoints::with_damping_per_stiffness`]); not with `damping_scale`.
    #[serde(default)]
    pub damping_per_stiffness: Option<f64>,
    /// `"fixed"` (the default: the URDF's root link is the world) or `"floating"` (a
    /// free-flyer between the world and the root link: a legged robot's trunk).
    #[serde(default)]
    pub base: BaseKind,
}

/// `[robot] base`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaseKind {
    /// The root link is fixed to the world.
    #[default]
    Fixed,
    /// A free-flyer root (nq = nv + 1, Pinocchio's layout; the SEAs drive the joints only).
    Floating,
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
    /// \[Hz\], default 1000.
    pub control_hz: f64,
    /// \[Hz\], a whole multiple of `control_hz`, default 10000.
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
    /// A floating base's position \[m\], default the origin.
    pub base_position: Option<[f64; 3]>,
    /// A floating base's orientation as roll, pitch, yaw \[rad\] (URDF convention), default
    /// aligned with the world.
    pub base_rpy: Option<[f64; 3]>,
    /// A floating base's linear velocity, world frame [m/s], default 0.
    pub base_velocity: Option<[f64; 3]>,
    /// A floating base's angular velocity, world frame [rad/s], default 0.
    pub base_angular_velocity: Option<[f64; 3]>,
}

/// Initial spring preload: `"gravity"`, `"zero"` or one value per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Default)]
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

/// One number for all joints, or an array of one per joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same for every joint.
    All(f64),
    /// One per joint.
    Each(Vec<f64>),
}

/// One signal for all joints, or an array of one per joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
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
    OpenLoop {
        /// τ_m(t).
        motor_torque: PerJointSignal,
    },
    /// Estimator → outer loop → torque loop.
    ClosedLoop {
        /// `[control.estimator]`.
        #[serde(default)]
        estimator: EstimatorSection,
        /// `[control.outer_loop]`.
        outer_loop: Box<OuterLoopSection>,
        /// `[control.torque_loop]`.
        torque_loop: TorqueLoopSection,
    },
}

/// `[control.estimator]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorSection {
    /// "measured" or "differentiate".
    pub velocity: VelocityChoice,
    /// Low-pass of differentiated velocities \[Hz\]; only with `velocity = "differentiate"`
    /// (absent: the estimator's default, 200 Hz).
    pub velocity_cutoff_hz: Option<f64>,
    /// Low-pass of q̈ \[Hz\].
    pub acceleration_cutoff_hz: Option<f64>,
    /// Low-pass of q⃛ \[Hz\].
    pub jerk_cutoff_hz: Option<f64>,
    /// Low-pass of τ̇_j \[Hz\].
    pub torque_rate_cutoff_hz: Option<f64>,
}

impl Default for EstimatorSection {
    fn default() -> Self {
        let d = EstimatorConfig::default();
        Self {
            velocity: VelocityChoice::Differentiate,
            velocity_cutoff_hz: None,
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
        /// K_d [N·m/rad].
        stiffness: PerJoint,
        /// D_d [N·m·s/rad].
        damping: PerJoint,
        /// q_d(t).
        target: PerJointSignal,
        /// Where g is evaluated (default at the target).
        #[serde(default = "default_gravity")]
        gravity: GravityChoice,
        /// Reference-step handling: absent = ignore; a number = filter time constant \[s\].
        #[serde(default)]
        step_filter: Option<f64>,
        /// Where q̈ comes from.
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
        /// World x, y, z of the frame origin's target \[m\]: three signals.
        target_position: Vec<Signal>,
        /// Target orientation (URDF roll, pitch, yaw \[rad\], world); absent = the frame's
        /// orientation at `initial.q`.
        #[serde(default)]
        target_rpy: Option<[f64; 3]>,
        /// Add g(q).
        #[serde(default = "default_true")]
        gravity: bool,
        /// Reference-step handling: absent = ignore; a number = filter time constant \[s\].
        #[serde(default)]
        step_filter: Option<f64>,
        /// Where q̈ comes from.
        #[serde(default)]
        acceleration: AccelerationChoice,
    },
    /// τ_d(t) given directly (torque-tracking tests).
    TorqueReference {
        /// τ_d(t).
        torque: PerJointSignal,
    },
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

/// `[control.torque_loop]`, `kind = "damped_dob"`, `"sea_pd_dob"` or `"ideal"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TorqueLoopSection {
    /// (20)–(21).
    DampedDob {
        /// L_nom.
        nominal: PerJoint,
        /// L_dob.
        observer: PerJoint,
        /// The link-motion term B q̈.
        #[serde(default)]
        compensation: CompensationChoice,
    },
    /// (29)–(30).
    SeaPdDob {
        /// L_nom,v.
        nominal_velocity: PerJoint,
        /// L_nom,p.
        nominal_position: PerJoint,
        /// L_dob.
        observer: PerJoint,
        /// The link-motion term B q̈.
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

/// `{ kind = … }` → [`PerJointSignal::All`]; an array → [`PerJointSignal::Each`]. A
/// misspelt `kind` gets serde's message listing the valid kinds (not the opaque
/// "did not match any variant" of an untagged enum).
impl<'de> Deserialize<'de> for PerJointSignal {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct PerJointSignalVisitor;
        impl<'de> Visitor<'de> for PerJointSignalVisitor {
            type Value = PerJointSignal;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a signal `{ kind = \"...\", ... }`, or an array of one per joint")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                Signal::deserialize(MapAccessDeserializer::new(map)).map(PerJointSignal::All)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                Vec::<Signal>::deserialize(SeqAccessDeserializer::new(seq))
                    .map(PerJointSignal::Each)
            }
        }
        deserializer.deserialize_any(PerJointSignalVisitor)
    }
}

/// A number → [`PerJoint::All`]; an array of numbers → [`PerJoint::Each`].
impl<'de> Deserialize<'de> for PerJoint {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct PerJointVisitor;
        impl<'de> Visitor<'de> for PerJointVisitor {
            type Value = PerJoint;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, or an array of one number per joint")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
                Ok(PerJoint::All(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
                Ok(PerJoint::All(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
                Ok(PerJoint::All(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                Vec::<f64>::deserialize(SeqAccessDeserializer::new(seq)).map(PerJoint::Each)
            }
        }
        deserializer.deserialize_any(PerJointVisitor)
    }
}

/// `"gravity"` or `"zero"` → [`InitialTorque::Named`]; an array → [`InitialTorque::Values`].
impl<'de> Deserialize<'de> for InitialTorque {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct InitialTorqueVisitor;
        impl<'de> Visitor<'de> for InitialTorqueVisitor {
            type Value = InitialTorque;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"gravity\", \"zero\", or an array of one torque per joint")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                InitialTorqueName::deserialize(de::value::StrDeserializer::<E>::new(v))
                    .map(InitialTorque::Named)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                Vec::<f64>::deserialize(SeqAccessDeserializer::new(seq)).map(InitialTorque::Values)
            }
        }
        deserializer.deserialize_any(InitialTorqueVisitor)
    }
}

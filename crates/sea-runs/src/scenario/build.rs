//! A [`Scenario`] becomes a [`SimulationBuilder`]: files resolved relative to the scenario,
//! the TOML sections turned into the builder's settings and the controller. Every setting
//! is checked here or by the builder, with the TOML key in the error.

#[cfg(feature = "rapier")]
use sea_sim::RapierOptions;
use sea_sim::{
    Actuation, Backend, BaseState, ContactLaw, InitialJointTorque, Obstacle, OpenLoop,
    PrescribedTorque, Rates, ScheduledCartesianCompliance, ScheduledJointCompliance, Signal,
    SimError, Simulation, SimulationBuilder,
};

use crate::scenario::schema::*;
use crate::scenario::Scenario;
use nalgebra::{DVector, UnitQuaternion, Vector3, Vector6};
use sea_control::{
    AccelerationSource, CartesianCompliance, CartesianComplianceConfig, ControlCycle, DampedSeaDob,
    DampedSeaDobGains, EstimatorConfig, GravityCompensation, IdealTorqueSource, JointCompliance,
    JointComplianceConfig, LinkMotionCompensation, OuterLoop, ReferenceStep, SeaPdDob,
    SeaPdDobGains, StateEstimator, TorqueLoop, VelocitySource,
};
use sea_dynamics::{
    frame_placements, LoadOptions, Model, Placement, RootJoint, SeaJoints, SeaSpec, SeaSpecError,
    Workspace,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

impl ContactSection {
    /// The keys that are present, with their values (for the inapplicable-key checks).
    fn present(&self) -> Vec<&'static str> {
        let mut keys = Vec::new();
        for (key, present) in [
            ("penetration_bound", self.penetration_bound.is_some()),
            ("friction", self.friction.is_some()),
            ("stiffness", self.stiffness.is_some()),
            ("damping", self.damping.is_some()),
            ("stiction_speed", self.stiction_speed.is_some()),
            ("mesh_search_path", self.mesh_search_path.is_some()),
        ] {
            if present {
                keys.push(key);
            }
        }
        keys
    }

    /// Refuses a key that is present but does not apply, whatever its value: any key
    /// without obstacles (nothing to touch), and a compliant-law key (`stiffness`,
    /// `damping`, `stiction_speed`) with the rapier backend, whose contacts are rigid
    /// constraints.
    fn check_applies(&self, backend: BackendKind, obstacles: usize) -> Result<(), SimError> {
        let present = self.present();
        if obstacles == 0 {
            if let Some(key) = present.first() {
                return Err(invalid(
                    &format!("contact.{key}"),
                    "applies only to a scenario with [[obstacles]] (this one has none)",
                ));
            }
        }
        if backend == BackendKind::Rapier {
            if let Some(key) = present
                .iter()
                .find(|k| ["stiffness", "damping", "stiction_speed"].contains(k))
            {
                return Err(invalid(
                    &format!("contact.{key}"),
                    "applies to backend = \"reduced\" (compliant contacts); the rapier \
                     backend's contacts are rigid constraints",
                ));
            }
        }
        Ok(())
    }

    /// The reduced backend's contact law: the keys given, the defaults of [`ContactLaw`]
    /// for the others; checked.
    fn law(&self) -> Result<ContactLaw, SimError> {
        let d = ContactLaw::default();
        let law = ContactLaw {
            stiffness: self.stiffness.unwrap_or(d.stiffness),
            damping: self.damping.unwrap_or(d.damping),
            friction: self.friction.unwrap_or(d.friction),
            stiction_speed: self.stiction_speed.unwrap_or(d.stiction_speed),
            penetration_bound: self.penetration_bound.unwrap_or(d.penetration_bound),
        };
        law.check()?;
        Ok(law)
    }
}

impl RobotSection {
    /// The SEA spec with this section's edits (`friction_scale`, `damping_scale`,
    /// `damping_per_stiffness`), each a checked edit of [`SeaJoints`].
    fn edit_sea(&self, mut sea: SeaJoints) -> Result<SeaJoints, SimError> {
        fn spec(key: &'static str) -> impl Fn(SeaSpecError) -> SimError {
            move |e| invalid(&format!("robot.{key}"), e.to_string())
        }
        if self.damping_scale.is_some() && self.damping_per_stiffness.is_some() {
            return Err(invalid(
                "robot.damping_per_stiffness",
                "sets D_j outright, so it cannot be combined with robot.damping_scale",
            ));
        }
        if let Some(f) = self.friction_scale {
            sea = sea
                .with_friction_scaled(f)
                .map_err(spec("friction_scale"))?;
        }
        if let Some(f) = self.damping_scale {
            sea = sea.with_damping_scaled(f).map_err(spec("damping_scale"))?;
        }
        if let Some(s) = self.damping_per_stiffness {
            sea = sea
                .with_damping_per_stiffness(s)
                .map_err(spec("damping_per_stiffness"))?;
        }
        Ok(sea)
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

impl From<GravityChoice> for GravityCompensation {
    fn from(choice: GravityChoice) -> Self {
        match choice {
            GravityChoice::Off => GravityCompensation::Off,
            GravityChoice::Target => GravityCompensation::AtTarget,
            GravityChoice::Measured => GravityCompensation::AtMeasured,
        }
    }
}

impl From<CompensationChoice> for LinkMotionCompensation {
    fn from(choice: CompensationChoice) -> Self {
        match choice {
            CompensationChoice::Off => LinkMotionCompensation::Off,
            CompensationChoice::Numeric => LinkMotionCompensation::Numeric,
            CompensationChoice::Model => LinkMotionCompensation::Model,
        }
    }
}

impl EstimatorSection {
    /// The estimator settings this section describes (absent velocity cut-off: the
    /// estimator's default); `velocity_cutoff_hz` with measured velocities is an error.
    pub fn config(&self) -> Result<EstimatorConfig, SimError> {
        Ok(EstimatorConfig {
            velocity: match (self.velocity, self.velocity_cutoff_hz) {
                (VelocityChoice::Measured, Some(_)) => {
                    return Err(invalid(
                        "control.estimator.velocity_cutoff_hz",
                        "applies only to velocity = \"differentiate\"",
                    ))
                }
                (VelocityChoice::Measured, None) => VelocitySource::Measured,
                (VelocityChoice::Differentiate, cutoff) => VelocitySource::Differentiate {
                    cutoff_hz: cutoff.or(match EstimatorConfig::default().velocity {
                        VelocitySource::Differentiate { cutoff_hz } => cutoff_hz,
                        VelocitySource::Measured => None,
                    }),
                },
            },
            acceleration_cutoff_hz: self.acceleration_cutoff_hz,
            jerk_cutoff_hz: self.jerk_cutoff_hz,
            torque_rate_cutoff_hz: self.torque_rate_cutoff_hz,
        })
    }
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
/// the critically damped filter of time constant T, none drops the impulse (31)
/// (docs/paper.md#a-step-of-the-target).
fn reference_step(step_filter: Option<f64>) -> ReferenceStep {
    match step_filter {
        None => ReferenceStep::Ignore,
        Some(time_constant) => ReferenceStep::Filter { time_constant },
    }
}

fn invalid(field: &str, reason: impl Into<String>) -> SimError {
    SimError::InvalidConfig {
        field: field.to_string(),
        reason: reason.into(),
    }
}

impl PerJoint {
    /// One value per joint of an `n`-joint robot; the error names `field`.
    pub fn expand(&self, field: &str, n: usize) -> Result<DVector<f64>, SimError> {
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
    /// One checked signal per joint of an `n`-joint robot; the error names `field`.
    pub fn expand(&self, field: &str, n: usize) -> Result<Vec<Signal>, SimError> {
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
    /// The floating base's initial state of `[initial]` (`None` for a fixed base); an
    /// error naming the key for a non-finite value, or for base keys with a fixed base.
    fn initial_base(&self) -> Result<Option<BaseState>, SimError> {
        let i = &self.initial;
        let keys = [
            ("initial.base_position", i.base_position),
            ("initial.base_rpy", i.base_rpy),
            ("initial.base_velocity", i.base_velocity),
            ("initial.base_angular_velocity", i.base_angular_velocity),
        ];
        for (key, value) in keys {
            match value {
                Some(_) if self.robot.base == BaseKind::Fixed => {
                    return Err(invalid(
                        key,
                        "applies only to a floating base ([robot] base = \"floating\")",
                    ))
                }
                Some(v) if !v.iter().all(|x| x.is_finite()) => {
                    return Err(invalid(key, format!("must be finite, got {v:?}")))
                }
                _ => {}
            }
        }
        if self.robot.base == BaseKind::Fixed {
            return Ok(None);
        }
        let vector = |v: Option<[f64; 3]>| Vector3::from(v.unwrap_or_default());
        let [roll, pitch, yaw] = i.base_rpy.unwrap_or_default();
        Ok(Some(BaseState {
            position: vector(i.base_position),
            orientation: UnitQuaternion::from_euler_angles(roll, pitch, yaw),
            linear_velocity: vector(i.base_velocity),
            angular_velocity: vector(i.base_angular_velocity),
        }))
    }

    /// Builds the simulation (relative paths from [`Scenario::directory`]).
    pub fn build(&self) -> Result<Simulation, SimError> {
        self.builder()?.build()
    }

    /// [`Scenario::build`], with `edit` applied to the resolved SEA spec first, e.g. a
    /// checked edit such as [`SeaJoints::with_friction_scaled`] for a sensitivity study
    /// without another spec file.
    pub fn build_with(
        &self,
        edit: impl FnOnce(SeaJoints) -> Result<SeaJoints, SeaSpecError>,
    ) -> Result<Simulation, SimError> {
        self.builder_with(edit)?.build()
    }

    /// The [`SimulationBuilder`] this scenario describes, to change further in code before
    /// [`SimulationBuilder::build`].
    pub fn builder(&self) -> Result<SimulationBuilder, SimError> {
        self.builder_with(Ok)
    }

    /// [`Scenario::builder`] with `edit` applied to the resolved SEA spec first.
    pub fn builder_with(
        &self,
        edit: impl FnOnce(SeaJoints) -> Result<SeaJoints, SeaSpecError>,
    ) -> Result<SimulationBuilder, SimError> {
        let base = self.directory.as_path();
        let load = |root| -> Result<Arc<Model>, SimError> {
            let options = LoadOptions::default().with_root(root);
            let mut model = Model::from_urdf_file_with(base.join(&self.robot.urdf), options)?;
            if let Some(g) = self.robot.gravity {
                if !g.iter().all(|x| x.is_finite()) {
                    return Err(invalid(
                        "robot.gravity",
                        format!("must be finite, got {g:?}"),
                    ));
                }
                model = model.with_gravity(g.into());
            }
            Ok(Arc::new(model))
        };
        // The controllers' model has the base held: with a floating base its g(q) is the
        // limbs' weight with the trunk fixed (what joint-space laws compensate).
        let control_model = load(RootJoint::Fixed)?;
        let model = match self.robot.base {
            BaseKind::Fixed => control_model.clone(),
            BaseKind::Floating => load(RootJoint::FreeFlyer)?,
        };
        let initial_base = self.initial_base()?;
        let names: Vec<&str> = model.joint_names().collect();
        let n = names.len();
        let sea = self
            .robot
            .edit_sea(SeaSpec::from_file(&base.join(&self.robot.sea))?.resolve(&names)?)?;
        let sea = edit(sea)?;
        if let Some(stability) = &self.stability {
            stability
                .check()
                .map_err(|reason| invalid("stability", reason))?;
        }
        let rates = Rates {
            control_hz: self.rates.control_hz,
            physics_hz: self.rates.physics_hz,
        };
        rates.substeps()?;
        let (controller, actuation) = self.controller(&control_model, &sea, rates)?;
        self.contact
            .check_applies(self.backend, self.obstacles.len())?;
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
            .flatten()
            .map(|p| base.join(p))
            .chain(urdf_dir)
            .collect();
        let law = self.contact.law()?;
        let backend = match self.backend {
            BackendKind::Reduced => Backend::Reduced(law),
            #[cfg(feature = "rapier")]
            BackendKind::Rapier => Backend::Rapier(RapierOptions {
                penetration_bound: law.penetration_bound,
                contact_friction: law.friction,
                ..RapierOptions::default()
            }),
            #[cfg(not(feature = "rapier"))]
            BackendKind::Rapier => {
                return Err(invalid(
                    "backend",
                    "\"rapier\" needs sea-sim's `rapier` feature, which this build leaves out",
                ))
            }
        };
        let q0 = vector_or_zeros("initial.q", &self.initial.q, n)?;
        let qd0 = vector_or_zeros("initial.qd", &self.initial.qd, n)?;
        let joint_torque = match &self.initial.joint_torque {
            InitialTorque::Named(InitialTorqueName::Zero) => InitialJointTorque::Zero,
            InitialTorque::Values(v) => InitialJointTorque::Values(vector_or_zeros(
                "initial.joint_torque",
                &Some(v.clone()),
                n,
            )?),
            InitialTorque::Named(InitialTorqueName::Gravity) | InitialTorque::Default => {
                InitialJointTorque::Gravity
            }
        };
        let mut builder = Simulation::builder(model, sea)
            .backend(backend)
            .obstacles(obstacles)
            .mesh_search_path(mesh_search_path)
            .rates(rates)
            .sensors(self.sensors.clone())
            .actuation(actuation)
            .initial_state(q0, qd0)
            .initial_joint_torque(joint_torque)
            .duration(self.duration)
            .divergence_speed(self.divergence_speed);
        if let Some(state) = initial_base {
            builder = builder.initial_base(state);
        }
        builder = match controller {
            ScenarioController::Open(c) => builder.controller(c),
            ScenarioController::Closed(c) => builder.controller(c),
        };
        if let Some(d) = &self.disturbance {
            builder = builder.disturbance(d.expand("disturbance", n)?);
        }
        if let Some(v) = self.friction_regularization {
            builder = builder.friction_regularization(v);
        }
        if let Some(integrator) = self.integrator {
            builder = builder.integrator(integrator);
        }
        Ok(builder)
    }

    fn controller(
        &self,
        model: &Arc<Model>,
        sea: &SeaJoints,
        rates: Rates,
    ) -> Result<(ScenarioController, Actuation), SimError> {
        let n = model.nv();
        let period = 1.0 / rates.control_hz;
        let control = |e: sea_control::ControlError| SimError::Control {
            time: 0.0,
            source: e,
        };
        match &self.control {
            ControlSection::OpenLoop { motor_torque } => Ok((
                ScenarioController::Open(OpenLoop::new(
                    motor_torque.expand("control.motor_torque", n)?,
                )?),
                Actuation::Sea,
            )),
            ControlSection::ClosedLoop {
                estimator,
                outer_loop,
                torque_loop,
            } => {
                let config = estimator.config()?;
                // The model-based q̈ (a forward-dynamics pass every cycle) only for the stages
                // that read it.
                let model_acceleration = match outer_loop.as_ref() {
                    OuterLoopSection::JointCompliance { acceleration, .. }
                    | OuterLoopSection::CartesianCompliance { acceleration, .. } => {
                        *acceleration == AccelerationChoice::Model
                    }
                    OuterLoopSection::TorqueReference { .. } => false,
                } || matches!(
                    torque_loop,
                    TorqueLoopSection::DampedDob {
                        compensation: CompensationChoice::Model,
                        ..
                    } | TorqueLoopSection::SeaPdDob {
                        compensation: CompensationChoice::Model,
                        ..
                    }
                );
                let estimator = if model_acceleration {
                    StateEstimator::with_model(model.clone(), config)
                } else {
                    StateEstimator::new(model.joint_names().map(String::from).collect(), config)
                }
                .map_err(control)?;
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
                                gravity: (*gravity).into(),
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
                                (*c).into(),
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
                                (*c).into(),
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
                    ScenarioController::Closed(Box::new(ControlCycle::new(
                        estimator, outer, torque,
                    ))),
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

/// The two kinds of controller a scenario file describes.
enum ScenarioController {
    Open(OpenLoop),
    Closed(Box<ControlCycle<Box<dyn OuterLoop + Send>, Box<dyn TorqueLoop + Send>>>),
}

//! The quadruped example (`cargo run --release --example quadruped_landing -- --out DIR`):
//! ANYmal C (`robots/published/anymal_c`, 52.13 kg, a free-flying base on the reduced
//! backend) on SEAs in its 12 joints (`robots/anymal_c`), held in a standing posture by
//! joint compliance (31) with the standing robot's gravity compensation, is dropped from
//! [`DROP_HEIGHT`] onto the ground (compliant contacts of the foot spheres). The landing
//! is the impact of the paper's section III-B on every leg at once: q̈ is large, and the
//! standard SEA's torque loop feeds it back. Three cases that differ only in the actuator
//! and its torque loop:
//!
//! - `"damped"`: the damped SEA (`sea_damped.toml`, D_j = 0.2 s · K_j) under the DOB loop
//!   (20) corrected, (21), Table II's L_nom = 10, L_dob = 1000;
//! - `"sea"`: the standard SEA (`sea_standard.toml`, D_j = 0) under PD+DOB (29)–(30),
//!   L_nom,v = 10, L_nom,p = 25 and **the same** L_dob;
//! - `"ideal"`: the ideal torque source τ_j ≡ τ_d.
//!
//! Gravity compensation of a standing robot: the g(q_d) of (31) for a fixed base would
//! hold the legs' own weight only. Standing, the joints carry the trunk through the feet:
//! with the feet's contact points' Jacobian J_c (3 per foot × nv) the static balance is
//! g(q) = Sᵀ τ + J_cᵀ λ; its base rows g_b = J_c,bᵀ λ fix the contact forces λ (the
//! least-norm solution of these 6 equations in 12 unknowns), and the joint rows give the
//! stance torque τ_g = g_j − J_c,jᵀ λ ([`standing_torque`]), which replaces g in (31):
//! τ_d = K_d (q_d − q) − D_d q̇ + τ_g ([`StandingCompliance`]). The robot starts at rest
//! in the air in the posture where this τ_d is zero, q(0) = q_d + K_d⁻¹ τ_g (what it
//! settles to in free fall), springs undeflected, so the fall adds no transient of its own.

use crate::harness::{
    case_metrics, case_run, report_table, run_cases, Actuator, CaseRun, Prepared,
    SEA_NOMINAL_POSITION, SEA_NOMINAL_VELOCITY,
};
pub use crate::harness::{Case, CaseMetrics, CommonMetrics};
use nalgebra::{DMatrix, DVector, UnitQuaternion, Vector3};
use sea_control::{
    ControlCycle, ControlError, DampedSeaDob, DampedSeaDobGains, EstimatorConfig,
    GravityCompensation, IdealTorqueSource, JointCompliance, JointComplianceConfig, JointState,
    LinkMotionCompensation, OuterLoop, ReferenceStep, SeaPdDob, SeaPdDobGains, StateEstimator,
    TorqueLoop, TorqueReference,
};
use sea_dynamics::{
    frame_jacobian, gravity, JacobianFrame, LoadOptions, Model, SeaJoints, SeaSpec, Workspace,
};
use sea_runs::{rms_difference, OutputDir, Stability};
use sea_sim::{
    Actuation, BaseState, ContactLaw, InitialJointTorque, Obstacle, Rates, SensorConfig, Simulation,
};
use std::collections::BTreeMap;
use std::error::Error;
use std::path::Path;
use std::sync::Arc;

/// The robot, relative to the repository's root.
pub const URDF: &str = "robots/published/anymal_c/anymal_c.urdf";
/// The damped SEA spec (the `"damped"` and `"ideal"` cases; the ideal one reads only its
/// torque limits).
pub const DAMPED_SEA: &str = "robots/anymal_c/sea_damped.toml";
/// The standard SEA spec (`"sea"`).
pub const STANDARD_SEA: &str = "robots/anymal_c/sea_standard.toml";
/// The feet's frames; each foot touches with a sphere of [`FOOT_RADIUS`] whose centre is
/// [`FOOT_SPHERE_HEIGHT`] above the frame on its z axis (the URDF's `<collision>`).
pub const FEET: [&str; 4] = ["LF_FOOT", "LH_FOOT", "RF_FOOT", "RH_FOOT"];
/// The links the feet belong to (the shanks, to which the feet are fixed).
pub const FOOT_LINKS: [&str; 4] = ["LF_SHANK", "LH_SHANK", "RF_SHANK", "RH_SHANK"];
/// Radius of the foot spheres \[m\] (URDF).
pub const FOOT_RADIUS: f64 = 0.03;
/// Height of the foot spheres' centres above the foot frames \[m\] (URDF).
pub const FOOT_SPHERE_HEIGHT: f64 = 0.0225;
/// The standing posture q_d in the model's joint order (the URDF's: LF, RF, LH, RH, and
/// HAA, HFE, KFE in each): hips 0, front thighs +0.4 rad and knees −0.8 rad, hind thighs
/// −0.4 rad and knees +0.8 rad (knees towards the body's centre). [`run`] checks the order
/// against the model's joint names.
pub const STANDING_POSE: [f64; 12] = [
    0.0, 0.4, -0.8, 0.0, 0.4, -0.8, 0.0, -0.4, 0.8, 0.0, -0.4, 0.8,
];
/// The joint names [`STANDING_POSE`] is written for, in its order.
pub const STANDING_POSE_JOINTS: [&str; 12] = [
    "LF_HAA", "LF_HFE", "LF_KFE", "RF_HAA", "RF_HFE", "RF_KFE", "LH_HAA", "LH_HFE", "LH_KFE",
    "RH_HAA", "RH_HFE", "RH_KFE",
];
/// Height of the lowest foot point above the ground at the start \[m\].
pub const DROP_HEIGHT: f64 = 0.15;
/// Simulated time \[s\]: the fall (0.175 s), the landing and the settling.
pub const DURATION: f64 = 2.0;
/// K_d of (31) [N·m/rad], every joint (assumed: holds the standing posture within
/// 0.1 rad under the stance torques).
pub const COMPLIANCE_STIFFNESS: f64 = 300.0;
/// D_d of (31) [N·m·s/rad], every joint (assumed).
pub const COMPLIANCE_DAMPING: f64 = 20.0;
/// L_nom of the damped-SEA loop (20)–(21), Table II.
pub const DAMPED_NOMINAL: f64 = 10.0;
/// L_dob of both SEA loops, Table II.
pub const OBSERVER: f64 = 1000.0;
/// "stable" ([`sea_runs::is_stable`]): completed, every state and joint torque finite and
/// below 10⁴, and over the last 0.25 s no motor at its limit in more than 5 % of the cycles
/// and every joint slower than 0.1 rad/s RMS (standing again: the ideal and damped cases
/// end at 0.010 and 0.003 rad/s in their slowest-settling joint, a collapsed or chattering
/// robot moves at several rad/s).
pub const REST: Stability = Stability {
    window: 0.25,
    settled_speed: 0.1,
    bound: 1e4,
    saturated_share: 0.05,
};

/// τ_d = K_d (q_d − q) − D_d q̇ + τ_g: joint compliance (31) whose gravity term is the
/// standing robot's stance torque τ_g ([`standing_torque`], constant), not the fixed-base
/// g(q_d).
#[derive(Clone, Debug)]
pub struct StandingCompliance {
    compliance: JointCompliance,
    stance: DVector<f64>,
    reference: TorqueReference,
}

impl StandingCompliance {
    /// (31) on `model`'s joints (a fixed-base model: its g is not used) with K_d, D_d per
    /// joint, holding `target` against the stance torque `stance`.
    pub fn new(
        model: Arc<Model>,
        stiffness: DVector<f64>,
        damping: DVector<f64>,
        target: DVector<f64>,
        stance: DVector<f64>,
    ) -> Result<Self, ControlError> {
        let n = target.len();
        let config = JointComplianceConfig {
            stiffness,
            damping,
            gravity: GravityCompensation::Off,
            step: ReferenceStep::Ignore,
            acceleration: sea_control::AccelerationSource::Numeric,
        };
        if stance.len() != n {
            return Err(ControlError::Dimension {
                what: "stance torque",
                expected: n,
                got: stance.len(),
            });
        }
        if let Some(k) = stance.iter().position(|x| !x.is_finite()) {
            return Err(ControlError::NotFinite {
                signal: "stance torque",
                joint: model.joint_names().nth(k).unwrap_or_default().to_string(),
                value: stance[k],
            });
        }
        Ok(Self {
            compliance: JointCompliance::new(model, config, target)?,
            stance,
            reference: TorqueReference::zeros(n),
        })
    }
}

impl OuterLoop for StandingCompliance {
    fn desired_torque(&mut self, state: &JointState) -> Result<&TorqueReference, ControlError> {
        let r = self.compliance.desired_torque(state)?;
        self.reference.torque.copy_from(&r.torque);
        self.reference.torque += &self.stance;
        self.reference.torque_rate.copy_from(&r.torque_rate);
        self.reference
            .torque_acceleration
            .copy_from(&r.torque_acceleration);
        Ok(&self.reference)
    }

    fn reset(&mut self) {
        self.compliance.reset();
    }
}

/// A foot's frame index and the world point where it touches.
type FootPoint = (usize, Vector3<f64>);

/// The stance torque τ_g and the contact forces (world, per foot) it assumes.
type Stance = (DVector<f64>, Vec<Vector3<f64>>);

/// The world points where the feet touch a flat ground below them at configuration `q`
/// (the foot spheres' lowest points).
fn contact_points(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
) -> Result<Vec<FootPoint>, Box<dyn Error>> {
    sea_dynamics::frame_placements(model, ws, q)?;
    FEET.iter()
        .map(|name| {
            let f = model
                .frame_index(name)
                .ok_or_else(|| format!("the robot has no frame '{name}'"))?;
            let frame = ws.frame_placement(f);
            let centre = frame.translation + frame.rotation * Vector3::z() * FOOT_SPHERE_HEIGHT;
            Ok((f, centre - Vector3::z() * FOOT_RADIUS))
        })
        .collect()
}

/// The stance torque of the free-flying `model` standing on its four feet at the whole
/// configuration `q` (module doc): λ the least-norm contact forces with J_c,bᵀ λ = g_b,
/// τ_g = g_j − J_c,jᵀ λ. Returns τ_g and the contact forces (world, per foot).
pub fn standing_torque(model: &Model, q: &DVector<f64>) -> Result<Stance, Box<dyn Error>> {
    if !model.is_floating() {
        return Err("the stance torque needs a free-flying base".into());
    }
    let (nv, n) = (model.nv(), model.joints().len());
    let mut ws = Workspace::new(model);
    let points = contact_points(model, &mut ws, q)?;
    // J_c: the translational Jacobian of each contact point, world frame
    let mut jc = DMatrix::zeros(3 * points.len(), nv);
    for (k, (frame, point)) in points.iter().enumerate() {
        let j =
            frame_jacobian(model, &mut ws, q, *frame, JacobianFrame::LocalWorldAligned)?.clone();
        let origin = ws.frame_placement(*frame).translation;
        let r = point - origin;
        for c in 0..nv {
            let linear = Vector3::new(j[(0, c)], j[(1, c)], j[(2, c)]);
            let angular = Vector3::new(j[(3, c)], j[(4, c)], j[(5, c)]);
            let v = linear + angular.cross(&r);
            jc.fixed_view_mut::<3, 1>(3 * k, c).copy_from(&v);
        }
    }
    let g = gravity(model, &mut ws, q)?.clone();
    let base_rows = jc.columns(0, nv - n).transpose(); // 6 × 12
    let lambda = base_rows
        .clone()
        .svd(true, true)
        .solve(&g.rows(0, nv - n), 1e-12)
        .map_err(|e| format!("stance forces: {e}"))?;
    let tau = g.rows(nv - n, n) - jc.columns(nv - n, n).transpose() * &lambda;
    let forces = (0..points.len())
        .map(|k| Vector3::new(lambda[3 * k], lambda[3 * k + 1], lambda[3 * k + 2]))
        .collect();
    Ok((tau, forces))
}

/// All three cases.
#[derive(Debug)]
pub struct LandingRun {
    /// In [`Case::ROBOTS`] order.
    pub cases: Vec<CaseRun>,
    /// The stance torque τ_g [N·m] and the contact forces' vertical parts it assumes \[N\].
    pub stance_torque: DVector<f64>,
    /// See `stance_torque`.
    pub stance_forces: Vec<f64>,
    /// The robot's weight m g \[N\].
    pub weight: f64,
    /// Wall-clock time of the three runs \[s\].
    pub wall_time_s: f64,
}

/// The SEA spec file `file` (relative to `root`) for `model`'s joints.
fn sea_joints(root: &Path, file: &str, model: &Model) -> Result<SeaJoints, Box<dyn Error>> {
    let names: Vec<&str> = model.joint_names().collect();
    Ok(SeaSpec::from_file(&root.join(file))?.resolve(&names)?)
}

/// The simulation of `case`: the robot at rest in the air, the outer loop, the case's
/// actuator and torque loop.
fn simulation(
    case: Case,
    root: &Path,
    model: &Arc<Model>,
    control_model: &Arc<Model>,
    stance: &DVector<f64>,
    start: (&DVector<f64>, f64),
) -> Result<Simulation, Box<dyn Error>> {
    let n = stance.len();
    let rates = Rates::default();
    let period = rates.control_period();
    let sea = sea_joints(
        root,
        if case.actuator() == Actuator::StandardSea {
            STANDARD_SEA
        } else {
            DAMPED_SEA
        },
        model,
    )?;
    let outer = StandingCompliance::new(
        control_model.clone(),
        DVector::from_element(n, COMPLIANCE_STIFFNESS),
        DVector::from_element(n, COMPLIANCE_DAMPING),
        DVector::from_row_slice(&STANDING_POSE),
        stance.clone(),
    )?;
    let names = model.joint_names().map(String::from).collect();
    let estimator = StateEstimator::new(names, EstimatorConfig::default())?;
    let all = |x: f64| DVector::from_element(n, x);
    let (torque, actuation): (Box<dyn TorqueLoop + Send>, Actuation) = match case.actuator() {
        Actuator::IdealTorqueSource => (
            Box::new(IdealTorqueSource::new(&sea)?),
            Actuation::IdealTorque,
        ),
        Actuator::StandardSea => (
            Box::new(SeaPdDob::new(
                &sea,
                SeaPdDobGains {
                    nominal_velocity: all(SEA_NOMINAL_VELOCITY),
                    nominal_position: all(SEA_NOMINAL_POSITION),
                    observer: all(OBSERVER),
                },
                LinkMotionCompensation::Numeric,
                period,
            )?),
            Actuation::Sea,
        ),
        Actuator::DampedSea => (
            Box::new(DampedSeaDob::new(
                &sea,
                DampedSeaDobGains {
                    nominal: all(DAMPED_NOMINAL),
                    observer: all(OBSERVER),
                },
                LinkMotionCompensation::Numeric,
                period,
            )?),
            Actuation::Sea,
        ),
    };
    let (q0, height) = start;
    let ground = Obstacle::Plane {
        name: "ground".into(),
        normal: Vector3::z(),
        offset: 0.0,
    };
    Ok(Simulation::builder(model.clone(), sea)
        .backend(sea_sim::Backend::Reduced(ContactLaw::default()))
        .obstacles(vec![ground])
        .rates(rates)
        .sensors(SensorConfig::default())
        .actuation(actuation)
        .initial_state(q0.clone(), DVector::zeros(n))
        .initial_base(BaseState::at_rest(
            Vector3::new(0.0, 0.0, height),
            UnitQuaternion::identity(),
        ))
        .initial_joint_torque(InitialJointTorque::Zero)
        .duration(DURATION)
        .controller(ControlCycle::new(estimator, outer, torque))
        .build()?)
}

/// Runs the three cases in parallel, the robot and specs read from the repository at
/// `root`; `progress(case, fraction)` is called from the runs' threads now and then.
pub fn run(
    root: &Path,
    progress: &(dyn Fn(Case, f64) + Sync),
) -> Result<LandingRun, Box<dyn Error>> {
    let urdf = root.join(URDF);
    let model = Arc::new(Model::from_urdf_file_with(&urdf, LoadOptions::floating())?);
    let control_model = Arc::new(Model::from_urdf_file(&urdf)?);
    let n = model.joints().len();
    let names: Vec<&str> = model.joint_names().collect();
    if names != STANDING_POSE_JOINTS {
        return Err(format!(
            "'{}': joints {names:?}, but the standing posture is written for {STANDING_POSE_JOINTS:?}",
            urdf.display()
        )
        .into());
    }
    let target = DVector::from_row_slice(&STANDING_POSE);
    let mut q = model.neutral_configuration();
    q.rows_mut(model.nq() - n, n).copy_from(&target);
    let (stance, forces) = standing_torque(&model, &q)?;
    // In the air the compliance balances τ_g alone: q(0) = q_d + K_d⁻¹ τ_g
    let q0 = &target + &stance / COMPLIANCE_STIFFNESS;
    q.rows_mut(model.nq() - n, n).copy_from(&q0);
    let mut ws = Workspace::new(&model);
    let lowest = contact_points(&model, &mut ws, &q)?
        .iter()
        .map(|(_, p)| p.z)
        .fold(f64::INFINITY, f64::min);
    let height = DROP_HEIGHT - lowest;
    let start = std::time::Instant::now();
    let prepared = Case::ROBOTS
        .iter()
        .map(|&case| {
            Ok(Prepared {
                case,
                title: format!("ANYmal C dropped {DROP_HEIGHT} m, {}", case.key()),
                simulation: simulation(case, root, &model, &control_model, &stance, (&q0, height))?,
                detail: (),
            })
        })
        .collect::<Result<Vec<_>, Box<dyn Error>>>()?;
    let cases = run_cases(prepared, progress)?
        .into_iter()
        .map(|(run, _)| run)
        .collect();
    let wall_time_s = start.elapsed().as_secs_f64();
    Ok(LandingRun {
        cases,
        stance_torque: stance,
        stance_forces: forces.iter().map(|f| f.z).collect(),
        weight: model.total_mass() * model.gravity().norm(),
        wall_time_s,
    })
}

/// One curve of an overlay figure: (legend label, time, values).
type Series<'a> = (&'a str, &'a [f64], &'a [f64]);

impl LandingRun {
    /// The case `case`.
    pub fn case(&self, case: Case) -> &CaseRun {
        case_run(&self.cases, case)
    }

    /// metrics.json's content: `{CASE: CaseMetrics}`, the deviation being the base
    /// height's (`base_height_rms_deviation_from_ideal` \[m\]).
    pub fn metrics(&self) -> BTreeMap<&'static str, CaseMetrics> {
        case_metrics(
            &self.cases,
            &REST,
            "base_height_rms_deviation_from_ideal",
            |c, ideal| {
                rms_difference(
                    (c.case.key(), &c.outcome.recording),
                    ("ideal", &ideal.outcome.recording),
                    &["base_position[z]"],
                )
                .ok()
            },
        )
    }

    /// Writes `metrics.json`, `report.md`, per case `CASE/run.csv` and its run figures
    /// (`torque_tracking.png`: τ_j and τ_d per joint, `contact_forces.png`: per foot, …),
    /// and the comparison figures `base_height.png` and `contact_force_FOOT.png` (one per
    /// foot, the three cases) into `out`.
    pub fn write(&self, out: &OutputDir) -> Result<(), Box<dyn Error>> {
        for c in &self.cases {
            let sub = c.case.key();
            out.write_csv(format!("{sub}/run.csv"), &c.outcome.recording)?;
            sea_runs::figures::write_run_figures(&c.outcome.recording, &c.title, &out.file(sub)?)?;
        }
        let series = |column: &str| -> Result<Vec<Series<'_>>, Box<dyn Error>> {
            self.cases
                .iter()
                .map(|c| {
                    let r = &c.outcome.recording;
                    Ok((c.case.key(), r.time(), r.column(column)?))
                })
                .collect()
        };
        sea_runs::figures::overlay(
            &out.file("base_height.png")?,
            &format!("base height, ANYmal C dropped {DROP_HEIGHT} m"),
            "z [m]",
            &series("base_position[z]")?,
        )?;
        for (foot, link) in FEET.iter().zip(FOOT_LINKS) {
            sea_runs::figures::overlay(
                &out.file(format!("contact_force_{foot}.png"))?,
                &format!("contact force on {foot}"),
                "|F| [N]",
                &series(&format!("contact_force[{link}]"))?,
            )?;
        }
        let metrics = self.metrics();
        out.write_json("metrics.json", &metrics)?;
        out.write("report.md", self.report(&metrics).as_bytes())?;
        Ok(())
    }

    /// report.md: the set-up, the metrics table and the errors of runs that stopped.
    fn report(&self, metrics: &BTreeMap<&'static str, CaseMetrics>) -> String {
        let rates = Rates::default();
        let stance: Vec<String> = self
            .stance_torque
            .iter()
            .map(|t| format!("{t:.2}"))
            .collect();
        let forces: Vec<String> = self
            .stance_forces
            .iter()
            .map(|f| format!("{f:.1}"))
            .collect();
        let mut s = format!(
            "# ANYmal C dropped {DROP_HEIGHT} m onto the ground\n\n\
             ANYmal C (robots/published/anymal_c, a free-flying base on the reduced backend, \
             compliant ground contacts) on SEAs (robots/anymal_c) under joint compliance (31), \
             K_d = {COMPLIANCE_STIFFNESS} N·m/rad, D_d = {COMPLIANCE_DAMPING} N·m·s/rad, whose \
             gravity term is the standing robot's stance torque τ_g = [{}] N·m (the feet \
             carrying [{}] N of the weight m g = {:.1} N). Dropped with its lowest foot \
             {DROP_HEIGHT} m above the ground. Duration {DURATION} s, control {} Hz, physics \
             {} Hz. Cases: `ideal` (τ_j ≡ τ_d), `sea` (standard SEA, D_j = 0, PD+DOB \
             (29)–(30), L_nom,v = {SEA_NOMINAL_VELOCITY}, L_nom,p = {SEA_NOMINAL_POSITION}), \
             `damped` (damped SEA, DOB (20)–(21), L_nom = {DAMPED_NOMINAL}); both SEA cases at \
             L_dob = {OBSERVER}. Wall time of the three runs (parallel): {:.1} s.\n\n",
            stance.join(", "),
            forces.join(", "),
            self.weight,
            rates.control_hz,
            rates.physics_hz,
            self.wall_time_s,
        );
        s += &report_table(
            "base height RMS deviation from ideal [m]",
            metrics,
            &REST,
            &self.cases,
        );
        s += "\nFigures: `base_height.png`, `contact_force_FOOT.png` per foot; per case \
              `CASE/torque_tracking.png` (τ_j and τ_d per joint), `CASE/motor_torque.png`, \
              `CASE/joint_positions.png`, `CASE/contact_forces.png`. Data: `CASE/run.csv` \
              (base pose and twist in the `base_*` columns).\n";
        s
    }
}

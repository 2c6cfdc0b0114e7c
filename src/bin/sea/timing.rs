//! Timing of the algorithms the way `shared/tools/pinocchio-bench/bench.cpp` times
//! Pinocchio's, so that the two can be compared in one run: 64 pseudo-random states with
//! every entry in [−1, 1], cycled; 25 batches of `iters` calls; the median batch's mean
//! time per call, in nanoseconds.
//!
//! The same harness times one whole control cycle ([`time_control_cycle`]: estimator,
//! an outer loop ([`BenchOuterLoop`]), damped-SEA torque loop), the `control_cycle*_ns`
//! keys, and one physics step of the SEA plant ([`time_plant_step`]), the `sim_step_*_ns`
//! keys.
//!
//! Timings are measurements on a shared machine: compare them only as ratios to a
//! reference measured in the same run (`sea bench --pinocchio`).

use nalgebra::{DVector, Vector6};
use rand::{rngs::SmallRng, Rng, SeedableRng};
use sea_control::{
    AccelerationSource, CartesianCompliance, CartesianComplianceConfig, ControlCycle, ControlError,
    DampedSeaDob, DampedSeaDobGains, EstimatorConfig, GravityCompensation, JointCompliance,
    JointComplianceConfig, LinkMotionCompensation, Measurement, OuterLoop, ReferenceStep,
    StateEstimator,
};
use sea_dynamics::{self as dynamics, FrameKind, Model, SeaJoints, SeaSpec, Workspace};
use serde::Serialize;
use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

/// Number of distinct states cycled through.
pub const STATES: usize = 64;
/// Number of timed batches; the median is reported.
pub const BATCHES: usize = 25;

/// Median over [`BATCHES`] batches of the mean time per call of `f(i)`, i = 0..iters, in ns.
pub fn median_ns(iters: usize, mut f: impl FnMut(usize)) -> f64 {
    let iters = iters.max(1);
    let mut batches = [0.0; BATCHES];
    for batch in batches.iter_mut() {
        let start = Instant::now();
        for i in 0..iters {
            f(i);
        }
        *batch = start.elapsed().as_secs_f64() * 1e9 / iters as f64;
    }
    batches.sort_by(f64::total_cmp);
    batches[BATCHES / 2]
}

/// [`STATES`] random vectors of length `n`, entries uniform in [−1, 1], from a fixed seed.
pub fn random_states(n: usize, seed: u64) -> Vec<DVector<f64>> {
    let mut rng = SmallRng::seed_from_u64(seed);
    (0..STATES)
        .map(|_| DVector::from_fn(n, |_, _| rng.random_range(-1.0..=1.0)))
        .collect()
}

/// Median ns per call of each rigid-body algorithm (the keys of `sea bench`).
#[derive(Clone, Debug, Serialize)]
pub struct DynamicsTimings {
    pub rnea_ns: f64,
    pub crba_ns: f64,
    pub gravity_ns: f64,
    pub nle_ns: f64,
    pub coriolis_ns: f64,
    pub aba_ns: f64,
    pub fk_ns: f64,
    pub jacobians_ns: f64,
}

/// Times every algorithm of `sea-dynamics` on `model`. With a free-flyer the base
/// quaternion of each random q is normalised (as Pinocchio's `randomConfiguration` draws a
/// unit one).
pub fn time_dynamics(model: &Model, iters: usize) -> DynamicsTimings {
    let n = model.nv();
    let mut qs = random_states(model.nq(), 1);
    for q in &mut qs {
        assert!(
            model.normalize_configuration(q),
            "random quaternions are not zero"
        );
    }
    let (vs, accs) = (random_states(n, 2), random_states(n, 3));
    let mut ws = Workspace::new(model);
    let mut sink = 0.0;
    let mut run = |f: &mut dyn FnMut(&mut Workspace, usize) -> f64| {
        median_ns(iters, |i| sink += f(&mut ws, i % STATES))
    };
    let first = |v: &DVector<f64>| v.get(0).copied().unwrap_or(0.0);
    let timings = DynamicsTimings {
        rnea_ns: run(&mut |ws, k| {
            first(dynamics::rnea(model, ws, &qs[k], &vs[k], &accs[k]).unwrap())
        }),
        crba_ns: run(&mut |ws, k| {
            dynamics::mass_matrix(model, ws, &qs[k])
                .unwrap()
                .get(0)
                .copied()
                .unwrap_or(0.0)
        }),
        gravity_ns: run(&mut |ws, k| first(dynamics::gravity(model, ws, &qs[k]).unwrap())),
        nle_ns: run(&mut |ws, k| {
            first(dynamics::nonlinear_effects(model, ws, &qs[k], &vs[k]).unwrap())
        }),
        coriolis_ns: run(&mut |ws, k| {
            dynamics::coriolis_matrix(model, ws, &qs[k], &vs[k])
                .unwrap()
                .get(0)
                .copied()
                .unwrap_or(0.0)
        }),
        aba_ns: run(&mut |ws, k| {
            first(dynamics::forward_dynamics(model, ws, &qs[k], &vs[k], &accs[k]).unwrap())
        }),
        fk_ns: run(&mut |ws, k| {
            dynamics::forward_kinematics(model, ws, &qs[k]).unwrap();
            if n > 0 {
                ws.body_placement(0).translation.x
            } else {
                0.0
            }
        }),
        jacobians_ns: run(&mut |ws, k| {
            dynamics::joint_jacobians(model, ws, &qs[k])
                .unwrap()
                .get(0)
                .copied()
                .unwrap_or(0.0)
        }),
    };
    black_box(sink);
    timings
}

/// Control period of the timed control cycle, in seconds.
pub const CONTROL_PERIOD: f64 = 1e-3;

/// The SEA spec `sea bench` uses when none is given: [`dynamics::scaled_sea_spec`], the
/// torque limits of joints without an effort limit from g over the bench's [`STATES`]
/// configurations.
pub fn default_sea_spec(model: &Model) -> SeaSpec {
    dynamics::scaled_sea_spec(model, &random_states(model.nq(), 1))
        .expect("the states have the model's size")
}

/// `q` with every joint that has finite position limits clamped into them: the start pose
/// of a timed plant run, so that a random pose does not start deep in an end stop of the
/// default spec.
pub fn within_limits(model: &Model, mut q: DVector<f64>) -> DVector<f64> {
    for (x, joint) in q.iter_mut().zip(model.joints()) {
        let (lower, upper) = (joint.limits.lower, joint.limits.upper);
        if lower.is_finite() && upper.is_finite() && lower <= upper {
            *x = x.clamp(lower, upper);
        }
    }
    q
}

/// The frame the timed control cycle controls: the last link frame on the last body (the
/// end effector of a serial arm), else any frame on the last body.
pub fn control_frame(model: &Model) -> Option<&str> {
    let last = model.nv().checked_sub(1)?;
    let on_last = || model.frames().iter().filter(|f| f.body == Some(last));
    on_last()
        .rfind(|f| f.kind == FrameKind::Link)
        .or_else(|| on_last().next_back())
        .map(|f| f.name.as_str())
}

/// The outer loop of the timed control cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchOuterLoop {
    /// [`CartesianCompliance`] on [`control_frame`]: K_x = diag(1000 N/m, 50 N·m/rad),
    /// D_x = diag(40 N·s/m, 2 N·m·s/rad), g(q), numeric q̈, target held
    /// ([`ReferenceStep::Ignore`]) — one kinematic pass for τ_d and τ̇_d (the damped-SEA
    /// loop does not read τ̈_d). The `control_cycle_ns` key.
    Cartesian,
    /// [`Self::Cartesian`] with null-space damping D_n = 0.5 N·m·s/rad and a filtered
    /// target (T = 50 ms). The `control_cycle_null_space_ns` key.
    CartesianNullSpace,
    /// [`JointCompliance`] (31) with the Table II gains K_d = 100 N·m/rad, D_d = 20 N·m·s/rad
    /// on every joint, g(q_d), numeric q̈, target held: the outer loop of the 1-DOF rig's
    /// scenarios (examples/scenarios/collision_1dof_*.toml). The `control_cycle_joint_ns`
    /// key.
    Joint,
}

/// Median ns of one full control cycle at [`CONTROL_PERIOD`], [`ControlCycle::step`] of:
///
/// 1. [`StateEstimator::update`] from a [`Measurement`] (default [`EstimatorConfig`]:
///    θ̇, q̇, q̈, q⃛, τ̇_j by filtered differences; no model);
/// 2. the outer loop `outer` (see [`BenchOuterLoop`]);
/// 3. [`DampedSeaDob`] (Table II gains L_nom = 10, L_dob = 1000, numeric B q̈), which reads
///    τ_d and τ̇_d (so the Cartesian law skips τ̈_d).
///
/// The [`STATES`] measurements are one period of a smooth trajectory (so that the
/// differentiated signals stay realistic when cycled): q_k = q̄ + 0.02 sin(2πk/64 + j) rad
/// about a random q̄ (entries in [−1, 1]), τ_j = g(q_k), θ = q + K_j⁻¹ τ_j, sampled at
/// [`CONTROL_PERIOD`]; the target is q̄ (joint) or the frame's pose at q̄ (Cartesian).
/// Time advances every cycle. `None` for a model without joints. Fails if the spec has no
/// invertible D_j.
pub fn time_control_cycle(
    model: &Model,
    sea: &SeaJoints,
    iters: usize,
    outer: BenchOuterLoop,
) -> Result<Option<f64>, ControlError> {
    let Some(frame) = control_frame(model) else {
        return Ok(None);
    };
    let n = model.nv();
    let model = Arc::new(model.clone());
    let mut ws = Workspace::new(&model);
    let mean = random_states(n, 1).swap_remove(0);
    let stiffness_inverse = sea.stiffness_inverse()?;
    let mut measurements: Vec<Measurement> = (0..STATES)
        .map(|k| {
            let phase = |j: usize| 2.0 * std::f64::consts::PI * k as f64 / STATES as f64 + j as f64;
            let rate = 2.0 * std::f64::consts::PI / (STATES as f64 * CONTROL_PERIOD);
            let mut m = Measurement::zeros(n);
            m.link_position = DVector::from_fn(n, |j, _| mean[j] + 0.02 * phase(j).sin());
            m.link_velocity = DVector::from_fn(n, |j, _| 0.02 * rate * phase(j).cos());
            m.joint_torque
                .copy_from(dynamics::gravity(&model, &mut ws, &m.link_position).expect("sized"));
            m.motor_position = &m.link_position + &stiffness_inverse * &m.joint_torque;
            m.motor_velocity.copy_from(&m.link_velocity);
            m
        })
        .collect();
    dynamics::frame_placements(&model, &mut ws, &mean).expect("sized");
    let frame_index = model.frame_index(frame).expect("a frame of the model");
    let target = *ws.frame_placement(frame_index);
    let outer: Box<dyn OuterLoop> = match outer {
        BenchOuterLoop::Cartesian | BenchOuterLoop::CartesianNullSpace => {
            let mut config = CartesianComplianceConfig::diagonal(
                n,
                Vector6::new(1000.0, 1000.0, 1000.0, 50.0, 50.0, 50.0),
                Vector6::new(40.0, 40.0, 40.0, 2.0, 2.0, 2.0),
            );
            if outer == BenchOuterLoop::CartesianNullSpace {
                config.null_space_damping = DVector::from_element(n, 0.5);
                config.step = ReferenceStep::Filter {
                    time_constant: 0.05,
                };
            }
            Box::new(CartesianCompliance::new(
                model.clone(),
                frame,
                config,
                target,
            )?)
        }
        BenchOuterLoop::Joint => Box::new(JointCompliance::new(
            model.clone(),
            JointComplianceConfig {
                stiffness: DVector::from_element(n, 100.0),
                damping: DVector::from_element(n, 20.0),
                gravity: GravityCompensation::AtTarget,
                step: ReferenceStep::Ignore,
                acceleration: AccelerationSource::Numeric,
            },
            mean.clone(),
        )?),
    };
    let estimator = StateEstimator::new(
        model.joint_names().map(String::from).collect(),
        EstimatorConfig::default(),
    )?;
    let inner = DampedSeaDob::new(
        sea,
        DampedSeaDobGains::uniform(n, 10.0, 1000.0),
        LinkMotionCompensation::Numeric,
        CONTROL_PERIOD,
    )?;
    let mut controller = ControlCycle::new(estimator, outer, inner);
    let mut cycle = 0usize;
    let mut run = || -> Result<f64, ControlError> {
        cycle += 1;
        let m = &mut measurements[cycle % STATES];
        m.time = cycle as f64 * CONTROL_PERIOD;
        Ok(controller.step(m)?[0])
    };
    let mut sink = 0.0;
    for _ in 0..2 * STATES {
        sink += run()?;
    }
    let ns = median_ns(iters, |_| {
        sink += run().expect("the warm-up cycles succeeded")
    });
    black_box(sink);
    Ok(Some(ns))
}

/// Physics step of the simulator [s] (the default 10 kHz physics rate).
pub const PHYSICS_STEP: f64 = 1e-4;

/// The contact case of the `sim_step_*_contact_ns` keys: the robot at a fixed random pose
/// ([`random_states`], seed 7, [`within_limits`]), motor torques zero, above a table whose top is 5 cm below
/// the lowest point of its moving collision shapes: the robot falls onto the table and lies
/// on it. The MuJoCo reference (`tools/mujoco_reference.py --q0 --table-top`) builds the
/// same table under the same pose.
#[derive(Clone, Debug)]
pub struct ContactCase {
    /// The start pose.
    pub q0: DVector<f64>,
    /// Height of the table top [m].
    pub table_top: f64,
}

/// Depth of the table [`ContactCase::table`], and the half-width of its square top [m].
pub const TABLE_DEPTH: f64 = 1.0;
pub const TABLE_HALF_WIDTH: f64 = 2.0;

impl ContactCase {
    /// The case for `model`, `None` when no moving body has a collision shape.
    pub fn new(model: &Model) -> Result<Option<Self>, sea_sim::SimError> {
        let q0 = within_limits(model, random_states(model.nv(), 7).swap_remove(0));
        Ok(sea_sim::lowest_point(model, &q0, &[])?.map(|lowest| Self {
            q0,
            table_top: lowest - 0.05,
        }))
    }

    /// The table: a box of 4 × 4 × 1 m centred under the base.
    pub fn table(&self) -> sea_sim::Obstacle {
        sea_sim::Obstacle::Box {
            name: "table".into(),
            size: nalgebra::Vector3::new(
                2.0 * TABLE_HALF_WIDTH,
                2.0 * TABLE_HALF_WIDTH,
                TABLE_DEPTH,
            ),
            placement: dynamics::Placement::new(
                nalgebra::Matrix3::identity(),
                nalgebra::Vector3::new(0.0, 0.0, self.table_top - TABLE_DEPTH / 2.0),
            ),
        }
    }
}

/// A plant step timing: median ns, and the share of the timed steps with a contact.
#[derive(Clone, Copy, Debug)]
pub struct PlantTiming {
    pub ns: f64,
    pub contact_share: f64,
}

/// The link backend and time-stepping scheme of a timed plant step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantScheme {
    /// The reduced-coordinate backend with this integrator.
    Reduced(sea_sim::Integrator),
    /// The rapier3d backend (split Euler, its only scheme).
    Rapier,
}

/// Median ns of one physics step of the SEA plant (motor side, coupling, link side) by
/// `scheme` (the reduced-coordinate backend with an integrator, or rapier), without the
/// controller (add `control_cycle_ns / 10` for the controller amortized at the default
/// 1 kHz control and 10 kHz physics rates). The plant starts at rest at a random pose
/// ([`within_limits`]) with
/// the springs preloaded by g(q) and is driven by that preload plus a 1 Hz sine of 5 % of
/// each torque limit; the simulation runs on through all batches. With `contact`, it starts
/// at [`ContactCase::q0`] among [`ContactCase::table`] with zero motor torque (it falls onto
/// the table), the reduced backend with the default [`sea_sim::ContactLaw`].
pub fn time_plant_step(
    model: &Model,
    sea: &SeaJoints,
    iters: usize,
    scheme: PlantScheme,
    contact: Option<&ContactCase>,
) -> Result<PlantTiming, sea_sim::SimError> {
    use sea_sim::{
        Actuation, ContactLaw, LinkBackend, RapierLinks, RapierOptions, ReducedLinks, SeaPlant,
    };
    let n = model.nv();
    let model = Arc::new(model.clone());
    let obstacles: Vec<_> = contact.iter().map(|c| c.table()).collect();
    let links: Box<dyn LinkBackend + Send> = if scheme == PlantScheme::Rapier {
        let options = RapierOptions::default();
        Box::new(RapierLinks::with_obstacles(
            model.clone(),
            sea,
            &obstacles,
            options,
            &[],
        )?)
    } else {
        Box::new(ReducedLinks::with_obstacles(
            model.clone(),
            sea,
            &obstacles,
            ContactLaw::default(),
            &[],
        )?)
    };
    let mut plant = SeaPlant::new(sea.clone(), links, Actuation::Sea)?;
    if let PlantScheme::Reduced(integrator) = scheme {
        plant.set_integrator(integrator)?;
    }
    let q0 = match contact {
        Some(case) => case.q0.clone(),
        None => within_limits(&model, random_states(n, 1).swap_remove(0)),
    };
    let preload = dynamics::gravity(&model, &mut Workspace::new(&model), &q0)?.clone();
    let torques: Vec<DVector<f64>> = match contact {
        Some(_) => vec![DVector::zeros(n)],
        None => (0..STATES)
            .map(|k| {
                let s = (std::f64::consts::TAU * k as f64 / STATES as f64).sin();
                DVector::from_fn(n, |i, _| {
                    preload[i] + 0.05 * sea.motor_torque_limit()[i] * s
                })
            })
            .collect(),
    };
    plant.set_state(&q0, &DVector::zeros(n), &preload)?;
    timed_steps(&mut plant, iters, |i, _, out| {
        out.copy_from(&torques[(i / 100) % torques.len()])
    })
}

/// [`median_ns`] of `plant`'s physics step under the motor torques `command(i, plant, τ_m)`
/// writes for call `i` (into a buffer of the joints' size), and the share of the steps with
/// a contact; the first failed step is the error.
fn timed_steps<L: sea_sim::LinkBackend>(
    plant: &mut sea_sim::SeaPlant<L>,
    iters: usize,
    mut command: impl FnMut(usize, &sea_sim::SeaPlant<L>, &mut DVector<f64>),
) -> Result<PlantTiming, sea_sim::SimError> {
    let mut torque = DVector::zeros(plant.sea().dof());
    let mut failure = None;
    let (mut steps, mut touching) = (0usize, 0usize);
    let ns = median_ns(iters, |i| {
        if failure.is_none() {
            command(i, plant, &mut torque);
            match plant.step(&torque, None, PHYSICS_STEP) {
                Ok(()) => {
                    steps += 1;
                    touching += usize::from(!plant.links().contacts().is_empty());
                }
                Err(e) => failure = Some(e),
            }
        }
    });
    match failure {
        Some(e) => Err(e),
        None => Ok(PlantTiming {
            ns,
            contact_share: touching as f64 / steps.max(1) as f64,
        }),
    }
}

/// K_p of the [`MotorHold`] per unit K_j.
pub const HOLD_STIFFNESS_PER_SPRING: f64 = 5.0;
/// Simulated time of one settling round of [`StandingCase::settle`] [s].
pub const SETTLE_ROUND: f64 = 0.5;
/// Number of settling rounds of [`StandingCase::settle`].
pub const SETTLE_ROUNDS: usize = 3;
/// A stand is at rest when no joint moves faster than this [rad/s] and the base slower
/// than this in m/s and rad/s.
pub const REST_SPEED: f64 = 1e-3;

/// A PD on the motor side: τ_m = K_p (θ_d − θ) − K_v θ̇ per joint, K_p =
/// [`HOLD_STIFFNESS_PER_SPRING`] K_j, K_v = 2 √((K_p + K_j) B) (the motor critically
/// damped against a link held still; K_j and B the diagonal of the spec's). A PD on the
/// collocated motor is passive: with the springs it holds a posture at the series
/// stiffness K_p K_j / (K_p + K_j) and never drives the plant unstable.
#[derive(Clone, Debug)]
struct MotorHold {
    /// θ_d.
    target: DVector<f64>,
    /// K_p, K_v, and the springs' K_j.
    stiffness: DVector<f64>,
    damping: DVector<f64>,
    spring: DVector<f64>,
}

impl MotorHold {
    fn new(sea: &SeaJoints, target: DVector<f64>) -> Self {
        let spring = sea.stiffness().diagonal();
        let stiffness = &spring * HOLD_STIFFNESS_PER_SPRING;
        let damping = DVector::from_fn(spring.len(), |i, _| {
            2.0 * ((stiffness[i] + spring[i]) * sea.motor_inertia()[(i, i)]).sqrt()
        });
        Self {
            target,
            stiffness,
            damping,
            spring,
        }
    }

    /// The joints' stiffness of the hold in series with the springs, K_p K_j / (K_p + K_j).
    fn series_stiffness(&self) -> DVector<f64> {
        self.stiffness
            .zip_map(&self.spring, |kp, kj| kp * kj / (kp + kj))
    }

    /// τ_m for the motor state of `plant` into `out` (no allocation).
    fn command<L: sea_sim::LinkBackend>(
        &self,
        plant: &sea_sim::SeaPlant<L>,
        out: &mut DVector<f64>,
    ) {
        let (theta, theta_dot) = (plant.motor_position(), plant.motor_velocity());
        for i in 0..out.len() {
            out[i] =
                self.stiffness[i] * (self.target[i] - theta[i]) - self.damping[i] * theta_dot[i];
        }
    }
}

/// The settled state of a [`StandingCase`]: what the MuJoCo reference starts from.
#[derive(Clone, Debug, Serialize)]
pub struct Stand {
    /// Base position [m] and orientation (quaternion w, x, y, z).
    pub base_position: [f64; 3],
    pub base_quaternion_wxyz: [f64; 4],
    /// Per joint: its position q [rad], the torque τ_j it carries [N·m] and the stiffness
    /// kp that holds it [N·m/rad] (the hold's series stiffness, [`MotorHold`]).
    pub joints: serde_json::Map<String, serde_json::Value>,
    /// The most a joint moved away from the stance while settling [rad].
    #[serde(skip)]
    pub posture_error: f64,
    /// The links touching the ground at rest.
    #[serde(skip)]
    pub contacts: usize,
}

/// The case of `sim_step_floating_contact_ns`: a floating-base robot standing on a ground
/// plane z = 0 in the joint posture `stance` (the reduced backend with the default
/// [`sea_sim::ContactLaw`], the implicit-midpoint plant step, every URDF collision shape),
/// held by a [`MotorHold`] (computed every physics step, inside the timing).
pub struct StandingCase {
    plant: sea_sim::SeaPlant<sea_sim::ReducedLinks>,
    hold: MotorHold,
    /// The settled state.
    pub stand: Stand,
}

impl StandingCase {
    /// Puts the robot at rest with the base level, its lowest collision point on the ground
    /// and the springs undeflected, and lets it settle: [`SETTLE_ROUNDS`] rounds of
    /// [`SETTLE_ROUND`], after each the hold's target moved by the posture's sag (θ_d +=
    /// stance − q), so that it ends standing in `stance` up to the last round's sag. An
    /// error if the robot has no collision shape or is not at rest at the end
    /// ([`REST_SPEED`]).
    pub fn settle(
        model: &Model,
        sea: &SeaJoints,
        stance: &DVector<f64>,
    ) -> Result<Self, sea_sim::SimError> {
        use sea_sim::{Actuation, BaseState, ContactLaw, LinkBackend, Obstacle, ReducedLinks};
        let model = Arc::new(model.clone());
        let n = model.joints().len();
        let invalid = |reason: String| sea_sim::SimError::InvalidConfig {
            field: "stance".into(),
            reason,
        };
        if stance.len() != n || !stance.iter().all(|x| x.is_finite()) {
            return Err(invalid(format!(
                "needs {n} finite joint positions, got {:?}",
                stance.as_slice()
            )));
        }
        let mut q = model.neutral_configuration();
        q.rows_mut(model.nq() - n, n).copy_from(stance);
        let lowest = sea_sim::lowest_point(&model, &q, &[])?
            .ok_or_else(|| invalid("no moving body has a collision shape to stand on".into()))?;
        let ground = Obstacle::Plane {
            name: "ground".into(),
            normal: nalgebra::Vector3::z(),
            offset: 0.0,
        };
        let mut links = ReducedLinks::with_obstacles(
            model.clone(),
            sea,
            &[ground],
            ContactLaw::default(),
            &[],
        )?;
        links.set_base(&BaseState::at_rest(
            nalgebra::Vector3::new(0.0, 0.0, -lowest),
            nalgebra::UnitQuaternion::identity(),
        ))?;
        let mut plant = sea_sim::SeaPlant::new(sea.clone(), links, Actuation::Sea)?;
        let zero = DVector::zeros(n);
        plant.set_state(stance, &zero, &zero)?;
        let mut hold = MotorHold::new(sea, stance.clone());
        let mut torque = zero.clone();
        let steps = (SETTLE_ROUND / PHYSICS_STEP).round() as usize;
        for _ in 0..SETTLE_ROUNDS {
            for _ in 0..steps {
                hold.command(&plant, &mut torque);
                plant.step(&torque, None, PHYSICS_STEP)?;
            }
            hold.target += stance - plant.links().position();
        }
        let links = plant.links();
        let base = links.base().expect("a floating model has a base");
        let joint_speed = links.velocity().amax();
        let base_speed = base
            .linear_velocity
            .norm()
            .max(base.angular_velocity.norm());
        if joint_speed > REST_SPEED || base_speed > REST_SPEED {
            return Err(invalid(format!(
                "the robot is not at rest after {} s standing (fastest joint {joint_speed:.2e} \
                 rad/s, base {base_speed:.2e}); it does not stand in this posture",
                SETTLE_ROUNDS as f64 * SETTLE_ROUND
            )));
        }
        let q = base.orientation.quaternion();
        let kp = hold.series_stiffness();
        let joints = model
            .joint_names()
            .enumerate()
            .map(|(i, name)| {
                let joint = serde_json::json!({
                    "q": links.position()[i],
                    "tau": plant.joint_torque()[i],
                    "kp": kp[i],
                });
                (name.to_string(), joint)
            })
            .collect();
        let stand = Stand {
            base_position: base.position.into(),
            base_quaternion_wxyz: [q.w, q.i, q.j, q.k],
            joints,
            posture_error: (links.position() - stance).amax(),
            contacts: links.contacts().len(),
        };
        Ok(Self { plant, hold, stand })
    }

    /// Median ns of one physics step of the standing robot, the hold's τ_m computed in each
    /// (without a controller), from the settled state on through all batches.
    pub fn time(&mut self, iters: usize) -> Result<PlantTiming, sea_sim::SimError> {
        let hold = &self.hold;
        timed_steps(&mut self.plant, iters, |_, plant, out| {
            hold.command(plant, out)
        })
    }
}

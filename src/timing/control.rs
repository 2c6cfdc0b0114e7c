//! One whole control cycle (estimator, outer loop, damped-SEA torque loop), timed.

use super::{median_ns, random_states, STATES};
use nalgebra::{DVector, Vector6};
use sea_control::{
    AccelerationSource, CartesianCompliance, CartesianComplianceConfig, ControlCycle, ControlError,
    DampedSeaDob, DampedSeaDobGains, EstimatorConfig, GravityCompensation, JointCompliance,
    JointComplianceConfig, LinkMotionCompensation, Measurement, OuterLoop, ReferenceStep,
    StateEstimator,
};
use sea_dynamics::{self as dynamics, FrameKind, Model, SeaJoints, SeaSpec, Workspace};
use std::hint::black_box;
use std::sync::Arc;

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

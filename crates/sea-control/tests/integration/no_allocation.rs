//! The controllers do not touch the heap per cycle (the promise of the crate docs, needed
//! in a real robot's 1–4 kHz loop).
//!
//! The counting global allocator of this test binary (`main.rs`) wraps the system
//! allocator and counts `alloc`, `alloc_zeroed` and `realloc` calls made by the thread that
//! has switched counting on (a thread-local flag, so the harness's threads and the other
//! tests of the binary, which run on other threads, cannot add to the count). Everything
//! is measured in one `#[test]`, the only one here that counts. On the
//! published xArm7, every controller is built and its inputs prepared first, one cycle is
//! run to warm up, and then 100 cycles must allocate exactly zero times: the estimator with
//! and without a model; [`JointCompliance`] in every gravity × reference-step ×
//! acceleration mode and [`CartesianCompliance`] in every step × null-space × acceleration
//! mode, with a new target set every cycle; [`DampedSeaDob`] and [`SeaPdDob`] in every
//! link-motion-compensation mode and the [`IdealTorqueSource`], with references that
//! saturate the motors every third cycle. A failure lists every case that allocated, with
//! the count.

use nalgebra::{DVector, Vector3, Vector6};
use sea_control::*;
use sea_dynamics::{frame_placements, Model, Placement, SeaJoints, SeaSpec, Workspace};
use sea_test_support::allocations_in;
use std::path::PathBuf;
use std::sync::Arc;

const CYCLES: usize = 100;
const PERIOD: f64 = 1e-3;

fn xarm7() -> Arc<Model> {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/published/xarm7/xarm7.urdf");
    Arc::new(Model::from_urdf_file(path).unwrap())
}

fn sea(model: &Model) -> SeaJoints {
    let names: Vec<&str> = model.joint_names().collect();
    SeaSpec::from_toml_str(
        "[defaults]\nstiffness = 2000.0\ndamping = 50.0\nmotor_inertia = 0.5\n\
         motor_torque_limit = 30.0",
    )
    .unwrap()
    .resolve(&names)
    .unwrap()
}

/// Measurements of a smooth motion (every entry non-zero, time advancing), for
/// `CYCLES + 1` cycles starting at cycle `start`.
fn measurements(n: usize, start: usize) -> Vec<Measurement> {
    (start..start + CYCLES + 1)
        .map(|k| {
            let t = k as f64 * PERIOD;
            let mut m = Measurement::zeros(n);
            m.time = t;
            for j in 0..n {
                let w = 3.0 + j as f64;
                let q = 0.3 + 0.1 * j as f64 + 0.2 * (w * t).sin();
                m.link_position[j] = q;
                m.link_velocity[j] = 0.2 * w * (w * t).cos();
                m.motor_position[j] = q + 0.01 * (1.0 + (w * t).cos());
                m.motor_velocity[j] = m.link_velocity[j] - 0.01 * w * (w * t).sin();
                m.joint_torque[j] = 5.0 * (w * t + 0.5).sin() + 1.0;
            }
            m
        })
        .collect()
}

/// Runs `cycle(k)` once to warm up, then for k = 1..=CYCLES, counting the allocations of
/// the latter; records a failure under `name` if any.
fn check(failures: &mut Vec<(String, usize)>, name: String, mut cycle: impl FnMut(usize)) {
    cycle(0);
    let n = allocations_in(|| {
        for k in 1..=CYCLES {
            cycle(k);
        }
    });
    if n > 0 {
        failures.push((name, n));
    }
}

#[test]
fn no_controller_allocates_per_cycle() {
    let model = xarm7();
    let n = model.nv();
    let sea = sea(&model);
    let mut failures = Vec::new();

    // The estimator, without and with the model (forward dynamics for q̈).
    for with_model in [false, true] {
        let config = EstimatorConfig::default();
        let mut estimator = if with_model {
            StateEstimator::with_model(model.clone(), config).unwrap()
        } else {
            StateEstimator::new(model.joint_names().map(String::from).collect(), config).unwrap()
        };
        let ms = measurements(n, 0);
        check(
            &mut failures,
            format!("StateEstimator::update (model: {with_model})"),
            |k| {
                estimator.update(&ms[k]).unwrap();
            },
        );
        // Measured velocities too.
        let config = EstimatorConfig {
            velocity: VelocitySource::Measured,
            ..EstimatorConfig::default()
        };
        let mut estimator = if with_model {
            StateEstimator::with_model(model.clone(), config).unwrap()
        } else {
            StateEstimator::new(model.joint_names().map(String::from).collect(), config).unwrap()
        };
        check(
            &mut failures,
            format!("StateEstimator::update (measured velocities, model: {with_model})"),
            |k| {
                estimator.update(&ms[k]).unwrap();
            },
        );
    }

    // Joint states with every signal (including the model q̈), prepared beforehand.
    let mut estimator =
        StateEstimator::with_model(model.clone(), EstimatorConfig::default()).unwrap();
    let states: Vec<JointState> = measurements(n, 0)
        .iter()
        .chain(measurements(n, CYCLES + 1).iter())
        .map(|m| estimator.update(m).unwrap().clone())
        .skip(CYCLES)
        .take(CYCLES + 1)
        .collect();
    assert!(states
        .iter()
        .all(|s| s.has_model_acceleration && s.period > 0.0));
    let steps = [
        ReferenceStep::Ignore,
        ReferenceStep::Filter {
            time_constant: 0.05,
        },
    ];
    let accelerations = [AccelerationSource::Numeric, AccelerationSource::Model];

    // JointCompliance: every mode, with a new target every cycle.
    let targets: Vec<DVector<f64>> = (0..=CYCLES)
        .map(|k| {
            DVector::from_fn(n, |j, _| {
                0.1 * j as f64 + if k % 2 == 0 { 0.2 } else { -0.2 }
            })
        })
        .collect();
    for gravity in [
        GravityCompensation::Off,
        GravityCompensation::AtTarget,
        GravityCompensation::AtMeasured,
    ] {
        for step in steps {
            for acceleration in accelerations {
                let mut c = JointCompliance::new(
                    model.clone(),
                    JointComplianceConfig {
                        stiffness: DVector::from_element(n, 100.0),
                        damping: DVector::from_element(n, 20.0),
                        gravity,
                        step,
                        acceleration,
                    },
                    targets[0].clone(),
                )
                .unwrap();
                check(
                    &mut failures,
                    format!("JointCompliance ({gravity:?}, {step:?}, {acceleration:?})"),
                    |k| {
                        c.set_target(&targets[k]).unwrap();
                        c.desired_torque(&states[k]).unwrap();
                    },
                );
            }
        }
    }

    // CartesianCompliance: every mode, with a new target pose every cycle.
    let mut ws = Workspace::new(&model);
    frame_placements(&model, &mut ws, &states[0].link_position).unwrap();
    let home = *ws.frame_placement(model.frame_index("link_eef").unwrap());
    let poses: Vec<Placement> = (0..=CYCLES)
        .map(|k| {
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            Placement::new(
                nalgebra::Rotation3::new(Vector3::new(0.1, -0.2, 0.3) * s).into_inner()
                    * home.rotation,
                home.translation + Vector3::new(0.02, -0.01, 0.03) * s,
            )
        })
        .collect();
    for step in steps {
        for (null_space, needed) in [(false, true), (true, true), (false, false), (true, false)] {
            for acceleration in accelerations {
                let mut config = CartesianComplianceConfig::diagonal(
                    n,
                    Vector6::new(1000.0, 1000.0, 1000.0, 50.0, 50.0, 50.0),
                    Vector6::new(40.0, 40.0, 40.0, 2.0, 2.0, 2.0),
                );
                config.step = step;
                config.acceleration = acceleration;
                if null_space {
                    config.null_space_damping = DVector::from_element(n, 0.5);
                }
                let mut c =
                    CartesianCompliance::new(model.clone(), "link_eef", config, poses[0]).unwrap();
                c.set_torque_acceleration_needed(needed);
                check(
                    &mut failures,
                    format!(
                        "CartesianCompliance ({step:?}, null-space damping: {null_space}, \
                         {acceleration:?}, τ̈_d needed: {needed})"
                    ),
                    |k| {
                        c.set_target(poses[k]).unwrap();
                        c.desired_torque(&states[k]).unwrap();
                    },
                );
            }
        }
    }

    // Torque loops: references that saturate every third cycle (30 N·m limit).
    let references: Vec<TorqueReference> = (0..=CYCLES)
        .map(|k| {
            let scale = if k % 3 == 2 { 1000.0 } else { 1.0 };
            let mut r = TorqueReference::zeros(n);
            for j in 0..n {
                let x = (k as f64 * 0.1 + j as f64).sin();
                r.torque[j] = scale * 5.0 * x;
                r.torque_rate[j] = scale * 20.0 * x;
                r.torque_acceleration[j] = scale * 50.0 * x;
            }
            r
        })
        .collect();
    let mut saturating = |name: String, torque_loop: &mut dyn TorqueLoop| {
        let mut saturated_cycles = 0;
        check(&mut failures, name.clone(), |k| {
            torque_loop
                .motor_torque(&states[k], &references[k])
                .unwrap();
            if torque_loop.saturated().iter().any(|&s| s) {
                saturated_cycles += 1;
            }
        });
        assert!(
            saturated_cycles >= CYCLES / 3,
            "{name}: saturation never exercised"
        );
    };
    for compensation in [
        LinkMotionCompensation::Off,
        LinkMotionCompensation::Numeric,
        LinkMotionCompensation::Model,
    ] {
        let mut dob = DampedSeaDob::new(
            &sea,
            DampedSeaDobGains::uniform(n, 10.0, 1000.0),
            compensation,
            PERIOD,
        )
        .unwrap();
        saturating(format!("DampedSeaDob ({compensation:?})"), &mut dob);
        let mut pd = SeaPdDob::new(
            &sea,
            SeaPdDobGains::uniform(n, 10.0, 25.0, 1000.0),
            compensation,
            PERIOD,
        )
        .unwrap();
        saturating(format!("SeaPdDob ({compensation:?})"), &mut pd);
    }
    let mut ideal = IdealTorqueSource::new(&sea).unwrap();
    saturating("IdealTorqueSource".into(), &mut ideal);

    assert!(
        failures.is_empty(),
        "allocations in {CYCLES} cycles after warm-up:\n{}",
        failures
            .iter()
            .map(|(name, count)| format!("  {name}: {count}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

//! The run layer as a library: the builder, step-wise use, the `Controller` trait, typed
//! recordings and the checks of rates, durations and sensors. Every comparison is bit for
//! bit: the same run made three ways, or a scenario file against the builder it describes,
//! must produce the same floating-point operations in the same order.

use crate::common;
use crate::common::robots;
use nalgebra::DVector;
use sea_control::{ControlError, Measurement};
use sea_dynamics::{Model, SeaJoints, SeaSpec};
use sea_runs::Scenario;
use sea_sim::{
    Channel, Controller, CustomChannel, JointSignal, OpenLoop, Rates, Recording, RowSink,
    SensorConfig, Signal, SimError, Simulation, MAX_IN_MEMORY_RECORDING_BYTES,
};
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Arc;

fn scenarios() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenarios")
}

fn collision() -> Simulation {
    let path = scenarios().join("collision_1dof_damped.toml");
    Scenario::from_file(&path).unwrap().build().unwrap()
}

fn rig() -> (Arc<Model>, SeaJoints) {
    let dir = robots().join("sea_1dof");
    let model = Arc::new(Model::from_urdf_file(dir.join("sea_1dof.urdf")).unwrap());
    let names: Vec<&str> = model.joint_names().collect();
    let sea = SeaSpec::from_file(&dir.join("sea_damped.toml"))
        .unwrap()
        .resolve(&names)
        .unwrap();
    (model, sea)
}

fn invalid_field(e: SimError) -> String {
    match e {
        SimError::InvalidConfig { field, reason } => format!("{field}: {reason}"),
        other => panic!("expected InvalidConfig, got {other}"),
    }
}

/// The collision scenario run whole in memory, cycle by cycle with `step`, and in two
/// stretches with `run_until`: the same rows to the bit, 1001 of them (1 s at 1 kHz and
/// the row at t = 1 s), the last at exactly the duration, and after the end `step` says so.
#[test]
fn run_step_and_run_until_make_the_same_rows() {
    let whole = collision().run(|_| {});
    assert!(whole.error.is_none(), "{:?}", whole.error);
    assert_eq!(whole.recording.len(), 1001);
    assert_eq!(whole.recording.time()[1000], 1.0);

    let mut stepped = collision();
    let mut rows = Recording::new(stepped.channels().clone(), 1001);
    while let Some(row) = stepped.step().unwrap() {
        rows.push_row(row);
    }
    assert!(stepped.is_finished());
    assert!(stepped.step().unwrap().is_none());
    assert_eq!(rows, whole.recording);

    let mut parts = collision();
    let mut joined = Recording::new(parts.channels().clone(), 1001);
    parts.run_until(0.3, &mut joined).unwrap();
    assert_eq!(joined.len(), 301);
    assert_eq!(parts.time(), 0.301);
    parts.run_until(10.0, &mut joined).unwrap();
    assert_eq!(joined, whole.recording);
}

/// The open-loop scenario file against the same simulation put together with the builder
/// (reduced backend, default rates, the file's sensors, the chirp as an `OpenLoop`): the
/// TOML is only a layer over the builder, so the rows are equal to the bit.
#[test]
fn a_scenario_is_the_builder_it_describes() {
    let path = scenarios().join("open_loop_1dof_chirp.toml");
    let from_file = Scenario::from_file(&path)
        .unwrap()
        .build()
        .unwrap()
        .run(|_| {});
    let (model, sea) = rig();
    let chirp = Signal::Chirp {
        amplitude: 20.0,
        f0: 2.0,
        f1: 8.0,
        start: 0.0,
        duration: 2.0,
        offset: 0.0,
        taper: 0.0,
    };
    let from_code = Simulation::builder(model, sea)
        .sensors(SensorConfig {
            torque_noise_std: 0.0,
            ..SensorConfig::default()
        })
        .duration(2.0)
        .controller(OpenLoop::new(vec![chirp]).unwrap())
        .build()
        .unwrap()
        .run(|_| {});
    assert!(from_file.error.is_none() && from_code.error.is_none());
    assert_eq!(from_file.recording, from_code.recording);
}

/// A user's controller: a constant motor torque that records one channel of its own.
struct Constant {
    torque: DVector<f64>,
    calls: f64,
}

impl Controller for Constant {
    fn motor_torque(&mut self, _: &Measurement) -> Result<&DVector<f64>, ControlError> {
        self.calls += 1.0;
        Ok(&self.torque)
    }

    fn custom_channels(&self) -> Vec<CustomChannel> {
        vec![CustomChannel::new("calls", "1")]
    }

    fn record(&self, values: &mut [f64]) {
        values[0] = self.calls;
    }
}

/// A controller written outside the library drives the plant exactly as the built-in open
/// loop with the same torque does, and its own channel is recorded with its unit, after
/// the standard ones. A command beyond ±τ_max (100 N·m on the rig) is recorded clamped and
/// flagged saturated, by the one definition of saturation (|τ| > τ_max).
#[test]
fn a_user_controller_is_run_and_recorded() {
    let run = |controller: Box<dyn Controller + Send>| {
        let (model, sea) = rig();
        Simulation::builder(model, sea)
            .duration(0.2)
            .controller(controller)
            .build()
            .unwrap()
            .run(|_| {})
    };
    let mine = run(Box::new(Constant {
        torque: DVector::from_element(1, 150.0),
        calls: 0.0,
    }));
    let builtin = run(Box::new(
        OpenLoop::new(vec![Signal::Constant { value: 150.0 }]).unwrap(),
    ));
    let channels = mine.recording.channels();
    assert_eq!(channels.custom(), [CustomChannel::new("calls", "1")]);
    assert_eq!(mine.recording.column("calls").unwrap()[200], 201.0);
    for signal in JointSignal::ALL {
        let ch = Channel::Joint(signal, 0);
        assert_eq!(
            mine.recording.get(ch).unwrap(),
            builtin.recording.get(ch).unwrap(),
            "{signal}"
        );
    }
    let tau_m = mine
        .recording
        .joint(JointSignal::MotorTorque, "joint")
        .unwrap();
    let saturated = mine
        .recording
        .joint(JointSignal::Saturated, "joint")
        .unwrap();
    assert!(tau_m.iter().all(|&t| t == 100.0), "clamped to τ_max");
    assert!(saturated.iter().all(|&s| s == 1.0));
}

/// After an error the simulation refuses to go on, and the row of the failed cycle is
/// still there: a controller that fails at t = 5 ms stops the run there.
#[test]
fn a_failed_run_stays_failed() {
    struct FailsLate(DVector<f64>);
    impl Controller for FailsLate {
        fn motor_torque(&mut self, m: &Measurement) -> Result<&DVector<f64>, ControlError> {
            if m.time >= 0.005 {
                return Err(ControlError::NotFinite {
                    signal: "test signal",
                    joint: "joint".into(),
                    value: f64::NAN,
                });
            }
            Ok(&self.0)
        }
    }
    let (model, sea) = rig();
    let mut sim = Simulation::builder(model, sea)
        .duration(1.0)
        .controller(FailsLate(DVector::zeros(1)))
        .build()
        .unwrap();
    let outcome = sim.run(|_| {});
    match &outcome.error {
        Some(SimError::Control { time, .. }) => assert_eq!(*time, 0.005),
        other => panic!("expected a controller error, got {other:?}"),
    }
    assert_eq!(outcome.recording.len(), 5);
    assert!(matches!(sim.step(), Err(SimError::Stopped { .. })));
}

/// A progress callback that breaks stops the run with `Interrupted` at the time reached;
/// the rows made until then are in the sink.
#[test]
fn a_run_can_be_interrupted_from_its_progress_callback() {
    let mut sim = collision();
    let mut rows = Recording::new(sim.channels().clone(), 0);
    let mut calls = 0;
    let result = sim.run_into(&mut rows, |_| {
        calls += 1;
        if calls > 3 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    match result {
        Err(SimError::Interrupted { time }) => {
            assert_eq!(time, 0.03);
            assert_eq!(rows.len(), 30);
        }
        other => panic!("expected Interrupted, got {other:?}"),
    }
}

/// Rates, durations and sensors are checked when the simulation is built, with the setting
/// named: a duration that is not a whole number of control periods (0.5 Hz for 1 s would
/// otherwise simulate 2 s), shorter than one period, a physics rate that would never end,
/// a delay line of 10⁹ samples, a run so long its step count overflows. None of them
/// allocates for the run or starts it.
#[test]
fn senseless_rates_and_durations_are_refused_at_build() {
    let build = |rates: Rates, duration: f64, sensors: SensorConfig| {
        let (model, sea) = rig();
        Simulation::builder(model, sea)
            .rates(rates)
            .duration(duration)
            .sensors(sensors)
            .controller(OpenLoop::new(vec![Signal::Constant { value: 0.0 }]).unwrap())
            .build()
    };
    let rates = |control_hz, physics_hz| Rates {
        control_hz,
        physics_hz,
    };
    let d = SensorConfig::default;
    for (r, duration, sensors, expected) in [
        (rates(0.5, 5.0), 1.0, d(), "shorter than one control period"),
        (
            rates(1000.0, 10_000.0),
            1e-9,
            d(),
            "shorter than one control period",
        ),
        (
            rates(1000.0, 10_000.0),
            0.0105,
            d(),
            "not a whole number of control periods",
        ),
        (rates(1000.0, 1e300), 1.0, d(), "rates.physics_hz"),
        (rates(1e6, 1e7), 1e10, d(), "physics steps"),
        (rates(1000.0, 10_000.0), f64::INFINITY, d(), "duration"),
        (
            rates(1000.0, 10_000.0),
            1.0,
            SensorConfig {
                delay_samples: 1_000_000_000,
                ..d()
            },
            "sensors.delay_samples",
        ),
    ] {
        let e = invalid_field(build(r, duration, sensors).err().unwrap());
        assert!(e.contains(expected), "expected '{expected}' in: {e}");
    }
    // The run that is only too long to hold in memory is built (it can be streamed), but
    // run() refuses it before allocating.
    let mut long = build(rates(1000.0, 10_000.0), 1e7, d()).unwrap();
    let outcome = long.run(|_| {});
    match outcome.error {
        Some(SimError::RecordingTooLarge { rows, limit, .. }) => {
            assert_eq!(rows, 10_000_000_001);
            assert_eq!(limit, MAX_IN_MEMORY_RECORDING_BYTES);
        }
        other => panic!("expected RecordingTooLarge, got {other:?}"),
    }
    assert!(outcome.recording.is_empty());
}

/// A builder whose SEA spec is not the model's joints in its order, or without a
/// controller, is refused naming what is wrong.
#[test]
fn a_builder_names_what_it_misses() {
    let (model, _) = rig();
    let other = common::resolve(
        &Model::from_urdf_str(&common::slider()).unwrap(),
        "[defaults]\nstiffness = 1.0\ndamping = 0.0\nmotor_inertia = 1.0\nmotor_torque_limit = 1.0\n",
    );
    let e = Simulation::builder(model.clone(), other)
        .controller(OpenLoop::new(vec![Signal::Constant { value: 0.0 }]).unwrap())
        .build()
        .err()
        .unwrap();
    assert!(invalid_field(e).contains("SEA joints"));
    let (_, sea) = rig();
    let e = Simulation::builder(model, sea).build().err().unwrap();
    assert!(invalid_field(e).starts_with("controller"));
}

/// A sink that records how often it was begun and how many rows it got.
#[derive(Default)]
struct Counter {
    begun: usize,
    rows: usize,
}

impl RowSink for Counter {
    fn begin(&mut self, _: &sea_sim::Channels) -> Result<(), SimError> {
        self.begun += 1;
        Ok(())
    }
    fn push(&mut self, _: &[f64]) -> Result<(), SimError> {
        self.rows += 1;
        Ok(())
    }
}

/// `run_into` hands every row to every sink of a list, after beginning each once.
#[test]
fn every_sink_gets_every_row() {
    let mut sim = collision();
    let (mut a, mut b) = (Counter::default(), Counter::default());
    let mut sinks: [&mut dyn RowSink; 2] = [&mut a, &mut b];
    sim.run_into(&mut sinks, |_| ControlFlow::Continue(()))
        .unwrap();
    for c in [&a, &b] {
        assert_eq!((c.begun, c.rows), (1, 1001));
    }
}

/// A robot with a coordinate that moves no mass loads (sea-dynamics warns), but its mass
/// matrix is singular, so the simulator, which needs M⁻¹, refuses it with an error naming
/// the joint, whether it is built from a scenario file or with the builder.
#[test]
fn a_massless_coordinate_is_refused_naming_the_joint() {
    let dir = std::env::temp_dir().join(format!("sea-massless-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = r#"<robot name="finger"><link name="base"/><link name="tip"/><joint name="finger_joint" type="revolute"><parent link="base"/><child link="tip"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint></robot>"#;
    std::fs::write(dir.join("finger.urdf"), urdf).unwrap();
    std::fs::write(dir.join("sea.toml"), common::ONE_JOINT).unwrap();
    let scenario = Scenario::from_toml_str(
        r#"
name = "massless finger"
duration = 0.01
backend = "reduced"

[robot]
urdf = "finger.urdf"
sea = "sea.toml"

[control]
mode = "open_loop"
motor_torque = { kind = "constant", value = 0.0 }
"#,
    )
    .unwrap();
    let from_file = scenario
        .with_directory(&dir)
        .build()
        .err()
        .expect("refused");
    std::fs::remove_dir_all(&dir).ok();
    let model = Arc::new(Model::from_urdf_str(urdf).unwrap());
    let sea = common::resolve(&model, common::ONE_JOINT);
    let from_code = Simulation::builder(model, sea)
        .controller(OpenLoop::new(vec![Signal::Constant { value: 0.0 }]).unwrap())
        .build()
        .err()
        .expect("refused");
    for err in [from_file, from_code] {
        let message = err.to_string();
        assert!(
            message.contains("finger_joint") && message.contains("moves no mass"),
            "{message}"
        );
    }
}

//! Identification against the truth: logs simulated by sea-sim with known parameters and
//! the default sensors (encoder quantisation, torque-sensor noise), written as CSV and read
//! back, must give back those parameters within the tolerances stated per test. The
//! simulator is an independent check of the fit: it integrates the model the fit inverts,
//! with its own step, friction regularisation and sensors, none of which the fit sees.

use nalgebra::DVector;
use sea_analysis::{identify, IdentifyOptions, JointLog, LogColumns, OptionalColumn};
use sea_control::{ControlError, Measurement};
use sea_dynamics::{Model, SeaSpec};
use sea_sim::{Controller, CustomChannel, OpenLoop, SensorConfig, Signal, Simulation};
use std::path::Path;
use std::sync::Arc;

/// Open loop, recording what the sensors report (θ and q quantised) besides the plant's
/// own signals, so that the fit sees what a real robot's log holds.
struct Measured {
    inner: OpenLoop,
    joints: Vec<String>,
    position: Vec<f64>,
}

impl Controller for Measured {
    fn motor_torque(&mut self, m: &Measurement) -> Result<&DVector<f64>, ControlError> {
        let n = self.joints.len();
        self.position[..n].copy_from_slice(m.motor_position.as_slice());
        self.position[n..].copy_from_slice(m.link_position.as_slice());
        self.inner.motor_torque(m)
    }

    fn custom_channels(&self) -> Vec<CustomChannel> {
        let theta = self
            .joints
            .iter()
            .map(|j| CustomChannel::new(format!("theta_measured[{j}]"), "rad"));
        let q = self
            .joints
            .iter()
            .map(|j| CustomChannel::new(format!("q_measured[{j}]"), "rad"));
        theta.chain(q).collect()
    }

    fn record(&self, values: &mut [f64]) {
        values.copy_from_slice(&self.position);
    }
}

/// The measured signals only: quantised θ and q (velocities differentiated), the noisy
/// τ_j, the commanded τ_m.
fn measured_columns() -> LogColumns {
    LogColumns {
        motor_position: "theta_measured[{joint}]".into(),
        link_position: "q_measured[{joint}]".into(),
        joint_torque: OptionalColumn::Required("tau_j_measured[{joint}]".into()),
        motor_velocity: OptionalColumn::Ignore,
        link_velocity: OptionalColumn::Ignore,
        ..LogColumns::default()
    }
}

/// Simulates `signals` (one per joint) for `duration` s with the default sensors and
/// returns run.csv's text.
fn simulate(model: Arc<Model>, spec: &SeaSpec, signals: Vec<Signal>, duration: f64) -> String {
    let joints: Vec<String> = model.joint_names().map(String::from).collect();
    let n = joints.len();
    let sea = spec.resolve(&joints).unwrap();
    let controller = Measured {
        inner: OpenLoop::new(signals).unwrap(),
        position: vec![0.0; 2 * n],
        joints,
    };
    let mut simulation = Simulation::builder(model, sea)
        .sensors(SensorConfig::default())
        .initial_state(DVector::zeros(n), DVector::zeros(n))
        .duration(duration)
        .controller(controller)
        .build()
        .unwrap();
    let outcome = simulation.run(|_| {});
    assert!(outcome.error.is_none(), "{:?}", outcome.error);
    let mut csv = Vec::new();
    sea_runs::write_recording(&outcome.recording, &mut csv).unwrap();
    String::from_utf8(csv).unwrap()
}

const RIG_SPEC: &str = r#"
[joints.joint]
stiffness = 500.0
damping = 100.0
motor_inertia = 1.62
motor_torque_limit = 100.0
link_damping = 0.01
[joints.joint.friction]
coulomb = 2.0
static = 3.0
stribeck_velocity = 0.05
viscous = 1.0
"#;

fn rig() -> Arc<Model> {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/sea_1dof/sea_1dof.urdf"
    );
    Arc::new(Model::from_urdf_file(urdf).unwrap())
}

/// The tolerances of the tests below, and why. The fit is exact on the model it inverts;
/// what is left is sensor noise and quantisation, the differentiation, and the simulator's
/// own step error (the implicit-midpoint step: second order, ≤ 1e-3 relative at 10 kHz).
/// On the old first-order split step the damper acted on the end-of-step velocity and the
/// logs showed B + h·D_j (rig 1.630, iiwa14 +1.2…2 %, to the digit); on the midpoint step B
/// is back within 0.1 %, so it is checked to 1 %. K_j and D_j are checked to 3 % (or their
/// interval), D_l, a small term next to τ_j, in absolute terms.
const RELATIVE: f64 = 0.03;

/// |estimate − truth| within `relative` of the truth or within the estimate's own 95 %
/// interval, whichever is wider (a parameter the log barely excites has a wide interval,
/// and the test then checks that the interval is honest).
fn check(name: &str, e: sea_analysis::Estimate, truth: f64, relative: f64) {
    let error = (e.value - truth).abs();
    assert!(
        error <= (relative * truth.abs()).max(e.half_width),
        "{name}: {} ± {} against {truth} (tolerance {relative} relative)",
        e.value,
        e.half_width
    );
}

/// The paper's damped-SEA rig (Table I values, the friction of robots/sea_1dof), no end
/// stop, a 10 s open-loop chirp 0.2 → 10 Hz of 20 N·m on the motor at 1 kHz, the default
/// sensors, the log's measured θ and q (velocities differentiated). Measured: K_j 500.3 ±
/// 10.1, D_j 99.83 ± 0.62, B 1.6193 ± 0.0041, τ_c 1.993 ± 0.028, τ_s 3.31 ± 0.71, ω_s
/// 0.046 ± 0.027, b 1.003 ± 0.028, D_l 0.011 ± 0.027 (truth 500, 100, 1.62, 2, 3, 0.05,
/// 1, 0.01): the chirp spends little time below 0.1 rad/s, so the Stribeck term is
/// loosely determined, and says so.
#[test]
fn rig_damped_sea_from_a_chirp() {
    let spec: SeaSpec = toml::from_str(RIG_SPEC).unwrap();
    let chirp = Signal::Chirp {
        amplitude: 20.0,
        f0: 0.2,
        f1: 10.0,
        start: 0.0,
        duration: 10.0,
        offset: 0.0,
        taper: 0.0,
    };
    let text = simulate(rig(), &spec, vec![chirp], 10.0);
    let joints = vec!["joint".to_string()];
    let log = JointLog::from_csv_str(&text, &measured_columns(), &joints).unwrap();
    let fit = identify(&rig(), &log, &IdentifyOptions::default()).unwrap();
    let j = &fit.joints[0];
    eprintln!("{j:#?}");
    check("K_j", j.stiffness, 500.0, RELATIVE);
    check("D_j", j.damping, 100.0, RELATIVE);
    check("B", j.motor_inertia, 1.62, 0.01);
    check("τ_c", j.coulomb, 2.0, 0.05);
    check("τ_s", j.static_friction, 3.0, 0.05);
    check("b", j.viscous, 1.0, 0.05);
    check(
        "ω_s",
        j.stribeck_velocity.expect("a Stribeck term"),
        0.05,
        0.2,
    );
    assert!(
        (j.link_damping.value - 0.01).abs() <= 0.05,
        "{:?}",
        j.link_damping
    );
}

/// Motor-side PD about a pose with gravity feed-forward, plus a chirp per joint: keeps a
/// 7-DOF arm near its pose under gravity while every joint is excited.
struct ExcitedPose {
    feed_forward: DVector<f64>,
    motor_target: DVector<f64>,
    chirps: Vec<Signal>,
    torque: DVector<f64>,
}

impl ExcitedPose {
    const STIFFNESS: f64 = 2000.0;
    const DAMPING: f64 = 40.0;
}

impl Controller for ExcitedPose {
    fn motor_torque(&mut self, m: &Measurement) -> Result<&DVector<f64>, ControlError> {
        for i in 0..self.torque.len() {
            self.torque[i] = self.feed_forward[i]
                + Self::STIFFNESS * (self.motor_target[i] - m.motor_position[i])
                - Self::DAMPING * m.motor_velocity[i]
                + self.chirps[i].evaluate(m.time).0;
        }
        Ok(&self.torque)
    }
}

/// The iiwa14 with the damped SEAs of robots/iiwa14/sea_damped.toml, held about a bent
/// pose by a motor-side PD with gravity feed-forward and excited by one chirp per joint
/// (each its own band, so that the joints' motions are not alike), 10 s at 1 kHz with
/// the default sensors. The log carries the plant's own velocities (run.csv's `thetad`,
/// `qd`) and the noisy τ_j. Measured: K_j within 0.1 % on a1–a6 (a7: 291.8 ± 81, its
/// spring barely deflects), D_j within 0.3 %, B within 0.1 %, τ_c within 0.2 %, b within
/// 1.7 %, D_l 0.50–0.56 (truth 0.5); the Stribeck term is found on a1–a5 (ω_s
/// 0.019–0.022 against 0.02) and dropped as not significant on the wrist.
#[test]
fn iiwa14_every_joint_from_one_log() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/iiwa14");
    let model = Arc::new(Model::from_urdf_file(format!("{root}/iiwa14.urdf")).unwrap());
    let spec = SeaSpec::from_file(format!("{root}/sea_damped.toml").as_ref()).unwrap();
    let joints: Vec<String> = model.joint_names().map(String::from).collect();
    let n = joints.len();
    let sea = spec.resolve(&joints).unwrap();
    let pose = DVector::from_vec(vec![0.0, 0.4, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let g = sea_dynamics::gravity(&model, &mut sea_dynamics::Workspace::new(&model), &pose)
        .unwrap()
        .clone();
    let motor_target = &pose + sea.stiffness_inverse().unwrap() * &g;
    let chirps = (0..n)
        .map(|i| Signal::Chirp {
            amplitude: 15.0,
            f0: 0.3 + 0.2 * i as f64,
            f1: 6.0 + i as f64,
            start: 0.0,
            duration: 10.0,
            offset: 0.0,
            taper: 0.0,
        })
        .collect();
    let controller = ExcitedPose {
        feed_forward: g,
        motor_target: motor_target.clone(),
        chirps,
        torque: DVector::zeros(n),
    };
    let mut simulation = Simulation::builder(model.clone(), sea.clone())
        .sensors(SensorConfig::default())
        .initial_state(pose.clone(), DVector::zeros(n))
        .initial_joint_torque(sea_sim::InitialJointTorque::Gravity)
        .duration(10.0)
        .controller(controller)
        .build()
        .unwrap();
    let outcome = simulation.run(|_| {});
    assert!(outcome.error.is_none(), "{:?}", outcome.error);
    let mut csv = Vec::new();
    sea_runs::write_recording(&outcome.recording, &mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    // Left in the target directory for timing `sea identify` on a 7-joint log (README).
    std::fs::write(
        Path::new(env!("CARGO_TARGET_TMPDIR")).join("iiwa14_excited.csv"),
        &text,
    )
    .unwrap();
    let log = JointLog::from_csv_str(&text, &LogColumns::default(), &joints).unwrap();
    let fit = match identify(&model, &log, &IdentifyOptions::default()) {
        Ok(f) => f,
        Err(e) => panic!("{e}"),
    };
    for (i, j) in fit.joints.iter().enumerate() {
        let (k, d, b) = (
            sea.stiffness()[(i, i)],
            sea.damping()[(i, i)],
            sea.motor_inertia()[(i, i)],
        );
        let f = &sea.friction()[i];
        let e = |x: sea_analysis::Estimate| format!("{:.4} ± {:.1e}", x.value, x.half_width);
        eprintln!(
            "{}: K {}/{k} D {}/{d} B {}/{b} τc {}/{} τs {}/{} ωs {:?}/{} b {}/{} Dl {}/{}",
            j.joint,
            e(j.stiffness),
            e(j.damping),
            e(j.motor_inertia),
            e(j.coulomb),
            f.coulomb,
            e(j.static_friction),
            f.static_friction,
            j.stribeck_velocity.map(e),
            f.stribeck_velocity,
            e(j.viscous),
            f.viscous,
            e(j.link_damping),
            sea.link_damping()[i]
        );
    }
    for (i, j) in fit.joints.iter().enumerate() {
        let f = &sea.friction()[i];
        check(
            &format!("{} K_j", j.joint),
            j.stiffness,
            sea.stiffness()[(i, i)],
            RELATIVE,
        );
        check(
            &format!("{} D_j", j.joint),
            j.damping,
            sea.damping()[(i, i)],
            RELATIVE,
        );
        check(
            &format!("{} B", j.joint),
            j.motor_inertia,
            sea.motor_inertia()[(i, i)],
            0.01,
        );
        check(&format!("{} τ_c", j.joint), j.coulomb, f.coulomb, 0.05);
        check(&format!("{} b", j.joint), j.viscous, f.viscous, 0.05);
        assert!(
            (j.link_damping.value - sea.link_damping()[i]).abs() <= 0.15,
            "{}: D_l {:?}",
            j.joint,
            j.link_damping
        );
    }
}

/// A log that cannot tell a parameter is refused naming it: the motor turning at a
/// constant speed with a constant spring deflection has θ̇ − q̇ ≡ 0, so D_j has nothing to
/// be fitted from; a log whose motor never moves has no sample for the friction fit.
#[test]
fn unexciting_logs_name_the_parameter() {
    let header = "time,theta[joint],q[joint],tau_m[joint],tau_j_measured[joint]\n";
    let mut ramp = header.to_string();
    let mut still = header.to_string();
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        ramp += &format!("{t},{},{},{},{}\n", t, t - 0.01, 5.0 + 1.0, 5.0);
        still += &format!("{t},0,0,0,0\n");
    }
    let joints = vec!["joint".to_string()];
    let log = JointLog::from_csv_str(&ramp, &LogColumns::default(), &joints).unwrap();
    let e = identify(&rig(), &log, &IdentifyOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("joint 'joint': the log does not excite D_j (damping)"),
        "{e}"
    );
    let log = JointLog::from_csv_str(&still, &LogColumns::default(), &joints).unwrap();
    let e = identify(&rig(), &log, &IdentifyOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("with the motor of joint 'joint' moving faster than 0.01 rad/s"),
        "{e}"
    );
}

//! Scenario files with `kind = "cartesian_compliance"` (docs/scenarios.md): the arm holds a
//! target equal to its start pose, and bad sections are errors naming the culprit.

use nalgebra::DVector;
use sea::dynamics::{frame_placements, Model, Workspace};
use sea::runs::scenario::{BackendKind, ControlSection, TorqueLoopSection};
use sea::runs::Scenario;
use sea::sim::Signal;
use std::path::Path;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios");

fn text() -> String {
    std::fs::read_to_string(format!("{DIR}/arm_7dof.toml")).unwrap()
}

/// With the target at the probe's start position, the default target orientation (the
/// frame's at `initial.q`), gravity compensated and an ideal torque source, q₀ is an
/// equilibrium: a wrong frame, orientation or gravity term would pull the arm away. The
/// target is computed here by forward kinematics, independently of the scenario code.
#[test]
fn cartesian_compliance_holds_the_start_pose() {
    let mut s = Scenario::from_toml_str(&text()).unwrap();
    let q0 = DVector::from_column_slice(s.initial.q.as_ref().unwrap());
    let model = Model::from_urdf_file(Path::new(DIR).join(&s.robot.urdf)).unwrap();
    let mut ws = Workspace::new(&model);
    frame_placements(&model, &mut ws, &q0).unwrap();
    let p = ws
        .frame_placement(model.frame_index("tool").unwrap())
        .translation;
    s.backend = BackendKind::Reduced;
    s.obstacles.clear();
    s.duration = 0.5;
    let ControlSection::ClosedLoop {
        outer_loop,
        torque_loop,
        ..
    } = &mut s.control
    else {
        panic!("closed loop expected")
    };
    *torque_loop = TorqueLoopSection::Ideal;
    let sea::runs::scenario::OuterLoopSection::CartesianCompliance {
        target_position, ..
    } = outer_loop.as_mut()
    else {
        panic!("cartesian compliance expected")
    };
    *target_position = (0..3).map(|i| Signal::Constant { value: p[i] }).collect();
    let mut sim = s.with_directory(DIR).build().unwrap();
    let outcome = sim.run(|_| {});
    assert!(outcome.error.is_none(), "{:?}", outcome.error);
    for (i, j) in sim.joint_names().iter().enumerate() {
        let q = outcome.recording.column(&format!("q[{j}]")).unwrap();
        let drift = q.iter().map(|x| (x - q0[i]).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-3, "{j} drifted {drift} rad");
    }
}

/// Three target signals are required, and the frame must exist.
#[test]
fn bad_cartesian_sections_name_the_culprit() {
    let two = text().replace("  { kind = \"constant\", value = 0.0 },\n", "");
    let err = Scenario::from_toml_str(&two)
        .unwrap()
        .with_directory(DIR)
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("target_position") && err.contains("got 2"),
        "{err}"
    );
    let frame = text().replace("frame = \"tool\"", "frame = \"gripper_tip\"");
    let err = Scenario::from_toml_str(&frame)
        .unwrap()
        .with_directory(DIR)
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("gripper_tip"), "{err}");
}

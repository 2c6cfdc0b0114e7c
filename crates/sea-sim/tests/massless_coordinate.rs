//! A robot with a coordinate that moves no mass loads (sea-dynamics warns), but its mass
//! matrix is singular, so the simulator, which needs M⁻¹, refuses the scenario with an
//! error naming the joint.

mod common;

use common::ONE_JOINT;
use sea_sim::scenario::Scenario;

#[test]
fn scenario_with_a_massless_coordinate_names_the_joint() {
    let dir = std::env::temp_dir().join(format!("sea-massless-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("finger.urdf"),
        r#"<robot name="finger"><link name="base"/><link name="tip"/><joint name="finger_joint" type="revolute"><parent link="base"/><child link="tip"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint></robot>"#,
    )
    .unwrap();
    std::fs::write(dir.join("sea.toml"), ONE_JOINT).unwrap();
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
    let err = scenario.build(&dir).err().expect("refused");
    std::fs::remove_dir_all(&dir).ok();
    let message = err.to_string();
    assert!(
        message.contains("finger_joint") && message.contains("moves no mass"),
        "{message}"
    );
}

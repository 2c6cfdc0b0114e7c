//! robots/iiwa14: the URDF and its two SEA specs load, and agree with the published numbers
//! they were written from (robots/iiwa14/SOURCE.md).

use nalgebra::DVector;
use sea::dynamics::{frame_placements, Model, SeaSpec, Workspace};
use std::path::Path;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/iiwa14");

fn model() -> Model {
    Model::from_urdf_file(format!("{ROOT}/iiwa14.urdf")).unwrap()
}

/// Seven revolute joints; at q = 0 (arm straight up) the flange sits at KUKA's published
/// 0.360 + 0.420 + 0.400 + 0.126 = 1.306 m above the base, on the base axis — FK through
/// the rotated joint frames must give back the sum of the datasheet's link lengths.
#[test]
fn kinematics_match_kukas_dimensions() {
    let model = model();
    assert_eq!(model.nv(), 7);
    let names: Vec<&str> = model.joint_names().collect();
    assert_eq!(
        names,
        ["joint_a1", "joint_a2", "joint_a3", "joint_a4", "joint_a5", "joint_a6", "joint_a7"]
    );
    let mut ws = Workspace::new(&model);
    frame_placements(&model, &mut ws, &DVector::zeros(7)).unwrap();
    let flange = ws.frame_placement(model.frame_index("flange").unwrap());
    let p = flange.translation;
    assert!(
        (p - nalgebra::Vector3::new(0.0, 0.0, 1.306)).norm() < 1e-12,
        "{p}"
    );
    // Joint a2 (shoulder) at 0.360 m, a4 (elbow) at 0.780 m, a6 (wrist) at 1.180 m.
    for (joint, z) in [("joint_a2", 0.36), ("joint_a4", 0.78), ("joint_a6", 1.18)] {
        let t = ws
            .frame_placement(model.frame_index(joint).unwrap())
            .translation;
        assert!(
            (t - nalgebra::Vector3::new(0.0, 0.0, z)).norm() < 1e-12,
            "{joint}: {t}"
        );
    }
    // Limits: KUKA's axis ranges ±170/120/170/120/170/120/175°.
    let upper = model.upper_limits();
    for (u, deg) in upper
        .iter()
        .zip([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0])
    {
        assert!((u - f64::to_radians(deg)).abs() < 1e-9);
    }
}

/// The moving mass is the sum of Drake's link masses 1–7 (5.76 + 6.35 + 3 · 3.5 + 1.8 + 1.2
/// = 25.61 kg) plus the 0.3 kg probe; the base (5 kg) does not move.
#[test]
fn masses_are_drakes() {
    let m = model().total_mass();
    assert!((m - 25.91).abs() < 1e-9, "{m}");
}

/// Both specs resolve against the URDF's joints; the damped one has D_j⁻¹ (the damped-SEA
/// controller (20) needs it), the standard one does not; B = J_rotor · N² as written.
#[test]
fn sea_specs_resolve() {
    let model = model();
    let names: Vec<&str> = model.joint_names().collect();
    let damped = SeaSpec::from_file(Path::new(&format!("{ROOT}/sea_damped.toml")))
        .unwrap()
        .resolve(&names)
        .unwrap();
    let standard = SeaSpec::from_file(Path::new(&format!("{ROOT}/sea_standard.toml")))
        .unwrap()
        .resolve(&names)
        .unwrap();
    assert!(damped.is_damped() && damped.damping_inverse().is_ok());
    assert!(!standard.is_damped() && standard.damping_inverse().is_err());
    assert_eq!(damped.stiffness(), standard.stiffness());
    assert_eq!(damped.motor_inertia(), standard.motor_inertia());
    let rotor = [1.2e-4, 1.2e-4, 0.8e-4, 0.8e-4, 0.5e-4, 0.2e-4, 0.2e-4];
    for (i, j) in rotor.iter().enumerate() {
        let b = damped.motor_inertia()[(i, i)];
        assert!(
            (b - j * 160.0 * 160.0).abs() < 1e-9 * b,
            "joint {i}: B = {b}"
        );
        assert!((damped.damping()[(i, i)] - 0.2 * damped.stiffness()[(i, i)]).abs() < 1e-9);
        assert_eq!(standard.damping()[(i, i)], 0.0);
    }
    assert_eq!(
        damped.motor_torque_limit().as_slice(),
        [320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0]
    );
}

//! `sea identify` end to end: a log written by `sea simulate`, fitted, written as a SEA spec
//! that loads; bad input named.

use crate::common::sea;
use sea::dynamics::SeaSpec;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The open-loop chirp of the damped rig (examples/scenarios/open_loop_1dof_chirp.toml,
/// 2 s) through `sea simulate`, then `sea identify` on its run.csv: the written spec
/// loads, holds K_j, D_j, B within 3 % of robots/sea_1dof/sea_damped.toml's (the link
/// starts at the end stop's edge, so only the coupling and the motor side are checked
/// here), and keeps the guess's torque limit and end stops.
#[test]
fn identify_a_simulated_log() {
    let dir = scratch("identify_cli");
    let run = dir.join("run");
    let (ok, _, err) = sea(&[
        "simulate",
        "examples/scenarios/open_loop_1dof_chirp.toml",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let fitted = dir.join("fitted.toml");
    let log = run.join("run.csv");
    let (ok, out, err) = sea(&[
        "identify",
        log.to_str().unwrap(),
        "--urdf",
        "robots/sea_1dof/sea_1dof.urdf",
        "--spec",
        "robots/sea_1dof/sea_damped.toml",
        "--out",
        fitted.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let report: Value = serde_json::from_str(&out).unwrap();
    let joint = &report["identification"]["joints"][0];
    let spec = SeaSpec::from_file(&fitted).unwrap();
    let sea = spec.resolve(&["joint"]).unwrap();
    let truth = SeaSpec::from_file(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/sea_1dof/sea_damped.toml"
    )))
    .unwrap()
    .resolve(&["joint"])
    .unwrap();
    for (name, fit, expected) in [
        ("K_j", sea.stiffness()[(0, 0)], truth.stiffness()[(0, 0)]),
        ("D_j", sea.damping()[(0, 0)], truth.damping()[(0, 0)]),
        (
            "B",
            sea.motor_inertia()[(0, 0)],
            truth.motor_inertia()[(0, 0)],
        ),
    ] {
        assert!(
            (fit / expected - 1.0).abs() < 0.03,
            "{name}: {fit} against {expected}\n{joint}"
        );
    }
    assert_eq!(sea.motor_torque_limit(), truth.motor_torque_limit());
    assert_eq!(sea.end_stops(), truth.end_stops());
    assert_eq!(
        joint["stiffness"]["value"].as_f64(),
        Some(sea.stiffness()[(0, 0)])
    );
}

/// A renamed column that is not in the log, a log that does not exist, and an unknown
/// signal kind are errors that name them; nothing is written.
#[test]
fn identify_names_bad_input() {
    let dir = scratch("identify_bad");
    let fitted = dir.join("fitted.toml");
    let log = dir.join("log.csv");
    std::fs::write(&log, "time,theta[joint],q[joint],tau_m[joint]\n0,0,0,0\n").unwrap();
    let base = |extra: &[&str]| {
        let mut args = vec![
            "identify",
            log.to_str().unwrap(),
            "--urdf",
            "robots/sea_1dof/sea_1dof.urdf",
            "--spec",
            "robots/sea_1dof/sea_damped.toml",
            "--out",
            fitted.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        sea(&args)
    };
    let (ok, _, err) = base(&["--column", "motor_position=enc[{joint}]"]);
    assert!(!ok && err.contains("no column 'enc[joint]'"), "{err}");
    let (ok, _, err) = base(&["--column", "motor_speed=x"]);
    assert!(!ok && err.contains("'motor_speed': not a signal"), "{err}");
    let missing = dir.join("absent.csv");
    let (ok, _, err) = sea(&[
        "identify",
        missing.to_str().unwrap(),
        "--urdf",
        "robots/sea_1dof/sea_1dof.urdf",
        "--spec",
        "robots/sea_1dof/sea_damped.toml",
        "--out",
        fitted.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("absent.csv"), "{err}");
    assert!(!fitted.exists());
}

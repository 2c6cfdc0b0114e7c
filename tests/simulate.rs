//! `sea simulate` end to end: the files it writes, repeatability of a seeded run, and a
//! diverging run that stops with an error naming time and joint but keeps its recording.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn sea(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sea"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the sea binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sea-simulate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn rows(csv: &Path) -> Vec<String> {
    std::fs::read_to_string(csv)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

/// The collision scenario writes run.csv with one row per control cycle (1 s at 1 kHz plus
/// the initial row) and metrics.json; two runs with the same seed are identical to the bit.
#[test]
fn collision_run_writes_files_and_repeats_bit_for_bit() {
    let (a, b) = (temp_dir("a"), temp_dir("b"));
    for dir in [&a, &b] {
        let (ok, out, err) = sea(&[
            "simulate",
            "examples/scenarios/collision_1dof_damped.toml",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(ok, "{err}");
        let summary: Value = serde_json::from_str(&out).unwrap();
        assert_eq!(summary["rows"], 1001);
        assert_eq!(summary["metrics"]["completed"], true);
    }
    let (ra, rb) = (rows(&a.join("run.csv")), rows(&b.join("run.csv")));
    assert_eq!(ra.len(), 1002);
    assert!(ra[0].starts_with("time,q[joint],theta[joint]"));
    assert_eq!(ra, rb, "a seeded run is repeatable");
    let metrics: Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("metrics.json")).unwrap()).unwrap();
    assert!(metrics["metrics"]["torque_rms_error"].as_f64().unwrap() > 0.0);
    // The link ends at the wall q ≈ 0 (upper end stop), pressed by the compliance law.
    let last: Vec<f64> = ra
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(last[1] > -0.01 && last[1] < 0.01, "final q = {}", last[1]);
}

/// A run that exceeds the divergence bound stops with an error that names the time and
/// the joint, and the rows recorded until then are written.
#[test]
fn diverging_run_keeps_what_was_recorded() {
    let dir = temp_dir("diverge");
    let scenario = dir.with_extension("toml");
    std::fs::create_dir_all(scenario.parent().unwrap()).unwrap();
    let text = std::fs::read_to_string("examples/scenarios/collision_1dof_damped.toml")
        .unwrap()
        .replace(
            "backend = \"reduced\"",
            "backend = \"reduced\"\ndivergence_speed = 0.5",
        )
        .replace(
            "../../robots/",
            &format!("{}/robots/", env!("CARGO_MANIFEST_DIR")),
        );
    std::fs::write(&scenario, text).unwrap();
    let (ok, _, err) = sea(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("diverged at t = ") && err.contains("'joint'"),
        "{err}"
    );
    let recorded = rows(&dir.join("run.csv"));
    assert!(
        recorded.len() > 100 && recorded.len() < 1002,
        "{} rows",
        recorded.len()
    );
    let metrics: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["metrics"]["completed"], false);
    assert!(metrics["error"].as_str().unwrap().contains("joint"));
    std::fs::remove_file(&scenario).ok();
}

/// A scenario with a misspelled key or a bad value is an error naming it.
#[test]
fn bad_scenarios_are_named() {
    let dir = temp_dir("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string("examples/scenarios/collision_1dof_damped.toml")
        .unwrap()
        .replace(
            "../../robots/",
            &format!("{}/robots/", env!("CARGO_MANIFEST_DIR")),
        );
    for (edit, expect) in [
        (good.replace("duration = 1.0", "duraton = 1.0"), "duraton"),
        (
            good.replace("physics_hz = 10000.0", "physics_hz = 1500.0"),
            "whole multiple",
        ),
        (
            good.replace("stiffness = 100.0", "stiffness = [100.0, 5.0]"),
            "control.outer_loop.stiffness",
        ),
        (
            format!("{good}\n[contact]\nstiffness = -5.0\n"),
            "contact.stiffness",
        ),
        (
            format!("{good}\n[contact]\ndamping = 50.0\n")
                .replace("backend = \"reduced\"", "backend = \"rapier\""),
            "contact.damping",
        ),
    ] {
        let path = dir.join("bad.toml");
        std::fs::write(&path, edit).unwrap();
        let (ok, _, err) = sea(&[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(!ok && err.contains(expect), "expected '{expect}' in: {err}");
    }
}

//! `sea simulate` end to end: the files it writes, repeatability of a seeded run, and a
//! diverging run that stops with an error naming time and joint but keeps its recording.

use crate::common::sea;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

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
        // Present but inapplicable, whatever the value: the default stiffness with rapier
        // (and with obstacles, so that only the backend makes it inapplicable).
        (
            format!(
                "{good}\n[[obstacles]]\nkind = \"plane\"\nname = \"floor\"\n\
                 normal = [0.0, 0.0, 1.0]\noffset = -2.0\n[contact]\nstiffness = 1e6\n"
            )
            .replace("backend = \"reduced\"", "backend = \"rapier\""),
            "contact.stiffness",
        ),
        // Contact keys without obstacles touch nothing.
        (
            format!("{good}\n[contact]\nfriction = 0.5\n"),
            "contact.friction: applies only to a scenario with [[obstacles]]",
        ),
        (
            good.replace("velocity = \"differentiate\"", "velocity = \"measured\""),
            "control.estimator.velocity_cutoff_hz",
        ),
        // Rates and durations that would hang, run the wrong time or exhaust memory.
        (
            good.replace("duration = 1.0", "duration = 1e-9"),
            "shorter than one control period",
        ),
        (
            good.replace("control_hz = 1000.0", "control_hz = 0.5")
                .replace("physics_hz = 10000.0", "physics_hz = 5.0"),
            "shorter than one control period",
        ),
        (
            good.replace("duration = 1.0", "duration = 1.0005"),
            "not a whole number of control periods",
        ),
        (
            good.replace("physics_hz = 10000.0", "physics_hz = 1e300"),
            "rates.physics_hz",
        ),
        (
            good.replace("delay_samples = 0", "delay_samples = 1000000000"),
            "sensors.delay_samples",
        ),
        // The implicit midpoint rule needs the reduced backend; a misspelt scheme lists both.
        (
            good.replace(
                "backend = \"reduced\"",
                "backend = \"rapier\"\nintegrator = \"implicit_midpoint\"",
            ),
            "invalid integrator: \"implicit_midpoint\" needs the reduced backend",
        ),
        (
            good.replace(
                "backend = \"reduced\"",
                "backend = \"reduced\"\nintegrator = \"midpoint\"",
            ),
            "unknown variant `midpoint`, expected `implicit_midpoint` or `split_euler`",
        ),
        // A misspelt signal kind lists the valid kinds.
        (
            good.replace("kind = \"step\"", "kind = \"stpe\""),
            "unknown variant `stpe`, expected one of `constant`, `step`, `ramp`, `chirp`, `waypoints`",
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

/// The collision scenario with `duration` seconds, its robot paths absolute, written next
/// to `dir` (so it can run from any directory).
fn long_scenario(dir: &Path, duration: f64) -> PathBuf {
    let path = dir.with_extension("toml");
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let text = std::fs::read_to_string("examples/scenarios/collision_1dof_damped.toml")
        .unwrap()
        .replace("duration = 1.0", &format!("duration = {duration:?}"))
        .replace(
            "../../robots/",
            &format!("{}/robots/", env!("CARGO_MANIFEST_DIR")),
        );
    std::fs::write(&path, text).unwrap();
    path
}

/// Starts `sea simulate scenario --out dir` and waits until it is running (its staging
/// directory exists).
#[cfg(unix)]
fn start_run(scenario: &Path, dir: &Path) -> std::process::Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sea"))
        .args([
            "simulate",
            scenario.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let staging = dir.join(format!(".sea-staging-{}", child.id()));
    for _ in 0..2000 {
        if staging.join("run.csv").exists() {
            return child;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().ok();
    let out = child.wait_with_output().unwrap();
    panic!(
        "the run did not start: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[cfg(unix)]
fn signal(child: &std::process::Child, name: &str) {
    let status = Command::new("kill")
        .args([name, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// The rows of run.csv, and `rows` of metrics.json: the files of one run agree.
fn consistent_outputs(dir: &Path) -> (usize, Value) {
    let csv = rows(&dir.join("run.csv"));
    let header = csv[0].split(',').count();
    assert!(csv.iter().all(|r| r.split(',').count() == header));
    let metrics: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["rows"].as_u64().unwrap() as usize, csv.len() - 1);
    (csv.len() - 1, metrics)
}

/// A second run into a directory in use fails at once, naming it, and the first run is
/// unharmed: it completes with all its rows. (Both exited 0 before, with run.csv an
/// interleaving of the two.)
#[cfg(unix)]
#[test]
fn a_second_run_into_a_directory_in_use_fails_at_once() {
    let dir = temp_dir("busy");
    let scenario = long_scenario(&dir, 300.0);
    let first = start_run(&scenario, &dir);
    let (ok, _, err) = sea(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("is in use by another run"), "{err}");
    let out = first.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (recorded, _) = consistent_outputs(&dir);
    assert_eq!(recorded, 300_001);
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_file(&scenario).ok();
}

/// Interrupted by SIGINT, a run stops at the next control cycle and commits what it
/// simulated as one complete set (run.csv and metrics.json of the same rows, the
/// interruption as its error, exit status 2); killed by SIGKILL it leaves the previous
/// run's outputs as they were, and the next run clears its staging directory.
#[cfg(unix)]
#[test]
fn an_interrupted_run_leaves_complete_outputs() {
    let dir = temp_dir("interrupt");
    let short = long_scenario(&dir.join("short"), 2.0);
    let long = long_scenario(&dir.join("long"), 300.0);
    let out = dir.join("out");
    let (ok, _, err) = sea(&[
        "simulate",
        short.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let previous = std::fs::read(out.join("run.csv")).unwrap();

    let killed = start_run(&long, &out);
    signal(&killed, "-KILL");
    killed.wait_with_output().unwrap();
    assert_eq!(std::fs::read(out.join("run.csv")).unwrap(), previous);
    assert_eq!(consistent_outputs(&out).0, 2001);

    let interrupted = start_run(&long, &out);
    signal(&interrupted, "-INT");
    let result = interrupted.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("interrupted at t = "), "{stderr}");
    let (recorded, metrics) = consistent_outputs(&out);
    assert!(recorded > 0 && recorded < 300_001, "{recorded} rows");
    assert_eq!(metrics["metrics"]["completed"], false);
    assert!(metrics["error"].as_str().unwrap().contains("interrupted"));
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(".sea-staging"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&dir).ok();
}

/// An output directory that cannot be written is an error before the run, naming it.
#[test]
fn an_unwritable_output_directory_is_found_before_the_run() {
    let dir = temp_dir("unwritable");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "not a directory").unwrap();
    let out = file.join("out");
    let (ok, _, err) = sea(&[
        "simulate",
        "examples/scenarios/collision_1dof_damped.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok, "{err}");
    assert!(
        err.contains("cannot write to the output directory") && err.contains("a-file/out"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A joint name with a comma: run.csv's header quotes the fields as RFC 4180 says, so a
/// CSV reader finds one column per channel (quotes inside names: the CSV unit tests).
#[test]
fn joint_names_with_commas_are_quoted_in_run_csv() {
    let dir = temp_dir("quoting");
    std::fs::create_dir_all(&dir).unwrap();
    let rig = std::fs::read_to_string("robots/sea_1dof/sea_1dof.urdf").unwrap();
    let spec = std::fs::read_to_string("robots/sea_1dof/sea_damped.toml").unwrap();
    assert!(rig.contains("name=\"joint\"") && spec.contains("[joints.joint]"));
    std::fs::write(
        dir.join("rig.urdf"),
        rig.replace("name=\"joint\"", "name=\"hip,left\""),
    )
    .unwrap();
    std::fs::write(
        dir.join("sea.toml"),
        spec.replace("[joints.joint", "[joints.\"hip,left\""),
    )
    .unwrap();
    let scenario = std::fs::read_to_string("examples/scenarios/collision_1dof_damped.toml")
        .unwrap()
        .replace("../../robots/sea_1dof/sea_1dof.urdf", "rig.urdf")
        .replace("../../robots/sea_1dof/sea_damped.toml", "sea.toml")
        .replace("duration = 1.0", "duration = 0.01");
    std::fs::write(dir.join("scenario.toml"), scenario).unwrap();
    let out = dir.join("out");
    let (ok, _, err) = sea(&[
        "simulate",
        dir.join("scenario.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let header = rows(&out.join("run.csv"))[0].clone();
    assert!(
        header.starts_with("time,\"q[hip,left]\",\"theta[hip,left]\","),
        "{header}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

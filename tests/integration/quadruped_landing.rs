//! The quadruped example's claims (sea_experiments::quadruped_landing,
//! examples/quadruped_landing.rs), on one shared run of the three cases: ANYmal C on SEAs
//! dropped 15 cm onto the ground. At the same disturbance-observer gain L_dob, the damped
//! SEA tracks the joint torques better than the standard SEA, saturates less, lands and
//! stands again (stable), and keeps the base height closer to the ideal torque source's.
//! What does not hold is left out of the claims and said in the README: the damped SEA's
//! peak foot force is not lower than the standard SEA's.

use sea_experiments::harness::Case;
use sea_experiments::quadruped_landing::{self, CaseMetrics, LandingRun};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::OnceLock;

fn run() -> &'static (LandingRun, BTreeMap<&'static str, CaseMetrics>) {
    static RUN: OnceLock<(LandingRun, BTreeMap<&'static str, CaseMetrics>)> = OnceLock::new();
    RUN.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let run = quadruped_landing::run(&root, &|_, _| {}).unwrap();
        let metrics = run.metrics();
        (run, metrics)
    })
}

/// The set-up the comparison rests on: the stance torque balances the weight (the feet's
/// assumed vertical forces sum to m g, the static balance of `standing_torque`), every case
/// touched the ground hard (a landing, more than 4 m g on one foot), and the ideal case
/// lands and stands again.
#[test]
fn the_robot_lands_on_its_feet_and_the_stance_carries_its_weight() {
    let (run, m) = run();
    let carried: f64 = run.stance_forces.iter().sum();
    assert!(
        (carried - run.weight).abs() < 1e-9 * run.weight,
        "{carried} vs {}",
        run.weight
    );
    for case in Case::ROBOTS {
        assert!(
            m[case.key()].max_contact_force > 4.0 * run.weight,
            "{case:?}: {m:?}"
        );
    }
    assert!(run.case(Case::IDEAL).outcome.error.is_none());
    assert!(m["ideal"].stable, "{m:?}");
    assert_eq!(m["ideal"].deviation_from_ideal, Some(0.0));
}

#[test]
fn damped_sea_tracks_torque_better_than_standard_sea() {
    let (_, m) = run();
    assert!(
        m["damped"].torque_rms_error < m["sea"].torque_rms_error,
        "{m:?}"
    );
    assert!(
        m["damped"].saturation_fraction < m["sea"].saturation_fraction,
        "{m:?}"
    );
}

#[test]
fn damped_sea_lands_and_stands_again() {
    let (run, m) = run();
    assert!(run.case(Case::DAMPED).outcome.error.is_none());
    assert!(m["damped"].stable, "{m:?}");
}

/// The base's path: the damped SEA's base height stays closer to the ideal torque
/// source's than the standard SEA's does.
#[test]
fn damped_sea_base_height_is_closer_to_ideal() {
    let (_, m) = run();
    let deviation = |c: &str| m[c].deviation_from_ideal.unwrap_or(f64::INFINITY);
    assert!(deviation("damped") < deviation("sea"), "{m:?}");
}

/// The files the example promises, written from the shared run.
#[test]
fn writes_metrics_report_csvs_and_figures() {
    let (run, _) = run();
    let dir = std::env::temp_dir().join(format!("sea-quadruped-{}", std::process::id()));
    let out = sea::runs::OutputDir::open(&dir).unwrap();
    run.write(&out).unwrap();
    out.commit().unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    for case in ["ideal", "sea", "damped"] {
        for key in [
            "torque_rms_error",
            "saturation_fraction",
            "max_contact_force",
            "base_height_rms_deviation_from_ideal",
            "motor_torque_hf_rms",
            "stable",
        ] {
            assert!(!json[case][key].is_null(), "{case}.{key}");
        }
        let csv = std::fs::read_to_string(dir.join(case).join("run.csv")).unwrap();
        let header = csv.lines().next().unwrap();
        for column in [
            "base_position[z]",
            "base_angular_velocity[x]",
            "contact_force[LF_SHANK]",
        ] {
            assert!(header.contains(column), "{case}: no {column}");
        }
        assert!(dir.join(case).join("torque_tracking.png").exists());
        assert!(dir.join(case).join("contact_forces.png").exists());
    }
    for f in ["report.md", "base_height.png", "contact_force_LF_FOOT.png"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

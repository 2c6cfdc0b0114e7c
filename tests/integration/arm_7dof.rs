//! The 7-DOF arm example's claims (sea_experiments::arm_7dof, examples/arm_7dof.rs), on one shared run
//! of the three cases: at the same disturbance-observer gain L_dob, the damped SEA tracks
//! the joint torques better than the standard SEA and stays stable, while the standard SEA
//! saturates and does not settle.
//!
//! No claim is made about the peak contact forces: the standard SEA's run is a saturating
//! limit cycle bouncing on a rigid table, and its peak moves with rounding-level changes of
//! the controller's arithmetic (1820 N and 156 N for two evaluations of the same Cartesian
//! law that agree to 1e-15), so "the damped SEA hits no harder" held by chance.

use sea_experiments::arm_7dof::{self, ArmRun, Case, CaseMetrics};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The damped case's scenario file of this repository.
fn scenario() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(arm_7dof::SCENARIO)
}

fn run() -> &'static (ArmRun, BTreeMap<&'static str, CaseMetrics>) {
    static RUN: OnceLock<(ArmRun, BTreeMap<&'static str, CaseMetrics>)> = OnceLock::new();
    RUN.get_or_init(|| {
        let run = arm_7dof::run(&scenario(), &|_, _| {}).unwrap();
        let metrics = run.metrics();
        (run, metrics)
    })
}

/// Same L_dob in both SEA cases (the comparison the example claims), and contact happened.
#[test]
fn cases_share_the_observer_gain_and_touch_the_table() {
    let (run, m) = run();
    assert_eq!(run.observer, 1000.0);
    for case in Case::ROBOTS {
        assert!(m[case.key()].max_contact_force > 10.0, "{case:?}: {m:?}");
    }
    assert_eq!(m["ideal"].deviation_from_ideal, Some(0.0));
}

#[test]
fn damped_sea_tracks_torque_better_than_standard_sea() {
    let (_, m) = run();
    assert!(
        m["damped"].torque_rms_error < m["sea"].torque_rms_error,
        "{m:?}"
    );
}

#[test]
fn damped_sea_is_stable() {
    let (run, m) = run();
    assert!(run.case(Case::DAMPED).outcome.error.is_none());
    assert!(m["damped"].stable, "{m:?}");
}

/// The paper's high-gain standard SEA in a collision: at L_dob = 1000 its motors are at
/// their limit most of the time (measured 97 % of cycles) and it is not stable.
#[test]
fn standard_sea_saturates_and_does_not_settle() {
    let (_, m) = run();
    assert!(m["sea"].saturation_fraction > 0.5, "{m:?}");
    assert!(!m["sea"].stable, "{m:?}");
}

/// The files the example promises, written from the shared run.
#[test]
fn writes_metrics_report_csvs_and_figures() {
    let (run, _) = run();
    let dir = std::env::temp_dir().join(format!("sea-arm-7dof-{}", std::process::id()));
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
            "ee_rms_deviation_from_ideal",
            "motor_torque_hf_rms",
            "stable",
        ] {
            assert!(!json[case][key].is_null(), "{case}.{key}");
        }
        assert!(dir.join(case).join("run.csv").exists());
        assert!(dir.join(case).join("torque_tracking.png").exists());
    }
    for f in ["report.md", "ee_height.png", "contact_force.png"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The damped case once more on the reduced backend (compliant contacts, the `[contact]`
/// defaults) against the shared rapier run (rigid contacts). Once the probe is pressed onto
/// the table the contact force is what the Cartesian spring and gravity compensation ask
/// for, not a property of the contact model, so the mean contact force over the last 0.5 s
/// must agree to 3 % (measured 100.4 N against 101.7 N); the damped SEA must complete and
/// stay stable on either backend.
#[test]
fn compliant_and_rigid_contacts_agree_on_the_resting_push() {
    use sea::runs::scenario::BackendKind;
    let (run, _) = run();
    let rigid = run.case(Case::DAMPED);
    let mut scenario = rigid.detail.scenario.clone();
    scenario.backend = BackendKind::Reduced;
    let mut simulation = scenario.build().unwrap();
    let compliant = simulation.run(|_| {});
    assert!(compliant.error.is_none(), "{:?}", compliant.error);
    let mean_tail = |recording: &sea::sim::Recording| {
        let f = recording.column("contact_force[link_7]").unwrap();
        let tail = &f[f.len() - 500..];
        tail.iter().sum::<f64>() / tail.len() as f64
    };
    let (soft, hard) = (
        mean_tail(&compliant.recording),
        mean_tail(&rigid.outcome.recording),
    );
    println!("resting push: compliant {soft:.2} N, rigid {hard:.2} N");
    assert!(hard > 50.0, "pressed onto the table: {hard} N");
    assert!((soft - hard).abs() < 0.03 * hard, "{soft} N vs {hard} N");
    assert!(sea::runs::is_stable(
        &compliant.recording,
        true,
        &arm_7dof::REST
    ));
}

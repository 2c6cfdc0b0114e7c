//! The sweep engine on the paper's damped-SEA collision (`examples/scenarios/paper_1dof`):
//! a sweep stopped halfway and run again leaves the very `results.csv` of one that was never
//! stopped; a setting the simulation refuses is a row with its error; a 2-D grid gets its
//! heat maps. (The Python tests kill `sea sweep` with SIGKILL for the same check.)

use sea_runs::scenario::ScenarioText;
use sea_runs::sweep::{split_values, Sweep, SweepError, SweepPlan, RESULTS_FILE};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

fn cases() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenarios/paper_1dof")
}

fn sweep() -> Sweep {
    let dir = cases();
    let plan = SweepPlan::new()
        .log("control.torque_loop.observer", 100.0, 1000.0, 3)
        .unwrap()
        .set("robot.damping_per_stiffness", split_values("0,0.2"))
        .unwrap();
    let base = ScenarioText::read(&dir.join("collision_damped.toml")).unwrap();
    Sweep::new(base, plan).unwrap()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sea-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run(s: &Sweep, dir: &Path, stop: &(dyn Fn() -> bool + Sync)) -> Result<(), SweepError> {
    s.run(dir, Some(2), &|_| {}, stop, |results, out| {
        s.draw_heat_maps(results, out, &[])
    })
    .map(|_| ())
}

/// Stopped after two runs, the sweep keeps exactly its finished rows (whole lines); run
/// again it makes only the other four and its results.csv is byte for byte the one of an
/// uninterrupted sweep, rows in plan order.
#[test]
fn a_stopped_sweep_resumes_to_the_uninterrupted_results() {
    let s = sweep();
    let (whole, cut) = (temp("whole"), temp("cut"));
    run(&s, &whole, &|| false).unwrap();
    let started = AtomicUsize::new(0);
    // The stop is asked before every run and at every 1 % of a run: stop on the third run.
    let stop = || started.fetch_add(1, Ordering::SeqCst) > 2 * 101;
    let err = run(&s, &cut, &stop).unwrap_err();
    assert!(
        matches!(err, SweepError::Interrupted { total: 6, .. }),
        "{err}"
    );
    let kept = std::fs::read_to_string(cut.join(RESULTS_FILE)).unwrap();
    let kept_rows = kept.lines().count() - 1;
    assert!(
        (1..6).contains(&kept_rows),
        "{kept_rows} rows kept:\n{kept}"
    );
    assert!(kept.ends_with('\n'));
    run(&s, &cut, &|| false).unwrap();
    let a = std::fs::read_to_string(whole.join(RESULTS_FILE)).unwrap();
    let b = std::fs::read_to_string(cut.join(RESULTS_FILE)).unwrap();
    assert_eq!(a, b);
    // Plan order: the observer slow, the damper fast; D_j = 0 refused by the damped loop.
    let rows: Vec<&str> = a.lines().skip(1).collect();
    assert_eq!(rows.len(), 6);
    assert!(rows[0].starts_with("100.0,0,") && rows[5].starts_with("1000.0,0.2,"));
    assert!(rows[0].contains("damping"), "{}", rows[0]);
    assert!(
        rows[1].ends_with(','),
        "a completed run has no error: {}",
        rows[1]
    );
    assert!(whole.join("heatmap_stable.png").exists());
    assert!(whole.join("heatmap_torque_rms_error.png").exists());
    // One joint: its torque error is the overall one, drawn once.
    assert!(!whole.join("heatmap_torque_rms_error_joint.png").exists());
    std::fs::remove_dir_all(&whole).ok();
    std::fs::remove_dir_all(&cut).ok();
}

/// A misspelt key or a value of the wrong type stops the sweep before any run, naming the
/// override; a directory holding another scenario's sweep is refused.
#[test]
fn bad_sweeps_are_refused_before_any_run() {
    let dir = cases();
    let base = ScenarioText::read(&dir.join("collision_damped.toml")).unwrap();
    let plan = SweepPlan::new()
        .set("control.torque_loop.observr", split_values("1,2"))
        .unwrap();
    let e = Sweep::new(base.clone(), plan).unwrap_err().to_string();
    assert!(e.contains("control.torque_loop.observr"), "{e}");
    let plan = SweepPlan::new()
        .set("sensors.seed", split_values("1,two"))
        .unwrap();
    let e = Sweep::new(base, plan).unwrap_err().to_string();
    assert!(e.contains("sensors.seed=\"two\""), "{e}");
    let out = temp("other");
    run(&sweep(), &out, &|| false).unwrap();
    let other = ScenarioText::read(&dir.join("collision_sea_high.toml")).unwrap();
    let plan = SweepPlan::new()
        .log("control.torque_loop.observer", 100.0, 1000.0, 3)
        .unwrap();
    let e = run(&Sweep::new(other, plan).unwrap(), &out, &|| false).unwrap_err();
    assert!(matches!(e, SweepError::OtherScenario { .. }), "{e}");
    std::fs::remove_dir_all(&out).ok();
}

//! The impedance the joint compliance (31) renders at the rig's link, from the collision
//! scenario of the damped SEA (Table II: K_d = 100, D_d = 20, L_nom = 10, L_dob = 1000,
//! 1 kHz control, q̈ differentiated through a 100 Hz low-pass), and its passivity.

use sea_analysis::response::{damping_study, impedance, log_grid, LinkCondition, LoopSetup};
use sea_analysis::AnalyzeError;
use sea_runs::Scenario;
use std::path::{Path, PathBuf};

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenarios")
}

fn setup(file: &str) -> LoopSetup {
    let path = scenarios().join(file);
    let scenario = Scenario::from_file(&path).unwrap();
    LoopSetup::from_scenario(&scenario, LinkCondition::Free).unwrap()
}

/// Where the torque loop tracks (its integral action makes τ_j = τ_d at low frequency)
/// the rendered impedance is the target: at 0.1 Hz S = −τ_j/q is within 1 % of
/// K_d + jω D_d and Re Z within 1 % of D_d = 20 N·m·s/rad.
#[test]
fn rendered_impedance_is_the_target_at_low_frequency() {
    let grid = log_grid(0.1, 495.0, 200);
    let z = &impedance(&setup("collision_1dof_damped.toml"), &grid).unwrap()[0];
    let (s, target) = (z.stiffness.value[0], z.target_stiffness.value[0]);
    assert!(
        (s - target).norm() < 0.01 * target.norm(),
        "{s} against {target}"
    );
    assert!((z.real_part[0] - 20.0).abs() < 0.2, "{}", z.real_part[0]);
    assert!(z.passivity.stable);
}

/// Measured, not derived: at the Table II gains the damped SEA is not passive between
/// about 40 and 126 Hz (Re Z down to −22 N·m·s/rad near 82 Hz: D_d q̈ in τ̇_d comes from a
/// differentiated, 100 Hz low-passed encoder signal and lags), and a larger physical damper
/// makes it worse: min Re Z falls monotonically as D_j goes 25 → 400 N·m·s/rad. Checked as
/// inequalities (a band inside 30–150 Hz; the order of the minima), so that a change of
/// the loop that moves them is noticed.
#[test]
fn damped_sea_is_not_passive_near_80_hz_and_more_damper_makes_it_worse() {
    let grid = log_grid(0.1, 495.0, 200);
    let s = setup("collision_1dof_damped.toml");
    let z = &impedance(&s, &grid).unwrap()[0];
    let p = &z.passivity;
    assert!(p.min_real_part < 0.0, "{p:?}");
    assert!(p.at_hz > 30.0 && p.at_hz < 150.0, "{p:?}");
    assert!(
        p.non_passive_bands
            .iter()
            .all(|[a, b]| *a > 30.0 && *b < 150.0),
        "{p:?}"
    );
    let study = damping_study(&s, &[0.25, 0.5, 1.0, 2.0, 4.0], &grid).unwrap();
    let minima: Vec<f64> = study.iter().map(|c| c.passivity[0].min_real_part).collect();
    assert!(minima.windows(2).all(|w| w[1] < w[0]), "{minima:?}");
}

/// Bad input: no joint compliance (the torque-reference chirp) names
/// control.outer_loop.kind; a zero damper for the damped-SEA law names the damping scale.
#[test]
fn impedance_errors_name_the_culprit() {
    let grid = log_grid(0.1, 495.0, 20);
    let chirp = setup("paper_1dof/chirp_damped.toml");
    match impedance(&chirp, &grid).unwrap_err() {
        AnalyzeError::Unsupported { key, .. } => assert_eq!(key, "control.outer_loop.kind"),
        other => panic!("{other}"),
    }
    let s = setup("collision_1dof_damped.toml");
    match damping_study(&s, &[0.0], &grid).unwrap_err() {
        AnalyzeError::InvalidOption { option, .. } => assert_eq!(option, "damping scale"),
        other => panic!("{other}"),
    }
}

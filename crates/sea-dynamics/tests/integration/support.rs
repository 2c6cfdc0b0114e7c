//! Where the tests find their inputs, and how the property tests are run.

use proptest::test_runner::Config;
use std::path::PathBuf;

/// The repository's root (fixtures and published robots are named from it).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `robots/published/ROBOT/ROBOT.urdf`.
pub fn urdf_path(robot: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../robots/published/{robot}/{robot}.urdf"))
}

/// The property tests' runner settings: 32 cases (override with `PROPTEST_CASES`), no
/// regression file (the runners are driven by hand, one per robot, so there is no source
/// file to attach regressions to; a failure prints the shrunk state instead).
pub fn proptest_config() -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(32);
    Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    }
}

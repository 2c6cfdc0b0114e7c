//! A run of an hour in bounded memory: the 1-DOF collision scenario for 3600 s (3.6 million
//! control cycles, 36 million physics steps) streamed through the sinks `sea simulate`
//! uses (the CSV file, the metrics, the figures). The heap may not grow with the duration:
//! its peak growth over the whole run is bounded by what the sinks hold at most (one
//! 65 536-sample FFT block per joint, 4000 points per figure curve, the CSV buffer), a few
//! megabytes, while holding the rows in memory would take 3.6e6 × 12 × 8 B = 346 MB.
//!
//! The heap measurement counts the allocations and frees of this test's thread only
//! ([`sea_test_support::peak_heap_growth_in`]), so the other tests of the binary may run
//! meanwhile.

use sea_runs::figures::RunFigures;
use sea_runs::{CsvFile, MetricsSink, Scenario};
use sea_sim::RowSink;
use std::ops::ControlFlow;
use std::path::PathBuf;

#[test]
fn an_hour_of_the_rig_runs_in_bounded_memory() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/scenarios/collision_1dof_damped.toml");
    let mut scenario = Scenario::from_file(&path).unwrap();
    scenario.duration = 3600.0;
    let mut simulation = scenario.build().unwrap();
    let rows = simulation.rows().unwrap();
    assert_eq!(rows, 3_600_001);
    let csv_path = std::env::temp_dir().join(format!("sea-long-run-{}.csv", std::process::id()));
    let mut csv = CsvFile::create(&csv_path).unwrap();
    let mut metrics = MetricsSink::new(1000.0).unwrap();
    let mut figures = RunFigures::new(rows as usize, (0.0, 3600.0));
    let mut result = Ok(());
    let growth = sea_test_support::peak_heap_growth_in(|| {
        let mut sinks: [&mut dyn RowSink; 3] = [&mut csv, &mut metrics, &mut figures];
        result = simulation.run_into(&mut sinks, |_| ControlFlow::Continue(()));
    });
    result.unwrap();
    csv.finish().unwrap();
    let bytes = std::fs::metadata(&csv_path).unwrap().len();
    std::fs::remove_file(&csv_path).ok();
    println!(
        "peak heap growth {:.2} MB over the run; run.csv {:.0} MB",
        growth as f64 / 1e6,
        bytes as f64 / 1e6
    );
    assert!(growth < 16_000_000, "heap grew by {growth} bytes");
    assert!(
        bytes > 300_000_000,
        "the CSV holds every row: {bytes} bytes"
    );
    assert_eq!(metrics.rows(), 3_600_001);
    let m = metrics.finish(true);
    assert_eq!(m.duration, 3600.0);
    assert!(m.torque_rms_error.is_finite() && m.motor_torque_hf_rms.is_finite());
}

//! The command line shared by the three-case robot examples (`arm_7dof`,
//! `quadruped_landing`): lock the output directory, run the cases with a progress bar
//! each, write and commit the outputs, print the metrics.

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use sea::runs::OutputDir;
use sea_experiments::harness::Case;
use std::error::Error;
use std::path::Path;
use std::process::ExitCode;

/// Runs `run` (which reports each case's progress through its argument), writes its
/// result with `write` into the output directory `out` and prints `metrics` of it (JSON).
pub fn run_cases<R>(
    out: &Path,
    run: impl FnOnce(&(dyn Fn(Case, f64) + Sync)) -> Result<R, Box<dyn Error>>,
    write: impl FnOnce(&R, &OutputDir) -> Result<(), Box<dyn Error>>,
    metrics: impl FnOnce(&R) -> serde_json::Value,
) -> ExitCode {
    let dir = match OutputDir::open(out) {
        Ok(dir) => dir,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let bars = MultiProgress::new();
    let style = ProgressStyle::with_template("{prefix:>7} [{bar:40}] {percent:>3}% ({elapsed})")
        .expect("a valid template")
        .progress_chars("=> ");
    let bar: Vec<ProgressBar> = Case::ROBOTS
        .iter()
        .map(|c| {
            let b = bars.add(ProgressBar::new(1000));
            b.set_style(style.clone());
            b.set_prefix(c.key());
            b
        })
        .collect();
    let index = |c: Case| Case::ROBOTS.iter().position(|&x| x == c).unwrap_or(0);
    let result =
        run(&|case, f| bar[index(case)].set_position((f * 1000.0) as u64)).and_then(|result| {
            bar.iter().for_each(ProgressBar::finish);
            write(&result, &dir)?;
            dir.commit()?;
            Ok(result)
        });
    match result {
        Ok(result) => {
            println!(
                "{}",
                serde_json::to_string_pretty(&metrics(&result)).unwrap_or_default()
            );
            println!(
                "wrote {} (report.md, metrics.json, CSVs, figures)",
                out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

//! Reproduces the paper's simulations on the 1-DOF rig (Figs. 4–8, Tables I–II,
//! section III): `cargo run --release --example paper_1dof -- --out DIR`.
//!
//! Writes DIR/metrics.json, DIR/report.md, one CSV per run and the figures; the logic is
//! `sea_experiments::paper_1dof`, this is its command line. The output directory is locked
//! and checked before the runs, and written whole at the end (`sea::runs::OutputDir`).

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use sea::runs::{interrupt, OutputDir};
use sea_experiments::paper_1dof::{claims, fig4, write_outputs, Reproduction, Settings, CASES_DIR};
use sea_experiments::paper_sensitivity::{sensitivity_variations, SensitivityStudy};
use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;

/// Runs the chirp (Fig. 4) and the collision (Figs. 5–8) for SEA high gain, SEA low gain,
/// the damped SEA and the ideal torque source, the Fig. 4 study (link blocked and free,
/// with and without torque noise) and the sensitivity study.
#[derive(Parser)]
struct Args {
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Noise seed of every case (default: the case files' seed, 1).
    #[arg(long)]
    seed: Option<u64>,
    /// Skip the sensitivity study (the default runs it into DIR/sensitivity/results.csv,
    /// resumable, and adds its table to report.md).
    #[arg(long)]
    no_sensitivity: bool,
    /// The directory of the case files (default: this repository's
    /// examples/scenarios/paper_1dof).
    #[arg(long)]
    cases: Option<PathBuf>,
}

fn main() -> ExitCode {
    match run(&Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<(), Box<dyn Error>> {
    let cases = args
        .cases
        .clone()
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(CASES_DIR));
    let out = OutputDir::open(&args.out)?;
    let settings = match args.seed {
        Some(seed) => Settings::default().with("sensors.seed", seed as i64),
        None => Settings::default(),
    };
    let study = (!args.no_sensitivity)
        .then(|| SensitivityStudy::new(&cases, sensitivity_variations()))
        .transpose()?;
    let bar = ProgressBar::new(Reproduction::run_count() as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg:40} [{bar:40}] {pos}/{len} ({elapsed})")?
            .progress_chars("=> "),
    );
    let run = Reproduction::run(&cases, &settings, &|label| {
        bar.set_message(label.to_string());
        bar.inc(1);
    })
    .and_then(|run| {
        bar.set_message("Fig. 4 revisited (18 runs)");
        Ok((fig4::run(&cases, &settings)?, run))
    });
    let table = match (&run, &study) {
        (Ok(_), Some(study)) => {
            // From now on Ctrl-C stops the study after the running variations; the
            // finished ones stay in sensitivity/results.csv for the next run.
            interrupt::install_handler();
            bar.set_message("sensitivity study (variations)");
            bar.set_length(0);
            let result = study.run(
                &args.out.join("sensitivity"),
                None,
                &|p| {
                    bar.set_length(p.total as u64);
                    bar.set_position(p.finished as u64);
                },
                &interrupt::requested,
            );
            Some(result.map(|(_, table)| table))
        }
        _ => None,
    };
    bar.finish_and_clear();
    let (fig4_rows, run) = run?;
    let table = table.transpose()?;
    write_outputs(&run, &fig4_rows, table.as_deref(), &out)?;
    let files = out.commit()?;
    let metrics = run.metrics()?;
    for c in claims(&metrics) {
        println!(
            "{} {}: {}",
            if c.holds { "holds" } else { "FAILS" },
            c.id,
            c.measured
        );
    }
    println!("wrote {} files to {}", files.len(), args.out.display());
    Ok(())
}

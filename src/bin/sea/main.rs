//! The `sea` command.

mod bench;
mod check;
mod dynamics;
mod simulate;
mod timing;

use clap::{Parser, Subcommand};
use std::io::Write;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "sea",
    version,
    about = "Series elastic actuators with physical damping: dynamics, control, simulation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Rigid-body dynamics of a URDF at one state, as one JSON object.
    Dynamics(dynamics::Args),
    /// Time every algorithm on a URDF (median ns per call), as one JSON object.
    Bench(bench::Args),
    /// Validate a URDF and its SEA spec; print joints, masses, limits, spring-dampers and
    /// each SEA joint's natural frequency and damping ratio, as one JSON object.
    Check(check::Args),
    /// Run a scenario file; writes run.csv, metrics.json and figures to --out.
    Simulate(simulate::Args),
}

/// Loading options shared by the subcommands that read a URDF.
#[derive(clap::Args)]
pub struct UrdfArgs {
    /// The robot's URDF file.
    pub urdf: std::path::PathBuf,
    /// Accept link inertias that break the triangle inequality (some published models do).
    #[arg(long)]
    pub allow_nonphysical_inertia: bool,
}

impl UrdfArgs {
    pub fn load(&self) -> Result<sea::dynamics::Model, Box<dyn std::error::Error>> {
        let options = sea::dynamics::LoadOptions {
            check_triangle_inequality: !self.allow_nonphysical_inertia,
        };
        sea::dynamics::Model::from_urdf_file_with(&self.urdf, options).map_err(|e| match e {
            sea::dynamics::UrdfError::TriangleInequality { .. } => {
                format!("{e}\n  (--allow-nonphysical-inertia loads it anyway)").into()
            }
            e => e.into(),
        })
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Dynamics(args) => dynamics::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Check(args) => check::run(&args),
    };
    match result {
        Ok(json) => {
            // A closed pipe (`sea dynamics … | head`) is not an error of ours.
            let _ = writeln!(std::io::stdout(), "{json}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            // Our errors carry their causes in their messages.
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

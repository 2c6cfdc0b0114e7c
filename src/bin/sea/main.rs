//! The `sea` command.

mod analyze;
mod bench;
mod check;
mod dynamics;
mod identify;
mod simulate;
mod sweep;

use clap::{CommandFactory, FromArgMatches, Subcommand};
use std::io::Write;
use std::process::ExitCode;

#[derive(clap::Parser)]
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
    /// Run a scenario over a grid of values of its keys (and noise seeds), in parallel;
    /// writes results.csv (resumable) and, for 2-D grids, heat maps to --out.
    Sweep(sweep::Args),
    /// Fit each joint's K_j, D_j, B, link damping and friction to a log; writes the SEA
    /// spec to --out and prints the estimates with 95 % intervals, as one JSON object.
    Identify(identify::Args),
    /// Frequency analysis of a closed-loop scenario's torque loop, linearised at its
    /// initial state: Bode diagrams, bandwidth, peak, margins, largest stable L_dob; writes
    /// analysis.json and PNGs to --out and prints a summary, as one JSON object.
    Analyze(analyze::Args),
}

/// Loading options shared by the subcommands that read a URDF.
#[derive(clap::Args)]
pub struct UrdfArgs {
    /// The robot's URDF file.
    pub urdf: std::path::PathBuf,
    /// Refuse what is only doubtful (point masses, triangle inequality, massless links,
    /// reversed limits, a mimic of a missing joint): every load warning becomes an error.
    #[arg(long)]
    pub strict: bool,
    /// Accepted for older scripts: the default now loads such inertias (with a warning).
    #[arg(long)]
    pub allow_nonphysical_inertia: bool,
}

impl UrdfArgs {
    /// Loads the robot (fixed base, or a free-flyer root with `floating`); its warnings
    /// are printed to stderr once, unless `quiet` (a command that lists them itself).
    pub fn load_with(
        &self,
        floating: bool,
        quiet: bool,
    ) -> Result<sea::dynamics::Model, Box<dyn std::error::Error>> {
        use sea::dynamics::{LoadOptions, RootJoint};
        let root = if floating {
            RootJoint::FreeFlyer
        } else {
            RootJoint::Fixed
        };
        let options = LoadOptions::default()
            .with_strict(self.strict)
            .with_root(root);
        let model = sea::dynamics::Model::from_urdf_file_with(&self.urdf, options)?;
        if !quiet {
            for w in model.warnings() {
                eprintln!("warning: {}: {w}", self.urdf.display());
            }
        }
        Ok(model)
    }

    /// [`UrdfArgs::load_with`] for a fixed base, printing the warnings.
    pub fn load(&self) -> Result<sea::dynamics::Model, Box<dyn std::error::Error>> {
        self.load_with(false, false)
    }
}

fn main() -> ExitCode {
    // The matches as well as the parsed arguments: `sea sweep` reads the order of its axes.
    let matches = Cli::command().get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let result = match cli.command {
        Command::Dynamics(args) => dynamics::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Sweep(args) => sweep::run(
            &args,
            matches
                .subcommand_matches("sweep")
                .expect("the sweep subcommand"),
        ),
        Command::Check(args) => check::run(&args),
        Command::Identify(args) => identify::run(&args),
        Command::Analyze(args) => analyze::run(&args),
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

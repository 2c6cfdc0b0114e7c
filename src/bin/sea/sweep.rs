//! `sea sweep SCENARIO --set KEY=V1,V2,… [--set …] [--log KEY=LO:HI:N] [--seeds N] --out DIR`
//!
//! A grid over scenario keys (and noise seeds), run in parallel on every core
//! ([`sea::runs::sweep`]): `DIR/results.csv` gets one row per run as it finishes, so an
//! interrupted sweep (Ctrl-C, SIGTERM, a kill) keeps every finished run, and the same
//! command run again makes only the rest. A complete sweep rewrites `results.csv` in plan
//! order and, for a 2-D grid, draws the heat maps.

use clap::ArgMatches;
use indicatif::{ProgressBar, ProgressStyle};
use sea::runs::sweep::{split_values, Mark, Sweep, SweepError, SweepPlan};
use sea::runs::{interrupt, scenario::ScenarioText};
use sea::sim::SimError;
use serde_json::{json, Value};
use std::error::Error;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The base scenario file (TOML; see docs/scenarios.md).
    scenario: PathBuf,
    /// An axis: a dotted scenario key and its values, `KEY=V1,V2,…` (TOML values; a bare
    /// word is a string). SEA-spec values: robot.damping_scale, robot.friction_scale,
    /// robot.damping_per_stiffness. Axes (--set and --log) vary in the order given, the
    /// last fastest; a 2-D grid's heat maps have the first across and the second up.
    #[arg(long = "set", value_name = "KEY=V1,V2,…")]
    set: Vec<String>,
    /// An axis of N log-spaced values from LO to HI, `KEY=LO:HI:N`.
    #[arg(long = "log", value_name = "KEY=LO:HI:N")]
    log: Vec<String>,
    /// Run every grid point with the noise seeds 1…N (sensors.seed).
    #[arg(long)]
    seeds: Option<u64>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    workers: Option<usize>,
    /// An operating point to mark on the heat maps: the two swept keys' values and a
    /// label, `X,Y[,LABEL]`.
    #[arg(long = "mark", value_name = "X,Y[,LABEL]")]
    mark: Vec<String>,
    /// Directory for results.csv and the heat maps (a rerun into it resumes the sweep).
    #[arg(long)]
    out: PathBuf,
}

fn log_axis(text: &str) -> Result<(String, f64, f64, usize), SimError> {
    let bad = || SimError::InvalidConfig {
        field: format!("--log '{text}'"),
        reason: "needs KEY=LO:HI:N (LO, HI positive numbers, N a whole number ≥ 2)".into(),
    };
    let (key, range) = text.split_once('=').ok_or_else(bad)?;
    let parts: Vec<&str> = range.split(':').collect();
    let [lo, hi, n] = parts[..] else {
        return Err(bad());
    };
    Ok((
        key.trim().to_string(),
        lo.trim().parse().map_err(|_| bad())?,
        hi.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    ))
}

/// Whether each axis option of the command line is a `--log` (true) or a `--set`, in the
/// order given: clap keeps each option's values in order, and their interleaving in the
/// indices of `matches` (the sweep subcommand's).
fn axis_kinds(matches: &ArgMatches) -> Vec<bool> {
    let positions = |id: &str, is_log: bool| {
        matches
            .indices_of(id)
            .into_iter()
            .flatten()
            .map(move |i| (i, is_log))
    };
    let mut tagged: Vec<(usize, bool)> = positions("set", false)
        .chain(positions("log", true))
        .collect();
    tagged.sort_unstable();
    tagged.into_iter().map(|(_, is_log)| is_log).collect()
}

/// The plan of the command line: the `--set` and `--log` axes in the order given (the first
/// is across the heat maps, the second up), then the seeds.
fn plan(args: &Args, matches: &ArgMatches) -> Result<SweepPlan, SimError> {
    let mut plan = SweepPlan::new();
    let (mut sets, mut logs) = (args.set.iter(), args.log.iter());
    for is_log in axis_kinds(matches) {
        if is_log {
            let (key, lo, hi, n) = log_axis(logs.next().expect("counted"))?;
            plan = plan.log(&key, lo, hi, n)?;
        } else {
            let s = sets.next().expect("counted");
            let (key, values) = s.split_once('=').ok_or_else(|| SimError::InvalidConfig {
                field: format!("--set '{s}'"),
                reason: "needs KEY=V1,V2,…".into(),
            })?;
            plan = plan.set(key.trim(), split_values(values))?;
        }
    }
    if let Some(n) = args.seeds {
        plan = plan.seeds(n)?;
    }
    Ok(plan)
}

/// Runs the sweep of `args`; `matches` are the sweep subcommand's (for the order of the axes).
pub fn run(args: &Args, matches: &ArgMatches) -> Result<Value, Box<dyn Error>> {
    let marks = args
        .mark
        .iter()
        .map(|m| Mark::parse(m))
        .collect::<Result<Vec<_>, _>>()?;
    let sweep = Sweep::new(ScenarioText::read(&args.scenario)?, plan(args, matches)?)?;
    let bar = ProgressBar::new(sweep.points().len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "sweep [{bar:40}] {pos}/{len} runs, {msg} ({elapsed}, ETA {eta})",
        )?
        .progress_chars("=> "),
    );
    interrupt::install_handler(); // from now on Ctrl-C stops the sweep instead of the process
    let result = sweep.run(
        &args.out,
        args.workers,
        &|p| {
            bar.set_position(p.finished as u64);
            bar.set_message(format!("{} failed", p.failed));
        },
        &interrupt::requested,
        |results, out| sweep.draw_heat_maps(results, out, &marks),
    );
    bar.finish_and_clear();
    let report = result.map_err(|e| match e {
        SweepError::Interrupted { .. } => format!("{e}").into(),
        other => Box::<dyn Error>::from(other),
    })?;
    Ok(json!({
        "scenario": args.scenario,
        "parameters": sweep.layout().parameters,
        "runs": report.total,
        "ran": report.ran,
        "skipped": report.skipped,
        "failed": report.failed,
        "wall_time_s": report.wall_time_s,
        "files": report.files,
    }))
}

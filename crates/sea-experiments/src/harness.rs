//! The harness every experiment of this crate runs on: the cases an experiment compares
//! ([`Case`]), its cases' simulations run side by side ([`run_cases`]), what each run
//! leaves ([`CaseRun`]), and the per-case numbers and table of the robot examples' reports
//! ([`CaseMetrics`], [`report_table`]).

use sea_runs::{is_stable, MetricsError, RunMetrics, Stability};
use sea_sim::{RunOutcome, Simulation};
use serde::ser::{Serialize, SerializeMap, Serializer};
use std::collections::BTreeMap;

/// L_nom,v of the standard-SEA loop (29)–(30) in the robots' `"sea"` case, Table II.
pub const SEA_NOMINAL_VELOCITY: f64 = 10.0;
/// L_nom,p of the standard-SEA loop (29)–(30) in the robots' `"sea"` case, Table II.
pub const SEA_NOMINAL_POSITION: f64 = 25.0;

/// The actuator and torque loop of a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Actuator {
    /// τ_j ≡ τ_d.
    IdealTorqueSource,
    /// Standard SEA (D_j = 0), PD+DOB (29)–(30).
    StandardSea,
    /// Damped SEA, DOB (20) corrected, (21).
    DampedSea,
}

/// One case of an experiment: what its run is called in `metrics.json`, file names and
/// reports ([`Case::key`]), its legend ([`Case::label`]), and its actuator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Case {
    key: &'static str,
    label: &'static str,
    actuator: Actuator,
}

impl Case {
    /// The ideal torque source (the reference every case deviates from).
    pub const IDEAL: Case = Case::new("ideal", "ideal torque source", Actuator::IdealTorqueSource);
    /// The robots' standard SEA, at the paper's high gains (Table II) and the damped case's
    /// L_dob.
    pub const SEA: Case = Case::new("sea", "standard SEA", Actuator::StandardSea);
    /// The paper's standard SEA with Table II's high gains.
    pub const SEA_HIGH: Case = Case::new("sea_high", "SEA high gain", Actuator::StandardSea);
    /// The paper's standard SEA with Table II's low gains.
    pub const SEA_LOW: Case = Case::new("sea_low", "SEA low gain", Actuator::StandardSea);
    /// The physically damped SEA.
    pub const DAMPED: Case = Case::new("damped", "damped SEA", Actuator::DampedSea);
    /// The three cases of the robot examples (the arm, the quadruped), in report order.
    pub const ROBOTS: [Case; 3] = [Case::IDEAL, Case::SEA, Case::DAMPED];

    const fn new(key: &'static str, label: &'static str, actuator: Actuator) -> Self {
        Self {
            key,
            label,
            actuator,
        }
    }

    /// The key in `metrics.json` and in file names.
    pub fn key(self) -> &'static str {
        self.key
    }

    /// The legend label.
    pub fn label(self) -> &'static str {
        self.label
    }

    /// The actuator and its torque loop.
    pub fn actuator(self) -> Actuator {
        self.actuator
    }
}

/// One case's run: the case, the title of its figures, the recording (and the error that
/// stopped the run early, if any), its metrics, and what the experiment keeps besides
/// (`detail`: the scenario as run, a derived path, …).
#[derive(Debug)]
pub struct CaseRun<D = ()> {
    /// Which case.
    pub case: Case,
    /// The title of its figures.
    pub title: String,
    /// The recording, and the error that stopped the run early, if any.
    pub outcome: RunOutcome,
    /// The sea-runs metrics of the recording.
    pub metrics: RunMetrics,
    /// What the experiment keeps of the case besides.
    pub detail: D,
}

/// A case ready to run: the case, the title of its figures, its simulation, and what the
/// experiment keeps of it.
pub struct Prepared<D> {
    /// Which case.
    pub case: Case,
    /// The title of its figures.
    pub title: String,
    /// The simulation, built.
    pub simulation: Simulation,
    /// What the experiment keeps of the case.
    pub detail: D,
}

/// Runs every prepared case to its end, side by side (one thread each: an experiment
/// compares a handful of runs, which then end together), and hands back each case's run
/// with its metrics at the simulation's control rate, and the simulation (for its model
/// and final state), in the order given; `progress(case, fraction)` is called from the
/// threads now and then.
pub fn run_cases<D: Send>(
    cases: Vec<Prepared<D>>,
    progress: &(dyn Fn(Case, f64) + Sync),
) -> Result<Vec<(CaseRun<D>, Simulation)>, MetricsError> {
    let finished: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = cases
            .into_iter()
            .map(|mut p| {
                scope.spawn(move || {
                    let outcome = p.simulation.run(|f| progress(p.case, f));
                    (p, outcome)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a simulation thread panicked"))
            .collect()
    });
    finished
        .into_iter()
        .map(|(p, outcome)| {
            let metrics = RunMetrics::compute(
                &outcome.recording,
                p.simulation.rates().control_hz,
                outcome.error.is_none(),
            )?;
            let run = CaseRun {
                case: p.case,
                title: p.title,
                outcome,
                metrics,
                detail: p.detail,
            };
            Ok((run, p.simulation))
        })
        .collect()
}

/// The case `case` of `runs`.
///
/// # Panics
/// If it was not run (every experiment runs each of its cases).
pub fn case_run<D>(runs: &[CaseRun<D>], case: Case) -> &CaseRun<D> {
    runs.iter()
        .find(|c| c.case == case)
        .expect("every case is run")
}

/// The numbers the robot examples' `metrics.json` gives per case.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CommonMetrics {
    /// RMS over time and joints of τ_j − τ_d [N·m] ([`RunMetrics::torque_rms_error`]).
    pub torque_rms_error: f64,
    /// Share of control cycles with some motor torque at its limit.
    pub saturation_fraction: f64,
    /// Largest total contact force on a link \[N\].
    pub max_contact_force: f64,
    /// RMS of τ_m above 50 Hz over joints [N·m] (chattering).
    pub motor_torque_hf_rms: f64,
    /// Completed and at rest at the end ([`is_stable`] with the example's criterion).
    pub stable: bool,
}

impl CommonMetrics {
    /// The numbers of one case's `metrics`, "stable" by `rest` on its `outcome`.
    pub fn new(metrics: &RunMetrics, outcome: &RunOutcome, rest: &Stability) -> Self {
        Self {
            torque_rms_error: metrics.torque_rms_error,
            saturation_fraction: metrics.saturation_fraction,
            max_contact_force: metrics.max_contact_force,
            motor_torque_hf_rms: metrics.motor_torque_hf_rms,
            stable: is_stable(&outcome.recording, outcome.error.is_none(), rest),
        }
    }
}

/// The numbers of one case in a robot example's `metrics.json`: the [`CommonMetrics`] and
/// the experiment's deviation from the ideal case, under the experiment's name for it.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseMetrics {
    /// Torque tracking, saturation, contact force, chattering, "stable".
    pub common: CommonMetrics,
    /// The key of the deviation in `metrics.json` (`ee_rms_deviation_from_ideal`, …).
    pub deviation_key: &'static str,
    /// The RMS deviation of the experiment's measure of motion from the ideal case's (0 for
    /// "ideal"); `None` when the case or the ideal one stopped early (no common time grid).
    pub deviation_from_ideal: Option<f64>,
}

impl std::ops::Deref for CaseMetrics {
    type Target = CommonMetrics;

    fn deref(&self) -> &CommonMetrics {
        &self.common
    }
}

impl Serialize for CaseMetrics {
    /// The common numbers, then the deviation under its key.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let c = &self.common;
        let mut map = serializer.serialize_map(Some(6))?;
        map.serialize_entry("torque_rms_error", &c.torque_rms_error)?;
        map.serialize_entry("saturation_fraction", &c.saturation_fraction)?;
        map.serialize_entry("max_contact_force", &c.max_contact_force)?;
        map.serialize_entry("motor_torque_hf_rms", &c.motor_torque_hf_rms)?;
        map.serialize_entry("stable", &c.stable)?;
        map.serialize_entry(self.deviation_key, &self.deviation_from_ideal)?;
        map.end()
    }
}

/// A robot example's `metrics.json`: `{CASE: CaseMetrics}` for `runs`, "stable" by `rest`,
/// the deviation from the ideal case (`deviation_key`) measured by `deviation` on a case's
/// run and the ideal one's.
pub fn case_metrics<D>(
    runs: &[CaseRun<D>],
    rest: &Stability,
    deviation_key: &'static str,
    deviation: impl Fn(&CaseRun<D>, &CaseRun<D>) -> Option<f64>,
) -> BTreeMap<&'static str, CaseMetrics> {
    let ideal = case_run(runs, Case::IDEAL);
    runs.iter()
        .map(|c| {
            (
                c.case.key(),
                CaseMetrics {
                    common: CommonMetrics::new(&c.metrics, &c.outcome, rest),
                    deviation_key,
                    deviation_from_ideal: deviation(c, ideal),
                },
            )
        })
        .collect()
}

/// The metrics table of a robot example's report (its deviation column headed
/// `deviation`), what "stable" means under `rest`, and the errors of the runs that stopped
/// early.
pub fn report_table<D>(
    deviation: &str,
    metrics: &BTreeMap<&'static str, CaseMetrics>,
    rest: &Stability,
    runs: &[CaseRun<D>],
) -> String {
    let mut s = format!(
        "| case | torque RMS error [N·m] | saturation fraction | max contact force [N] \
         | {deviation} | τ_m RMS > 50 Hz [N·m] | stable |\n|---|---|---|---|---|---|---|\n"
    );
    for case in Case::ROBOTS {
        let m = &metrics[case.key()];
        s += &format!(
            "| {} | {:.3} | {:.3} | {:.1} | {} | {:.3} | {} |\n",
            case.key(),
            m.torque_rms_error,
            m.saturation_fraction,
            m.max_contact_force,
            m.deviation_from_ideal
                .map_or("–".into(), |d| format!("{d:.4}")),
            m.motor_torque_hf_rms,
            m.stable
        );
    }
    s += &format!(
        "\n\"stable\": the run completed with every state and joint torque below {:e} \
         in magnitude, and over the last {} s no motor torque was at its limit in more \
         than {} % of the cycles and every joint's RMS velocity was below {} rad/s.\n",
        rest.bound,
        rest.window,
        100.0 * rest.saturated_share,
        rest.settled_speed
    );
    for c in runs {
        if let Some(e) = &c.outcome.error {
            s += &format!("\n`{}` stopped early: {e}\n", c.case.key());
        }
    }
    s
}

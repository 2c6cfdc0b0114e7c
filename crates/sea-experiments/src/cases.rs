//! The three actuator cases the robot examples compare ([`crate::arm_7dof`],
//! [`crate::quadruped_landing`]), and running their simulations side by side.

use sea_runs::{is_stable, RunMetrics, Stability};
use sea_sim::{RunOutcome, Simulation};
use serde::Serialize;

/// L_nom,v of the standard-SEA loop (29)–(30) in the `"sea"` case, Table II.
pub const SEA_NOMINAL_VELOCITY: f64 = 10.0;
/// L_nom,p of the standard-SEA loop (29)–(30) in the `"sea"` case, Table II.
pub const SEA_NOMINAL_POSITION: f64 = 25.0;

/// One of the three actuator / torque-loop cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Case {
    /// τ_j ≡ τ_d.
    Ideal,
    /// Standard SEA, PD+DOB (29)–(30).
    Sea,
    /// Damped SEA, DOB (20) corrected, (21).
    Damped,
}

impl Case {
    /// All cases, in the order they are reported.
    pub const ALL: [Case; 3] = [Case::Ideal, Case::Sea, Case::Damped];

    /// The key in metrics.json.
    pub fn name(self) -> &'static str {
        match self {
            Case::Ideal => "ideal",
            Case::Sea => "sea",
            Case::Damped => "damped",
        }
    }
}

/// Runs every simulation of `built` to its end, one thread each, and hands back each
/// case's `T`, its simulation (for its model and final state) and its outcome, in the order
/// given; `progress(case, fraction)` is called from the threads now and then.
pub fn run_in_parallel<T: Send>(
    built: Vec<(Case, T, Simulation)>,
    progress: &(dyn Fn(Case, f64) + Sync),
) -> Vec<(Case, T, Simulation, RunOutcome)> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = built
            .into_iter()
            .map(|(case, extra, mut simulation)| {
                scope.spawn(move || {
                    let outcome = simulation.run(|f| progress(case, f));
                    (case, extra, simulation, outcome)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a simulation thread panicked"))
            .collect()
    })
}

/// The numbers metrics.json gives per case in both examples (each adds its own deviation
/// from the ideal case).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CommonMetrics {
    /// RMS over time and joints of τ_j − τ_d [N·m] ([`RunMetrics::torque_rms_error`]).
    pub torque_rms_error: f64,
    /// Share of control cycles with some motor torque at its limit.
    pub saturation_fraction: f64,
    /// Largest total contact force on a link [N].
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

/// The metrics table of a report (its deviation column headed `deviation`, read from each
/// case's metrics by `deviation_of`), what "stable" means under `rest`, and the errors of
/// the runs that stopped early (`errors`, per case).
pub fn report_table<'e, M: std::ops::Deref<Target = CommonMetrics>>(
    deviation: &str,
    metrics: &std::collections::BTreeMap<&'static str, M>,
    deviation_of: impl Fn(&M) -> Option<f64>,
    rest: &Stability,
    errors: impl Iterator<Item = (Case, Option<&'e sea_sim::SimError>)>,
) -> String {
    let mut s = format!(
        "| case | torque RMS error [N·m] | saturation fraction | max contact force [N] \
         | {deviation} | τ_m RMS > 50 Hz [N·m] | stable |\n|---|---|---|---|---|---|---|\n"
    );
    for case in Case::ALL {
        let m = &metrics[case.name()];
        s += &format!(
            "| {} | {:.3} | {:.3} | {:.1} | {} | {:.3} | {} |\n",
            case.name(),
            m.torque_rms_error,
            m.saturation_fraction,
            m.max_contact_force,
            deviation_of(m).map_or("–".into(), |d| format!("{d:.4}")),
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
    for (case, e) in errors {
        if let Some(e) = e {
            s += &format!("\n`{}` stopped early: {e}\n", case.name());
        }
    }
    s
}

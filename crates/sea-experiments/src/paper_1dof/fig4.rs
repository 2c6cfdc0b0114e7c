//! Fig. 4 revisited (issue 15): the chirp of Fig. 4 for both SEA gain sets and the damped
//! SEA, with the link blocked and with the link free, each with the case files' sensors,
//! without the torque-sensor noise, and with ideal sensors ([`Sensors`]): 18 runs, in
//! parallel.
//!
//! - Blocked: `chirp_CASE.toml`, the link pressed into the end stop by the chirp's 10 N·m
//!   offset (the torque bench of the paper reproduction's Fig. 4).
//! - Free: `chirp_free_CASE.toml`, the link at rest half a radian from the wall, the same
//!   sweep with zero mean.
//!
//! Both sweep τ_d = offset + 5 w(t) sin φ(t), 2 → 8 Hz over 2 s, under the same Tukey window
//! w ([`TAPER`] s sin² ramps, the signal's `taper`): it keeps the free link from drifting,
//! and in both conditions it removes the step in τ̇_d at the start of an unwindowed sweep,
//! whose transient (decaying at the nominal poles) otherwise dominates the noise-free error.
//! So the measured error is the tracking of the sweep itself, which the frequency responses
//! of `sea analyze` (|T − 1|, the noise gain to τ_m) explain.

use super::{prepare, run_prepared, Case, Experiment, PaperError, Settings, CASES};
use sea_sim::JointSignal;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Length of each ramp of the chirp's window in every run of the study \[s\].
pub const TAPER: f64 = 0.25;

/// How the link is held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Link {
    /// Pressed into the end stop (`chirp_CASE.toml`).
    Blocked,
    /// Free, away from the stops (`chirp_free_CASE.toml`).
    Free,
}

impl Link {
    /// Both, in the order of the table.
    pub const ALL: [Link; 2] = [Link::Blocked, Link::Free];

    /// The scenario file of `case`.
    pub fn file(self, case: Case) -> String {
        match self {
            Link::Blocked => Experiment::Chirp.file(case),
            Link::Free => format!("chirp_free_{}.toml", case.key()),
        }
    }
}

/// The sensors of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sensors {
    /// As in the case files: 0.05 N·m torque-sensor noise, 2¹⁶- and 2¹⁸-count encoders.
    CaseFiles,
    /// The case files' encoders, no torque-sensor noise (`sensors.torque_noise_std = 0`).
    NoTorqueNoise,
    /// No torque-sensor noise and exact encoders: the linear model's sensors.
    Ideal,
}

impl Sensors {
    /// All three, in the order of the table.
    pub const ALL: [Sensors; 3] = [Sensors::CaseFiles, Sensors::NoTorqueNoise, Sensors::Ideal];

    /// `settings` with this level's overrides.
    fn apply(self, settings: &Settings) -> Settings {
        let s = settings.clone();
        match self {
            Sensors::CaseFiles => s,
            Sensors::NoTorqueNoise => s.with("sensors.torque_noise_std", 0.0),
            Sensors::Ideal => s
                .with("sensors.torque_noise_std", 0.0)
                .with("sensors.link_encoder_counts", "exact")
                .with("sensors.motor_encoder_counts", "exact"),
        }
    }

    /// The label in the table.
    pub fn label(self) -> &'static str {
        match self {
            Sensors::CaseFiles => "case files",
            Sensors::NoTorqueNoise => "no torque noise",
            Sensors::Ideal => "ideal",
        }
    }
}

/// One run of the study.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Fig4Row {
    /// [`Case::key`].
    pub case: &'static str,
    /// How the link is held.
    pub link: Link,
    /// The sensors.
    pub sensors: Sensors,
    /// RMS of τ_j − τ_d over the run [N·m].
    pub torque_rms_error: f64,
    /// Share of control cycles with |τ_m| at its limit.
    pub saturation_fraction: f64,
    /// RMS of τ_m above 50 Hz [N·m]: what the noise gain to τ_m makes of the sensor noise.
    pub motor_torque_hf_rms: f64,
    /// The largest |q − q(0)| of the run \[rad\]: the free link's excursion (it does not
    /// drift), the blocked link's give in the stop.
    pub link_excursion: f64,
}

/// The 18 runs of the case directory `dir`, with `settings` applied to every case (plus the
/// window and the [`Sensors`] overrides), side by side; rows in the order case × link ×
/// sensors.
pub fn run(dir: &Path, settings: &Settings) -> Result<Vec<Fig4Row>, PaperError> {
    let cases = Experiment::Chirp.cases();
    let items: Vec<(Case, Link, Sensors)> = cases
        .iter()
        .flat_map(|&case| {
            Link::ALL
                .into_iter()
                .flat_map(move |link| Sensors::ALL.map(|sensors| (case, link, sensors)))
        })
        .collect();
    let prepared = items
        .iter()
        .map(|&(case, link, sensors)| {
            let s = sensors.apply(
                &settings
                    .clone()
                    .with("control.outer_loop.torque.taper", TAPER),
            );
            prepare(dir, &link.file(case), case, &s, false)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let runs = run_prepared(prepared, &|_| {})?;
    Ok(items
        .iter()
        .zip(runs)
        .map(|(&(case, link, sensors), r)| {
            let q = r.signal(JointSignal::LinkPosition);
            let q0 = q.first().copied().unwrap_or(f64::NAN);
            Fig4Row {
                case: case.key(),
                link,
                sensors,
                torque_rms_error: r.metrics.torque_rms_error,
                saturation_fraction: r.metrics.saturation_fraction,
                motor_torque_hf_rms: r.metrics.motor_torque_hf_rms,
                link_excursion: q.iter().fold(0.0, |m, x| f64::max(m, (x - q0).abs())),
            }
        })
        .collect())
}

/// The study's table (markdown).
pub fn table(rows: &[Fig4Row]) -> String {
    let mut s = String::from(
        "| case | link | sensors | torque_rms_error [N·m] | saturation_fraction | τ_m hf rms [N·m] | link excursion [rad] |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let label = CASES
            .into_iter()
            .find(|c| c.key() == r.case)
            .map_or(r.case, Case::label);
        let _ = writeln!(
            s,
            "| {label} | {} | {} | {:.3} | {:.3} | {:.2} | {:.4} |",
            match r.link {
                Link::Blocked => "blocked",
                Link::Free => "free",
            },
            r.sensors.label(),
            r.torque_rms_error,
            r.saturation_fraction,
            r.motor_torque_hf_rms,
            r.link_excursion
        );
    }
    s
}

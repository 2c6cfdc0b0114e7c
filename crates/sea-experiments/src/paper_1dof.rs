//! Reproduction of the paper's simulations on its 1-DOF rig (Table I): the chirp torque
//! test of Fig. 4 and the collision of section III-B steps 3)–4) (Figs. 5–8), for the cases
//! of Table II (SEA high gain, SEA low gain, damped SEA) and the ideal torque source.
//!
//! The cases are the scenario files of a directory given to [`Reproduction::run`] (the
//! repository's is `examples/scenarios/paper_1dof/`, [`CASES_DIR`]);
//! [`Settings`] change the open settings (noise, rates, friction, the B q̈ source) of all of
//! them at once, for the sensitivity study ([`crate::paper_sensitivity`]). [`Reproduction::run`] runs every case,
//! [`Reproduction::metrics`] gives the numbers of `metrics.json` ([`PaperMetrics`]),
//! [`claims`] states the paper's claims as inequalities on them, and [`write_outputs`]
//! writes CSVs, figures and `report.md`. `examples/paper_1dof.rs` is the command line.

pub mod fig4;

pub use crate::harness::Case;
use crate::harness::{run_cases, CaseRun, Prepared};
use sea_runs::figures::{overlay, stacked, FigureError, PanelSpec};
use sea_runs::scenario::{
    CompensationChoice, ControlSection, Override, ScenarioText, TorqueLoopSection,
};
use sea_runs::{is_stable, rms_difference, MetricsError, OutputDir, OutputError, Scenario};
use sea_sim::{Channel, JointSignal, SimError};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Where the repository keeps the case files, relative to its root.
pub const CASES_DIR: &str = "examples/scenarios/paper_1dof";

/// The cases of the paper, in the order of the figures: the ideal torque source (section
/// III-B, the reference of Fig. 6), the standard SEA (29)–(30) with Table II's high and
/// low gains, and the physically damped SEA, (20) corrected + (21), Table II.
pub const CASES: [Case; 4] = [Case::IDEAL, Case::SEA_HIGH, Case::SEA_LOW, Case::DAMPED];

/// The two simulated experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Experiment {
    /// Fig. 4: τ_d = chirp 2 → 8 Hz, output blocked at the end stop.
    Chirp,
    /// Section III-B 3)–4): q_d steps from −π/12 to +π/12, the end stop at q = 0 stops
    /// the link (Figs. 5–8).
    Collision,
}

impl Experiment {
    /// The key in `metrics.json` and in the file names.
    pub fn key(self) -> &'static str {
        match self {
            Experiment::Chirp => "chirp",
            Experiment::Collision => "collision",
        }
    }

    /// The cases the paper shows for it (the chirp has no ideal case).
    pub fn cases(self) -> &'static [Case] {
        match self {
            Experiment::Chirp => &[Case::SEA_HIGH, Case::SEA_LOW, Case::DAMPED],
            Experiment::Collision => &CASES,
        }
    }

    /// The scenario file of `case`, in the case directory.
    pub fn file(self, case: Case) -> String {
        format!("{}_{}.toml", self.key(), case.key())
    }
}

/// Changes to the open settings of every case file: dotted-key overrides of the scenario
/// (the keys of `docs/scenarios.md`, SEA-spec values through `robot.friction_scale`), the
/// same for every case, with a label for the report. Keys under `control.torque_loop.` do
/// not apply to the ideal torque source (it has no torque loop) and are left out of its
/// case.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Settings {
    label: Option<String>,
    overrides: Vec<Override>,
}

impl Settings {
    /// The same, with `key = value` added (checked when a case is read with it).
    pub fn with(mut self, key: &str, value: impl Into<toml::Value>) -> Self {
        let value = value.into();
        self.overrides.push(
            Override::new(key, value).unwrap_or_else(|e| panic!("a dotted key in code: {e}")),
        );
        self
    }

    /// The same under `label` in the report.
    pub fn labelled(mut self, label: &str) -> Self {
        self.label = Some(label.to_string());
        self
    }

    /// The overrides, in order.
    pub fn overrides(&self) -> &[Override] {
        &self.overrides
    }

    /// The label, or the overrides as `key=value` ("defaults" when there are none).
    pub fn describe(&self) -> String {
        match (&self.label, self.overrides.is_empty()) {
            (Some(l), _) => l.clone(),
            (None, true) => "defaults".into(),
            (None, false) => self
                .overrides
                .iter()
                .map(Override::to_string)
                .collect::<Vec<_>>()
                .join(", "),
        }
    }

    /// The overrides that apply to `case` (the ideal source has no torque loop to set).
    pub(crate) fn for_case(&self, case: Case) -> Vec<Override> {
        self.overrides
            .iter()
            .filter(|o| !(case == Case::IDEAL && o.key().starts_with("control.torque_loop.")))
            .cloned()
            .collect()
    }
}

fn compensation_name(c: CompensationChoice) -> &'static str {
    match c {
        CompensationChoice::Off => "off",
        CompensationChoice::Numeric => "numeric",
        CompensationChoice::Model => "model",
    }
}

/// Why the reproduction could not be run or written.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    /// A case file could not be read, built or run.
    #[error("case '{file}': {source}")]
    Case {
        /// The scenario file.
        file: String,
        /// The cause.
        #[source]
        source: SimError,
    },
    /// A case file has no `[stability]`, which the claims on stability need.
    #[error("case '{file}': no [stability] table (the collision's claims judge stability)")]
    NoStability {
        /// The scenario file.
        file: String,
    },
    /// The SEA spec of a case lacks the end stop the collision needs.
    #[error("case '{file}': the SEA spec has no end stop on the rig's joint")]
    NoEndStop {
        /// The scenario file.
        file: String,
    },
    /// Two runs could not be compared.
    #[error(transparent)]
    Metrics(#[from] MetricsError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// What the reproduction keeps of a case besides its run.
#[derive(Debug)]
pub struct PaperCase {
    /// The scenario as run (with the [`Settings`] applied).
    pub scenario: Scenario,
    /// The upper end stop of the joint \[rad\] (the wall).
    pub wall: f64,
    /// Bounded and settled by the case file's `[stability]` (false without one).
    pub stable: bool,
}

impl CaseRun<PaperCase> {
    /// The rig joint's recorded `signal`.
    pub fn signal(&self, signal: JointSignal) -> &[f64] {
        self.outcome
            .recording
            .get(Channel::Joint(signal, 0))
            .expect("a run records every signal of its joints")
    }

    /// The recorded times \[s\].
    pub fn time(&self) -> &[f64] {
        self.outcome.recording.time()
    }
}

/// The scenario `file` of `dir` as `case` with `settings`, built; `needs_stability`: refuse
/// a file without `[stability]`.
fn prepare(
    dir: &Path,
    file: &str,
    case: Case,
    settings: &Settings,
    needs_stability: bool,
) -> Result<Prepared<PaperCase>, PaperError> {
    let file = file.to_string();
    let wrap = |source: SimError| PaperError::Case {
        file: file.clone(),
        source,
    };
    let scenario = ScenarioText::read(&dir.join(&file))
        .and_then(|text| text.with_overrides(&settings.for_case(case)))
        .and_then(|text| text.scenario())
        .map_err(wrap)?;
    if needs_stability && scenario.stability.is_none() {
        return Err(PaperError::NoStability { file });
    }
    let simulation = scenario.build().map_err(wrap)?;
    let wall = simulation.sea_joints().end_stops()[0]
        .as_ref()
        .map(|s| s.upper)
        .ok_or_else(|| PaperError::NoEndStop { file: file.clone() })?;
    Ok(Prepared {
        case,
        title: scenario.name.clone(),
        simulation,
        detail: PaperCase {
            scenario,
            wall,
            stable: false,
        },
    })
}

/// Runs `prepared` side by side ([`run_cases`]) and judges each by its scenario's
/// `[stability]`; `progress(case)` is called as each run ends.
fn run_prepared(
    prepared: Vec<Prepared<PaperCase>>,
    progress: &(dyn Fn(Case) + Sync),
) -> Result<Vec<CaseRun<PaperCase>>, PaperError> {
    let runs = run_cases(prepared, &|case, f| {
        if f >= 1.0 {
            progress(case)
        }
    })?;
    Ok(runs
        .into_iter()
        .map(|(mut run, _)| {
            let completed = run.outcome.error.is_none();
            let stability = run.detail.scenario.stability.as_ref();
            run.detail.stable =
                stability.is_some_and(|s| is_stable(&run.outcome.recording, completed, s));
            run
        })
        .collect())
}

/// Every case of both experiments, run with the same [`Settings`].
#[derive(Debug)]
pub struct Reproduction {
    /// What was changed from the case files.
    pub settings: Settings,
    /// Fig. 4, one run per [`Experiment::Chirp`] case.
    pub chirp: Vec<CaseRun<PaperCase>>,
    /// Figs. 5–8, one run per case.
    pub collision: Vec<CaseRun<PaperCase>>,
}

impl Reproduction {
    /// Number of runs [`Reproduction::run`] makes.
    pub fn run_count() -> usize {
        Experiment::Chirp.cases().len() + Experiment::Collision.cases().len()
    }

    /// Runs every case of the case directory `dir` with `settings`, the cases of each
    /// experiment side by side; `progress(label)` is called as each run ends.
    pub fn run(
        dir: &Path,
        settings: &Settings,
        progress: &(dyn Fn(&str) + Sync),
    ) -> Result<Self, PaperError> {
        let runs = |experiment: Experiment| -> Result<Vec<CaseRun<PaperCase>>, PaperError> {
            let needs_stability = experiment == Experiment::Collision;
            let prepared = experiment
                .cases()
                .iter()
                .map(|&case| prepare(dir, &experiment.file(case), case, settings, needs_stability))
                .collect::<Result<Vec<_>, _>>()?;
            run_prepared(prepared, &|case| {
                progress(&format!("{} {}", experiment.key(), case.key()))
            })
        };
        let chirp = runs(Experiment::Chirp)?;
        let collision = runs(Experiment::Collision)?;
        Ok(Self {
            settings: settings.clone(),
            chirp,
            collision,
        })
    }

    /// The run of `case` in `experiment`.
    pub fn get(&self, experiment: Experiment, case: Case) -> Option<&CaseRun<PaperCase>> {
        let runs = match experiment {
            Experiment::Chirp => &self.chirp,
            Experiment::Collision => &self.collision,
        };
        runs.iter().find(|r| r.case == case)
    }

    /// The numbers of `metrics.json`.
    pub fn metrics(&self) -> Result<PaperMetrics, PaperError> {
        let chirp = self
            .chirp
            .iter()
            .map(|r| {
                (
                    r.case.key(),
                    ChirpMetrics {
                        torque_rms_error: r.metrics.torque_rms_error,
                        saturation_fraction: r.metrics.saturation_fraction,
                    },
                )
            })
            .collect();
        let ideal = self.get(Experiment::Collision, Case::IDEAL);
        let mut collision = BTreeMap::new();
        for r in &self.collision {
            let deviation = match ideal {
                Some(ideal) if ideal.outcome.error.is_none() && r.outcome.error.is_none() => {
                    let q = r
                        .outcome
                        .recording
                        .channels()
                        .name(Channel::Joint(JointSignal::LinkPosition, 0));
                    Some(rms_difference(
                        (r.case.key(), &r.outcome.recording),
                        ("ideal", &ideal.outcome.recording),
                        &[&q],
                    )?)
                }
                _ => None,
            };
            collision.insert(
                r.case.key(),
                CollisionMetrics {
                    torque_rms_error: r.metrics.torque_rms_error,
                    saturation_fraction: r.metrics.saturation_fraction,
                    max_rebound: max_rebound(r.signal(JointSignal::LinkPosition), r.detail.wall),
                    link_rms_deviation_from_ideal: deviation,
                    motor_torque_hf_rms: r.metrics.motor_torque_hf_rms,
                    stable: r.detail.stable,
                },
            );
        }
        Ok(PaperMetrics { chirp, collision })
    }
}

/// After the first contact (the first sample with q ≥ `wall`), the largest distance the
/// link moves back from the wall, `max(wall − q)` over the rest of the run \[rad\]; `None`
/// when the link never reaches the wall.
pub fn max_rebound(q: &[f64], wall: f64) -> Option<f64> {
    let first = q.iter().position(|&x| x >= wall)?;
    Some(q[first..].iter().fold(0.0, |m, &x| f64::max(m, wall - x)))
}

/// Per case of the chirp (Fig. 4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ChirpMetrics {
    /// RMS of τ_j − τ_d [N·m].
    pub torque_rms_error: f64,
    /// Share of control cycles with |τ_m| at its limit.
    pub saturation_fraction: f64,
}

/// Per case of the collision (Figs. 5–8).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CollisionMetrics {
    /// RMS of τ_j − τ_d [N·m].
    pub torque_rms_error: f64,
    /// Share of control cycles with |τ_m| at its limit.
    pub saturation_fraction: f64,
    /// [`max_rebound`] \[rad\]; `null` when the link never reached the wall.
    pub max_rebound: Option<f64>,
    /// RMS of q − q_ideal over the run \[rad\]; `null` when either run diverged.
    pub link_rms_deviation_from_ideal: Option<f64>,
    /// RMS of τ_m above 50 Hz [N·m] (the chattering of Fig. 10).
    pub motor_torque_hf_rms: f64,
    /// Bounded and settled (the case file's `[stability]`: over the last 0.3 s slower than
    /// 0.05 rad/s RMS, the motor at its limit in at most 5 % of the cycles).
    pub stable: bool,
}

/// `metrics.json`: `{"chirp": {CASE: ...}, "collision": {CASE: ...}}`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PaperMetrics {
    /// Keyed by [`Case::key`], without `ideal`.
    pub chirp: BTreeMap<&'static str, ChirpMetrics>,
    /// Keyed by [`Case::key`].
    pub collision: BTreeMap<&'static str, CollisionMetrics>,
}

impl PaperMetrics {
    /// The chirp numbers of `case` (NaN where the case was not run).
    pub fn chirp(&self, case: Case) -> ChirpMetrics {
        self.chirp.get(case.key()).copied().unwrap_or(ChirpMetrics {
            torque_rms_error: f64::NAN,
            saturation_fraction: f64::NAN,
        })
    }

    /// The collision numbers of `case` (NaN / unstable where the case was not run).
    pub fn collision(&self, case: Case) -> CollisionMetrics {
        self.collision
            .get(case.key())
            .copied()
            .unwrap_or(CollisionMetrics {
                torque_rms_error: f64::NAN,
                saturation_fraction: f64::NAN,
                max_rebound: None,
                link_rms_deviation_from_ideal: None,
                motor_torque_hf_rms: f64::NAN,
                stable: false,
            })
    }
}

/// One of the paper's claims, as an inequality on the metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// Short identifier (`"damped_barely_saturates"`, ...).
    pub id: &'static str,
    /// The claim and where the paper makes it.
    pub statement: &'static str,
    /// The inequality with our numbers in it.
    pub measured: String,
    /// Whether it holds.
    pub holds: bool,
}

/// The paper's simulation claims (section III-C, Figs. 4–8, 10) as inequalities on `m`.
/// A missing or diverged run makes its claims fail (NaN compares false).
pub fn claims(m: &PaperMetrics) -> Vec<Claim> {
    let (high, low, damped, ideal) = (
        m.collision(Case::SEA_HIGH),
        m.collision(Case::SEA_LOW),
        m.collision(Case::DAMPED),
        m.collision(Case::IDEAL),
    );
    let dev = |c: CollisionMetrics| c.link_rms_deviation_from_ideal.unwrap_or(f64::NAN);
    // A link that never reaches the wall is as far from the ideal as it gets: +∞ here.
    let rebound = |c: CollisionMetrics| c.max_rebound.unwrap_or(f64::INFINITY);
    let mut out = Vec::new();
    let mut claim = |id, statement, measured: String, holds: bool| {
        out.push(Claim {
            id,
            statement,
            measured,
            holds,
        })
    };
    claim(
        "chirp_high_tracks_better_than_low",
        "Fig. 4: the high-gain SEA tracks the chirp better than the low-gain SEA",
        format!(
            "rms(τ_j − τ_d) high {:.2} < low {:.2} N·m",
            m.chirp(Case::SEA_HIGH).torque_rms_error,
            m.chirp(Case::SEA_LOW).torque_rms_error
        ),
        m.chirp(Case::SEA_HIGH).torque_rms_error < m.chirp(Case::SEA_LOW).torque_rms_error,
    );
    claim(
        "chirp_damped_tracks_best",
        "Sec. III-C-2 (tracking without sacrificing gains): the damped SEA tracks the chirp at least as well as either SEA",
        format!(
            "rms damped {:.2} < min(high {:.2}, low {:.2}) N·m",
            m.chirp(Case::DAMPED).torque_rms_error,
            m.chirp(Case::SEA_HIGH).torque_rms_error,
            m.chirp(Case::SEA_LOW).torque_rms_error
        ),
        m.chirp(Case::DAMPED).torque_rms_error
            < m.chirp(Case::SEA_HIGH)
                .torque_rms_error
                .min(m.chirp(Case::SEA_LOW).torque_rms_error),
    );
    claim(
        "high_gain_saturates",
        "Fig. 5a: the high-gain SEA's motor torque hits saturation through much of the collision",
        format!("saturation high {:.3} > 0.3", high.saturation_fraction),
        high.saturation_fraction > 0.3,
    );
    claim(
        "damped_barely_saturates",
        "Fig. 8a: the damped SEA is not saturated except for short instants",
        format!("saturation damped {:.3} < 0.05", damped.saturation_fraction),
        damped.saturation_fraction < 0.05,
    );
    claim(
        "low_gain_saturates_less_than_high",
        "Fig. 7a vs 5a: lowering the SEA gains reduces saturation",
        format!(
            "saturation low {:.3} < high {:.3}",
            low.saturation_fraction, high.saturation_fraction
        ),
        low.saturation_fraction < high.saturation_fraction,
    );
    claim(
        "low_gain_not_saturated",
        "Fig. 7a: the low-gain SEA's motor torque is not saturated",
        format!("saturation low {:.3} < 0.05", low.saturation_fraction),
        low.saturation_fraction < 0.05,
    );
    claim(
        "damped_tracks_best_in_collision",
        "Fig. 8b vs 5b, 7b: the damped SEA tracks τ_d better than either SEA",
        format!(
            "rms damped {:.2} < min(high {:.2}, low {:.2}) N·m",
            damped.torque_rms_error, high.torque_rms_error, low.torque_rms_error
        ),
        damped.torque_rms_error < high.torque_rms_error.min(low.torque_rms_error),
    );
    claim(
        "link_motion_order",
        "Fig. 6: link motion closest to the ideal for the damped SEA, then the low-gain, then the high-gain SEA",
        format!(
            "rms(q − q_ideal) damped {:.4} < low {:.4} < high {:.4} rad",
            dev(damped),
            dev(low),
            dev(high)
        ),
        dev(damped) < dev(low) && dev(low) < dev(high),
    );
    claim(
        "sea_bounces_more_than_damped",
        "Fig. 6: the standard SEA bounces on the wall, the damped SEA behaves like the ideal",
        format!(
            "rebound damped {:.4} < high {:.4} and < low {:.4} rad (ideal {:.4}; inf: never reached the wall)",
            rebound(damped),
            rebound(high),
            rebound(low),
            rebound(ideal)
        ),
        damped.max_rebound.is_some()
            && rebound(damped) < rebound(high)
            && rebound(damped) < rebound(low),
    );
    claim(
        "sea_chatters_more",
        "Fig. 10 / Sec. IV: the SEA's motor torque chatters, the damped SEA's does not (above 50 Hz)",
        format!(
            "hf rms damped {:.2} < min(high {:.2}, low {:.2}) / 2 N·m",
            damped.motor_torque_hf_rms, high.motor_torque_hf_rms, low.motor_torque_hf_rms
        ),
        damped.motor_torque_hf_rms < 0.5 * high.motor_torque_hf_rms.min(low.motor_torque_hf_rms),
    );
    claim(
        "damped_and_ideal_stable",
        "Sec. III-C-2: the damped SEA (like the ideal source) is robust against the collision",
        format!("stable: damped {}, ideal {}", damped.stable, ideal.stable),
        damped.stable && ideal.stable,
    );
    claim(
        "high_gain_not_stabilized",
        "Sec. III-C-1: high gains did not stabilize the SEA in the collision",
        format!("stable: high {}", high.stable),
        !high.stable,
    );
    claim(
        "low_gain_more_robust",
        "Sec. III-C-1: with low gains the SEA was more robust against the collision (settles at the wall)",
        format!("stable: low {}", low.stable),
        low.stable,
    );
    out
}

/// `metrics.json`: the [`PaperMetrics`] and, when the study was run, its rows under
/// `fig4_revisited`.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MetricsJson<'a> {
    /// `chirp` and `collision`.
    #[serde(flatten)]
    pub paper: &'a PaperMetrics,
    /// [`fig4::run`]'s rows (the key is left out when there are none).
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    pub fig4_revisited: &'a [fig4::Fig4Row],
}

/// Writes into `out`: `metrics.json` ([`MetricsJson`]), one CSV per run
/// (`chirp_sea_high.csv`, `collision_damped.csv`, ...), the figures `fig4_chirp.png`,
/// `fig5_sea_high.png`, `fig6_link_position.png`, `fig7_sea_low.png`, `fig8_damped.png`,
/// and `report.md` (settings, metrics, claims, the `fig4` study's table and the
/// `sensitivity` table if given, [`crate::paper_sensitivity::sensitivity_table`]). They
/// take their place in the directory when `out` is committed.
pub fn write_outputs(
    run: &Reproduction,
    fig4: &[fig4::Fig4Row],
    sensitivity: Option<&str>,
    out: &OutputDir,
) -> Result<(), PaperError> {
    let metrics = run.metrics()?;
    out.write_json(
        "metrics.json",
        &MetricsJson {
            paper: &metrics,
            fig4_revisited: fig4,
        },
    )?;
    for (experiment, runs) in [
        (Experiment::Chirp, &run.chirp),
        (Experiment::Collision, &run.collision),
    ] {
        for r in runs {
            let name = format!("{}_{}.csv", experiment.key(), r.case.key());
            out.write_csv(name, &r.outcome.recording)?;
        }
    }
    write_figures(run, out.staging())?;
    out.write(
        "report.md",
        report(run, &metrics, fig4, sensitivity).as_bytes(),
    )?;
    Ok(())
}

/// One curve of a figure: (legend label, time, values).
type Series<'a> = (&'a str, &'a [f64], &'a [f64]);

fn torque_panel<'a>(
    caption: &'a str,
    r: &'a CaseRun<PaperCase>,
    series: &'a mut Vec<Series<'a>>,
) -> PanelSpec<'a> {
    series.push((
        "τ_d (desired)",
        r.time(),
        r.signal(JointSignal::DesiredTorque),
    ));
    series.push((
        "τ_j (joint torque)",
        r.time(),
        r.signal(JointSignal::JointTorque),
    ));
    PanelSpec {
        caption,
        y_label: "torque [N·m]",
        series,
        saturation: None,
    }
}

fn write_figures(run: &Reproduction, dir: &Path) -> Result<Vec<PathBuf>, PaperError> {
    let mut written = Vec::new();
    let missing = |what: &str| FigureError::InvalidSeries {
        path: dir.to_path_buf(),
        reason: format!("no {what} run"),
    };
    // Fig. 4: τ_j and τ_d in the chirp, one panel per case.
    let captions = [
        "(a) SEA high gain",
        "(b) SEA low gain",
        "(c) physically damped SEA",
    ];
    let mut series: Vec<Vec<Series>> = vec![Vec::new(); 3];
    let mut panels = Vec::new();
    for ((case, caption), s) in [Case::SEA_HIGH, Case::SEA_LOW, Case::DAMPED]
        .into_iter()
        .zip(captions)
        .zip(series.iter_mut())
    {
        let r = run
            .get(Experiment::Chirp, case)
            .ok_or_else(|| missing("chirp"))?;
        panels.push(torque_panel(caption, r, s));
    }
    let path = dir.join("fig4_chirp.png");
    stacked(
        &path,
        "Fig. 4: torque tracking of a 2 → 8 Hz chirp (output blocked at the end stop)",
        &panels,
    )?;
    written.push(path);
    // Figs. 5, 7, 8: (a) motor torque with saturation, (b) τ_j and τ_d in the collision.
    for (case, number) in [(Case::SEA_HIGH, 5), (Case::SEA_LOW, 7), (Case::DAMPED, 8)] {
        let r = run
            .get(Experiment::Collision, case)
            .ok_or_else(|| missing("collision"))?;
        let motor = [(
            "τ_m (motor torque)",
            r.time(),
            r.signal(JointSignal::MotorTorque),
        )];
        let mut torques = Vec::new();
        let panels = [
            PanelSpec {
                caption: "(a) control input",
                y_label: "motor torque [N·m]",
                series: &motor,
                saturation: Some((r.time(), r.signal(JointSignal::Saturated))),
            },
            torque_panel("(b) joint torque tracking", r, &mut torques),
        ];
        let path = dir.join(format!("fig{number}_{}.png", case.key()));
        stacked(
            &path,
            &format!("Fig. {number}: collision, {}", case.label()),
            &panels,
        )?;
        written.push(path);
    }
    // Fig. 6: q of every case on one axis.
    let series: Vec<Series> = run
        .collision
        .iter()
        .map(|r| {
            (
                r.case.label(),
                r.time(),
                r.signal(JointSignal::LinkPosition),
            )
        })
        .collect();
    let path = dir.join("fig6_link_position.png");
    overlay(
        &path,
        "Fig. 6: link position q in the collision (end stop at q = 0)",
        "q [rad]",
        &series,
    )?;
    written.push(path);
    Ok(written)
}

fn fmt_opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("–".into(), |v| format!("{v:.digits$}"))
}

/// The metrics tables (markdown) of `m`.
pub fn metrics_tables(m: &PaperMetrics) -> String {
    let mut s = String::new();
    s.push_str(
        "| chirp (Fig. 4) | torque_rms_error [N·m] | saturation_fraction |\n|---|---|---|\n",
    );
    for case in Experiment::Chirp.cases() {
        let c = m.chirp(*case);
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} |",
            case.label(),
            c.torque_rms_error,
            c.saturation_fraction
        );
    }
    s.push_str("\n| collision (Figs. 5–8) | torque_rms_error [N·m] | saturation_fraction | max_rebound [rad] | link_rms_deviation_from_ideal [rad] | motor_torque_hf_rms [N·m] | stable |\n|---|---|---|---|---|---|---|\n");
    for case in CASES {
        let c = m.collision(case);
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {} | {} | {:.2} | {} |",
            case.label(),
            c.torque_rms_error,
            c.saturation_fraction,
            fmt_opt(c.max_rebound, 4),
            fmt_opt(c.link_rms_deviation_from_ideal, 4),
            c.motor_torque_hf_rms,
            c.stable
        );
    }
    s
}

/// The claims table (markdown) of `m`.
pub fn claims_table(m: &PaperMetrics) -> String {
    let mut s = String::from("| claim | measured | holds |\n|---|---|---|\n");
    for c in claims(m) {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            c.statement,
            c.measured,
            if c.holds { "yes" } else { "**no**" }
        );
    }
    s
}

fn report(
    run: &Reproduction,
    m: &PaperMetrics,
    fig4: &[fig4::Fig4Row],
    sensitivity: Option<&str>,
) -> String {
    let mut s =
        String::from("# The paper on the 1-DOF rig: Figs. 4–8, Tables I–II, section III\n\n");
    let _ = writeln!(
        s,
        "Case files: `{CASES_DIR}/` (Table I rig `robots/sea_1dof/`, Table II gains); changes to them: {}.\n",
        run.settings.describe()
    );
    s.push_str("## Settings used\n\n| case | file | control / physics [Hz] | link / motor encoder [counts/rev] | torque noise [N·m] | delay | seed | B q̈ | duration [s] |\n|---|---|---|---|---|---|---|---|---|\n");
    for (experiment, runs) in [
        (Experiment::Chirp, &run.chirp),
        (Experiment::Collision, &run.collision),
    ] {
        for r in runs {
            let sc = &r.detail.scenario;
            let counts = |c: Option<f64>| c.map_or("exact".into(), |c| format!("{c}"));
            let compensation = match &sc.control {
                ControlSection::ClosedLoop {
                    torque_loop:
                        TorqueLoopSection::DampedDob { compensation, .. }
                        | TorqueLoopSection::SeaPdDob { compensation, .. },
                    ..
                } => compensation_name(*compensation),
                _ => "–",
            };
            let _ = writeln!(
                s,
                "| {} {} | `{}` | {} / {} | {} / {} | {} | {} | {} | {} | {} |",
                experiment.key(),
                r.case.label(),
                experiment.file(r.case),
                sc.rates.control_hz,
                sc.rates.physics_hz,
                counts(sc.sensors.link_encoder_counts),
                counts(sc.sensors.motor_encoder_counts),
                sc.sensors.torque_noise_std,
                sc.sensors.delay_samples,
                sc.sensors.seed,
                compensation,
                sc.duration
            );
        }
    }
    s.push_str("\nMotor friction: the rig's SEA spec (`robots/sea_1dof/sea_*.toml`)");
    if let Some(f) = run
        .collision
        .first()
        .and_then(|r| r.detail.scenario.robot.friction_scale)
    {
        let _ = write!(s, ", scaled by {f}");
    }
    s.push_str(". Gains: Table II (see the case files).\n\n## Metrics\n\n");
    s.push_str(&metrics_tables(m));
    s.push_str("\n## The paper's claims\n\n");
    s.push_str(&claims_table(m));
    if !fig4.is_empty() {
        let _ = write!(
            s,
            "\n## Fig. 4 revisited: the link blocked and free, with and without torque noise\n\n\
             The chirp under a Tukey window ({} s sin² ramps) in every run; blocked: `chirp_CASE.toml`, \
             free: `chirp_free_CASE.toml` (zero mean, the link away from the stops).\n\n",
            fig4::TAPER
        );
        s.push_str(&fig4::table(fig4));
    }
    if let Some(table) = sensitivity {
        s.push_str("\n## Sensitivity to the open settings\n\n");
        s.push_str(
            "One row per variation of the settings, all case files rerun with it \
             (`sensitivity/results.csv`, every number of `metrics.json` and each claim).\n\n",
        );
        s.push_str(table);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rebound counts only after the first contact: the approach from −0.26 rad does
    /// not count, a bounce to −0.02 does; a link that never gets there has none.
    #[test]
    fn max_rebound_after_first_contact() {
        let q = [-0.26, -0.1, 0.0, 0.001, -0.02, -0.005, 0.0005];
        assert!((max_rebound(&q, 0.0).unwrap() - 0.02).abs() < 1e-15);
        assert_eq!(max_rebound(&[0.0, 0.001], 0.0), Some(0.0));
        assert_eq!(max_rebound(&[-0.3, -0.2], 0.0), None);
    }
}

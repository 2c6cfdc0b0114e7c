//! The sensitivity study of the paper example: every case file of the rig
//! ([`crate::paper_1dof`]) run again with each variation of the settings the paper leaves
//! open (noise, encoders, rates, delay, friction, the B q̈ source), as a study of the sweep
//! engine ([`sea_runs::sweep::study`]). `DIR/results.csv` gets one row per variation — its
//! label and overrides, the numbers of `metrics.json` and whether each claim holds — appended
//! as the variation finishes, so an interrupted study keeps every finished variation and a
//! rerun makes only the rest, exactly as `sea sweep` does for one scenario.

use crate::paper_1dof::{claims, Case, Experiment, PaperMetrics, Reproduction, Settings};
use sea_runs::scenario::ScenarioText;
use sea_runs::sweep::{study, PointOutcome, ResultsLayout, Study, SweepError, SweepReport};
use sea_runs::MetricValue;
use sea_sim::SimError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The file that tells a sensitivity study's directory apart: the case files it ran, one
/// after the other, each under a `# FILE` line.
pub const CASES_FILE: &str = "cases.txt";

/// The parameter column holding each variation's label.
pub const VARIATION_COLUMN: &str = "variation";

/// The label of the first row, the case files as they are.
pub const DEFAULTS: &str = "defaults";

/// The variations of the open settings the study runs, each against the defaults of the
/// case files (listed in the README and in `report.md`), as overrides of the case files'
/// keys.
pub fn sensitivity_variations() -> Vec<Settings> {
    let s = Settings::default;
    vec![
        s().with("sensors.seed", 2).labelled("seed 2"),
        s().with("sensors.seed", 3).labelled("seed 3"),
        s().with("sensors.torque_noise_std", 0.0)
            .labelled("torque noise 0 N·m"),
        s().with("sensors.torque_noise_std", 0.005)
            .labelled("torque noise 0.005 N·m"),
        s().with("sensors.torque_noise_std", 0.2)
            .labelled("torque noise 0.2 N·m"),
        s().with("sensors.link_encoder_counts", "exact")
            .labelled("exact link encoder"),
        s().with("sensors.link_encoder_counts", 16384.0)
            .labelled("link encoder 2^14"),
        s().with("sensors.torque_noise_std", 0.0)
            .with("sensors.link_encoder_counts", "exact")
            .with("sensors.motor_encoder_counts", "exact")
            .labelled("torque noise 0 N·m, exact link encoder, exact motor encoder"),
        s().with("rates.control_hz", 500.0)
            .with("rates.physics_hz", 5000.0)
            .labelled("control 500 Hz"),
        s().with("rates.control_hz", 4000.0)
            .with("rates.physics_hz", 40000.0)
            .labelled("control 4000 Hz"),
        s().with("sensors.delay_samples", 1)
            .labelled("delay 1 sample(s)"),
        s().with("robot.friction_scale", 0.0)
            .labelled("friction ×0"),
        s().with("robot.friction_scale", 3.0)
            .labelled("friction ×3"),
        s().with("control.torque_loop.compensation", "model")
            .labelled("B q̈ model"),
        s().with("control.torque_loop.compensation", "off")
            .labelled("B q̈ off"),
    ]
}

/// The numbers of [`PaperMetrics`] and the claims as named values: `chirp.CASE.METRIC`,
/// `collision.CASE.METRIC` and `claim.ID`, in that order. A rebound of a link that never
/// reached the wall, and the ideal case's deviation from itself, are
/// [`MetricValue::Absent`].
pub fn metric_values(m: &PaperMetrics) -> Vec<(String, MetricValue)> {
    use MetricValue::{Absent, Flag, Number};
    let mut values = Vec::new();
    for &case in Experiment::Chirp.cases() {
        let c = m.chirp(case);
        let key = |metric: &str| format!("chirp.{}.{metric}", case.key());
        values.push((key("torque_rms_error"), Number(c.torque_rms_error)));
        values.push((key("saturation_fraction"), Number(c.saturation_fraction)));
    }
    for &case in Experiment::Collision.cases() {
        let c = m.collision(case);
        let key = |metric: &str| format!("collision.{}.{metric}", case.key());
        let optional = |x: Option<f64>| x.map_or(Absent, Number);
        values.push((key("torque_rms_error"), Number(c.torque_rms_error)));
        values.push((key("saturation_fraction"), Number(c.saturation_fraction)));
        values.push((key("max_rebound"), optional(c.max_rebound)));
        if case != Case::IDEAL {
            values.push((
                key("link_rms_deviation_from_ideal"),
                optional(c.link_rms_deviation_from_ideal),
            ));
        }
        values.push((key("motor_torque_hf_rms"), Number(c.motor_torque_hf_rms)));
        values.push((key("stable"), Flag(c.stable)));
    }
    for c in claims(m) {
        values.push((format!("claim.{}", c.id), Flag(c.holds)));
    }
    values
}

/// The sensitivity study: the case directory, the variations (the defaults first) and the
/// columns of its `results.csv`.
#[derive(Debug)]
pub struct SensitivityStudy {
    dir: PathBuf,
    variations: Vec<Settings>,
    keys: Vec<String>,
    layout: ResultsLayout,
    cases: String,
}

impl SensitivityStudy {
    /// Checks the study before any run: every case file of `dir` reads with every
    /// variation's overrides, and no two variations have the same label. The first row is
    /// the case files as they are ([`DEFAULTS`]); then `variations`, in order.
    pub fn new(dir: &Path, variations: Vec<Settings>) -> Result<Self, SimError> {
        let variations: Vec<Settings> = std::iter::once(Settings::default().labelled(DEFAULTS))
            .chain(variations)
            .collect();
        let mut cases = String::new();
        let mut texts = Vec::new();
        for experiment in [Experiment::Chirp, Experiment::Collision] {
            for &case in experiment.cases() {
                let file = experiment.file(case);
                let text = ScenarioText::read(&dir.join(&file))?;
                let _ = writeln!(cases, "# {file}\n{}", text.to_toml());
                texts.push((case, text));
            }
        }
        let mut keys: Vec<String> = Vec::new();
        for (i, v) in variations.iter().enumerate() {
            let label = v.describe();
            if variations[..i].iter().any(|w| w.describe() == label) {
                return Err(SimError::InvalidConfig {
                    field: format!("variation '{label}'"),
                    reason: "two variations have this label; each row needs its own".into(),
                });
            }
            for (case, text) in &texts {
                text.with_overrides(&v.for_case(*case))?;
            }
            for o in v.overrides() {
                if !keys.iter().any(|k| k == o.key()) {
                    keys.push(o.key().to_string());
                }
            }
        }
        let layout = ResultsLayout {
            parameters: std::iter::once(VARIATION_COLUMN.to_string())
                .chain(keys.iter().cloned())
                .collect(),
            metrics: metric_values(&PaperMetrics::default())
                .into_iter()
                .map(|(name, _)| name)
                .collect(),
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            variations,
            keys,
            layout,
            cases,
        })
    }

    /// Runs every variation not yet in `out/results.csv` on `workers` threads (default:
    /// one per core), `progress` after each, `stop()` true stopping it after the running
    /// variations ([`SweepError::Interrupted`], the finished rows kept); once complete, the
    /// table of [`sensitivity_table`] is returned with the report.
    pub fn run(
        &self,
        out: &Path,
        workers: Option<usize>,
        progress: &(dyn Fn(study::Progress) + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<(SweepReport, String), SweepError> {
        let mut table = String::new();
        let report = study::run(self, out, workers, progress, stop, |results, _| {
            table = sensitivity_table(&self.layout.header(), results.rows());
            Ok(())
        })?;
        Ok((report, table))
    }
}

impl Study for SensitivityStudy {
    type Point = Settings;

    fn identity(&self) -> (&'static str, String) {
        (CASES_FILE, self.cases.clone())
    }

    fn layout(&self) -> &ResultsLayout {
        &self.layout
    }

    fn points(&self) -> &[Settings] {
        &self.variations
    }

    fn parameters(&self, settings: &Settings) -> Vec<String> {
        let value = |key: &str| {
            settings
                .overrides()
                .iter()
                .rev()
                .find(|o| o.key() == key)
                .map_or(String::new(), |o| {
                    sea_runs::sweep::parameter_text(o.value())
                })
        };
        std::iter::once(settings.describe())
            .chain(self.keys.iter().map(|k| value(k)))
            .collect()
    }

    /// Every case file with the variation's overrides: the variation's [`metric_values`].
    /// The study checks `stop` between variations only (one variation takes a fraction of
    /// a second).
    fn outcome(
        &self,
        settings: &Settings,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<PointOutcome, String> {
        if stop() {
            return Ok(None);
        }
        let run = Reproduction::run(&self.dir, settings, &|_| {}).map_err(|e| e.to_string())?;
        let metrics = run.metrics().map_err(|e| e.to_string())?;
        Ok(Some((metric_values(&metrics), None)))
    }
}

/// The sensitivity table (markdown) of a study's `rows` (columns `header`): per variation,
/// the numbers the claims rest on, how many claims hold and which changed against the
/// first row (the defaults).
pub fn sensitivity_table<'r>(
    header: &[String],
    rows: impl Iterator<Item = &'r [String]>,
) -> String {
    let column = |name: &str| header.iter().position(|h| h == name);
    let claim_columns: Vec<(usize, &str)> = header
        .iter()
        .enumerate()
        .filter_map(|(i, h)| h.strip_prefix("claim.").map(|id| (i, id)))
        .collect();
    let mut s = String::from(
        "| settings | chirp rms high / low / damped [N·m] | collision saturation high / low / damped | rms(q − q_ideal) high / low / damped [rad] | τ_m hf rms high / low / damped [N·m] | stable high / low / damped | claims held | changed against the defaults |\n|---|---|---|---|---|---|---|---|\n",
    );
    let mut defaults: Option<Vec<bool>> = None;
    for row in rows {
        let field = |name: &str| column(name).map_or("", |i| row[i].as_str());
        let three = |metric: &str, digits: usize| {
            ["sea_high", "sea_low", "damped"]
                .map(|case| {
                    let f = field(&metric.replace("CASE", case));
                    match f.parse::<f64>() {
                        Ok(x) => format!("{x:.digits$}"),
                        Err(_) if f.is_empty() => "–".into(),
                        Err(_) => f.to_string(),
                    }
                })
                .join(" / ")
        };
        let held: Vec<bool> = claim_columns
            .iter()
            .map(|&(i, _)| row[i] == "true")
            .collect();
        let base = defaults.get_or_insert_with(|| held.clone());
        let changed: Vec<String> = claim_columns
            .iter()
            .zip(held.iter().zip(base.iter()))
            .filter(|(_, (now, then))| now != then)
            .map(|((_, id), (now, _))| format!("{} {id}", if *now { "+" } else { "−" }))
            .collect();
        let error = field(sea_runs::sweep::ERROR_COLUMN);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {}/{} | {} |",
            field(VARIATION_COLUMN),
            three("chirp.CASE.torque_rms_error", 2),
            three("collision.CASE.saturation_fraction", 3),
            three("collision.CASE.link_rms_deviation_from_ideal", 3),
            three("collision.CASE.motor_torque_hf_rms", 1),
            three("collision.CASE.stable", 0),
            held.iter().filter(|h| **h).count(),
            held.len(),
            match (error.is_empty(), changed.is_empty()) {
                (false, _) => format!("error: {error}"),
                (true, true) => "–".into(),
                (true, false) => changed.join(", "),
            }
        );
    }
    s
}

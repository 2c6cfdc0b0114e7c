//! The paper example's sensitivity study as a study of the sweep engine
//! (`sea_experiments::paper_sensitivity`): its rows are the numbers the reproduction itself
//! gives for the same settings, an interrupted study resumed leaves the file of an
//! uninterrupted one, and bad variations are refused before any run. Three variations
//! (defaults, seed 2, friction ×0), about 1 s in release.

use sea::runs::sweep::{SweepError, RESULTS_FILE};
use sea::runs::MetricValue;
use sea_experiments::paper_1dof::{Reproduction, Settings, CASES_DIR};
use sea_experiments::paper_sensitivity::{
    metric_values, SensitivityStudy, CASES_FILE, DEFAULTS, VARIATION_COLUMN,
};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

fn cases() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(CASES_DIR)
}

fn variations() -> Vec<Settings> {
    vec![
        Settings::default()
            .with("sensors.seed", 2)
            .labelled("seed 2"),
        Settings::default()
            .with("robot.friction_scale", 0.0)
            .labelled("friction x0"),
    ]
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sea-sensitivity-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The uninterrupted study: its directory, `results.csv` and the table.
fn uninterrupted() -> &'static (PathBuf, String, String) {
    static RUN: OnceLock<(PathBuf, String, String)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("whole");
        let study = SensitivityStudy::new(&cases(), variations()).unwrap();
        let (report, table) = study.run(&dir, None, &|_| {}, &|| false).unwrap();
        assert_eq!((report.total, report.ran, report.failed), (3, 3, 0));
        let text = std::fs::read_to_string(dir.join(RESULTS_FILE)).unwrap();
        (dir, text, table)
    })
}

/// The row of `label` as (column, field) pairs (these labels hold no commas or quotes).
fn row(text: &str, label: &str) -> Vec<(String, String)> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let line = lines
        .find(|l| l.split(',').next() == Some(label))
        .unwrap_or_else(|| panic!("no row '{label}' in\n{text}"));
    header
        .iter()
        .map(|h| h.to_string())
        .zip(line.split(',').map(str::to_string))
        .collect()
}

/// Each row holds what `Reproduction::run` gives for its settings, computed here directly
/// (not through the study): every number, read back from its field, is the same f64 (the
/// field is the shortest text that parses back to it), every flag the same, every absent
/// value an empty field. The parameter columns show each variation's overrides, empty
/// where it keeps the case files' value. The table has a line per row, the defaults
/// changing nothing against themselves.
#[test]
fn rows_are_the_reproductions_numbers() {
    let (_, text, table) = uninterrupted();
    for (label, settings) in [
        (DEFAULTS, Settings::default()),
        ("seed 2", variations().remove(0)),
    ] {
        let direct = Reproduction::run(&cases(), &settings, &|_| {})
            .and_then(|r| r.metrics())
            .unwrap();
        let fields = row(text, label);
        let field = |name: &str| {
            fields
                .iter()
                .find(|(h, _)| h == name)
                .map(|(_, f)| f.as_str())
                .unwrap_or_else(|| panic!("no column '{name}'"))
        };
        for (name, value) in metric_values(&direct) {
            let f = field(&name);
            match value {
                MetricValue::Number(x) => {
                    assert_eq!(f.parse::<f64>().unwrap(), x, "{label} {name}")
                }
                MetricValue::Flag(b) => assert_eq!(f, b.to_string(), "{label} {name}"),
                MetricValue::Absent => assert_eq!(f, "", "{label} {name}"),
            }
        }
        assert_eq!(field("error"), "", "{label}");
    }
    let seed2 = row(text, "seed 2");
    assert_eq!(
        seed2[0],
        (VARIATION_COLUMN.to_string(), "seed 2".to_string())
    );
    assert!(seed2.contains(&("sensors.seed".into(), "2".into())));
    assert!(seed2.contains(&("robot.friction_scale".into(), "".into())));
    let defaults_line = table
        .lines()
        .find(|l| l.starts_with(&format!("| {DEFAULTS} |")))
        .expect("a defaults line");
    assert!(defaults_line.ends_with("| – |"), "{defaults_line}");
    assert_eq!(table.lines().count(), 2 + 3, "{table}");
}

/// Stopped after its first variation (one worker), the study keeps that row and says it
/// was interrupted; the same study again makes only the other two and leaves
/// `results.csv` byte for byte as the uninterrupted study left it.
#[test]
fn an_interrupted_study_resumes_to_the_same_file() {
    let (_, whole, _) = uninterrupted();
    let dir = scratch("resumed");
    let study = SensitivityStudy::new(&cases(), variations()).unwrap();
    let one_done = AtomicBool::new(false);
    let e = study
        .run(
            &dir,
            Some(1),
            &|p| one_done.store(p.finished >= 1, Ordering::Relaxed),
            &|| one_done.load(Ordering::Relaxed),
        )
        .unwrap_err();
    assert!(
        matches!(
            e,
            SweepError::Interrupted {
                finished: 1,
                total: 3,
                ..
            }
        ),
        "{e}"
    );
    let kept = std::fs::read_to_string(dir.join(RESULTS_FILE)).unwrap();
    assert_eq!(kept.lines().count(), 2, "{kept}");
    let (report, _) = study.run(&dir, None, &|_| {}, &|| false).unwrap();
    assert_eq!((report.ran, report.skipped), (2, 1));
    assert_eq!(
        &std::fs::read_to_string(dir.join(RESULTS_FILE)).unwrap(),
        whole
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Refused before any run, naming the culprit: a key no case file has, two variations
/// under one label, and a directory holding a study of other case files.
#[test]
fn bad_variations_are_refused_before_any_run() {
    let e = SensitivityStudy::new(
        &cases(),
        vec![Settings::default().with("sensors.torque_nois_std", 0.1)],
    )
    .unwrap_err();
    assert!(e.to_string().contains("torque_nois_std"), "{e}");
    let twice = vec![
        Settings::default().with("sensors.seed", 2).labelled("a"),
        Settings::default().with("sensors.seed", 3).labelled("a"),
    ];
    let e = SensitivityStudy::new(&cases(), twice).unwrap_err();
    assert!(e.to_string().contains("'a'"), "{e}");

    // A directory whose study ran other case files: its results.csv is kept, not mixed.
    let (_, whole, _) = uninterrupted();
    let other = scratch("other-cases");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join(RESULTS_FILE), whole).unwrap();
    std::fs::write(
        other.join(CASES_FILE),
        "# chirp_damped.toml\nduration = 1.5\n",
    )
    .unwrap();
    let study = SensitivityStudy::new(&cases(), variations()).unwrap();
    let e = study.run(&other, None, &|_| {}, &|| false).unwrap_err();
    assert!(matches!(e, SweepError::OtherScenario { .. }), "{e}");
    assert!(e.to_string().contains(CASES_FILE), "{e}");
    assert_eq!(
        &std::fs::read_to_string(other.join(RESULTS_FILE)).unwrap(),
        whole
    );
    std::fs::remove_dir_all(&other).ok();
}

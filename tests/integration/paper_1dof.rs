//! The paper's simulation claims (section III-C, Figs. 4–8, 10) on the 1-DOF rig, as
//! inequalities on the numbers of `metrics.json` (`sea_experiments::paper_1dof`), with the defaults of
//! the case files and for other noise seeds. One run of all cases per seed, shared by the
//! tests through a `OnceLock` (about 0.1 s per seed in release), and one run of the Fig. 4
//! study (`paper_1dof::fig4`, 18 runs, case files' seed), shared the same way.
//!
//! Each test names the claim it checks and why its threshold is the paper's statement.
//! Claims the reproduction does *not* confirm are tested as what was measured, so that a
//! change that makes them hold (or breaks the explanation) is noticed.

use sea_experiments::paper_1dof::fig4::{self, Fig4Row, Link, Sensors};
use sea_experiments::paper_1dof::{
    claims, Case, Claim, PaperMetrics, Reproduction, Settings, CASES_DIR,
};
use std::path::PathBuf;
use std::sync::OnceLock;

/// The case files of this repository.
fn cases() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(CASES_DIR)
}

fn metrics_for(seed: u64) -> PaperMetrics {
    let settings = Settings::default().with("sensors.seed", seed as i64);
    Reproduction::run(&cases(), &settings, &|_| {})
        .and_then(|r| r.metrics())
        .unwrap_or_else(|e| panic!("seed {seed}: {e}"))
}

/// Seed 1 is the case files' default; 2, 3 and 4 are other torque-noise realisations.
fn all_seeds() -> &'static [(u64, PaperMetrics)] {
    static RUNS: OnceLock<Vec<(u64, PaperMetrics)>> = OnceLock::new();
    RUNS.get_or_init(|| {
        [1, 2, 3, 4]
            .into_iter()
            .map(|s| (s, metrics_for(s)))
            .collect()
    })
}

fn claim(m: &PaperMetrics, id: &str) -> Claim {
    claims(m)
        .into_iter()
        .find(|c| c.id == id)
        .unwrap_or_else(|| panic!("no claim '{id}'"))
}

/// Asserts that claim `id` holds for every seed.
fn holds_for_every_seed(id: &str) {
    for (seed, m) in all_seeds() {
        let c = claim(m, id);
        assert!(c.holds, "seed {seed}: {}: {}", c.statement, c.measured);
    }
}

/// Fig. 5a: the high-gain SEA saturates "easily"; > 30 % of all control cycles of the
/// collision run is "through much of the collision" (the contact phase is ~70 % of it).
#[test]
fn high_gain_sea_saturates_through_much_of_the_collision() {
    holds_for_every_seed("high_gain_saturates");
}

/// Fig. 8a: the damped SEA "was not saturated except for some short instants": < 5 %.
#[test]
fn damped_sea_barely_saturates() {
    holds_for_every_seed("damped_barely_saturates");
}

/// Fig. 7a vs 5a: lowering L_dob and D_d reduces saturation.
#[test]
fn low_gain_saturates_less_than_high_gain() {
    holds_for_every_seed("low_gain_saturates_less_than_high");
}

/// Fig. 6: the link motion is closest to the ideal torque source's for the damped SEA,
/// then for the low-gain SEA, then for the high-gain SEA (RMS of q − q_ideal).
#[test]
fn link_motion_closest_to_ideal_for_damped_then_low_then_high() {
    holds_for_every_seed("link_motion_order");
}

/// Fig. 6: the standard SEA bounces on the wall (or never settles on it); the damped SEA
/// comes to rest on it.
#[test]
fn standard_sea_bounces_more_than_damped() {
    holds_for_every_seed("sea_bounces_more_than_damped");
}

/// Fig. 8b vs 5b/7b: the damped SEA tracks τ_d better than either SEA in the collision.
#[test]
fn damped_sea_tracks_best_in_the_collision() {
    holds_for_every_seed("damped_tracks_best_in_collision");
}

/// Fig. 10 / section IV: chattering (τ_m above 50 Hz) is larger for the SEA than for the
/// damped SEA; "larger" taken as at least twice, for both SEA gain sets.
#[test]
fn standard_sea_chatters_more_than_damped() {
    holds_for_every_seed("sea_chatters_more");
}

/// Section III-C: the damped SEA and the ideal source come to rest at the wall; the
/// high-gain SEA does not ("high control gains did not stabilize the system"); the
/// low-gain SEA does ("more robust against collision").
#[test]
fn stability_in_the_collision() {
    holds_for_every_seed("damped_and_ideal_stable");
    holds_for_every_seed("high_gain_not_stabilized");
    holds_for_every_seed("low_gain_more_robust");
}

/// Section III-C-2 on the reproduction's chirp (unwindowed, link blocked): the damped SEA
/// tracks it better than either SEA. It holds because the unwindowed sweep starts with a
/// step in τ̇_d whose transient the SEA's τ̈_d feed-forward and nominal poles (−5/s) make
/// last; under a window (the Fig. 4 study below) the low-gain SEA tracks better than the
/// damped one with the case files' sensors, so this is not the paper's reason.
#[test]
fn damped_sea_tracks_the_unwindowed_chirp_best() {
    holds_for_every_seed("chirp_damped_tracks_best");
}

/// NOT the paper's result (Fig. 4 says the high-gain SEA tracks the chirp better): with
/// the default 0.05 N·m torque-sensor noise the high-gain SEA chatters into saturation
/// even in the chirp, and the low-gain SEA tracks better. The study below shows why (the
/// noise gain to τ_m) and that without the noise the paper's order holds. Measured, not
/// wished: this test fails when that stops being so.
#[test]
fn with_default_noise_the_low_gain_sea_tracks_the_chirp_better() {
    for (seed, m) in all_seeds() {
        let c = claim(m, "chirp_high_tracks_better_than_low");
        assert!(!c.holds, "seed {seed}: {}", c.measured);
        assert!(m.chirp["sea_high"].saturation_fraction > 0.3, "seed {seed}");
    }
}

/// The Fig. 4 study (`paper_1dof::fig4`: 3 cases × link blocked/free × 3 sensor levels,
/// the windowed chirp), run once with the case files' seed and shared by the tests below.
fn study() -> &'static [Fig4Row] {
    static ROWS: OnceLock<Vec<Fig4Row>> = OnceLock::new();
    ROWS.get_or_init(|| fig4::run(&cases(), &Settings::default()).unwrap())
}

fn row(case: Case, link: Link, sensors: Sensors) -> Fig4Row {
    *study()
        .iter()
        .find(|r| r.case == case.key() && r.link == link && r.sensors == sensors)
        .unwrap_or_else(|| panic!("no run {case:?} {link:?} {sensors:?}"))
}

/// Fig. 4's order, where it holds: with ideal sensors the high-gain SEA tracks the chirp
/// better than the low-gain SEA, blocked and free; required by at least a factor 3
/// (measured about 8). Why: both have the same |T − 1| (≈ 1.6 % RMS over 2–8 Hz, from
/// `sea analyze`), but motor friction (2 N·m Coulomb) reaches τ_j through τ_j/τ_f, which
/// L_dob = 1000 keeps at 0.006–0.02 and L_dob = 50 only at 0.09–0.41.
#[test]
fn fig4_with_ideal_sensors_the_high_gain_sea_tracks_better_than_the_low_gain() {
    for link in Link::ALL {
        let high = row(Case::SEA_HIGH, link, Sensors::Ideal);
        let low = row(Case::SEA_LOW, link, Sensors::Ideal);
        assert!(
            3.0 * high.torque_rms_error < low.torque_rms_error,
            "{link:?}: high {} low {}",
            high.torque_rms_error,
            low.torque_rms_error
        );
    }
}

/// With the case files' 0.05 N·m torque-sensor noise only the high-gain SEA saturates, in
/// more than 30 % of the cycles against less than 1 % for the low-gain and the damped SEA, blocked and
/// free, and its error is then more than 5 times the low-gain SEA's. Why: `sea analyze`'s
/// noise gain to τ_m above 50 Hz integrates to an RMS of about 4100 σ for the high-gain
/// SEA (206 N·m for σ = 0.05, twice the ±100 N·m limit), 170 σ for the low-gain and 20 σ
/// for the damped SEA.
#[test]
fn fig4_torque_noise_saturates_only_the_high_gain_sea() {
    for link in Link::ALL {
        let high = row(Case::SEA_HIGH, link, Sensors::CaseFiles);
        let low = row(Case::SEA_LOW, link, Sensors::CaseFiles);
        let damped = row(Case::DAMPED, link, Sensors::CaseFiles);
        assert!(high.saturation_fraction > 0.3, "{link:?}: {high:?}");
        assert!(low.saturation_fraction < 0.01, "{link:?}: {low:?}");
        assert!(damped.saturation_fraction < 0.01, "{link:?}: {damped:?}");
        assert!(
            high.torque_rms_error > 5.0 * low.torque_rms_error,
            "{link:?}: high {high:?} low {low:?}"
        );
    }
}

/// The torque-sensor noise hardly changes the tracking of the low-gain and the damped SEA
/// (within 10 % of the same run without it, blocked and free). Why: their gain from the
/// noise to τ_j is at most 1.01 at every frequency (`sea analyze`), so 0.05 N·m of white
/// noise adds at most 0.05 N·m RMS to τ_j, in quadrature with errors of 0.3–1.2 N·m
/// (about 1 %); their noise gain to τ_m stays far from saturating (170 σ, 20 σ RMS).
#[test]
fn fig4_torque_noise_barely_moves_the_low_gain_and_the_damped_sea() {
    for case in [Case::SEA_LOW, Case::DAMPED] {
        for link in Link::ALL {
            let with = row(case, link, Sensors::CaseFiles).torque_rms_error;
            let without = row(case, link, Sensors::NoTorqueNoise).torque_rms_error;
            assert!(
                (with - without).abs() < 0.1 * without,
                "{case:?} {link:?}: {with} vs {without}"
            );
        }
    }
}

/// The damped SEA's chirp error with the case files' encoders is their quantisation: with
/// exact encoders it falls by more than a factor 3 (measured 5–16) and the RMS of τ_m
/// above 50 Hz by more than 10 (measured 28–85): the 2¹⁶-count link encoder differentiated
/// twice for the numeric B q̈ (δ/T² ≈ 96 rad/s² per count at 1 kHz), the README's
/// "remaining chatter" of the damped SEA.
#[test]
fn fig4_the_damped_sea_error_is_encoder_quantisation() {
    for link in Link::ALL {
        let quantised = row(Case::DAMPED, link, Sensors::NoTorqueNoise);
        let ideal = row(Case::DAMPED, link, Sensors::Ideal);
        assert!(
            quantised.torque_rms_error > 3.0 * ideal.torque_rms_error,
            "{link:?}: {quantised:?} vs {ideal:?}"
        );
        assert!(
            quantised.motor_torque_hf_rms > 10.0 * ideal.motor_torque_hf_rms,
            "{link:?}: {quantised:?} vs {ideal:?}"
        );
    }
}

/// The windowed zero-mean chirp keeps the free link off the stops: every free run stays
/// within 0.3 rad of its start, 0.5 rad from the wall (the window's ideal excursion is
/// 0.08 rad; an unwindowed sine would carry it 1.6 rad into the wall). The blocked link
/// gives less than 5 mrad in the stop (10 ± 5 N·m on 10⁴ N·m/rad) in every run that does
/// not saturate; the saturating high-gain SEA pulls it off the stop.
#[test]
fn fig4_the_free_link_does_not_drift_and_the_blocked_link_stays_blocked() {
    for r in study() {
        match r.link {
            Link::Free => assert!(r.link_excursion < 0.3, "{r:?}"),
            Link::Blocked if r.saturation_fraction < 0.05 => {
                assert!(r.link_excursion < 5e-3, "{r:?}")
            }
            Link::Blocked => {}
        }
    }
    assert_eq!(study().len(), 18);
}

/// metrics.json has exactly the shape: chirp without "ideal", collision with all
/// four cases, and the six collision keys.
#[test]
fn metrics_json_shape() {
    let (_, m) = &all_seeds()[0];
    let v = serde_json::to_value(m).unwrap();
    let keys = |x: &serde_json::Value| -> Vec<String> {
        let mut k: Vec<String> = x.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(&v), ["chirp", "collision"]);
    assert_eq!(keys(&v["chirp"]), ["damped", "sea_high", "sea_low"]);
    assert_eq!(
        keys(&v["collision"]),
        ["damped", "ideal", "sea_high", "sea_low"]
    );
    assert_eq!(
        keys(&v["chirp"]["damped"]),
        ["saturation_fraction", "torque_rms_error"]
    );
    assert_eq!(
        keys(&v["collision"]["damped"]),
        [
            "link_rms_deviation_from_ideal",
            "max_rebound",
            "motor_torque_hf_rms",
            "saturation_fraction",
            "stable",
            "torque_rms_error"
        ]
    );
    assert_eq!(
        v["collision"]["ideal"]["link_rms_deviation_from_ideal"],
        0.0
    );
}

/// What `cargo run --example paper_1dof -- --out DIR` writes (without the sensitivity
/// study): metrics.json equal to the in-memory metrics and the Fig. 4 study's rows, one
/// CSV per run, Figs. 4–8 as PNG, and report.md with the metrics, claims and study tables.
#[test]
fn outputs_are_written() {
    use sea_experiments::paper_1dof::MetricsJson;
    let run = Reproduction::run(&cases(), &Settings::default(), &|_| {}).unwrap();
    let dir = std::env::temp_dir().join(format!("sea-paper-1dof-{}", std::process::id()));
    let out = sea::runs::OutputDir::open(&dir).unwrap();
    sea_experiments::paper_1dof::write_outputs(&run, study(), None, &out).unwrap();
    let written = out.commit().unwrap();
    let names: Vec<String> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for name in [
        "metrics.json",
        "chirp_sea_high.csv",
        "collision_ideal.csv",
        "fig4_chirp.png",
        "fig5_sea_high.png",
        "fig6_link_position.png",
        "fig7_sea_low.png",
        "fig8_damped.png",
        "report.md",
    ] {
        assert!(names.iter().any(|n| n == name), "{name} not in {names:?}");
        assert!(
            std::fs::metadata(dir.join(name)).unwrap().len() > 100,
            "{name}"
        );
    }
    let json = std::fs::read_to_string(dir.join("metrics.json")).unwrap();
    let metrics = run.metrics().unwrap();
    let expected = MetricsJson {
        paper: &metrics,
        fig4_revisited: study(),
    };
    assert_eq!(json, serde_json::to_string_pretty(&expected).unwrap());
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["fig4_revisited"].as_array().unwrap().len(), 18);
    assert_eq!(v["fig4_revisited"][0]["link"], "blocked");
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("## The paper's claims") && report.contains("| SEA low gain |"));
    assert!(
        report.contains("## Fig. 4 revisited") && report.contains("| damped SEA | free | ideal |")
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The `robot.friction_scale` override reaches the plant (the scenario's checked SEA-spec
/// edit, `SeaJoints::with_friction_scaled`): with scale 0 the recorded motor friction τ_f is
/// zero throughout, with the default it is not; a negative scale is a typed error naming
/// the key and the value.
#[test]
fn friction_scale_reaches_the_plant() {
    use sea::sim::{JointSignal, SimError};
    use sea_experiments::paper_1dof::{Experiment, PaperError};
    let friction = |scale: Option<f64>| {
        let settings = match scale {
            Some(f) => Settings::default().with("robot.friction_scale", f),
            None => Settings::default(),
        };
        let run = Reproduction::run(&cases(), &settings, &|_| {}).unwrap();
        let r = run.get(Experiment::Collision, Case::DAMPED).unwrap();
        let max = |s| r.signal(s).iter().fold(0.0, |m: f64, x| m.max(x.abs()));
        (
            max(JointSignal::FrictionTorque),
            max(JointSignal::MotorVelocity),
        )
    };
    assert_eq!(friction(Some(0.0)).0, 0.0);
    // The rig's law: |τ_f| ≤ τ_s + b |θ̇| with τ_s = 3 N·m, b = 1 N·m·s/rad; and the motor
    // moves, so it is well above zero.
    let (with, speed) = friction(None);
    assert!(
        with > 1.0 && with <= 3.0 + speed + 1e-9,
        "max |τ_f| = {with}, max |θ̇| = {speed}"
    );
    let err = Reproduction::run(
        &cases(),
        &Settings::default().with("robot.friction_scale", -1.0),
        &|_| {},
    )
    .unwrap_err();
    assert!(
        matches!(
            &err,
            PaperError::Case {
                source: SimError::InvalidConfig { .. },
                ..
            }
        ) && err.to_string().contains("robot.friction_scale")
            && err.to_string().contains("-1"),
        "{err}"
    );
}

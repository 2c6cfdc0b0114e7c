//! The model-based sampled-data responses of `sea_analysis::response` against two
//! independent references:
//!
//! - the simulator itself: on the linear 1-DOF rig (no gravity, friction off, ideal
//!   sensors) sea-sim's run of a scenario is an exactly linear map of its reference, so the
//!   model, built separately from the same scenario, must reproduce the recorded τ_j sample
//!   by sample to rounding error — with the estimator's filters, a sensor delay and both
//!   torque loops. This is what keeps the model from drifting from the implementation;
//! - the paper's continuous transfer functions (9), (18) and the DOB's (38), which the
//!   sampled loop must approach as the rates grow, with the link blocked.

use nalgebra::{Complex, DVector};
use sea_analysis::response::{
    ClosedLoop, Closure, Disturbance, Excitation, FrequencySolver, LinkCondition, LoopSetup,
    Output, SampleInput,
};
use sea_analysis::{analyze, AnalyzeError, AnalyzeOptions};
use sea_runs::Scenario;
use sea_sim::{JointSignal, Signal};
use std::path::{Path, PathBuf};

fn rig() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/sea_1dof")
}

/// The 1-DOF rig (Table I) as a scenario: `spec` the SEA spec file, friction off, ideal
/// sensors with `delay` samples, the link free at q = −0.2 rad (away from the end stops),
/// τ_d(t) = `reference` given directly, and the given estimator and torque-loop tables.
fn rig_scenario(
    spec: &str,
    (control_hz, physics_hz): (f64, f64),
    delay: usize,
    estimator: &str,
    torque_loop: &str,
    reference: &str,
) -> Scenario {
    Scenario::from_toml_str(&format!(
        r#"
duration = 1.0
[robot]
urdf = "sea_1dof.urdf"
sea = "{spec}"
friction_scale = 0.0
[rates]
control_hz = {control_hz}
physics_hz = {physics_hz}
[sensors]
motor_encoder_counts = "exact"
link_encoder_counts = "exact"
torque_noise_std = 0.0
delay_samples = {delay}
[initial]
q = [-0.2]
joint_torque = "zero"
[control]
mode = "closed_loop"
[control.estimator]
{estimator}
[control.outer_loop]
kind = "torque_reference"
torque = {reference}
[control.torque_loop]
{torque_loop}
"#
    ))
    .expect("the test scenario parses")
    .with_directory(rig())
}

const DIFFERENTIATE: &str = r#"velocity = "differentiate"
velocity_cutoff_hz = 200.0
acceleration_cutoff_hz = 100.0
jerk_cutoff_hz = 50.0
torque_rate_cutoff_hz = 200.0"#;

const MEASURED_RAW: &str = r#"velocity = "measured""#;

const DAMPED_TABLE_II: &str = r#"kind = "damped_dob"
nominal = 10.0
observer = 1000.0
compensation = "numeric""#;

const SEA_LOW_TABLE_II: &str = r#"kind = "sea_pd_dob"
nominal_velocity = 10.0
nominal_position = 25.0
observer = 50.0
compensation = "numeric""#;

const CHIRP: &str =
    r#"{ kind = "chirp", amplitude = 1.0, f0 = 1.0, f1 = 15.0, start = 0.05, duration = 0.9 }"#;

/// The largest |τ_j(model) − τ_j(simulated)| over a run, and the largest |τ_j|.
fn time_domain_mismatch(scenario: &Scenario, case: &str) -> (f64, f64) {
    let mut simulation = scenario.build().unwrap();
    let outcome = simulation.run(|_| {});
    assert!(outcome.error.is_none(), "{:?}", outcome.error);
    let saturated = outcome
        .recording
        .joint(JointSignal::Saturated, "joint")
        .unwrap();
    assert!(
        saturated.iter().all(|s| *s == 0.0),
        "{case}: the run must stay linear (no saturation): {} of {} cycles saturated",
        saturated.iter().filter(|s| **s != 0.0).count(),
        saturated.len()
    );
    let recorded = outcome
        .recording
        .joint(JointSignal::JointTorque, "joint")
        .unwrap()
        .to_vec();
    let time = outcome.recording.time().to_vec();
    let setup = LoopSetup::from_scenario(scenario, LinkCondition::Free).unwrap();
    let model = ClosedLoop::new(&setup, Closure::TorqueLoop, None).unwrap();
    // The reference the simulation ran, from the scenario itself.
    let sea_runs::scenario::ControlSection::ClosedLoop { outer_loop, .. } = &scenario.control
    else {
        panic!("a closed-loop scenario")
    };
    let sea_runs::scenario::OuterLoopSection::TorqueReference {
        torque: sea_runs::scenario::PerJointSignal::All(signal),
    } = outer_loop.as_ref()
    else {
        panic!("a torque reference")
    };
    let mut x = DVector::zeros(model.states());
    let mut w = DVector::zeros(model.b.ncols());
    let none = vec![DVector::zeros(2); setup.substeps];
    let (mut worst, mut largest) = (0.0f64, 0.0f64);
    for (k, t) in time.iter().enumerate() {
        let (r, rate, acceleration) = signal.evaluate(*t);
        w[model.input_column(SampleInput::Torque, 0)] = r;
        w[model.input_column(SampleInput::TorqueRate, 0)] = rate;
        w[model.input_column(SampleInput::TorqueAcceleration, 0)] = acceleration;
        let y = model.simulate_step(&mut x, &w, &none);
        let tau = y[model.output_row(Output::JointTorque, 0)];
        worst = worst.max((tau - recorded[k]).abs());
        largest = largest.max(recorded[k].abs());
    }
    (worst, largest)
}

/// The model's τ_j follows the simulated τ_j to 10⁻⁹ of its amplitude through a 1 → 15 Hz
/// chirp, for the damped-SEA DOB and the standard-SEA PD+DOB (Table II, the latter's low
/// gain: with L_dob = 1000 the free-link run saturates 16 % of the time), with
/// the estimator differentiating the encoders through its low-passes and a sensor delay of
/// 0 and 1 samples, at 1 kHz control / 10 kHz physics (with 2 samples the damped loop is
/// unstable, spectral radius 1.05, and the simulation runs into saturation: no linear
/// comparison then). On this linear plant the simulator
/// is itself linear, so any difference beyond rounding would be a modelling error (a
/// filter, the delay line, the hold or the midpoint step taken differently).
#[test]
fn model_reproduces_the_simulated_loop_sample_by_sample() {
    for (spec, law) in [
        ("sea_damped.toml", DAMPED_TABLE_II),
        ("sea_standard.toml", SEA_LOW_TABLE_II),
    ] {
        for delay in [0, 1] {
            let scenario = rig_scenario(spec, (1000.0, 10_000.0), delay, DIFFERENTIATE, law, CHIRP);
            let (worst, largest) =
                time_domain_mismatch(&scenario, &format!("{spec}, delay {delay}"));
            assert!(largest > 0.1, "the chirp must move τ_j ({largest})");
            assert!(
                worst <= 1e-9 * largest,
                "{spec}, delay {delay}: |Δτ_j| up to {worst:e} N·m against |τ_j| up to {largest}"
            );
        }
    }
}

/// The largest relative error |H − H_ref| / |H_ref| on `grid`.
fn worst_relative_error(
    response: &[Complex<f64>],
    reference: impl Fn(Complex<f64>) -> Complex<f64>,
    grid: &[f64],
) -> f64 {
    grid.iter()
        .zip(response)
        .map(|(f, h)| {
            let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
            let r = reference(s);
            (h - r).norm() / r.norm()
        })
        .fold(0.0, f64::max)
}

fn blocked_response(
    scenario: &Scenario,
    excitation: Excitation,
    grid: &[f64],
) -> Vec<Complex<f64>> {
    let setup = LoopSetup::from_scenario(scenario, LinkCondition::Blocked).unwrap();
    let model = ClosedLoop::new(&setup, Closure::TorqueLoop, None).unwrap();
    FrequencySolver::new(&model)
        .response(excitation, 0, Output::JointTorque, 0, grid)
        .unwrap()
        .value
}

/// (9), τ_j/τ_d = (L_v s + L_p)/(s² + L_v s + L_p): the standard SEA (D_j = 0) under the PD
/// law (5), (7) — [`sea_control::SeaPdDob`] with L_dob = 0 and L_nom,v = L_v = 10,
/// L_nom,p = L_p = 25 (Table II), τ̇_d fed forward and no τ̈_d, as (7) is written — with
/// the link blocked. The sampled loop differentiates τ_j by a backward difference and
/// holds τ_m, half a sample of lag each: its error against (9) is O(ωT). Bound: ω_max T
/// over 0.1–50 Hz, 3.1 % at 10 kHz (measured 1.9 %); and the error at 1 kHz at least five
/// times that at 10 kHz (the O(T) convergence, so that the agreement is no coincidence of
/// one rate).
#[test]
fn standard_sea_pd_approaches_eq_9() {
    let pd = r#"kind = "sea_pd_dob"
nominal_velocity = 10.0
nominal_position = 25.0
observer = 0.0
compensation = "off""#;
    let grid = sea_analysis::response::log_grid(0.1, 50.0, 60);
    let eq9 = |s: Complex<f64>| (s * 10.0 + 25.0) / (s * s + s * 10.0 + 25.0);
    let excitation = Excitation::Reference {
        with_acceleration: false,
    };
    let error_at = |hz: f64| {
        let scenario = rig_scenario(
            "sea_standard.toml",
            (hz, hz),
            0,
            MEASURED_RAW_TORQUE,
            pd,
            CHIRP,
        );
        worst_relative_error(&blocked_response(&scenario, excitation, &grid), eq9, &grid)
    };
    let (fast, slow) = (error_at(10_000.0), error_at(1000.0));
    let bound = 2.0 * std::f64::consts::PI * 50.0 / 10_000.0;
    assert!(fast < bound, "10 kHz: {fast} against ω_max T = {bound}");
    assert!(slow > 5.0 * fast, "1 kHz: {slow} against 10 kHz: {fast}");
}

/// Measured velocities and an unfiltered torque derivative: the estimator adds nothing
/// but the backward difference of τ_j.
const MEASURED_RAW_TORQUE: &str = r#"velocity = "measured"
acceleration_cutoff_hz = 100.0
jerk_cutoff_hz = 50.0"#;

/// (18), τ_j/τ_d = (L_p D_j s + L_p K_j)/(s² + L_p D_j s + L_p K_j): the damped SEA
/// (D_j = 100, K_j = 500) under the P law (16) with (5), τ_m = τ_j − B L_p e_τ. That is
/// [`sea_control::SeaPdDob`]'s (29) with L_nom,v = 0, L_dob = 0 and L_nom,p = K_j L_p
/// (then B K_j⁻¹ u = −B L_p e_τ); here L_p = 1 (closed-loop poles −5.3 and −94.7 rad/s).
/// Link blocked, 20 kHz, over 0.1–50 Hz: within ω_max T = 1.6 % (the hold's O(ωT) lag;
/// measured 0.76 %).
#[test]
fn damped_sea_p_control_approaches_eq_18() {
    let p = r#"kind = "sea_pd_dob"
nominal_velocity = 0.0
nominal_position = 500.0
observer = 0.0
compensation = "off""#;
    let grid = sea_analysis::response::log_grid(0.1, 50.0, 60);
    let eq18 = |s: Complex<f64>| (s * 100.0 + 500.0) / (s * s + s * 100.0 + 500.0);
    let scenario = rig_scenario(
        "sea_damped.toml",
        (20_000.0, 20_000.0),
        0,
        MEASURED_RAW,
        p,
        CHIRP,
    );
    let h = blocked_response(
        &scenario,
        Excitation::Reference {
            with_acceleration: false,
        },
        &grid,
    );
    let error = worst_relative_error(&h, eq18, &grid);
    let bound = 2.0 * std::f64::consts::PI * 50.0 / 20_000.0;
    assert!(error < bound, "{error} against ω_max T = {bound}");
}

/// The damped-SEA DOB (20)–(21) at the Table II gains, link blocked: a motor-side torque
/// τ_f enters (32) as w = D_j B⁻¹ τ_f, the observer removes it as (38),
/// u_dob = −L_dob/(s + L_dob) w, and (33) leaves e_τ = w s / ((s + L_nom)(s + L_dob)):
/// τ_j/τ_f = (D_j/B) s / ((s + 10)(s + 1000)). And with τ̇_d fed forward the tracking is
/// exact, τ_j/τ_d = 1. At 20 kHz (L_dob T = 0.05), over 0.1–100 Hz, both within
/// ω_max T = 3.1 %, the O(ωT) of the hold: measured below 1 % for τ_j/τ_f and 1.6 % for
/// τ_j/τ_d (τ̂_j and τ_j advance by T τ̇_d per sample, an Euler step of the reference).
#[test]
fn damped_dob_rejects_motor_torque_as_eq_38() {
    let grid = sea_analysis::response::log_grid(0.1, 100.0, 60);
    let scenario = rig_scenario(
        "sea_damped.toml",
        (20_000.0, 20_000.0),
        0,
        MEASURED_RAW,
        DAMPED_TABLE_II,
        CHIRP,
    );
    let rejection = blocked_response(
        &scenario,
        Excitation::Plant(Disturbance::MotorTorque),
        &grid,
    );
    let eq38 = |s: Complex<f64>| s * (100.0 / 1.62) / ((s + 10.0) * (s + 1000.0));
    let bound = 2.0 * std::f64::consts::PI * 100.0 / 20_000.0;
    let error = worst_relative_error(&rejection, eq38, &grid);
    assert!(error < bound, "τ_j/τ_f: {error}");
    let tracking = blocked_response(
        &scenario,
        Excitation::Reference {
            with_acceleration: false,
        },
        &grid,
    );
    let error = worst_relative_error(&tracking, |_| Complex::new(1.0, 0.0), &grid);
    assert!(error < bound, "τ_j/τ_d: {error}");
}

/// What `analyze` reports for the Table II damped SEA with the link blocked at 1 kHz: a
/// stable loop, a phase margin, and a bisected L_dob limit above the Table II gain of 1000
/// (at which the loop is stable) and below 4/T = 4000 /s (the observer integrates with
/// Euler steps of T: a gain of several per sample cannot be stable).
#[test]
fn analysis_of_the_damped_rig() {
    let scenario = rig_scenario(
        "sea_damped.toml",
        (1000.0, 10_000.0),
        0,
        DIFFERENTIATE,
        DAMPED_TABLE_II,
        CHIRP,
    );
    let setup = LoopSetup::from_scenario(&scenario, LinkCondition::Blocked).unwrap();
    let analysis = analyze(&setup, &AnalyzeOptions::default()).unwrap();
    assert!(analysis.stable, "{}", analysis.spectral_radius);
    let joint = &analysis.joints[0];
    let limit = joint.observer_gain.as_ref().unwrap();
    let largest = limit.largest_stable.expect("a bisected limit");
    assert!(largest > 1000.0 && largest < 4000.0, "{largest}");
    assert!(joint.margins.phase_margin_deg.is_some());
}

/// The damped rig at Table II, 1 kHz / 10 kHz, no delay, the estimator differentiating.
fn damped_rig() -> Scenario {
    rig_scenario(
        "sea_damped.toml",
        (1000.0, 10_000.0),
        0,
        DIFFERENTIATE,
        DAMPED_TABLE_II,
        CHIRP,
    )
}

/// Bad input gives a typed error naming the culprit: an open-loop scenario
/// (control.mode), the ideal torque source (control.torque_loop.kind), an initial velocity
/// (initial.qd), a grid beyond Nyquist (high_hz), a grid of one point (points), an unknown
/// joint.
#[test]
fn bad_input_names_the_culprit() {
    let base = damped_rig();
    let mut open = base.clone();
    open.control = sea_runs::scenario::ControlSection::OpenLoop {
        motor_torque: sea_runs::scenario::PerJointSignal::All(Signal::Constant { value: 0.0 }),
    };
    let key = |e: AnalyzeError| match e {
        AnalyzeError::Unsupported { key, .. } => key.to_string(),
        AnalyzeError::InvalidOption { option, .. } => option.to_string(),
        AnalyzeError::Joint { joint, .. } => joint,
        other => panic!("unexpected error {other}"),
    };
    let err = LoopSetup::from_scenario(&open, LinkCondition::Free).unwrap_err();
    assert_eq!(key(err), "control.mode");
    let ideal = rig_scenario(
        "sea_damped.toml",
        (1000.0, 10_000.0),
        0,
        DIFFERENTIATE,
        r#"kind = "ideal""#,
        CHIRP,
    );
    let err = LoopSetup::from_scenario(&ideal, LinkCondition::Free).unwrap_err();
    assert_eq!(key(err), "control.torque_loop.kind");
    let mut moving = base.clone();
    moving.initial.qd = Some(vec![0.5]);
    let err = LoopSetup::from_scenario(&moving, LinkCondition::Free).unwrap_err();
    assert_eq!(key(err), "initial.qd");
    let setup = LoopSetup::from_scenario(&base, LinkCondition::Free).unwrap();
    let beyond = AnalyzeOptions {
        high_hz: Some(600.0),
        ..AnalyzeOptions::default()
    };
    assert_eq!(key(analyze(&setup, &beyond).unwrap_err()), "high_hz");
    let one = AnalyzeOptions {
        points: 1,
        ..AnalyzeOptions::default()
    };
    assert_eq!(key(analyze(&setup, &one).unwrap_err()), "points");
    assert_eq!(key(setup.joint_index("elbow").unwrap_err()), "elbow");
    // A scenario key the simulator refuses comes through with its key.
    let mut bad = base.clone();
    bad.rates.physics_hz = 1500.0;
    match LoopSetup::from_scenario(&bad, LinkCondition::Free).unwrap_err() {
        AnalyzeError::Scenario(e) => assert!(e.to_string().contains("physics_hz"), "{e}"),
        other => panic!("unexpected error {other}"),
    }
}

/// `LoopSetup`'s fields are public, so a library user can hand the loop model a setup no
/// scenario gives. Each matrix the model inverts, when singular, is a typed error naming
/// it (not a panic), and so is a field of the wrong size or an out-of-range joint index.
///
/// The physics step x⁺ = (I − hA/2)⁻¹ (I + hA/2) x is undefined exactly when A has the
/// real eigenvalue 2/h: a free link with q̈ = J_q q (a falling mode, gravity about an
/// unstable equilibrium) and J_q = 4/h². With h = 2⁻¹⁰ s and J_q = 2²², the spring and the
/// damper removed so that the link block is alone, every number is a power of two and the
/// LU elimination meets an exact zero pivot, so the case is reached deterministically.
#[test]
fn a_singular_or_misshapen_setup_is_a_typed_error() {
    let base = damped_rig();
    let setup = LoopSetup::from_scenario(&base, LinkCondition::Free).unwrap();
    let build = |s: &LoopSetup| ClosedLoop::new(s, Closure::TorqueLoop, None).map(|_| ());
    build(&setup).unwrap();
    let singular = |s: &LoopSetup| match build(s).unwrap_err() {
        AnalyzeError::Singular { what, .. } => what,
        other => panic!("unexpected error {other}"),
    };
    let mut no_rotor = setup.clone();
    no_rotor.motor_inertia.fill(0.0);
    assert!(singular(&no_rotor).contains("motor inertia B"));
    let mut no_damper = setup.clone();
    no_damper.damping.fill(0.0);
    assert!(singular(&no_damper).contains("D_j"));
    let mut falling = setup.clone();
    let h = 2f64.powi(-10);
    falling.control_period = h;
    falling.substeps = 1;
    falling.stiffness.fill(0.0);
    falling.damping.fill(0.0);
    falling.link.position.fill(4.0 / (h * h));
    falling.link.velocity.fill(0.0);
    falling.link.damping.fill(0.0);
    falling.link.stop_stiffness.fill(0.0);
    let what = singular(&falling);
    assert!(
        what.contains("I − hA/2") && what.contains(&format!("{h}")),
        "{what}"
    );
    // Blocked, the same setup has no such mode (the motor alone): only D_j = 0 remains.
    falling.condition = LinkCondition::Blocked;
    assert!(singular(&falling).contains("D_j"));
    let mut short = setup.clone();
    short.motor_viscous = DVector::zeros(2);
    match build(&short).unwrap_err() {
        AnalyzeError::Setup { field, .. } => assert_eq!(field, "motor_viscous"),
        other => panic!("unexpected error {other}"),
    }
    let mut no_steps = setup.clone();
    no_steps.substeps = 0;
    match build(&no_steps).unwrap_err() {
        AnalyzeError::Setup { field, .. } => assert_eq!(field, "substeps"),
        other => panic!("unexpected error {other}"),
    }
    let option = |e: AnalyzeError| match e {
        AnalyzeError::InvalidOption { option, .. } => option,
        other => panic!("unexpected error {other}"),
    };
    let err = ClosedLoop::new(&setup, Closure::TorqueLoop, Some(1)).unwrap_err();
    assert_eq!(option(err), "joint");
    let model = ClosedLoop::new(&setup, Closure::TorqueLoop, None).unwrap();
    let err = FrequencySolver::new(&model)
        .response(Excitation::MotorCommand, 0, Output::JointTorque, 3, &[1.0])
        .unwrap_err();
    assert_eq!(option(err), "joint");
    let err = sea_analysis::response::observer_gain_limit(&setup, 5).unwrap_err();
    assert_eq!(option(err), "joint");
}

//! The model-based τ_j/τ_d against the one measured from simulation: sea-sim runs the
//! nonlinear plant (the implicit-midpoint step, the friction law, the sensors), the torque
//! reference swept by a 0.5 N·m chirp, and Welch's ETF of the recorded τ_d → τ_j is
//! compared with the model's response at the same frequencies, where the coherence says
//! the measurement is good (γ² ≥ 0.99). The model and the measurement share only the
//! scenario: the model is built from it by sea-analysis, the measurement is what the
//! simulator does with it.

use nalgebra::Complex;
use sea_analysis::response::{
    measure, ClosedLoop, Closure, EmpiricalResponse, Excitation, FrequencySolver, LinkCondition,
    LoopSetup, MeasureOptions, Output,
};
use sea_runs::Scenario;
use std::path::{Path, PathBuf};

fn rig() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/sea_1dof")
}

/// The rig (Table I), the link pressed into its end stop at q = 0 by a 10 N·m preload (the
/// output blocked as in the Fig. 4 chirp; a free link would drift under a torque chirp and
/// hit the stop), 1 kHz control and 10 kHz physics, the
/// estimator differentiating the encoders (200/100/50/200 Hz low-passes), with `sensors`
/// and `friction_scale`.
fn rig_scenario(spec: &str, torque_loop: &str, sensors: &str, friction_scale: f64) -> Scenario {
    Scenario::from_toml_str(&format!(
        r#"
duration = 1.0
[robot]
urdf = "sea_1dof.urdf"
sea = "{spec}"
friction_scale = {friction_scale}
[rates]
control_hz = 1000.0
physics_hz = 10000.0
[sensors]
{sensors}
[initial]
q = [0.0]
joint_torque = [10.0]
[control]
mode = "closed_loop"
[control.estimator]
velocity = "differentiate"
velocity_cutoff_hz = 200.0
acceleration_cutoff_hz = 100.0
jerk_cutoff_hz = 50.0
torque_rate_cutoff_hz = 200.0
[control.outer_loop]
kind = "torque_reference"
torque = {{ kind = "constant", value = 0.0 }}
[control.torque_loop]
{torque_loop}
"#
    ))
    .expect("the test scenario parses")
    .with_directory(rig())
}

const IDEAL: &str = r#"motor_encoder_counts = "exact"
link_encoder_counts = "exact"
torque_noise_std = 0.0
delay_samples = 0"#;

/// The scenario files' sensors: 2^18 / 2^16 counts, 0.05 N·m torque noise.
const DEFAULT: &str = r#"motor_encoder_counts = 262144.0
link_encoder_counts = 65536.0
torque_noise_std = 0.05
delay_samples = 0
seed = 1"#;

const DAMPED: &str = r#"kind = "damped_dob"
nominal = 10.0
observer = 1000.0
compensation = "numeric""#;

const SEA_LOW: &str = r#"kind = "sea_pd_dob"
nominal_velocity = 10.0
nominal_position = 25.0
observer = 50.0
compensation = "numeric""#;

/// The worst |Ĥ − H| / |H| where γ² ≥ 0.99, the number of such bins, and the largest
/// saturated fraction.
fn compare(scenario: &Scenario) -> (f64, usize, EmpiricalResponse) {
    let setup = LoopSetup::from_scenario(scenario, LinkCondition::Free).unwrap();
    let options = MeasureOptions {
        f1: 15.0,
        ..MeasureOptions::default()
    };
    let measured = measure(scenario, &setup, 0, &options).unwrap();
    let model = ClosedLoop::new(&setup, Closure::TorqueLoop, None).unwrap();
    let with_acceleration = matches!(
        setup.law,
        sea_analysis::response::TorqueLaw::SeaPdDob { .. }
    );
    let h = FrequencySolver::new(&model)
        .response(
            Excitation::Reference { with_acceleration },
            0,
            Output::JointTorque,
            0,
            &measured.frequency_hz,
        )
        .unwrap();
    let mut worst = 0.0f64;
    let mut used = 0;
    for k in 0..h.value.len() {
        if measured.coherence[k] >= 0.99 {
            let e: Complex<f64> = measured.value[k] - h.value[k];
            worst = worst.max(e.norm() / h.value[k].norm());
            used += 1;
        }
    }
    (worst, used, measured)
}

/// Friction off, ideal sensors: the measured ETF of the damped SEA (Table II) and of the
/// low-gain standard SEA agrees with the model within 3 % at every well-measured bin
/// (γ² ≥ 0.99) of a 0.5–15 Hz sweep over 30 s, and nothing saturates (to 30 Hz the
/// standard SEA's τ_m ≈ B K_j⁻¹ τ̈_d alone would approach the limit). What is left is the ETF's
/// own error (Hann-window leakage of a swept sine across a 0.49 Hz bin), not the model's:
/// `tests/response.rs` shows the model equal to the simulation to rounding.
#[test]
fn model_agrees_with_the_measured_etf_in_the_linear_range() {
    for (spec, law) in [("sea_damped.toml", DAMPED), ("sea_standard.toml", SEA_LOW)] {
        let (worst, used, measured) = compare(&rig_scenario(spec, law, IDEAL, 0.0));
        assert_eq!(measured.saturated_fraction, 0.0, "{spec}");
        assert!(used > 20, "{spec}: only {used} bins with γ² ≥ 0.99");
        assert!(worst < 0.03, "{spec}: |Ĥ − H|/|H| up to {worst}");
    }
}

/// With the scenario files' sensors (encoder quantisation, 0.05 N·m torque noise) the
/// damped SEA's measurement is noisier but the model still holds: within 5 % where
/// γ² ≥ 0.99. The low-gain standard SEA is then out of the linear range: the torque noise,
/// differentiated for ė_τ and multiplied by its D gain B K_j⁻¹ (L_nom,v + L_dob), drives τ_m
/// into saturation in part of the run (measured, so that a change of it is noticed).
#[test]
fn model_agrees_with_the_measured_etf_with_sensor_noise() {
    let (worst, used, measured) = compare(&rig_scenario("sea_damped.toml", DAMPED, DEFAULT, 0.0));
    assert_eq!(measured.saturated_fraction, 0.0);
    assert!(used > 20, "only {used} bins with γ² ≥ 0.99");
    assert!(worst < 0.05, "|Ĥ − H|/|H| up to {worst}");
    let (_, _, standard) = compare(&rig_scenario("sea_standard.toml", SEA_LOW, DEFAULT, 0.0));
    assert!(
        standard.saturated_fraction > 0.0,
        "{}",
        standard.saturated_fraction
    );
}

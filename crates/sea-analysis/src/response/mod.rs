//! Model-based frequency analysis of the sampled-data SEA loops of a scenario, linearised
//! at its initial state (the coupled MIMO system; per-joint responses are its diagonal):
//!
//! 1. [`LoopSetup::from_scenario`] reads what the loop is made of from the scenario, built
//!    by the simulator's own code;
//! 2. [`ClosedLoop`] is the discrete state space of one control period as it runs: the
//!    plant's implicit-midpoint physics steps under a zero-order hold, the sensor delay,
//!    the estimator's filters, the outer loop and the DOB of (20)–(21) or (29)–(30);
//! 3. [`FrequencySolver`] gives its frequency responses, [`TrackingSummary`] the −3 dB
//!    bandwidth and the resonance peak, [`Margins`] the gain and phase margins of the loop
//!    broken at a motor, [`observer_gain_limit`] the largest stable L_dob;
//! 4. [`analyze`] does all of it for every joint ([`Analysis`], written by `sea analyze` as
//!    analysis.json next to Bode plots).

mod bode;
mod closed_loop;
mod frequency;
mod impedance;
mod measured;
mod metrics;
mod plant;
mod setup;

pub use bode::bode_figure;
pub use closed_loop::{ClosedLoop, Closure, Disturbance, Output, SampleInput};
pub use frequency::{log_grid, spectral_radius, BodeData, Excitation, FrequencySolver, Response};
pub use impedance::{damping_study, impedance, DampingCase, Impedance, PassivityReport};
pub use measured::{empirical_transfer, measure, EmpiricalResponse, MeasureOptions};
pub use metrics::{
    observer_gain_limit, GainSearch, Margins, ObserverGainLimit, TrackingSummary, MAX_GAIN_FACTOR,
};
pub use setup::{ComplianceLaw, LinkCondition, LinkLinearisation, LoopSetup, TorqueLaw};

use crate::error::AnalyzeError;
use sea_runs::sweep::parallel_map;
use serde::{Serialize, Serializer};

/// Settings of [`analyze`].
#[derive(Clone, Debug, PartialEq)]
pub struct AnalyzeOptions {
    /// Lowest frequency of the grid \[Hz\].
    pub low_hz: f64,
    /// Highest frequency \[Hz\]; `None`: 0.99 × the Nyquist frequency of the control rate.
    pub high_hz: Option<f64>,
    /// Grid points (log-spaced).
    pub points: usize,
    /// Search the largest stable L_dob of every joint.
    pub observer_gain_search: bool,
}

impl Default for AnalyzeOptions {
    /// 0.1 Hz to 0.99 f_Nyquist, 200 points (50 a decade at 1 kHz), with the L_dob search.
    fn default() -> Self {
        Self {
            low_hz: 0.1,
            high_hz: None,
            points: 200,
            observer_gain_search: true,
        }
    }
}

impl AnalyzeOptions {
    /// The grid for control period `period`, checked.
    pub fn grid(&self, period: f64) -> Result<Vec<f64>, AnalyzeError> {
        let nyquist = 0.5 / period;
        let high = self.high_hz.unwrap_or(0.99 * nyquist);
        if !(self.low_hz.is_finite() && self.low_hz > 0.0) {
            return Err(AnalyzeError::InvalidOption {
                option: "low_hz",
                reason: format!("must be positive, got {}", self.low_hz),
            });
        }
        if !(high.is_finite() && high > self.low_hz && high < nyquist) {
            return Err(AnalyzeError::InvalidOption {
                option: "high_hz",
                reason: format!(
                    "must lie between low_hz = {} Hz and the Nyquist frequency {nyquist} Hz, got {high}",
                    self.low_hz
                ),
            });
        }
        if self.points < 2 {
            return Err(AnalyzeError::InvalidOption {
                option: "points",
                reason: format!("at least 2, got {}", self.points),
            });
        }
        Ok(log_grid(self.low_hz, high, self.points))
    }
}

impl Serialize for Response {
    /// As its [`BodeData`].
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.bode().serialize(s)
    }
}

/// The responses of one joint (its own input to its own output, the other joints' loops
/// closed).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointResponses {
    /// τ_j/τ_d, the reference with the rates the torque loop reads (τ̇_d; τ̈_d for (30)).
    pub tracking: Response,
    /// τ_j/τ_ext, a link-side torque (free link only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub link_torque: Option<Response>,
    /// τ_j/τ_f, a motor-side torque (friction).
    pub motor_torque: Response,
    /// L = −τ_m/u with the loop broken at this joint's motor (u added at the plant input).
    pub loop_gain: Response,
    /// τ_j/n: the torque-sensor error n that reaches the true joint torque.
    pub noise_to_joint_torque: Response,
    /// τ_m/n: the torque-sensor error n that reaches the motor command (what saturates).
    pub noise_to_motor_torque: Response,
}

/// The analysis of one joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointAnalysis {
    /// The joint.
    pub joint: String,
    /// Bandwidth and peak of τ_j/τ_d.
    pub tracking: TrackingSummary,
    /// Margins of the loop broken at this joint's motor.
    pub margins: Margins,
    /// The stability range of this joint's L_dob (absent without the search).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observer_gain: Option<ObserverGainLimit>,
    /// The responses.
    pub responses: JointResponses,
}

/// [`analyze`]'s result: analysis.json.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Analysis {
    /// Free or blocked link.
    pub link: LinkCondition,
    /// `damped_dob` or `sea_pd_dob`.
    pub torque_loop: &'static str,
    /// \[Hz\].
    pub control_hz: f64,
    /// \[Hz\].
    pub physics_hz: f64,
    /// Sensor delay [control samples].
    pub delay_samples: usize,
    /// Size of the discrete state.
    pub states: usize,
    /// Spectral radius of the torque loop (stable iff < 1).
    pub spectral_radius: f64,
    /// Whether the torque loop is stable.
    pub stable: bool,
    /// Per joint.
    pub joints: Vec<JointAnalysis>,
}

/// The torque-loop analysis of every joint of `setup` (see the module doc).
pub fn analyze(setup: &LoopSetup, options: &AnalyzeOptions) -> Result<Analysis, AnalyzeError> {
    let grid = options.grid(setup.control_period)?;
    let system = ClosedLoop::new(setup, Closure::TorqueLoop, None)?;
    let radius = spectral_radius(&system.a)?;
    let stable = radius < 1.0;
    let solver = FrequencySolver::new(&system);
    let with_acceleration = matches!(setup.law, TorqueLaw::SeaPdDob { .. });
    // Every joint's excitations in one pass over the grid.
    let free = setup.condition == LinkCondition::Free;
    let kinds: Vec<Excitation> = [
        Some(Excitation::Reference { with_acceleration }),
        free.then_some(Excitation::Plant(Disturbance::LinkTorque)),
        Some(Excitation::Plant(Disturbance::MotorTorque)),
        Some(Excitation::TorqueSensorNoise),
    ]
    .into_iter()
    .flatten()
    .collect();
    let inputs: Vec<(Excitation, usize)> = (0..setup.dof())
        .flat_map(|i| kinds.iter().map(move |k| (*k, i)))
        .collect();
    let all = solver.responses(&inputs, &grid)?;
    let pick = |excitation: Excitation, joint: usize, output: Output| {
        let input = inputs
            .iter()
            .position(|x| *x == (excitation, joint))
            .expect("requested above");
        let row = system.output_row(output, joint);
        Response {
            frequency_hz: grid.clone(),
            value: all.iter().map(|at_f| at_f[input][row]).collect(),
        }
    };
    // The joints in parallel: each one's loop gain and L_dob search are most of the time.
    let one_joint = |&i: &usize| -> Result<JointAnalysis, AnalyzeError> {
        let tracking = pick(
            Excitation::Reference { with_acceleration },
            i,
            Output::JointTorque,
        );
        let link_torque = free.then(|| {
            pick(
                Excitation::Plant(Disturbance::LinkTorque),
                i,
                Output::JointTorque,
            )
        });
        let motor_torque = pick(
            Excitation::Plant(Disturbance::MotorTorque),
            i,
            Output::JointTorque,
        );
        let noise_to_joint_torque = pick(Excitation::TorqueSensorNoise, i, Output::JointTorque);
        let noise_to_motor_torque = pick(Excitation::TorqueSensorNoise, i, Output::MotorCommand);
        let broken = ClosedLoop::new(setup, Closure::TorqueLoop, Some(i))?;
        let mut loop_gain = FrequencySolver::new(&broken).response(
            Excitation::MotorCommand,
            i,
            Output::MotorCommand,
            i,
            &grid,
        )?;
        for l in &mut loop_gain.value {
            *l = -*l;
        }
        let observer_gain = if options.observer_gain_search {
            Some(observer_gain_limit(setup, i)?)
        } else {
            None
        };
        Ok(JointAnalysis {
            joint: setup.joint_names[i].clone(),
            tracking: TrackingSummary::of(&tracking),
            margins: Margins::of(&loop_gain),
            observer_gain,
            responses: JointResponses {
                tracking,
                link_torque,
                motor_torque,
                loop_gain,
                noise_to_joint_torque,
                noise_to_motor_torque,
            },
        })
    };
    let indices: Vec<usize> = (0..setup.dof()).collect();
    let joints = parallel_map(&indices, None, &|| false, one_joint)?
        .into_iter()
        .map(|r| r.expect("nothing stops the analysis"))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Analysis {
        link: setup.condition,
        torque_loop: setup.law.kind(),
        control_hz: 1.0 / setup.control_period,
        physics_hz: setup.substeps as f64 / setup.control_period,
        delay_samples: setup.delay_samples,
        states: system.states(),
        spectral_radius: radius,
        stable,
        joints,
    })
}

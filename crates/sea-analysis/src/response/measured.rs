//! Responses measured from simulation: the scenario's robot and controller run by sea-sim
//! on the nonlinear plant, the torque reference of one joint swept by a chirp around its
//! initial joint torque (the other joints held at theirs), and the empirical transfer
//! function τ_j/τ_d with its coherence estimated from the recording by Welch's method.
//!
//! ETF: the recording is cut into segments of [`MeasureOptions::segment`] samples,
//! overlapping by half, each with its mean removed and a Hann window applied; with X, Y the
//! segments' DFTs of input and output, Ĥ = Σ X̄ Y / Σ |X|² and the coherence
//! γ² = |Σ X̄ Y|² / (Σ |X|² Σ |Y|²) (1 for a noiseless linear system, less where noise,
//! nonlinearity or a lack of excitation enter).

use super::setup::LoopSetup;
use crate::error::AnalyzeError;
use nalgebra::Complex;
use rustfft::FftPlanner;
use sea_runs::scenario::{OuterLoopSection, PerJointSignal};
use sea_runs::Scenario;
use sea_sim::{JointSignal, Signal};
use serde::Serialize;

/// The excitation of [`measure`].
#[derive(Clone, Debug, PartialEq)]
pub struct MeasureOptions {
    /// Chirp amplitude [N·m] (small: the linear range, no saturation).
    pub amplitude: f64,
    /// Start frequency \[Hz\].
    pub f0: f64,
    /// End frequency \[Hz\].
    pub f1: f64,
    /// Sweep length \[s\].
    pub duration: f64,
    /// Settling time before the sweep, left out of the estimate \[s\].
    pub settle: f64,
    /// Welch segment length \[samples\].
    pub segment: usize,
}

impl Default for MeasureOptions {
    /// 0.5 N·m, 0.5 → 30 Hz over 30 s after 0.5 s, segments of 2048 samples.
    fn default() -> Self {
        Self {
            amplitude: 0.5,
            f0: 0.5,
            f1: 30.0,
            duration: 30.0,
            settle: 0.5,
            segment: 2048,
        }
    }
}

/// An empirical transfer function with its coherence, at the bins inside the swept band.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EmpiricalResponse {
    /// f \[Hz\].
    pub frequency_hz: Vec<f64>,
    /// |Ĥ| \[dB\].
    pub magnitude_db: Vec<f64>,
    /// ∠Ĥ \[deg\], unwrapped.
    pub phase_deg: Vec<f64>,
    /// γ² ∈ [0, 1].
    pub coherence: Vec<f64>,
    /// Ĥ.
    #[serde(skip)]
    pub value: Vec<Complex<f64>>,
    /// The fraction of control cycles in which a motor command saturated (0 in the linear
    /// range).
    pub saturated_fraction: f64,
}

/// Welch's ETF of `output` against `input`, sampled at `rate` \[Hz\], at the bins from `low`
/// to `high` \[Hz\].
pub fn empirical_transfer(
    input: &[f64],
    output: &[f64],
    rate: f64,
    segment: usize,
    (low, high): (f64, f64),
) -> Result<EmpiricalResponse, AnalyzeError> {
    if input.len() != output.len() {
        return Err(AnalyzeError::InvalidOption {
            option: "output",
            reason: format!(
                "{} samples against the input's {}",
                output.len(),
                input.len()
            ),
        });
    }
    if segment < 16 || input.len() < 2 * segment {
        return Err(AnalyzeError::InvalidOption {
            option: "segment",
            reason: format!(
                "a segment of {segment} samples needs at least 16 and two segments of data, the record has {}",
                input.len()
            ),
        });
    }
    if let Some(x) = input.iter().chain(output).find(|x| !x.is_finite()) {
        return Err(AnalyzeError::NotFinite {
            what: "a sample of the measured record".into(),
            value: *x,
        });
    }
    let window: Vec<f64> = (0..segment)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / segment as f64).cos())
        .collect();
    let fft = FftPlanner::new().plan_fft_forward(segment);
    let bins = segment / 2 + 1;
    let (mut sxx, mut syy) = (vec![0.0; bins], vec![0.0; bins]);
    let mut sxy = vec![Complex::new(0.0, 0.0); bins];
    let prepare = |x: &[f64]| -> Vec<Complex<f64>> {
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        x.iter()
            .zip(&window)
            .map(|(v, w)| Complex::new((v - mean) * w, 0.0))
            .collect()
    };
    let mut start = 0;
    while start + segment <= input.len() {
        let mut x = prepare(&input[start..start + segment]);
        let mut y = prepare(&output[start..start + segment]);
        fft.process(&mut x);
        fft.process(&mut y);
        for k in 0..bins {
            sxx[k] += x[k].norm_sqr();
            syy[k] += y[k].norm_sqr();
            sxy[k] += x[k].conj() * y[k];
        }
        start += segment / 2;
    }
    let mut out = EmpiricalResponse {
        frequency_hz: Vec::new(),
        magnitude_db: Vec::new(),
        phase_deg: Vec::new(),
        coherence: Vec::new(),
        value: Vec::new(),
        saturated_fraction: 0.0,
    };
    let mut previous: Option<f64> = None;
    for k in 1..bins {
        let f = k as f64 * rate / segment as f64;
        if f < low || f > high || sxx[k] == 0.0 {
            continue;
        }
        let h = sxy[k] / sxx[k];
        let mut p = h.arg().to_degrees();
        if let Some(last) = previous {
            p += 360.0 * ((last - p) / 360.0).round();
        }
        previous = Some(p);
        out.frequency_hz.push(f);
        out.magnitude_db.push(20.0 * h.norm().log10());
        out.phase_deg.push(p);
        out.coherence.push(if syy[k] > 0.0 {
            sxy[k].norm_sqr() / (sxx[k] * syy[k])
        } else {
            0.0
        });
        out.value.push(h);
    }
    Ok(out)
}

/// Runs `scenario` (relative paths from its directory) with the torque reference of joint
/// `joint` swept by a chirp (`options`) around its initial joint torque and every other
/// joint's held at its own, and returns the ETF τ_j/τ_d of that joint from the recorded τ_d
/// and the plant's τ_j. The rest of the scenario (robot, sensors, estimator, torque loop,
/// backend, obstacles) runs as written; its outer loop is replaced.
pub fn measure(
    scenario: &Scenario,
    setup: &LoopSetup,
    joint: usize,
    options: &MeasureOptions,
) -> Result<EmpiricalResponse, AnalyzeError> {
    let nyquist = 0.5 / setup.control_period;
    if !(options.f0 > 0.0 && options.f1 > options.f0 && options.f1 < nyquist) {
        return Err(AnalyzeError::InvalidOption {
            option: "measure f0, f1",
            reason: format!(
                "need 0 < f0 < f1 < the Nyquist frequency {nyquist} Hz, got {} and {}",
                options.f0, options.f1
            ),
        });
    }
    for (option, v) in [
        ("measure amplitude", options.amplitude),
        ("measure duration", options.duration),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(AnalyzeError::InvalidOption {
                option,
                reason: format!("must be positive, got {v}"),
            });
        }
    }
    let preload = scenario.build()?.plant().joint_torque().clone();
    let mut run = scenario.clone();
    let signals: Vec<Signal> = (0..setup.dof())
        .map(|i| {
            if i == joint {
                Signal::Chirp {
                    amplitude: options.amplitude,
                    f0: options.f0,
                    f1: options.f1,
                    start: options.settle,
                    duration: options.duration,
                    offset: preload[i],
                    taper: 0.0,
                }
            } else {
                Signal::Constant { value: preload[i] }
            }
        })
        .collect();
    if let sea_runs::scenario::ControlSection::ClosedLoop { outer_loop, .. } = &mut run.control {
        **outer_loop = OuterLoopSection::TorqueReference {
            torque: PerJointSignal::Each(signals),
        };
    }
    run.duration = options.settle + options.duration;
    let mut simulation = run.build()?;
    let outcome = simulation.run(|_| {});
    if let Some(e) = outcome.error {
        return Err(AnalyzeError::Scenario(e));
    }
    let name = &setup.joint_names[joint];
    let recording = &outcome.recording;
    let column = |signal| {
        recording
            .joint(signal, name)
            .map(|c| c.to_vec())
            .map_err(|e| AnalyzeError::Joint {
                joint: name.clone(),
                reason: e.to_string(),
            })
    };
    let (desired, torque, saturated) = (
        column(JointSignal::DesiredTorque)?,
        column(JointSignal::JointTorque)?,
        column(JointSignal::Saturated)?,
    );
    let first = (options.settle / setup.control_period).ceil() as usize;
    let mut response = empirical_transfer(
        &desired[first..],
        &torque[first..],
        1.0 / setup.control_period,
        options.segment,
        (options.f0, options.f1),
    )?;
    response.saturated_fraction = saturated[first..].iter().filter(|s| **s > 0.5).count() as f64
        / (saturated.len() - first) as f64;
    Ok(response)
}

//! The impedance the joint compliance (31) renders at the link, and where it is not
//! passive.
//!
//! The loop is closed under (31) ([`Closure::WithCompliance`]) with the link free, and
//! excited by a link-side torque τ_ext on one joint; from the responses of τ_j and q
//! the actuator's rendered stiffness is S(jω) = −τ_j/q [N·m/rad], to compare with the
//! target K_d + D_d s (the Z(jω) against K_d + D_d s), and its impedance in the
//! velocity form Z(jω) = S(jω)/(jω) = −τ_j/q̇ [N·m·s/rad], to compare with
//! D_d + K_d/s. The port (q̇, −τ_j) is passive iff Re Z(jω) ≥ 0 at every frequency
//! (Re Z = Im S/ω: the damping the actuator renders at ω); a band with Re Z < 0 is where
//! the controlled joint can feed energy into a passive environment (Colgate's
//! criterion for one port). On the grid of the analysis, up to 0.99 of the Nyquist
//! frequency.

use super::closed_loop::{ClosedLoop, Closure, Disturbance, Output};
use super::frequency::{spectral_radius, Excitation, FrequencySolver, Response};
use super::setup::{LinkCondition, LoopSetup, TorqueLaw};
use crate::error::AnalyzeError;
use nalgebra::Complex;
use serde::Serialize;

/// Passivity of one joint's rendered impedance on the grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PassivityReport {
    /// Whether the loop under (31) is stable (an unstable loop renders no impedance one
    /// could measure; its numbers are still given).
    pub stable: bool,
    /// min Re Z over the grid [N·m·s/rad].
    pub min_real_part: f64,
    /// Where \[Hz\].
    pub at_hz: f64,
    /// The bands [f_low, f_high] \[Hz\] in which Re Z < 0 (grid points).
    pub non_passive_bands: Vec<[f64; 2]>,
}

/// One joint's rendered impedance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Impedance {
    /// The joint.
    pub joint: String,
    /// S = −τ_j/q [N·m/rad].
    pub stiffness: Response,
    /// K_d + D_d s.
    pub target_stiffness: Response,
    /// Z = S/(jω) [N·m·s/rad].
    pub impedance: Response,
    /// Re Z [N·m·s/rad], on the grid.
    pub real_part: Vec<f64>,
    /// D_d + K_d/s.
    pub target_impedance: Response,
    /// Where Re Z < 0.
    pub passivity: PassivityReport,
}

/// The rendered impedance of every joint of `setup` (which must have a joint compliance
/// outer loop) on `grid` \[Hz\], the link free.
pub fn impedance(setup: &LoopSetup, grid: &[f64]) -> Result<Vec<Impedance>, AnalyzeError> {
    let Some(compliance) = &setup.compliance else {
        return Err(AnalyzeError::Unsupported {
            key: "control.outer_loop.kind",
            reason: "the rendered impedance is that of the joint compliance (31): the scenario's outer loop must be \"joint_compliance\"".into(),
        });
    };
    let mut free = setup.clone();
    free.condition = LinkCondition::Free;
    let system = ClosedLoop::new(&free, Closure::WithCompliance, None)?;
    let stable = spectral_radius(&system.a)? < 1.0;
    let solver = FrequencySolver::new(&system);
    let mut out = Vec::with_capacity(setup.dof());
    for (i, name) in setup.joint_names.iter().enumerate() {
        let excitation = Excitation::Plant(Disturbance::LinkTorque);
        let torque = solver.response(excitation, i, Output::JointTorque, i, grid)?;
        let position = solver.response(excitation, i, Output::LinkPosition, i, grid)?;
        let jw = |f: f64| Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let map = |g: &dyn Fn(f64, usize) -> Complex<f64>| Response {
            frequency_hz: grid.to_vec(),
            value: grid.iter().enumerate().map(|(k, f)| g(*f, k)).collect(),
        };
        let stiffness = map(&|_, k| -torque.value[k] / position.value[k]);
        let (kd, dd) = (compliance.stiffness[i], compliance.damping[i]);
        let target_stiffness = map(&|f, _| jw(f) * dd + kd);
        let impedance = map(&|f, k| stiffness.value[k] / jw(f));
        let target_impedance = map(&|f, _| Complex::new(dd, 0.0) + Complex::new(kd, 0.0) / jw(f));
        if let Some(z) = impedance
            .value
            .iter()
            .find(|z| !(z.re.is_finite() && z.im.is_finite()))
        {
            return Err(AnalyzeError::NotFinite {
                what: format!("the rendered impedance of joint '{name}'"),
                value: z.norm(),
            });
        }
        let real_part: Vec<f64> = impedance.value.iter().map(|z| z.re).collect();
        out.push(Impedance {
            joint: name.clone(),
            passivity: passivity(&real_part, grid, stable),
            stiffness,
            target_stiffness,
            impedance,
            real_part,
            target_impedance,
        });
    }
    Ok(out)
}

fn passivity(real_part: &[f64], grid: &[f64], stable: bool) -> PassivityReport {
    let (k, min) =
        real_part
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |best, (k, v)| if v < best.1 { (k, v) } else { best },
            );
    let mut bands = Vec::new();
    let mut start: Option<usize> = None;
    for j in 0..=real_part.len() {
        let negative = j < real_part.len() && real_part[j] < 0.0;
        match (start, negative) {
            (None, true) => start = Some(j),
            (Some(s), false) => {
                bands.push([grid[s], grid[j - 1]]);
                start = None;
            }
            _ => {}
        }
    }
    PassivityReport {
        stable,
        min_real_part: min,
        at_hz: grid[k],
        non_passive_bands: bands,
    }
}

/// One case of [`damping_study`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DampingCase {
    /// The factor on the spec's D_j.
    pub scale: f64,
    /// D_j of each joint [N·m·s/rad].
    pub damping: Vec<f64>,
    /// Per joint.
    pub passivity: Vec<PassivityReport>,
}

/// Passivity as a function of the physical damper D_j: the loop of `setup` with D_j
/// scaled by each of `scales` (the controller's model scaled with it, as a spec edit
/// would), on `grid`. The damped-SEA law (20) needs D_j > 0.
pub fn damping_study(
    setup: &LoopSetup,
    scales: &[f64],
    grid: &[f64],
) -> Result<Vec<DampingCase>, AnalyzeError> {
    scales
        .iter()
        .map(|&scale| {
            let positive = matches!(setup.law, TorqueLaw::DampedDob { .. });
            if !(scale.is_finite() && (scale > 0.0 || (!positive && scale == 0.0))) {
                return Err(AnalyzeError::InvalidOption {
                    option: "damping scale",
                    reason: format!(
                        "must be finite and {} 0 for the {} loop, got {scale}",
                        if positive { ">" } else { "≥" },
                        setup.law.kind()
                    ),
                });
            }
            let mut s = setup.clone();
            s.damping *= scale;
            let cases = impedance(&s, grid)?;
            Ok(DampingCase {
                scale,
                damping: s.damping.diagonal().iter().copied().collect(),
                passivity: cases.into_iter().map(|c| c.passivity).collect(),
            })
        })
        .collect()
}

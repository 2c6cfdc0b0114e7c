//! What a control engineer reads off the responses: the −3 dB bandwidth and resonance peak
//! of the torque tracking, the gain and phase margins of the loop broken at a motor, and
//! the largest observer gain L_dob that keeps the sampled loop stable.

use super::closed_loop::{ClosedLoop, Closure};
use super::frequency::{spectral_radius, Response};
use super::setup::{check_joint_index, LinkCondition, LoopSetup};
use crate::error::AnalyzeError;
use serde::Serialize;

/// Bandwidth and peak of a tracking response.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackingSummary {
    /// |H| at the lowest grid frequency \[dB\] (the reference of the −3 dB point).
    pub low_frequency_gain_db: f64,
    /// The first frequency where |H| falls 3 dB below that \[Hz\] (interpolated in log f);
    /// absent if it does not within the grid.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bandwidth_hz: Option<f64>,
    /// max |H| over the grid \[dB\].
    pub peak_db: f64,
    /// Where \[Hz\].
    pub peak_hz: f64,
}

impl TrackingSummary {
    /// From `response` (its grid ascending).
    pub fn of(response: &Response) -> Self {
        let db: Vec<f64> = response
            .value
            .iter()
            .map(|h| 20.0 * h.norm().log10())
            .collect();
        let f = &response.frequency_hz;
        let low = db[0];
        let threshold = low - 10.0 * 2f64.log10(); // −3.01 dB: |H| / √2
        let bandwidth_hz = (1..db.len()).find(|&k| db[k] < threshold).map(|k| {
            let t = (threshold - db[k - 1]) / (db[k] - db[k - 1]);
            (f[k - 1].ln() + t * (f[k].ln() - f[k - 1].ln())).exp()
        });
        let (peak_index, peak_db) =
            db.iter()
                .copied()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |best, (k, v)| {
                    if v > best.1 {
                        (k, v)
                    } else {
                        best
                    }
                });
        Self {
            low_frequency_gain_db: low,
            bandwidth_hz,
            peak_db,
            peak_hz: f[peak_index],
        }
    }
}

/// Margins of a loop gain L (negative feedback: the loop closes as 1/(1 + L)).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Margins {
    /// The smallest of −20 log₁₀ |L| where ∠L = −180° (mod 360°) \[dB\]; absent: no phase
    /// crossover within the grid.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gain_margin_db: Option<f64>,
    /// Where \[Hz\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase_crossover_hz: Option<f64>,
    /// The smallest of 180° + ∠L (wrapped to (−180°, 180°]) where |L| = 1 \[deg\]; absent: no
    /// gain crossover within the grid.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase_margin_deg: Option<f64>,
    /// Where \[Hz\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gain_crossover_hz: Option<f64>,
}

impl Margins {
    /// From the loop gain on an ascending grid; crossings are located between grid points
    /// by linear interpolation in log f.
    pub fn of(loop_gain: &Response) -> Self {
        let f = &loop_gain.frequency_hz;
        let l = &loop_gain.value;
        let lerp = |k: usize, t: f64| (f[k - 1].ln() + t * (f[k].ln() - f[k - 1].ln())).exp();
        let mut gain: Option<(f64, f64)> = None;
        let mut phase: Option<(f64, f64)> = None;
        for k in 1..l.len() {
            let (a, b) = (l[k - 1], l[k]);
            // Phase crossover: L crosses the negative real axis (Im changes sign, Re < 0).
            if a.im.signum() != b.im.signum() && a.im != b.im {
                let t = a.im / (a.im - b.im);
                let re = a.re + t * (b.re - a.re);
                if re < 0.0 {
                    let margin = -20.0 * (-re).log10();
                    if gain.is_none_or(|(m, _)| margin < m) {
                        gain = Some((margin, lerp(k, t)));
                    }
                }
            }
            // Gain crossover: |L| crosses 1.
            let (ma, mb) = (a.norm().ln(), b.norm().ln());
            if (ma > 0.0) != (mb > 0.0) {
                let t = ma / (ma - mb);
                let z = a + (b - a) * t;
                let margin = 180.0 + z.arg().to_degrees();
                let margin = if margin > 180.0 {
                    margin - 360.0
                } else {
                    margin
                };
                if phase.is_none_or(|(m, _)| margin < m) {
                    phase = Some((margin, lerp(k, t)));
                }
            }
        }
        Self {
            gain_margin_db: gain.map(|g| g.0),
            phase_crossover_hz: gain.map(|g| g.1),
            phase_margin_deg: phase.map(|p| p.0),
            gain_crossover_hz: phase.map(|p| p.1),
        }
    }
}

/// How the search for the largest stable L_dob ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GainSearch {
    /// A stable and an unstable gain were found and bisected to 1 %.
    Bisected,
    /// The loop is unstable down to a thousandth of the current gain.
    UnstableThroughout,
    /// The loop is stable up to [`MAX_GAIN_FACTOR`] times the current gain.
    StableThroughout,
}

/// The stability range of one joint's L_dob, the others held, with the link blocked.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObserverGainLimit {
    /// The scenario's L_dob [1/s].
    pub current: f64,
    /// The largest L_dob found stable [1/s]: from the current gain (halved first until the
    /// loop is stable, if it is not), doubled until the loop is unstable, then bisected in
    /// log L to 1 %. Absent unless the search [`GainSearch::Bisected`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub largest_stable: Option<f64>,
    /// How the search ended.
    pub search: GainSearch,
}

/// How far above the current L_dob the search goes.
pub const MAX_GAIN_FACTOR: f64 = 1e6;

/// Whether the torque loop of `setup` is stable with L_dob of `joint` set to `gain`, the
/// link blocked: with the link free a pure torque loop also has the link's rigid-body
/// modes on the unit circle (z = 1 for q, and gravity's falling modes of an arm held by
/// torque alone outside it), which no observer gain changes.
fn stable_with(setup: &LoopSetup, joint: usize, gain: f64) -> Result<bool, AnalyzeError> {
    let mut s = setup.clone();
    s.condition = LinkCondition::Blocked;
    s.law.observer_gain_mut()[joint] = gain;
    let system = ClosedLoop::new(&s, Closure::TorqueLoop, None)?;
    Ok(spectral_radius(&system.a)? < 1.0)
}

/// [`ObserverGainLimit`] of `joint`, with the link blocked (see `stable_with`).
pub fn observer_gain_limit(
    setup: &LoopSetup,
    joint: usize,
) -> Result<ObserverGainLimit, AnalyzeError> {
    setup.check()?;
    check_joint_index(joint, setup.dof())?;
    let current = setup.law.observer_gain()[joint];
    let start = if current > 0.0 { current } else { 1.0 };
    let mut stable = start;
    if !stable_with(setup, joint, start)? {
        // Down until stable.
        let mut g = start;
        loop {
            g /= 2.0;
            if g < start * 1e-3 {
                return Ok(ObserverGainLimit {
                    current,
                    largest_stable: None,
                    search: GainSearch::UnstableThroughout,
                });
            }
            if stable_with(setup, joint, g)? {
                stable = g;
                break;
            }
        }
    }
    let mut unstable = stable * 2.0;
    while stable_with(setup, joint, unstable)? {
        stable = unstable;
        unstable *= 2.0;
        if unstable > start * MAX_GAIN_FACTOR {
            return Ok(ObserverGainLimit {
                current,
                largest_stable: None,
                search: GainSearch::StableThroughout,
            });
        }
    }
    while unstable / stable > 1.01 {
        let mid = (stable * unstable).sqrt();
        if stable_with(setup, joint, mid)? {
            stable = mid;
        } else {
            unstable = mid;
        }
    }
    Ok(ObserverGainLimit {
        current,
        largest_stable: Some(stable),
        search: GainSearch::Bisected,
    })
}

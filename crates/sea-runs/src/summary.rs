//! What one run is judged by: its [`RunMetrics`] and, when the scenario says how, whether it
//! is [stable](crate::Stability); as one JSON object (`metrics.json`) or as named values
//! (a row of a sweep's `results.csv`, a Python dict). Defined once for all of them.

use crate::metrics::{is_stable, MetricsError, RunMetrics, Stability};
use sea_sim::Recording;
use serde::Serialize;

/// The metrics of one run, and its stability when it was judged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// The generic metrics.
    #[serde(flatten)]
    pub metrics: RunMetrics,
    /// [`is_stable`] by the scenario's criterion; `None` (absent from JSON) without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stable: Option<bool>,
}

/// One named metric value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MetricValue {
    /// A number (finite: the metrics of a run are).
    Number(f64),
    /// A yes/no judgement.
    Flag(bool),
    /// Not defined for this run (a study's rebound of a link that never reached its wall):
    /// an empty field of `results.csv`, `None` in Python, not an error.
    Absent,
}

impl RunSummary {
    /// The summary of `recording`, sampled at `control_hz`, of a run that `completed` or not,
    /// judged by `stability` if given.
    pub fn of(
        recording: &Recording,
        control_hz: f64,
        completed: bool,
        stability: Option<&Stability>,
    ) -> Result<Self, MetricsError> {
        Ok(Self {
            metrics: RunMetrics::compute(recording, control_hz, completed)?,
            stable: stability.map(|s| is_stable(recording, completed, s)),
        })
    }

    /// The names of [`RunSummary::values`] for a robot with `joints`, in their order.
    pub fn names(joints: &[String], judged: bool) -> Vec<String> {
        let mut names = vec!["torque_rms_error".to_string()];
        names.extend(joints.iter().map(|j| format!("torque_rms_error[{j}]")));
        names.extend(
            [
                "max_torque_error",
                "saturation_fraction",
                "motor_torque_hf_rms",
                "hf_cutoff_hz",
                "max_contact_force",
                "duration",
                "completed",
            ]
            .map(String::from),
        );
        if judged {
            names.push("stable".into());
        }
        names
    }

    /// Every metric as a named value, per-joint ones as `torque_rms_error[joint]`, in the
    /// order of [`RunSummary::names`].
    pub fn values(&self, joints: &[String]) -> Vec<(String, MetricValue)> {
        use MetricValue::{Flag, Number};
        let m = &self.metrics;
        let mut values = vec![Number(m.torque_rms_error)];
        values.extend(m.torque_rms_error_per_joint.iter().map(|&x| Number(x)));
        values.extend([
            Number(m.max_torque_error),
            Number(m.saturation_fraction),
            Number(m.motor_torque_hf_rms),
            Number(m.hf_cutoff_hz),
            Number(m.max_contact_force),
            Number(m.duration),
            Flag(m.completed),
        ]);
        values.extend(self.stable.map(Flag));
        Self::names(joints, self.stable.is_some())
            .into_iter()
            .zip(values)
            .collect()
    }
}

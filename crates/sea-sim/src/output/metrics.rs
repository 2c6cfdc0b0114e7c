//! Metrics of a run, computed from its [`Recording`]; and metrics that compare runs or
//! judge their end: [`rms_difference`] of one signal between two recordings on the same
//! time grid, and [`is_stable`] (bounded and settled).

use crate::output::recording::Recording;
use rustfft::{num_complex::Complex, FftPlanner};
use serde::Serialize;

/// Summary numbers of one run (SI units).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunMetrics {
    /// RMS over time and joints of τ_j − τ_d [N·m].
    pub torque_rms_error: f64,
    /// Per joint, the same.
    pub torque_rms_error_per_joint: Vec<f64>,
    /// Largest |τ_j − τ_d| [N·m].
    pub max_torque_error: f64,
    /// Share of control cycles in which some joint's motor torque was at its limit.
    pub saturation_fraction: f64,
    /// RMS of the motor torque command above `hf_cutoff_hz` (chattering), over joints [N·m].
    pub motor_torque_hf_rms: f64,
    /// The cut-off of `motor_torque_hf_rms` [Hz].
    pub hf_cutoff_hz: f64,
    /// Largest total contact force on any link [N] (0 without contacts).
    pub max_contact_force: f64,
    /// Simulated time reached [s].
    pub duration: f64,
    /// The run reached its end without an error.
    pub completed: bool,
}

/// RMS of the part of `x` (sampled at `rate` Hz) above `cutoff` Hz, by the discrete Fourier
/// transform of the mean-removed signal (Parseval).
pub fn high_frequency_rms(x: &[f64], rate: f64, cutoff: f64) -> f64 {
    let n = x.len();
    if n < 2 {
        return 0.0;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut buffer: Vec<Complex<f64>> = x.iter().map(|v| Complex::new(v - mean, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buffer);
    let mut power = 0.0;
    for (k, c) in buffer.iter().enumerate() {
        let frequency = k.min(n - k) as f64 * rate / n as f64;
        if frequency > cutoff {
            power += c.norm_sqr();
        }
    }
    (power / (n as f64 * n as f64)).sqrt()
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, count) = values.fold((0.0, 0usize), |(s, c), v| (s + v * v, c + 1));
    if count == 0 {
        0.0
    } else {
        (sum / count as f64).sqrt()
    }
}

impl RunMetrics {
    /// Metrics of `recording` for `joints`, sampled at `control_hz`.
    pub fn compute(
        recording: &Recording,
        joints: &[String],
        control_hz: f64,
        completed: bool,
    ) -> RunMetrics {
        const HF_CUTOFF: f64 = 50.0;
        let col =
            |signal: &str, j: &str| recording.column(&format!("{signal}[{j}]")).unwrap_or(&[]);
        let per_joint: Vec<f64> = joints
            .iter()
            .map(|j| {
                rms(col("tau_j", j)
                    .iter()
                    .zip(col("tau_d", j))
                    .map(|(a, b)| a - b))
            })
            .collect();
        let all = rms(joints.iter().flat_map(|j| {
            col("tau_j", j)
                .iter()
                .zip(col("tau_d", j))
                .map(|(a, b)| a - b)
        }));
        let max_error = joints
            .iter()
            .flat_map(|j| {
                col("tau_j", j)
                    .iter()
                    .zip(col("tau_d", j))
                    .map(|(a, b)| (a - b).abs())
            })
            .fold(0.0, f64::max);
        let rows = recording.len();
        let saturated_rows = (0..rows)
            .filter(|&r| {
                joints
                    .iter()
                    .any(|j| col("saturated", j).get(r).is_some_and(|&s| s > 0.5))
            })
            .count();
        let hf = rms(joints
            .iter()
            .map(|j| high_frequency_rms(col("tau_m", j), control_hz, HF_CUTOFF)));
        let max_contact = recording
            .names()
            .iter()
            .filter(|n| n.starts_with("contact_force["))
            .flat_map(|n| recording.column(n).unwrap_or(&[]).iter().copied())
            .fold(0.0, f64::max);
        RunMetrics {
            torque_rms_error: all,
            torque_rms_error_per_joint: per_joint,
            max_torque_error: max_error,
            saturation_fraction: if rows == 0 {
                0.0
            } else {
                saturated_rows as f64 / rows as f64
            },
            motor_torque_hf_rms: hf,
            hf_cutoff_hz: HF_CUTOFF,
            max_contact_force: max_contact,
            duration: recording
                .column("time")
                .and_then(|t| t.last().copied())
                .unwrap_or(0.0),
            completed,
        }
    }
}

/// Why a comparison of recordings could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// A recording lacks the column.
    #[error("the recording '{recording}' has no column '{column}'")]
    MissingColumn {
        /// Which recording (the caller's name for it).
        recording: String,
        /// The missing column.
        column: String,
    },
    /// The two recordings are not on the same time grid.
    #[error("recordings '{a}' and '{b}' are not on the same time grid: {reason}")]
    TimeGrid {
        /// The first recording.
        a: String,
        /// The second recording.
        b: String,
        /// Length or first differing time.
        reason: String,
    },
}

fn named_column<'r>(
    recording: &'r Recording,
    name: &str,
    column: &str,
) -> Result<&'r [f64], MetricsError> {
    recording
        .column(column)
        .ok_or_else(|| MetricsError::MissingColumn {
            recording: name.to_string(),
            column: column.to_string(),
        })
}

/// RMS over time of the Euclidean distance between the `columns` of `a` and of `b`, taken
/// together as one vector per row, for two recordings `(name, recording)` on the same time
/// grid (same length, `time` columns equal to 1e-9 s). One column gives the RMS of
/// `a[column] − b[column]`, e.g. a link position against that of the ideal torque source
/// (Fig. 6); `["ee_x", "ee_y", "ee_z"]` gives the RMS distance between two end-effector
/// paths.
pub fn rms_difference(
    (name_a, a): (&str, &Recording),
    (name_b, b): (&str, &Recording),
    columns: &[&str],
) -> Result<f64, MetricsError> {
    let (ta, tb) = (
        named_column(a, name_a, "time")?,
        named_column(b, name_b, "time")?,
    );
    let grid = |reason: String| MetricsError::TimeGrid {
        a: name_a.to_string(),
        b: name_b.to_string(),
        reason,
    };
    if ta.len() != tb.len() {
        return Err(grid(format!("{} rows against {}", ta.len(), tb.len())));
    }
    if let Some(k) = ta.iter().zip(tb).position(|(x, y)| (x - y).abs() > 1e-9) {
        return Err(grid(format!(
            "row {k}: t = {} s against {} s",
            ta[k], tb[k]
        )));
    }
    let pairs = columns
        .iter()
        .map(|c| Ok((named_column(a, name_a, c)?, named_column(b, name_b, c)?)))
        .collect::<Result<Vec<_>, MetricsError>>()?;
    Ok(rms((0..ta.len()).map(|r| {
        pairs
            .iter()
            .map(|(x, y)| (x[r] - y[r]).powi(2))
            .sum::<f64>()
            .sqrt()
    })))
}

/// When a run counts as stable: it completed (no non-finite state, no divergence), every
/// recorded `q`, `qd`, `theta`, `thetad` and `tau_j` value is finite and below `bound` in
/// magnitude, and it has calmed down: over the last `window` seconds the RMS of every
/// joint's link speed stays below `settled_speed` and no motor torque is at its limit in
/// more than `saturated_share` of the rows (`saturated[j]`, where recorded). A growing
/// oscillation or a saturating limit cycle (chattering against an obstacle, say) fails;
/// settling against an obstacle passes, also with a stray noise-driven cycle at the limit.
/// A recording shorter than `window` is judged on all it has.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stability {
    /// Length of the final window [s].
    pub window: f64,
    /// Largest RMS link speed allowed in that window [rad/s or m/s].
    pub settled_speed: f64,
    /// Largest magnitude of any recorded state or joint torque.
    pub bound: f64,
    /// Largest share of the window's rows in which a joint's motor may be at its limit.
    pub saturated_share: f64,
}

/// True when `recording` (of a run that `completed`) is bounded and settled for `joints`
/// by `criterion`; a missing state column counts as not stable.
pub fn is_stable(
    recording: &Recording,
    joints: &[String],
    completed: bool,
    criterion: &Stability,
) -> bool {
    let Some(time) = recording.column("time") else {
        return false;
    };
    let Some(&end) = time.last() else {
        return false;
    };
    let first = time.partition_point(|&t| t < end - criterion.window);
    let bounded = joints.iter().all(|j| {
        ["q", "qd", "theta", "thetad", "tau_j"].iter().all(|s| {
            recording.column(&format!("{s}[{j}]")).is_some_and(|c| {
                c.iter()
                    .all(|x| x.is_finite() && x.abs() <= criterion.bound)
            })
        })
    });
    let settled = joints.iter().all(|j| {
        recording
            .column(&format!("qd[{j}]"))
            .is_some_and(|v| rms(v[first..].iter().copied()) <= criterion.settled_speed)
            && recording
                .column(&format!("saturated[{j}]"))
                .is_none_or(|s| {
                    let window = &s[first..];
                    let at_limit = window.iter().filter(|&&x| x >= 0.5).count();
                    at_limit as f64 <= criterion.saturated_share * window.len() as f64
                })
    });
    completed && bounded && settled
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One joint "j" with θ = q, θ̇ = q̇, τ_j = 0 and `saturated[j]` set at the rows given.
    fn recording(times: &[f64], q: &[f64], qd: &[f64], saturated_at: &[usize]) -> Recording {
        let names = [
            "time",
            "q[j]",
            "qd[j]",
            "theta[j]",
            "thetad[j]",
            "tau_j[j]",
            "saturated[j]",
        ];
        let mut r = Recording::new(names.iter().map(|s| s.to_string()).collect(), times.len());
        for k in 0..times.len() {
            let saturated = if saturated_at.contains(&k) { 1.0 } else { 0.0 };
            r.push(&[times[k], q[k], qd[k], q[k], qd[k], 0.0, saturated]);
        }
        r
    }

    /// The RMS difference of a constant offset c is |c|; two columns a constant (3, 4)
    /// apart are 5 apart; different grids are refused with the culprit named.
    #[test]
    fn rms_difference_of_an_offset_and_of_mismatched_grids() {
        let t = [0.0, 0.001, 0.002, 0.003];
        let a = recording(&t, &[0.1, 0.2, -0.3, 0.4], &[0.0; 4], &[]);
        let b = recording(&t, &[0.35, 0.45, -0.05, 0.65], &[0.0; 4], &[]);
        let d = rms_difference(("a", &a), ("b", &b), &["q[j]"]).unwrap();
        assert!((d - 0.25).abs() < 1e-12, "{d}");
        let c = recording(&t, &[3.1, 3.2, 2.7, 3.4], &[4.0; 4], &[]);
        let d = rms_difference(("a", &a), ("c", &c), &["q[j]", "qd[j]"]).unwrap();
        assert!((d - 5.0).abs() < 1e-12, "{d}");
        let shifted = recording(&[0.0, 0.001, 0.0025, 0.003], &[0.0; 4], &[0.0; 4], &[]);
        let err = rms_difference(("a", &a), ("shifted", &shifted), &["q[j]"]).unwrap_err();
        assert!(err.to_string().contains("row 2"), "{err}");
        let err = rms_difference(("a", &a), ("b", &b), &["x[j]"]).unwrap_err();
        assert_eq!(
            err,
            MetricsError::MissingColumn {
                recording: "a".into(),
                column: "x[j]".into()
            }
        );
    }

    /// A decaying motion is stable, also when a motor saturated before the final window or
    /// in one stray cycle of it; a sustained oscillation, a motor at its limit in a third of
    /// the window's rows, a non-finite value or an incomplete run is not.
    #[test]
    fn stability_needs_bounded_settled_and_completed() {
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 1e-3).collect();
        let decaying: Vec<f64> = t
            .iter()
            .map(|t| (-20.0 * t).exp() * (30.0 * t).cos())
            .collect();
        let ringing: Vec<f64> = t.iter().map(|t| 0.5 * (60.0 * t).sin()).collect();
        let criterion = Stability {
            window: 0.2,
            settled_speed: 0.05,
            bound: 1e3,
            saturated_share: 0.05,
        };
        let joints = ["j".to_string()];
        assert!(is_stable(
            &recording(&t, &decaying, &decaying, &[]),
            &joints,
            true,
            &criterion
        ));
        assert!(!is_stable(
            &recording(&t, &decaying, &decaying, &[]),
            &joints,
            false,
            &criterion
        ));
        assert!(!is_stable(
            &recording(&t, &ringing, &ringing, &[]),
            &joints,
            true,
            &criterion
        ));
        let mut blown = decaying.clone();
        blown[10] = f64::NAN;
        assert!(!is_stable(
            &recording(&t, &blown, &decaying, &[]),
            &joints,
            true,
            &criterion
        ));
        assert!(is_stable(
            &recording(&t, &decaying, &decaying, &[500]),
            &joints,
            true,
            &criterion
        ));
        assert!(is_stable(
            &recording(&t, &decaying, &decaying, &[950]),
            &joints,
            true,
            &criterion
        ));
        let limit_cycle: Vec<usize> = (800..1000).step_by(3).collect();
        assert!(!is_stable(
            &recording(&t, &decaying, &decaying, &limit_cycle),
            &joints,
            true,
            &criterion
        ));
    }

    /// A 10 Hz sine plus a 200 Hz sine of amplitude a: the RMS above 50 Hz is a/√2, whatever
    /// the low-frequency part.
    #[test]
    fn high_frequency_rms_separates_bands() {
        let rate = 1000.0;
        let x: Vec<f64> = (0..2000)
            .map(|k| {
                let t = k as f64 / rate;
                5.0 * (2.0 * std::f64::consts::PI * 10.0 * t).sin()
                    + 0.3 * (2.0 * std::f64::consts::PI * 200.0 * t).sin()
            })
            .collect();
        let hf = high_frequency_rms(&x, rate, 50.0);
        assert!((hf - 0.3 / 2f64.sqrt()).abs() < 1e-9, "{hf}");
    }
}

//! Metrics of a run, accumulated row by row as the run produces them ([`MetricsSink`], so a
//! run of any length needs bounded memory) or computed from a [`Recording`]
//! ([`RunMetrics::compute`], the same accumulator fed from memory); and metrics that
//! compare runs or judge their end: [`rms_difference`] of signals between two recordings
//! on the same time grid, and [`is_stable`] (bounded and settled).

use rustfft::{num_complex::Complex, FftPlanner};
use sea_sim::{Channel, Channels, JointSignal, MissingChannel, Recording, RowSink, SimError};
use serde::{Deserialize, Serialize};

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
    /// RMS of the motor torque command above `hf_cutoff_hz` (chattering), over joints [N·m]
    /// (`HighFrequencyPower`).
    pub motor_torque_hf_rms: f64,
    /// The cut-off of `motor_torque_hf_rms` \[Hz\].
    pub hf_cutoff_hz: f64,
    /// Largest total contact force on any link \[N\] (0 without contacts).
    pub max_contact_force: f64,
    /// Simulated time reached \[s\] (the time of the last row).
    pub duration: f64,
    /// The run reached its end without an error.
    pub completed: bool,
}

/// The cut-off of [`RunMetrics::motor_torque_hf_rms`] [Hz].
pub const HF_CUTOFF_HZ: f64 = 50.0;

/// Why metrics could not be computed or runs not compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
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
    /// The recording has no joints, so no joint metrics.
    #[error("the recording has no joint channels (q, tau_j, …): no run metrics")]
    NoJoints,
    /// The control rate is not positive and finite.
    #[error("invalid control rate {0} Hz for the metrics (must be positive and finite)")]
    ControlRate(f64),
}

/// The mean-square power of a signal above a cut-off frequency, by the discrete Fourier
/// transform of the mean-removed signal (Parseval), accumulated over consecutive blocks of
/// [`HighFrequencyPower::BLOCK`] samples so that memory stays bounded: a signal of up to one
/// block gives exactly the whole-signal DFT value; a longer one the sample-weighted mean of
/// its blocks' values (each block with its own mean removed).
#[derive(Clone, Debug)]
pub struct HighFrequencyPower {
    rate: f64,
    cutoff: f64,
    block: Vec<f64>,
    /// Σ over finished blocks of (mean-square HF power × samples).
    weighted_power: f64,
    samples: usize,
}

impl HighFrequencyPower {
    /// Samples per block (65.5 s at 1 kHz).
    pub const BLOCK: usize = 1 << 16;

    /// For a signal sampled at `rate` Hz, the part above `cutoff` Hz.
    pub fn new(rate: f64, cutoff: f64) -> Self {
        Self {
            rate,
            cutoff,
            block: Vec::new(),
            weighted_power: 0.0,
            samples: 0,
        }
    }

    /// Takes one sample.
    pub fn push(&mut self, x: f64) {
        self.block.push(x);
        if self.block.len() == Self::BLOCK {
            self.flush();
        }
    }

    fn flush(&mut self) {
        let n = self.block.len();
        if n >= 2 {
            self.weighted_power += n as f64 * self.block_power();
            self.samples += n;
        }
        self.block.clear();
    }

    /// Mean-square power of the current block above the cut-off.
    fn block_power(&self) -> f64 {
        let n = self.block.len();
        let mean = self.block.iter().sum::<f64>() / n as f64;
        let mut buffer: Vec<Complex<f64>> = self
            .block
            .iter()
            .map(|v| Complex::new(v - mean, 0.0))
            .collect();
        FftPlanner::new().plan_fft_forward(n).process(&mut buffer);
        let mut power = 0.0;
        for (k, c) in buffer.iter().enumerate() {
            let frequency = k.min(n - k) as f64 * self.rate / n as f64;
            if frequency > self.cutoff {
                power += c.norm_sqr();
            }
        }
        power / (n as f64 * n as f64)
    }

    /// The RMS above the cut-off of everything pushed (0 for fewer than two samples).
    pub fn rms(mut self) -> f64 {
        self.flush();
        if self.samples == 0 {
            0.0
        } else {
            (self.weighted_power / self.samples as f64).sqrt()
        }
    }
}

/// RMS of the part of `x` (sampled at `rate` Hz) above `cutoff` Hz (`HighFrequencyPower`).
pub fn high_frequency_rms(x: &[f64], rate: f64, cutoff: f64) -> f64 {
    let mut power = HighFrequencyPower::new(rate, cutoff);
    x.iter().for_each(|&v| power.push(v));
    power.rms()
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, count) = values.fold((0.0, 0usize), |(s, c), v| (s + v * v, c + 1));
    if count == 0 {
        0.0
    } else {
        (sum / count as f64).sqrt()
    }
}

/// Column indices of one joint's metric inputs.
#[derive(Clone, Copy, Debug)]
struct JointColumns {
    torque: usize,
    desired: usize,
    motor: usize,
    saturated: usize,
}

/// Accumulates [`RunMetrics`] row by row: a [`RowSink`] whose memory does not grow with the
/// run (one `HighFrequencyPower` block per joint).
#[derive(Clone, Debug)]
pub struct MetricsSink {
    control_hz: f64,
    columns: Vec<JointColumns>,
    contact: std::ops::Range<usize>,
    squared_error: Vec<f64>,
    max_error: f64,
    rows: usize,
    saturated_rows: usize,
    max_contact: f64,
    last_time: f64,
    high_frequency: Vec<HighFrequencyPower>,
}

impl MetricsSink {
    /// For rows sampled at `control_hz`; the layout comes with [`RowSink::begin`].
    pub fn new(control_hz: f64) -> Result<Self, MetricsError> {
        if !(control_hz.is_finite() && control_hz > 0.0) {
            return Err(MetricsError::ControlRate(control_hz));
        }
        Ok(Self {
            control_hz,
            columns: Vec::new(),
            contact: 0..0,
            squared_error: Vec::new(),
            max_error: 0.0,
            rows: 0,
            saturated_rows: 0,
            max_contact: 0.0,
            last_time: 0.0,
            high_frequency: Vec::new(),
        })
    }

    fn layout(&mut self, channels: &Channels) -> Result<(), MetricsError> {
        let n = channels.joints().len();
        if n == 0 {
            return Err(MetricsError::NoJoints);
        }
        let index = |signal, j| {
            channels
                .index(Channel::Joint(signal, j))
                .expect("every joint has every joint signal")
        };
        self.columns = (0..n)
            .map(|j| JointColumns {
                torque: index(JointSignal::JointTorque, j),
                desired: index(JointSignal::DesiredTorque, j),
                motor: index(JointSignal::MotorTorque, j),
                saturated: index(JointSignal::Saturated, j),
            })
            .collect();
        let links = channels.contact_links().len();
        self.contact = match channels.index(Channel::ContactForce(0)) {
            Some(first) => first..first + links,
            None => 0..0,
        };
        self.squared_error = vec![0.0; n];
        self.high_frequency = vec![HighFrequencyPower::new(self.control_hz, HF_CUTOFF_HZ); n];
        Ok(())
    }

    /// Rows taken so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The metrics of the rows so far; `completed` says whether the run reached its end.
    pub fn finish(self, completed: bool) -> RunMetrics {
        let rows = self.rows.max(1) as f64;
        let per_joint: Vec<f64> = self
            .squared_error
            .iter()
            .map(|s| (s / rows).sqrt())
            .collect();
        let joints = self.squared_error.len().max(1) as f64;
        let all = (self.squared_error.iter().sum::<f64>() / (rows * joints)).sqrt();
        let hf = rms(self.high_frequency.into_iter().map(HighFrequencyPower::rms));
        RunMetrics {
            torque_rms_error: if self.rows == 0 { 0.0 } else { all },
            torque_rms_error_per_joint: if self.rows == 0 {
                vec![0.0; per_joint.len()]
            } else {
                per_joint
            },
            max_torque_error: self.max_error,
            saturation_fraction: if self.rows == 0 {
                0.0
            } else {
                self.saturated_rows as f64 / self.rows as f64
            },
            motor_torque_hf_rms: hf,
            hf_cutoff_hz: HF_CUTOFF_HZ,
            max_contact_force: self.max_contact,
            duration: self.last_time,
            completed,
        }
    }
}

impl RowSink for MetricsSink {
    fn begin(&mut self, channels: &Channels) -> Result<(), SimError> {
        self.layout(channels).map_err(SimError::sink)
    }

    fn push(&mut self, row: &[f64]) -> Result<(), SimError> {
        let mut saturated = false;
        for (j, c) in self.columns.iter().enumerate() {
            let error = row[c.torque] - row[c.desired];
            self.squared_error[j] += error * error;
            self.max_error = self.max_error.max(error.abs());
            saturated |= row[c.saturated] > 0.5;
            self.high_frequency[j].push(row[c.motor]);
        }
        self.saturated_rows += usize::from(saturated);
        for &f in &row[self.contact.clone()] {
            self.max_contact = self.max_contact.max(f);
        }
        self.last_time = row[0];
        self.rows += 1;
        Ok(())
    }
}

impl RunMetrics {
    /// Metrics of `recording`, sampled at `control_hz`; `completed` says whether its run
    /// reached the end. The same numbers as a [`MetricsSink`] fed the run's rows.
    pub fn compute(
        recording: &Recording,
        control_hz: f64,
        completed: bool,
    ) -> Result<RunMetrics, MetricsError> {
        let mut sink = MetricsSink::new(control_hz)?;
        sink.layout(recording.channels())?;
        recording
            .replay_into(&mut sink)
            .expect("the metrics sink fails only on a layout without joints, checked above");
        Ok(sink.finish(completed))
    }
}

fn named_column<'r>(
    recording: &'r Recording,
    name: &str,
    column: &str,
) -> Result<&'r [f64], MetricsError> {
    recording
        .column(column)
        .map_err(
            |MissingChannel { name: column }| MetricsError::MissingColumn {
                recording: name.to_string(),
                column,
            },
        )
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
    let (ta, tb) = (a.time(), b.time());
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
/// more than `saturated_share` of the rows. A growing oscillation or a saturating limit
/// cycle (chattering against an obstacle, say) fails; settling against an obstacle passes,
/// also with a stray noise-driven cycle at the limit. A recording shorter than `window` is
/// judged on all it has.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stability {
    /// Length of the final window \[s\].
    pub window: f64,
    /// Largest RMS link speed allowed in that window [rad/s or m/s].
    pub settled_speed: f64,
    /// Largest magnitude of any recorded state or joint torque.
    pub bound: f64,
    /// Largest share of the window's rows in which a joint's motor may be at its limit.
    pub saturated_share: f64,
}

impl Stability {
    /// Refuses a criterion that cannot judge: a window or speed that is not positive and
    /// finite, a bound that is not positive, a share outside [0, 1].
    pub fn check(&self) -> Result<(), String> {
        let positive = |name: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be positive and finite, got {x}"))
            }
        };
        positive("window", self.window)?;
        positive("settled_speed", self.settled_speed)?;
        positive("bound", self.bound)?;
        if !(0.0..=1.0).contains(&self.saturated_share) {
            return Err(format!(
                "saturated_share must be in [0, 1], got {}",
                self.saturated_share
            ));
        }
        Ok(())
    }
}

/// True when `recording` (of a run that `completed`) is bounded and settled by
/// `criterion`; an empty recording or one without joints is not stable. The same judgement
/// as a [`StabilitySink`] fed the rows, with the recording's last time as the end.
pub fn is_stable(recording: &Recording, completed: bool, criterion: &Stability) -> bool {
    let Some(&end) = recording.time().last() else {
        return false;
    };
    let mut sink = StabilitySink::new(*criterion, end);
    recording
        .replay_into(&mut sink)
        .expect("the stability sink does not fail");
    sink.finish(completed)
}

/// Column indices of one joint's stability inputs.
#[derive(Clone, Copy, Debug)]
struct StabilityColumns {
    /// q, q̇, θ, θ̇, τ_j: bounded.
    bounded: [usize; 5],
    speed: usize,
    saturated: usize,
}

/// [`Stability`] judged row by row, so a streamed run of any length is judged in bounded
/// memory: the run's end time must be known beforehand (a run that does not reach it did
/// not complete, and is not stable anyway), so the final window is the rows at or after
/// `end − window`.
#[derive(Clone, Debug)]
pub struct StabilitySink {
    criterion: Stability,
    window_start: f64,
    columns: Vec<StabilityColumns>,
    bounded: bool,
    rows: usize,
    window_rows: usize,
    squared_speed: Vec<f64>,
    at_limit: Vec<usize>,
}

impl StabilitySink {
    /// Judges a run that ends at `end` \[s\] by `criterion`.
    pub fn new(criterion: Stability, end: f64) -> Self {
        Self {
            criterion,
            window_start: end - criterion.window,
            columns: Vec::new(),
            bounded: true,
            rows: 0,
            window_rows: 0,
            squared_speed: Vec::new(),
            at_limit: Vec::new(),
        }
    }

    /// The judgement of the rows so far; `completed` says whether the run reached its end.
    pub fn finish(self, completed: bool) -> bool {
        let rows = self.window_rows;
        let settled = self
            .squared_speed
            .iter()
            .zip(&self.at_limit)
            .all(|(&sum, &at_limit)| {
                let speed = if rows == 0 {
                    0.0
                } else {
                    (sum / rows as f64).sqrt()
                };
                speed <= self.criterion.settled_speed
                    && at_limit as f64 <= self.criterion.saturated_share * rows as f64
            });
        completed && self.rows > 0 && !self.columns.is_empty() && self.bounded && settled
    }
}

impl RowSink for StabilitySink {
    fn begin(&mut self, channels: &Channels) -> Result<(), SimError> {
        let n = channels.joints().len();
        let index = |signal, j| {
            channels
                .index(Channel::Joint(signal, j))
                .expect("every joint has every joint signal")
        };
        self.columns = (0..n)
            .map(|j| StabilityColumns {
                bounded: [
                    JointSignal::LinkPosition,
                    JointSignal::LinkVelocity,
                    JointSignal::MotorPosition,
                    JointSignal::MotorVelocity,
                    JointSignal::JointTorque,
                ]
                .map(|s| index(s, j)),
                speed: index(JointSignal::LinkVelocity, j),
                saturated: index(JointSignal::Saturated, j),
            })
            .collect();
        self.squared_speed = vec![0.0; n];
        self.at_limit = vec![0; n];
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), SimError> {
        let bound = self.criterion.bound;
        let in_window = row[0] >= self.window_start;
        for (j, c) in self.columns.iter().enumerate() {
            self.bounded &= c
                .bounded
                .iter()
                .all(|&i| row[i].is_finite() && row[i].abs() <= bound);
            if in_window {
                self.squared_speed[j] += row[c.speed] * row[c.speed];
                self.at_limit[j] += usize::from(row[c.saturated] >= 0.5);
            }
        }
        self.window_rows += usize::from(in_window);
        self.rows += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One joint "j" with θ = q, θ̇ = q̇, τ_j = 0 and `saturated[j]` set at the rows given.
    fn recording(times: &[f64], q: &[f64], qd: &[f64], saturated_at: &[usize]) -> Recording {
        let channels = Channels::new(vec!["j".into()], vec![true], vec![]);
        let mut r = Recording::new(channels, times.len());
        for k in 0..times.len() {
            let saturated = if saturated_at.contains(&k) { 1.0 } else { 0.0 };
            let mut row = [0.0; 12];
            row[0] = times[k];
            row[1] = q[k]; // q
            row[2] = q[k]; // theta
            row[3] = qd[k]; // qd
            row[4] = qd[k]; // thetad
            row[9] = saturated;
            r.push_row(&row);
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
        let stable = |r: &Recording, completed| is_stable(r, completed, &criterion);
        assert!(stable(&recording(&t, &decaying, &decaying, &[]), true));
        assert!(!stable(&recording(&t, &decaying, &decaying, &[]), false));
        assert!(!stable(&recording(&t, &ringing, &ringing, &[]), true));
        let mut blown = decaying.clone();
        blown[10] = f64::NAN;
        assert!(!stable(&recording(&t, &blown, &decaying, &[]), true));
        assert!(stable(&recording(&t, &decaying, &decaying, &[500]), true));
        assert!(stable(&recording(&t, &decaying, &decaying, &[950]), true));
        let limit_cycle: Vec<usize> = (800..1000).step_by(3).collect();
        assert!(!stable(
            &recording(&t, &decaying, &decaying, &limit_cycle),
            true
        ));
    }

    /// A 10 Hz sine plus a 200 Hz sine of amplitude a: the RMS above 50 Hz is a/√2, whatever
    /// the low-frequency part; over several blocks as over one.
    #[test]
    fn high_frequency_rms_separates_bands() {
        let rate = 1000.0;
        let signal = |n: usize| -> Vec<f64> {
            (0..n)
                .map(|k| {
                    let t = k as f64 / rate;
                    5.0 * (2.0 * std::f64::consts::PI * 10.0 * t).sin()
                        + 0.3 * (2.0 * std::f64::consts::PI * 200.0 * t).sin()
                })
                .collect()
        };
        let hf = high_frequency_rms(&signal(2000), rate, 50.0);
        assert!((hf - 0.3 / 2f64.sqrt()).abs() < 1e-9, "{hf}");
        // 2.5 blocks: the blocks' mean is still a/√2, to the leakage of the block edges
        // (neither sine has a whole number of periods per block; measured 1.1 %).
        let long = signal(HighFrequencyPower::BLOCK * 5 / 2);
        let hf = high_frequency_rms(&long, rate, 50.0);
        assert!((hf / (0.3 / 2f64.sqrt()) - 1.0).abs() < 0.02, "{hf}");
    }

    /// The streamed metrics are those of the whole recording: τ_j − τ_d = 1 on every row
    /// gives an RMS error of 1, a saturated row counts once, the largest contact force is
    /// found, and a recording without joints is an error, not zeros.
    #[test]
    fn metrics_of_a_recording() {
        let channels = Channels::new(vec!["j".into()], vec![true], vec!["tip".into()]);
        let mut r = Recording::new(channels, 4);
        for k in 0..4 {
            let mut row = [0.0; 13];
            row[0] = k as f64 * 1e-3;
            row[5] = 3.0; // tau_j
            row[7] = 2.0; // tau_d
            row[9] = f64::from(u8::from(k == 2)); // saturated
            row[12] = 10.0 * k as f64; // contact_force[tip]
            r.push_row(&row);
        }
        let m = RunMetrics::compute(&r, 1000.0, true).unwrap();
        assert_eq!(m.torque_rms_error, 1.0);
        assert_eq!(m.torque_rms_error_per_joint, vec![1.0]);
        assert_eq!(m.saturation_fraction, 0.25);
        assert_eq!(m.max_contact_force, 30.0);
        assert_eq!(m.duration, 3e-3);
        let empty = Recording::new(Channels::custom_only(vec![]), 0);
        assert_eq!(
            RunMetrics::compute(&empty, 1000.0, true),
            Err(MetricsError::NoJoints)
        );
    }
}

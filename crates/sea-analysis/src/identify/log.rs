//! A log of one run, per joint: the columns an identification reads, found by name.

use crate::error::IdentifyError;
use std::collections::HashMap;
use std::path::Path;

/// The name of one column per joint: `{joint}` in the template is replaced by the joint's
/// name (`"theta[{joint}]"` → `theta[joint_a1]`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColumnTemplate(pub String);

impl ColumnTemplate {
    /// The column of `joint`.
    pub fn column(&self, joint: &str) -> String {
        self.0.replace("{joint}", joint)
    }
}

impl From<&str> for ColumnTemplate {
    fn from(s: &str) -> Self {
        Self(s.to_string())
    }
}

/// Whether a signal is read from the log.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum OptionalColumn {
    /// Not read (differentiated or left out).
    Ignore,
    /// Read when every joint's column is in the log, otherwise left out.
    IfPresent(ColumnTemplate),
    /// Read; a missing column is an error.
    Required(ColumnTemplate),
}

/// The column names of a log. [`LogColumns::default`] is run.csv's (`sea simulate`): `time`,
/// `theta[J]`, `q[J]`, `tau_m[J]`, the measured joint torque `tau_j_measured[J]` and the
/// velocities `thetad[J]`, `qd[J]` when present.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogColumns {
    /// Time \[s\].
    pub time: String,
    /// Motor position θ, at the gear output \[rad\].
    pub motor_position: ColumnTemplate,
    /// Link position q \[rad\].
    pub link_position: ColumnTemplate,
    /// Motor torque τ_m, at the gear output [N·m] (the command, or the current times the
    /// torque constant and the gear ratio).
    pub motor_torque: ColumnTemplate,
    /// Measured joint (spring-damper) torque τ_j [N·m].
    pub joint_torque: OptionalColumn,
    /// Motor velocity θ̇ [rad/s]; differentiated from θ when not read.
    pub motor_velocity: OptionalColumn,
    /// Link velocity q̇ [rad/s]; differentiated from q when not read.
    pub link_velocity: OptionalColumn,
}

impl Default for LogColumns {
    fn default() -> Self {
        Self {
            time: "time".into(),
            motor_position: "theta[{joint}]".into(),
            link_position: "q[{joint}]".into(),
            motor_torque: "tau_m[{joint}]".into(),
            joint_torque: OptionalColumn::IfPresent("tau_j_measured[{joint}]".into()),
            motor_velocity: OptionalColumn::IfPresent("thetad[{joint}]".into()),
            link_velocity: OptionalColumn::IfPresent("qd[{joint}]".into()),
        }
    }
}

/// The signals of a log, per joint in the order asked for (samples × joints).
#[derive(Clone, Debug, PartialEq)]
pub struct JointLog {
    /// The joints, in the order of the per-joint vectors.
    pub joints: Vec<String>,
    /// Sample times \[s\], increasing at a uniform step.
    pub time: Vec<f64>,
    /// θ per joint.
    pub motor_position: Vec<Vec<f64>>,
    /// q per joint.
    pub link_position: Vec<Vec<f64>>,
    /// τ_m per joint.
    pub motor_torque: Vec<Vec<f64>>,
    /// Measured τ_j per joint, if read.
    pub joint_torque: Option<Vec<Vec<f64>>>,
    /// θ̇ per joint, if read.
    pub motor_velocity: Option<Vec<Vec<f64>>>,
    /// q̇ per joint, if read.
    pub link_velocity: Option<Vec<Vec<f64>>>,
}

/// The relative deviation of one time step from the median step that is still taken as
/// uniform sampling (jitter of a real-time loop's clock).
pub const TIME_STEP_TOLERANCE: f64 = 0.05;

impl JointLog {
    /// Reads the CSV file `path` (RFC 4180, a header line of column names) for `joints`.
    pub fn from_csv_file(
        path: &Path,
        columns: &LogColumns,
        joints: &[String],
    ) -> Result<Self, IdentifyError> {
        let text = std::fs::read_to_string(path).map_err(|source| IdentifyError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_csv_str(&text, columns, joints)
    }

    /// Reads CSV `text` (see [`JointLog::from_csv_file`]).
    pub fn from_csv_str(
        text: &str,
        columns: &LogColumns,
        joints: &[String],
    ) -> Result<Self, IdentifyError> {
        let table = Table::parse(text)?;
        let time = table.column(&columns.time, "time")?;
        let per_joint = |template: &ColumnTemplate, what: &str| {
            joints
                .iter()
                .map(|j| table.column(&template.column(j), &format!("{what} of joint '{j}'")))
                .collect::<Result<Vec<_>, _>>()
        };
        let optional = |column: &OptionalColumn, what: &str| match column {
            OptionalColumn::Ignore => Ok(None),
            OptionalColumn::IfPresent(t) => {
                if joints.iter().all(|j| table.has(&t.column(j))) {
                    per_joint(t, what).map(Some)
                } else {
                    Ok(None)
                }
            }
            OptionalColumn::Required(t) => per_joint(t, what).map(Some),
        };
        let log = Self {
            joints: joints.to_vec(),
            motor_position: per_joint(&columns.motor_position, "motor position θ")?,
            link_position: per_joint(&columns.link_position, "link position q")?,
            motor_torque: per_joint(&columns.motor_torque, "motor torque τ_m")?,
            joint_torque: optional(&columns.joint_torque, "joint torque τ_j")?,
            motor_velocity: optional(&columns.motor_velocity, "motor velocity θ̇")?,
            link_velocity: optional(&columns.link_velocity, "link velocity q̇")?,
            time,
        };
        // After the columns, so that a misnamed column is reported even in a short log.
        check_time(&log.time)?;
        Ok(log)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The sample step \[s\] (the median step).
    pub fn step(&self) -> f64 {
        median_step(&self.time)
    }
}

/// A parsed CSV table: the header and the rows as text (parsed per column on demand).
struct Table {
    header: Vec<String>,
    index: HashMap<String, usize>,
    rows: Vec<csv::StringRecord>,
}

impl Table {
    fn parse(text: &str) -> Result<Self, IdentifyError> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| IdentifyError::Csv(e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut index = HashMap::new();
        for (i, name) in header.iter().enumerate() {
            // The first of a repeated name counts.
            index.entry(name.clone()).or_insert(i);
        }
        let mut rows = Vec::new();
        for (r, record) in reader.records().enumerate() {
            let record = record.map_err(|e| IdentifyError::Csv(e.to_string()))?;
            if record.len() != header.len() {
                return Err(IdentifyError::RaggedRow {
                    row: r + 1,
                    expected: header.len(),
                    found: record.len(),
                });
            }
            rows.push(record);
        }
        Ok(Self {
            header,
            index,
            rows,
        })
    }

    fn has(&self, name: &str) -> bool {
        self.index.contains_key(name)
    }

    fn column(&self, name: &str, what: &str) -> Result<Vec<f64>, IdentifyError> {
        let Some(&c) = self.index.get(name) else {
            return Err(IdentifyError::MissingColumn {
                column: name.to_string(),
                what: what.to_string(),
                available: self.header.join(", "),
            });
        };
        self.rows
            .iter()
            .enumerate()
            .map(|(r, row)| {
                let text = &row[c];
                match text.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(IdentifyError::NotANumber {
                        column: name.to_string(),
                        row: r + 1,
                        text: text.to_string(),
                    }),
                }
            })
            .collect()
    }
}

fn median_step(time: &[f64]) -> f64 {
    let mut steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    if steps.is_empty() {
        return f64::NAN;
    }
    steps.sort_by(f64::total_cmp);
    steps[steps.len() / 2]
}

/// Time increasing at a uniform step (within [`TIME_STEP_TOLERANCE`]).
fn check_time(time: &[f64]) -> Result<(), IdentifyError> {
    if time.len() < 3 {
        return Err(IdentifyError::TooShort {
            rows: time.len(),
            needed: 3,
            detail: String::new(),
        });
    }
    let median = median_step(time);
    for (k, w) in time.windows(2).enumerate() {
        let step = w[1] - w[0];
        if !(median > 0.0 && (step - median).abs() <= TIME_STEP_TOLERANCE * median) {
            return Err(IdentifyError::NonUniformTime {
                row: k + 2,
                time: w[1],
                step,
                median,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joints() -> Vec<String> {
        vec!["a,b".to_string()]
    }

    /// A quoted joint name with a comma, as run.csv writes it, is found; a log without the
    /// measured torque still reads (τ_j is optional by default).
    #[test]
    fn reads_run_csv_names() {
        let text =
            "time,\"theta[a,b]\",\"q[a,b]\",\"tau_m[a,b]\"\n0,1,2,3\n0.001,1,2,3\n0.002,1,2,4\n";
        let log = JointLog::from_csv_str(text, &LogColumns::default(), &joints()).unwrap();
        assert_eq!(log.motor_torque, vec![vec![3.0, 3.0, 4.0]]);
        assert!(log.joint_torque.is_none() && log.motor_velocity.is_none());
        assert!((log.step() - 0.001).abs() < 1e-15);
    }

    /// Each kind of bad log names its culprit.
    #[test]
    fn bad_logs_name_the_culprit() {
        let columns = LogColumns::default();
        let missing = "time,\"theta[a,b]\",\"tau_m[a,b]\"\n0,1,3\n1,1,3\n2,1,3\n";
        let e = JointLog::from_csv_str(missing, &columns, &joints()).unwrap_err();
        assert!(e.to_string().contains("no column 'q[a,b]'"), "{e}");
        let nan = "time,\"theta[a,b]\",\"q[a,b]\",\"tau_m[a,b]\"\n0,1,2,3\n1,NaN,2,3\n2,1,2,3\n";
        let e = JointLog::from_csv_str(nan, &columns, &joints()).unwrap_err();
        assert!(e.to_string().contains("'theta[a,b]', row 2: 'NaN'"), "{e}");
        let jump =
            "time,\"theta[a,b]\",\"q[a,b]\",\"tau_m[a,b]\"\n0,1,2,3\n1,1,2,3\n2,1,2,3\n5,1,2,3\n";
        let e = JointLog::from_csv_str(jump, &columns, &joints()).unwrap_err();
        assert!(e.to_string().contains("row 4 (t = 5 s)"), "{e}");
        let ragged = "time,\"theta[a,b]\",\"q[a,b]\",\"tau_m[a,b]\"\n0,1,2,3\n1,1,2\n";
        let e = JointLog::from_csv_str(ragged, &columns, &joints()).unwrap_err();
        assert!(e.to_string().contains("row 2 has 3 fields"), "{e}");
        let mut required = columns.clone();
        required.joint_torque = OptionalColumn::Required("tau_j[{joint}]".into());
        let ok = "time,\"theta[a,b]\",\"q[a,b]\",\"tau_m[a,b]\"\n0,1,2,3\n1,1,2,3\n2,1,2,3\n";
        let e = JointLog::from_csv_str(ok, &required, &joints()).unwrap_err();
        assert!(
            e.to_string()
                .contains("'tau_j[a,b]' (joint torque τ_j of joint 'a,b')"),
            "{e}"
        );
    }
}

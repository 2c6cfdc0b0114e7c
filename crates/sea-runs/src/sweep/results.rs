//! `results.csv`: one row per run of a sweep — its parameters, every metric, then the error
//! if it failed — appended whole as runs finish, so an interrupted sweep loses no finished
//! run, and rewritten in plan order when the sweep is complete, so a resumed sweep and an
//! uninterrupted one leave the same file.
//!
//! Each row is appended with one `write` of the whole line to a file opened for appending:
//! a process that is killed leaves every row it wrote whole. Only a crash of the machine
//! itself can cut the last line short; such a line (no line end) is dropped when the file
//! is opened again, and its run made again.

use crate::output::csv::{quoted, read_records};
use crate::summary::MetricValue;
use std::collections::{BTreeMap, HashMap};
use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why `results.csv` cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ResultsError {
    /// The file could not be read or written.
    #[error("cannot write '{}': {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file holds results of another sweep.
    #[error("'{}' holds the results of another sweep ({reason}); use another output directory, or remove the file to start over", path.display())]
    Foreign {
        /// The file.
        path: PathBuf,
        /// What does not match.
        reason: String,
    },
}

/// The columns of `results.csv`: the parameters (dotted scenario keys), the metrics, then
/// `error`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ResultsLayout {
    /// Parameter columns.
    pub parameters: Vec<String>,
    /// Metric columns ([`crate::RunSummary::names`]).
    pub metrics: Vec<String>,
}

/// The last column.
pub const ERROR_COLUMN: &str = "error";

impl ResultsLayout {
    /// Every column name, in order.
    pub fn header(&self) -> Vec<String> {
        let mut h = self.parameters.clone();
        h.extend(self.metrics.iter().cloned());
        h.push(ERROR_COLUMN.to_string());
        h
    }

    /// The fields of one row: `parameters` as written ([`parameter_text`]), then the
    /// metrics (empty when the run made none), then the error (empty when none). A metric
    /// that is not finite is left empty and named in the error, never written as NaN.
    pub fn fields(
        &self,
        parameters: Vec<String>,
        metrics: Option<&[(String, MetricValue)]>,
        error: Option<String>,
    ) -> Vec<String> {
        let mut fields = parameters;
        let mut error = error;
        match metrics {
            None => fields.extend(self.metrics.iter().map(|_| String::new())),
            Some(values) => {
                for name in &self.metrics {
                    let field = match values.iter().find(|(n, _)| n == name).map(|v| v.1) {
                        Some(MetricValue::Number(x)) if x.is_finite() => format!("{x}"),
                        Some(MetricValue::Number(x)) => {
                            error.get_or_insert_with(|| format!("metric '{name}' is {x}"));
                            String::new()
                        }
                        Some(MetricValue::Flag(b)) => b.to_string(),
                        Some(MetricValue::Absent) => String::new(),
                        None => {
                            error.get_or_insert_with(|| {
                                format!("the run has no metric '{name}' (another robot?)")
                            });
                            String::new()
                        }
                    };
                    fields.push(field);
                }
            }
        }
        fields.push(error.unwrap_or_default());
        fields
    }
}

/// How a parameter value is written: a string as itself, anything else as TOML.
pub fn parameter_text(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn line(fields: &[String]) -> String {
    let mut s = fields
        .iter()
        .map(|f| quoted(f).into_owned())
        .collect::<Vec<_>>()
        .join(",");
    s.push('\n');
    s
}

/// An open `results.csv` of a sweep (see the module documentation).
#[derive(Debug)]
pub struct ResultsFile {
    path: PathBuf,
    header: Vec<String>,
    parameter_count: usize,
    /// Parameter fields of every point of the plan → its index.
    points: HashMap<Vec<String>, usize>,
    finished: BTreeMap<usize, Vec<String>>,
    file: File,
}

impl ResultsFile {
    /// Opens (or creates) `path` for a sweep whose points have the parameter fields
    /// `points` (in plan order): the rows already there are read — they must be rows of
    /// this layout and of points of this plan — and a last line cut short is dropped.
    pub fn open(
        path: &Path,
        layout: &ResultsLayout,
        points: &[Vec<String>],
    ) -> Result<Self, ResultsError> {
        let io = |source| ResultsError::Io {
            path: path.to_path_buf(),
            source,
        };
        let foreign = |reason: String| ResultsError::Foreign {
            path: path.to_path_buf(),
            reason,
        };
        let header = layout.header();
        let index: HashMap<Vec<String>, usize> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (p.clone(), i))
            .collect();
        let mut finished = BTreeMap::new();
        let text = match fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => return Err(io(e)),
        };
        let records = read_records(&text);
        let whole = records.last().map_or(0, |r| r.1);
        if let Some(((first, _), rows)) = records.split_first() {
            if *first != header {
                return Err(foreign(format!(
                    "its columns are {first:?}, this sweep's are {header:?}"
                )));
            }
            for (r, (fields, _)) in rows.iter().enumerate() {
                if fields.len() != header.len() {
                    return Err(foreign(format!(
                        "row {} has {} fields, the header {}",
                        r + 2,
                        fields.len(),
                        header.len()
                    )));
                }
                let params = fields[..layout.parameters.len()].to_vec();
                let i = *index.get(&params).ok_or_else(|| {
                    foreign(format!(
                        "row {} ({params:?}) is no run of this sweep",
                        r + 2
                    ))
                })?;
                finished.entry(i).or_insert_with(|| fields.clone());
            }
        }
        if whole != text.len() || text.is_empty() {
            // A fresh file, or one whose last line was cut short: rewrite what was whole.
            let kept = if records.is_empty() {
                line(&header)
            } else {
                text[..whole].to_string()
            };
            replace(path, kept.as_bytes()).map_err(io)?;
        }
        let file = OpenOptions::new().append(true).open(path).map_err(io)?;
        Ok(Self {
            path: path.to_path_buf(),
            header,
            parameter_count: layout.parameters.len(),
            points: index,
            finished,
            file,
        })
    }

    /// True when the point at `index` has its row.
    pub fn is_finished(&self, index: usize) -> bool {
        self.finished.contains_key(&index)
    }

    /// Rows so far.
    pub fn finished(&self) -> usize {
        self.finished.len()
    }

    /// The rows so far, in plan order.
    pub fn rows(&self) -> impl Iterator<Item = &[String]> {
        self.finished.values().map(Vec::as_slice)
    }

    /// Appends the row of a finished run (its `fields` in header order), whole, at once.
    pub fn append(&mut self, fields: Vec<String>) -> Result<(), ResultsError> {
        let index = *self
            .points
            .get(&fields[..self.parameter_count])
            .ok_or_else(|| ResultsError::Foreign {
                path: self.path.clone(),
                reason: format!(
                    "the row {:?} is no run of this sweep",
                    &fields[..self.parameter_count]
                ),
            })?;
        assert_eq!(fields.len(), self.header.len(), "results row length");
        self.file
            .write_all(line(&fields).as_bytes())
            .map_err(|source| ResultsError::Io {
                path: self.path.clone(),
                source,
            })?;
        self.finished.insert(index, fields);
        Ok(())
    }

    /// The whole table in plan order: what the file holds once the sweep is complete.
    pub fn sorted_text(&self) -> String {
        std::iter::once(&self.header)
            .chain(self.finished.values())
            .map(|f| line(f))
            .collect()
    }
}

/// Replaces `path` by `bytes` at once (a temporary file beside it, renamed over it).
fn replace(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!("csv.tmp-{}", std::process::id()));
    let mut f = File::create(&tmp)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout() -> ResultsLayout {
        ResultsLayout {
            parameters: vec!["k".into()],
            metrics: vec!["m".into(), "stable".into()],
        }
    }

    /// Rows appended out of order come back in plan order; a reopened file knows its rows;
    /// a last line cut short is dropped; a file of another layout or plan is refused.
    #[test]
    fn rows_survive_reopening_and_torn_lines() {
        let dir = std::env::temp_dir().join(format!("sea-results-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("results.csv");
        let points: Vec<Vec<String>> = (0..3).map(|i| vec![i.to_string()]).collect();
        let l = layout();
        let values = |x: f64| {
            vec![
                ("m".to_string(), MetricValue::Number(x)),
                ("stable".to_string(), MetricValue::Flag(true)),
            ]
        };
        let mut f = ResultsFile::open(&path, &l, &points).unwrap();
        f.append(l.fields(vec!["2".into()], Some(&values(0.5)), None))
            .unwrap();
        f.append(l.fields(vec!["0".into()], None, Some("diverged, at \"t\"".into())))
            .unwrap();
        drop(f);
        // A torn third row.
        let mut raw = OpenOptions::new().append(true).open(&path).unwrap();
        raw.write_all(b"1,0.2,tr").unwrap();
        drop(raw);
        let mut f = ResultsFile::open(&path, &l, &points).unwrap();
        assert_eq!(f.finished(), 2);
        assert!(f.is_finished(0) && f.is_finished(2) && !f.is_finished(1));
        f.append(l.fields(vec!["1".into()], Some(&values(f64::NAN)), None))
            .unwrap();
        assert_eq!(
            f.sorted_text(),
            "k,m,stable,error\n0,,,\"diverged, at \"\"t\"\"\"\n1,,true,metric 'm' is NaN\n2,0.5,true,\n"
        );
        let other = ResultsLayout {
            parameters: vec!["j".into()],
            ..layout()
        };
        let e = ResultsFile::open(&path, &other, &points).unwrap_err();
        assert!(e.to_string().contains("another sweep"), "{e}");
        let e = ResultsFile::open(&path, &l, &points[..1]).unwrap_err();
        assert!(e.to_string().contains("no run of this sweep"), "{e}");
        fs::remove_dir_all(&dir).ok();
    }
}

//! Dotted-key settings (`control.torque_loop.observer = 50.0`) applied to a scenario's TOML
//! tree before it is read, so an override goes through exactly the validation, and gets
//! exactly the messages, of the same key written in the file. This is how a sweep or a
//! Python caller changes a scenario without another file.

use crate::scenario::Scenario;
use sea_sim::SimError;
use serde::Deserialize;
use std::fmt;
use std::path::{Path, PathBuf};

/// One `KEY = VALUE`: `key` is a dotted path of TOML keys (`sensors.seed`), a segment that is
/// a whole number indexes an array (`obstacles.0.offset`); `value` any TOML value.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    key: String,
    value: toml::Value,
}

impl Override {
    /// `key = value`; the key must be a dotted path of non-empty segments.
    pub fn new(key: &str, value: toml::Value) -> Result<Self, SimError> {
        if key.is_empty() || key.split('.').any(|s| s.trim().is_empty()) {
            return Err(invalid_key(
                key,
                "is not a dotted key (segments separated by '.', none empty)",
            ));
        }
        Ok(Self {
            key: key.to_string(),
            value,
        })
    }

    /// Parses `KEY=VALUE`, the value as [`Override::parse_value`] reads it.
    pub fn parse(text: &str) -> Result<Self, SimError> {
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| invalid_key(text, "needs the form KEY=VALUE"))?;
        Self::new(key.trim(), Override::parse_value(value.trim()))
    }

    /// A value as written on a command line: a TOML value (`50`, `1e-3`, `true`, `"model"`,
    /// `[1.0, 2.0]`, `{ kind = "step", … }`), or else the text itself as a string (so
    /// `model` means `"model"`).
    pub fn parse_value(text: &str) -> toml::Value {
        let document = format!("v = {text}");
        match document.parse::<toml::Table>() {
            Ok(mut table) if table.len() == 1 => table.remove("v").expect("one key, v"),
            _ => toml::Value::String(text.to_string()),
        }
    }

    /// The dotted key.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The value.
    pub fn value(&self) -> &toml::Value {
        &self.value
    }

    /// Sets the key in `tree`, creating the tables on its path that are missing.
    pub fn apply(&self, tree: &mut toml::Table) -> Result<(), SimError> {
        let segments: Vec<&str> = self.key.split('.').map(str::trim).collect();
        let (last, path) = segments.split_last().expect("a key has a segment");
        let mut node = Node::Table(tree);
        for (depth, segment) in path.iter().enumerate() {
            let here = segments[..=depth].join(".");
            node = match node {
                Node::Table(t) => {
                    let entry = t
                        .entry(segment.to_string())
                        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                    Node::of(entry, &self.key, &here)?
                }
                Node::Array(a) => {
                    let entry = index(a, segment, &self.key, &here)?;
                    Node::of(entry, &self.key, &here)?
                }
            };
        }
        match node {
            Node::Table(t) => {
                t.insert(last.to_string(), self.value.clone());
            }
            Node::Array(a) => {
                *index(a, last, &self.key, &self.key)? = self.value.clone();
            }
        }
        Ok(())
    }
}

impl fmt::Display for Override {
    /// `key=value`, the value in TOML.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.key, self.value)
    }
}

fn invalid_key(key: &str, reason: impl fmt::Display) -> SimError {
    SimError::InvalidConfig {
        field: format!("override '{key}'"),
        reason: reason.to_string(),
    }
}

/// Where a dotted path has got to: a table or an array.
enum Node<'a> {
    Table(&'a mut toml::Table),
    Array(&'a mut Vec<toml::Value>),
}

impl<'a> Node<'a> {
    fn of(value: &'a mut toml::Value, key: &str, here: &str) -> Result<Self, SimError> {
        match value {
            toml::Value::Table(t) => Ok(Node::Table(t)),
            toml::Value::Array(a) => Ok(Node::Array(a)),
            other => Err(invalid_key(
                key,
                format!(
                    "'{here}' is a {}, not a table, so it has no keys",
                    other.type_str()
                ),
            )),
        }
    }
}

fn index<'a>(
    array: &'a mut [toml::Value],
    segment: &str,
    key: &str,
    here: &str,
) -> Result<&'a mut toml::Value, SimError> {
    let len = array.len();
    segment
        .parse::<usize>()
        .ok()
        .and_then(|i| array.get_mut(i))
        .ok_or_else(|| {
            invalid_key(
                key,
                format!("'{here}' indexes an array of {len}: the index must be 0 to {len} − 1"),
            )
        })
}

/// A scenario as a TOML tree, with overrides applied; read into a [`Scenario`] by
/// [`ScenarioText::scenario`]. Cheap to clone, and plain data (its TOML text).
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioText {
    tree: toml::Table,
    /// Where its relative paths resolve ([`Scenario::directory`]).
    directory: PathBuf,
}

impl ScenarioText {
    /// Parses TOML text (a syntax error is an error; the schema is checked by
    /// [`ScenarioText::scenario`]); its relative paths resolve against the current
    /// directory (or the one given to [`ScenarioText::with_directory`]).
    pub fn parse(text: &str) -> Result<Self, SimError> {
        let tree = text
            .parse::<toml::Table>()
            .map_err(|e| SimError::InvalidConfig {
                field: "scenario".into(),
                reason: e.to_string(),
            })?;
        Ok(Self {
            tree,
            directory: PathBuf::new(),
        })
    }

    /// The same text with its relative paths resolved against `directory`.
    pub fn with_directory(mut self, directory: impl Into<PathBuf>) -> Self {
        self.directory = directory.into();
        self
    }

    /// The directory its relative paths resolve against (empty: the current directory).
    pub fn directory(&self) -> &Path {
        &self.directory
    }

    /// Reads a scenario file's text; its relative paths resolve against the file's
    /// directory.
    pub fn read(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|e| SimError::InvalidConfig {
            field: "scenario file".into(),
            reason: format!("cannot read '{}': {e}", path.display()),
        })?;
        let text = Self::parse(&text).map_err(|e| match e {
            SimError::InvalidConfig { reason, .. } => SimError::InvalidConfig {
                field: "scenario file".into(),
                reason: format!("'{}': {reason}", path.display()),
            },
            other => other,
        })?;
        Ok(text.with_directory(super::file_directory(path)))
    }

    /// The tree with `overrides` applied in order, checked: the result must read as a
    /// [`Scenario`], and when it does not, the error names the first override that made it
    /// fail (the key and value) with the schema's message.
    pub fn with_overrides(&self, overrides: &[Override]) -> Result<Self, SimError> {
        let mut tree = self.tree.clone();
        for o in overrides {
            o.apply(&mut tree)?;
        }
        let edited = Self {
            tree,
            directory: self.directory.clone(),
        };
        if let Err(e) = edited.scenario() {
            // Which override broke it: the first after which the tree no longer reads.
            let mut partial = self.tree.clone();
            let base_reads = self.scenario().is_ok();
            for o in overrides {
                o.apply(&mut partial)?;
                if base_reads && deserialize(&partial).is_err() {
                    return Err(SimError::InvalidConfig {
                        field: format!("override '{o}'"),
                        reason: schema_reason(&e),
                    });
                }
            }
            return Err(e);
        }
        Ok(edited)
    }

    /// The scenario this tree describes (the schema checked, with its messages).
    pub fn scenario(&self) -> Result<Scenario, SimError> {
        let scenario = deserialize(&self.tree).map_err(|e| SimError::InvalidConfig {
            field: "scenario".into(),
            reason: e.to_string(),
        })?;
        Ok(scenario.with_directory(self.directory.clone()))
    }

    /// The value at a dotted key, if the tree has it (array segments as in [`Override`]).
    pub fn get(&self, key: &str) -> Option<&toml::Value> {
        let mut segments = key.split('.').map(str::trim);
        let mut value = self.tree.get(segments.next()?)?;
        for s in segments {
            value = match value {
                toml::Value::Table(t) => t.get(s)?,
                toml::Value::Array(a) => a.get(s.parse::<usize>().ok()?)?,
                _ => return None,
            };
        }
        Some(value)
    }

    /// The TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.tree).expect("a TOML table always serializes")
    }
}

fn deserialize(tree: &toml::Table) -> Result<Scenario, toml::de::Error> {
    Scenario::deserialize(toml::Value::Table(tree.clone()))
}

fn schema_reason(e: &SimError) -> String {
    match e {
        SimError::InvalidConfig { reason, .. } => reason.trim().to_string(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"
duration = 1.0
[robot]
urdf = "r.urdf"
sea = "s.toml"
[control]
mode = "closed_loop"
[control.outer_loop]
kind = "torque_reference"
torque = { kind = "constant", value = 1.0 }
[control.torque_loop]
kind = "damped_dob"
nominal = 10.0
observer = 1000.0
[[obstacles]]
kind = "plane"
name = "floor"
normal = [0.0, 0.0, 1.0]
offset = 0.0
"#;

    /// An override of a key in the file, of a key in a table the file lacks, and of an
    /// array element each land where the same key written in the file would.
    #[test]
    fn overrides_set_the_key_the_file_would() {
        let base = ScenarioText::parse(BASE).unwrap();
        let edited = base
            .with_overrides(&[
                Override::parse("control.torque_loop.observer=50").unwrap(),
                Override::parse("sensors.seed=7").unwrap(),
                Override::parse("obstacles.0.offset=-0.25").unwrap(),
                Override::parse("control.torque_loop.compensation=model").unwrap(),
            ])
            .unwrap();
        let s = edited.scenario().unwrap();
        assert_eq!(s.sensors.seed, 7);
        match &s.control {
            crate::scenario::ControlSection::ClosedLoop { torque_loop, .. } => {
                assert_eq!(
                    torque_loop,
                    &crate::scenario::TorqueLoopSection::DampedDob {
                        nominal: crate::scenario::PerJoint::All(10.0),
                        observer: crate::scenario::PerJoint::All(50.0),
                        compensation: crate::scenario::CompensationChoice::Model,
                    }
                );
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(
            edited.get("obstacles.0.offset"),
            Some(&toml::Value::Float(-0.25))
        );
        // The original is untouched.
        assert_eq!(base.get("sensors.seed"), None);
    }

    /// A misspelt key, a wrong type, a key through a number and an index past the end are
    /// refused, each naming the override.
    #[test]
    fn bad_overrides_name_the_key() {
        let base = ScenarioText::parse(BASE).unwrap();
        let err = |o: &str| {
            base.with_overrides(&[Override::parse(o).unwrap()])
                .unwrap_err()
                .to_string()
        };
        let e = err("control.torque_loop.observr=5");
        assert!(
            e.contains("control.torque_loop.observr") && e.contains("observr"),
            "{e}"
        );
        let e = err("sensors.seed=\"one\"");
        assert!(e.contains("sensors.seed"), "{e}");
        let e = err("duration.x=1");
        assert!(e.contains("'duration' is a float"), "{e}");
        let e = err("obstacles.3.offset=1");
        assert!(e.contains("obstacles.3") && e.contains("array of 1"), "{e}");
        assert!(Override::parse("no_equals_sign").is_err());
        assert!(Override::parse("a..b=1").is_err());
    }

    /// Command-line values: numbers, booleans, arrays and inline tables are TOML; a bare
    /// word is a string.
    #[test]
    fn values_are_toml_or_strings() {
        assert_eq!(Override::parse_value("50"), toml::Value::Integer(50));
        assert_eq!(Override::parse_value("1e-3"), toml::Value::Float(1e-3));
        assert_eq!(
            Override::parse_value("model"),
            toml::Value::String("model".into())
        );
        assert_eq!(
            Override::parse_value("\"a,b\""),
            toml::Value::String("a,b".into())
        );
        assert!(Override::parse_value("[1.0, 2.0]").is_array());
        assert!(Override::parse_value("{ kind = \"constant\", value = 1.0 }").is_table());
    }
}

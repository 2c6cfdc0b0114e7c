//! What a sweep runs: axes of values for scenario keys, their grid, and the noise seeds of
//! each grid point (the Monte-Carlo part).

use crate::scenario::Override;
use sea_sim::SimError;

/// The key the seeds of [`SweepPlan::seeds`] go to.
pub const SEED_KEY: &str = "sensors.seed";

/// The most runs one plan may hold (a typo such as `--log k=1:10:1e6` should not start a
/// billion runs or fill memory with their descriptions).
pub const MAX_RUNS: usize = 1_000_000;

/// How an axis's values were given.
#[derive(Clone, Debug, PartialEq)]
pub enum Spacing {
    /// A list of values.
    Listed,
    /// Log-spaced between two positive bounds.
    Log,
}

/// One swept key and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The dotted scenario key.
    pub key: String,
    /// Its values, in order.
    pub values: Vec<toml::Value>,
    /// How they were given (log axes are drawn on a log scale).
    pub spacing: Spacing,
}

/// One run of a sweep: its place in the plan and the overrides that make its scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Position in the plan (the row order of the final `results.csv`).
    pub index: usize,
    /// One override per parameter, in the order of [`SweepPlan::parameters`].
    pub overrides: Vec<Override>,
}

/// A grid over [`Axis`]es (the last fastest), each grid point run for every seed
/// `1..=seeds` of [`SEED_KEY`] when seeds are asked for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SweepPlan {
    axes: Vec<Axis>,
    seeds: Option<u64>,
}

fn invalid(field: &str, reason: impl Into<String>) -> SimError {
    SimError::InvalidConfig {
        field: field.to_string(),
        reason: reason.into(),
    }
}

impl SweepPlan {
    /// An empty plan: one run of the scenario as it is.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an axis of `values` for `key`.
    pub fn set(self, key: &str, values: Vec<toml::Value>) -> Result<Self, SimError> {
        Override::new(key, toml::Value::Boolean(false))?;
        if values.is_empty() {
            return Err(invalid(&format!("sweep axis '{key}'"), "has no values"));
        }
        self.add(Axis {
            key: key.to_string(),
            values,
            spacing: Spacing::Listed,
        })
    }

    /// Adds an axis of `n` values of `key` spaced evenly in log between `low` and `high`
    /// (both positive and finite; `n` ≥ 2, the ends included), each rounded to six
    /// significant digits so that the values read well in `results.csv` and on the figures.
    pub fn log(self, key: &str, low: f64, high: f64, n: usize) -> Result<Self, SimError> {
        Override::new(key, toml::Value::Boolean(false))?;
        let field = format!("sweep axis '{key}'");
        if !(low.is_finite() && high.is_finite() && low > 0.0 && high > 0.0) {
            return Err(invalid(
                &field,
                format!("log bounds must be positive and finite, got {low} and {high}"),
            ));
        }
        if !(2..=MAX_RUNS).contains(&n) {
            return Err(invalid(
                &field,
                format!("needs 2 to {MAX_RUNS} log-spaced values, got {n}"),
            ));
        }
        let ratio = (high / low).ln();
        let values = (0..n)
            .map(|i| match i {
                0 => low,
                i if i == n - 1 => high,
                i => low * (ratio * i as f64 / (n - 1) as f64).exp(),
            })
            .map(|x| {
                format!("{x:.5e}")
                    .parse::<f64>()
                    .expect("a formatted float parses")
            })
            .map(toml::Value::Float)
            .collect();
        self.add(Axis {
            key: key.to_string(),
            values,
            spacing: Spacing::Log,
        })
    }

    /// Runs every grid point with the seeds `1..=n` of [`SEED_KEY`] (n ≥ 1).
    pub fn seeds(mut self, n: u64) -> Result<Self, SimError> {
        if n == 0 {
            return Err(invalid("sweep seeds", "must be at least 1"));
        }
        if self.axes.iter().any(|a| a.key == SEED_KEY) {
            return Err(invalid(
                "sweep seeds",
                format!("'{SEED_KEY}' is swept as an axis already"),
            ));
        }
        self.seeds = Some(n);
        self.check_size()?;
        Ok(self)
    }

    fn add(mut self, axis: Axis) -> Result<Self, SimError> {
        if self.axes.iter().any(|a| a.key == axis.key)
            || (axis.key == SEED_KEY && self.seeds.is_some())
        {
            return Err(invalid(
                &format!("sweep axis '{}'", axis.key),
                "is swept twice",
            ));
        }
        self.axes.push(axis);
        self.check_size()?;
        Ok(self)
    }

    fn check_size(&self) -> Result<(), SimError> {
        let runs = self
            .axes
            .iter()
            .map(|a| a.values.len() as u128)
            .product::<u128>()
            * u128::from(self.seeds.unwrap_or(1));
        if runs > MAX_RUNS as u128 {
            return Err(invalid(
                "sweep",
                format!("has {runs} runs, more than the {MAX_RUNS} one sweep may hold"),
            ));
        }
        Ok(())
    }

    /// The axes, in order.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The number of seeds per grid point (`None`: the scenario's own seed).
    pub fn seed_count(&self) -> Option<u64> {
        self.seeds
    }

    /// The parameter columns: the axes' keys, then [`SEED_KEY`] with seeds.
    pub fn parameters(&self) -> Vec<String> {
        let mut keys: Vec<String> = self.axes.iter().map(|a| a.key.clone()).collect();
        if self.seeds.is_some() {
            keys.push(SEED_KEY.to_string());
        }
        keys
    }

    /// Every run, the last axis varying fastest and the seed fastest of all.
    pub fn points(&self) -> Vec<Point> {
        let mut dims: Vec<Vec<Override>> = self
            .axes
            .iter()
            .map(|a| {
                a.values
                    .iter()
                    .map(|v| Override::new(&a.key, v.clone()).expect("key checked when added"))
                    .collect()
            })
            .collect();
        if let Some(n) = self.seeds {
            dims.push(
                (1..=n)
                    .map(|s| {
                        Override::new(SEED_KEY, toml::Value::Integer(s as i64))
                            .expect("a valid key")
                    })
                    .collect(),
            );
        }
        let total: usize = dims.iter().map(Vec::len).product();
        (0..total)
            .map(|index| {
                let mut rest = index;
                let mut overrides = vec![None; dims.len()];
                for (d, values) in dims.iter().enumerate().rev() {
                    overrides[d] = Some(values[rest % values.len()].clone());
                    rest /= values.len();
                }
                Point {
                    index,
                    overrides: overrides.into_iter().map(|o| o.expect("set")).collect(),
                }
            })
            .collect()
    }
}

/// Splits `V1,V2,…` at the commas outside brackets, braces and quotes (so `[1, 2]` and
/// `{ kind = "step", … }` stay whole), each value read as [`Override::parse_value`].
pub fn split_values(text: &str) -> Vec<toml::Value> {
    let mut values = Vec::new();
    let (mut depth, mut quote, mut start) = (0i32, None, 0);
    for (i, c) in text.char_indices() {
        match (c, quote) {
            ('"' | '\'', None) => quote = Some(c),
            (q, Some(open)) if q == open => quote = None,
            (_, Some(_)) => {}
            ('[' | '{', None) => depth += 1,
            (']' | '}', None) => depth -= 1,
            (',', None) if depth == 0 => {
                values.push(text[start..i].trim());
                start = i + 1;
            }
            _ => {}
        }
    }
    values.push(text[start..].trim());
    values
        .into_iter()
        .filter(|v| !v.is_empty())
        .map(Override::parse_value)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 × 3 grid with 2 seeds has 12 runs, the seed fastest, then the last axis; log
    /// values hit both ends exactly and are evenly spaced in log.
    #[test]
    fn grid_order_and_log_spacing() {
        let plan = SweepPlan::new()
            .set("a", split_values("1,2"))
            .unwrap()
            .log("b", 10.0, 1000.0, 3)
            .unwrap()
            .seeds(2)
            .unwrap();
        let points = plan.points();
        assert_eq!(points.len(), 12);
        assert_eq!(plan.parameters(), ["a", "b", SEED_KEY]);
        let text = |p: &Point| {
            p.overrides
                .iter()
                .map(|o| o.value().to_string())
                .collect::<Vec<_>>()
                .join(" ")
        };
        assert_eq!(text(&points[0]), "1 10.0 1");
        assert_eq!(text(&points[1]), "1 10.0 2");
        assert_eq!(text(&points[2]), "1 100.0 1");
        assert_eq!(text(&points[11]), "2 1000.0 2");
        assert!(points.iter().enumerate().all(|(i, p)| p.index == i));
    }

    /// Values split at top-level commas only; bad plans are refused naming the axis.
    #[test]
    fn values_and_bad_plans() {
        let v = split_values("[1.0, 2.0],{ kind = \"constant\", value = 1.0 },model, \"a,b\"");
        assert_eq!(v.len(), 4);
        assert!(v[0].is_array() && v[1].is_table());
        assert_eq!(v[2], toml::Value::String("model".into()));
        assert_eq!(v[3], toml::Value::String("a,b".into()));
        let e = SweepPlan::new().log("k", 0.0, 1.0, 3).unwrap_err();
        assert!(e.to_string().contains("'k'"), "{e}");
        let e = SweepPlan::new()
            .set("k", split_values("1"))
            .unwrap()
            .set("k", split_values("2"))
            .unwrap_err();
        assert!(e.to_string().contains("swept twice"), "{e}");
        let e = SweepPlan::new()
            .log("a", 1.0, 2.0, 1000)
            .unwrap()
            .log("b", 1.0, 2.0, 1001)
            .unwrap_err();
        assert!(e.to_string().contains("1001000 runs"), "{e}");
    }
}

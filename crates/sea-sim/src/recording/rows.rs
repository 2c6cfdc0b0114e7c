//! Recordings: the rows of a run, one per control cycle, in the [`Channels`] layout; and
//! the [`RowSink`] interface through which a run hands its rows to whatever keeps them (a
//! [`Recording`] in memory, a CSV file streamed to disk, the metrics and figures
//! accumulated on the fly).

use crate::error::SimError;
use crate::recording::channel::{Channel, Channels, JointSignal, MissingChannel};

/// Whatever takes the rows of a run as they are produced.
pub trait RowSink {
    /// Called once before the first row, with the layout of every row.
    fn begin(&mut self, channels: &Channels) -> Result<(), SimError>;

    /// One row: one value per channel, in [`Channels`] order.
    fn push(&mut self, row: &[f64]) -> Result<(), SimError>;
}

impl<S: RowSink + ?Sized> RowSink for &mut S {
    fn begin(&mut self, channels: &Channels) -> Result<(), SimError> {
        (**self).begin(channels)
    }

    fn push(&mut self, row: &[f64]) -> Result<(), SimError> {
        (**self).push(row)
    }
}

/// Every sink of a list gets every row (e.g. `[&mut csv as &mut dyn RowSink, &mut metrics]`).
impl<S: RowSink, const N: usize> RowSink for [S; N] {
    fn begin(&mut self, channels: &Channels) -> Result<(), SimError> {
        self.iter_mut().try_for_each(|s| s.begin(channels))
    }

    fn push(&mut self, row: &[f64]) -> Result<(), SimError> {
        self.iter_mut().try_for_each(|s| s.push(row))
    }
}

/// A table of f64 columns in a [`Channels`] layout, held in memory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    channels: Channels,
    columns: Vec<Vec<f64>>,
}

impl Recording {
    /// An empty recording of `channels`, with room for `rows` rows.
    pub fn new(channels: Channels, rows: usize) -> Self {
        let columns = (0..channels.len())
            .map(|_| Vec::with_capacity(rows))
            .collect();
        Self { channels, columns }
    }

    /// The layout.
    pub fn channels(&self) -> &Channels {
        &self.channels
    }

    /// Joint names, in coordinate order.
    pub fn joints(&self) -> &[String] {
        self.channels.joints()
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// True when no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Column names, in column order.
    pub fn names(&self) -> Vec<String> {
        self.channels.names().collect()
    }

    /// The `time` column \[s\].
    pub fn time(&self) -> &[f64] {
        &self.columns[0]
    }

    /// The column of `channel`.
    pub fn get(&self, channel: Channel) -> Result<&[f64], MissingChannel> {
        self.channels
            .index(channel)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| MissingChannel {
                name: format!("{channel:?}"),
            })
    }

    /// The column of `signal` for the joint named `joint`.
    pub fn joint(&self, signal: JointSignal, joint: &str) -> Result<&[f64], MissingChannel> {
        self.get(self.channels.joint(signal, joint)?)
    }

    /// The column named `name` (`time`, `q[joint]`, `contact_force[link]`, a custom name).
    pub fn column(&self, name: &str) -> Result<&[f64], MissingChannel> {
        self.get(self.channels.find(name)?)
    }

    /// The column at `index`, in column order.
    ///
    /// # Panics
    /// If `index` is not below [`Channels::len`].
    pub fn column_at(&self, index: usize) -> &[f64] {
        &self.columns[index]
    }

    /// Appends one row; `row` has one value per channel, in column order.
    ///
    /// # Panics
    /// If `row` has the wrong length (a bug of the caller, which builds rows from the same
    /// layout).
    pub fn push_row(&mut self, row: &[f64]) {
        assert_eq!(row.len(), self.columns.len(), "recording row length");
        for (column, x) in self.columns.iter_mut().zip(row) {
            column.push(*x);
        }
    }

    /// A recording of `columns` (one per channel, in column order, all of one length) in
    /// the `channels` layout: the inverse of reading its columns out.
    pub fn from_columns(channels: Channels, columns: Vec<Vec<f64>>) -> Result<Self, SimError> {
        if columns.len() != channels.len() {
            return Err(SimError::Dimension {
                what: "recording's columns",
                expected: channels.len(),
                got: columns.len(),
            });
        }
        let rows = columns.first().map_or(0, Vec::len);
        if let Some(c) = columns.iter().position(|c| c.len() != rows) {
            return Err(SimError::InvalidConfig {
                field: format!(
                    "recording column '{}'",
                    channels.names().nth(c).unwrap_or_default()
                ),
                reason: format!("has {} rows, the first column {rows}", columns[c].len()),
            });
        }
        Ok(Self { channels, columns })
    }

    /// The layout and the columns, in column order (no copy).
    pub fn into_columns(self) -> (Channels, Vec<Vec<f64>>) {
        (self.channels, self.columns)
    }

    /// Hands the layout and then every row to `sink`, as the run that made them did.
    pub fn replay_into(&self, sink: &mut dyn RowSink) -> Result<(), SimError> {
        sink.begin(&self.channels)?;
        let mut row = vec![0.0; self.columns.len()];
        for r in 0..self.len() {
            self.copy_row(r, &mut row);
            sink.push(&row)?;
        }
        Ok(())
    }

    /// Copies row `r` into `row` (one value per channel).
    ///
    /// # Panics
    /// If `r` is not a row of the recording or `row` has the wrong length.
    pub fn copy_row(&self, r: usize, row: &mut [f64]) {
        assert_eq!(row.len(), self.columns.len(), "row length");
        for (x, column) in row.iter_mut().zip(&self.columns) {
            *x = column[r];
        }
    }
}

impl RowSink for Recording {
    /// Adopts the layout (the recording must be empty or already have it).
    fn begin(&mut self, channels: &Channels) -> Result<(), SimError> {
        if self.is_empty() && self.channels != *channels {
            *self = Recording::new(channels.clone(), 0);
        }
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), SimError> {
        self.push_row(row);
        Ok(())
    }
}

//! Recordings: every signal of a run at the control rate, in named columns, preallocated
//! so that recording a sample does not allocate; written as CSV.

use std::io::Write;
use std::path::Path;

/// A table of f64 columns with names, one row per control cycle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Recording {
    /// Columns `names`, with room for `rows` rows.
    pub fn new(names: Vec<String>, rows: usize) -> Self {
        let columns = names.iter().map(|_| Vec::with_capacity(rows)).collect();
        Self { names, columns }
    }

    /// Column names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// True when no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Index of a column.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// A column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.index(name).map(|i| self.columns[i].as_slice())
    }

    /// A column by index.
    pub fn column_at(&self, index: usize) -> &[f64] {
        &self.columns[index]
    }

    /// Appends one row; `row` has one value per column, in column order.
    ///
    /// # Panics
    /// If `row` has the wrong length (a bug of the caller, which builds rows from the same
    /// column list).
    pub fn push(&mut self, row: &[f64]) {
        assert_eq!(row.len(), self.columns.len(), "recording row length");
        for (column, x) in self.columns.iter_mut().zip(row) {
            column.push(*x);
        }
    }

    /// Writes the table as CSV with a header line.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "{}", self.names.join(","))?;
        for r in 0..self.len() {
            for (c, column) in self.columns.iter().enumerate() {
                if c > 0 {
                    out.write_all(b",")?;
                }
                write!(out, "{}", column[r])?;
            }
            out.write_all(b"\n")?;
        }
        out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip() {
        let mut r = Recording::new(vec!["time".into(), "q[j]".into()], 2);
        r.push(&[0.0, 1.5]);
        r.push(&[0.001, -2.25e-7]);
        let path = std::env::temp_dir().join(format!("sea-recording-{}.csv", std::process::id()));
        r.write_csv(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).ok();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "time,q[j]");
        let back: Vec<f64> = lines[2].split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(back, vec![0.001, -2.25e-7]);
        assert_eq!(r.column("q[j]").unwrap(), &[1.5, -2.25e-7]);
    }
}

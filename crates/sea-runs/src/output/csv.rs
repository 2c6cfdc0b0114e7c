//! CSV as RFC 4180 has it: comma-separated fields, CRLF-free `\n` line ends (RFC 4180
//! allows readers to accept either; every CSV reader does), a header line, and a field
//! quoted exactly when it holds a comma, a double quote, a carriage return or a line feed
//! (quotes inside doubled). Numbers are written with Rust's shortest round-trip formatting,
//! so they read back to the same f64.

use crate::output::dir::OutputError;
use sea_sim::{Channels, Recording, RowSink, SimError};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Streams rows of numbers under a header of channel names.
#[derive(Debug)]
pub struct CsvWriter<W: Write> {
    out: BufWriter<W>,
    columns: usize,
}

/// `field`, quoted if RFC 4180 requires it.
pub fn quoted(field: &str) -> std::borrow::Cow<'_, str> {
    if field.contains([',', '"', '\r', '\n']) {
        format!("\"{}\"", field.replace('"', "\"\"")).into()
    } else {
        field.into()
    }
}

/// The records of CSV `text` as RFC 4180 reads them (quoted fields may hold commas, quotes
/// and line breaks), each with the byte offset just past its line end. A last record
/// without its line end (a write cut short) is left out, so `text[..end of the last
/// record]` is the part of the file that was written whole.
pub fn read_records(text: &str) -> Vec<(Vec<String>, usize)> {
    let mut records = Vec::new();
    let (mut record, mut field) = (Vec::new(), String::new());
    let (mut quoted, mut chars) = (false, text.char_indices().peekable());
    while let Some((i, c)) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek().map(|p| p.1) == Some('"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => record.push(std::mem::take(&mut field)),
            ('\n', false) => {
                record.push(std::mem::take(&mut field));
                records.push((std::mem::take(&mut record), i + 1));
            }
            (c, _) => field.push(c),
        }
    }
    records
}

impl<W: Write> CsvWriter<W> {
    /// Writes the header line of `channels` to `out`.
    pub fn new(out: W, channels: &Channels) -> io::Result<Self> {
        let mut out = BufWriter::with_capacity(1 << 16, out);
        let header: Vec<String> = channels.names().map(|n| quoted(&n).into_owned()).collect();
        writeln!(out, "{}", header.join(","))?;
        Ok(Self {
            out,
            columns: channels.len(),
        })
    }

    /// One row, one number per column.
    ///
    /// # Panics
    /// If `row` has the wrong length (a bug of the caller).
    pub fn write_row(&mut self, row: &[f64]) -> io::Result<()> {
        assert_eq!(row.len(), self.columns, "CSV row length");
        for (c, x) in row.iter().enumerate() {
            if c > 0 {
                self.out.write_all(b",")?;
            }
            write!(self.out, "{x}")?;
        }
        self.out.write_all(b"\n")
    }

    /// Flushes everything written and returns the underlying writer.
    pub fn into_inner(self) -> io::Result<W> {
        self.out.into_inner().map_err(|e| e.into_error())
    }

    /// Flushes everything written.
    pub fn finish(mut self) -> io::Result<()> {
        self.out.flush()
    }
}

/// Writes `recording` as CSV to `out`: a header line of its channel names, then one line
/// per row.
pub fn write_recording(recording: &Recording, out: impl Write) -> io::Result<()> {
    let mut csv = CsvWriter::new(out, recording.channels())?;
    let mut row = vec![0.0; recording.channels().len()];
    for r in 0..recording.len() {
        recording.copy_row(r, &mut row);
        csv.write_row(&row)?;
    }
    csv.finish()
}

/// A CSV file that takes a run's rows as they are made ([`RowSink`]): the header at
/// [`RowSink::begin`], then one line per row, so the file grows with the run and memory
/// does not.
#[derive(Debug)]
pub struct CsvFile {
    path: PathBuf,
    file: Option<File>,
    writer: Option<CsvWriter<File>>,
}

impl CsvFile {
    /// Creates (truncates) `path`.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, OutputError> {
        let path = path.as_ref().to_path_buf();
        let file = File::create(&path).map_err(|source| OutputError::Io {
            path: path.clone(),
            source,
        })?;
        Ok(Self {
            path,
            file: Some(file),
            writer: None,
        })
    }

    fn error(&self, source: io::Error) -> OutputError {
        OutputError::Io {
            path: self.path.clone(),
            source,
        }
    }

    /// Flushes everything written (the header alone if no row came).
    pub fn finish(self) -> Result<(), OutputError> {
        match self.writer {
            Some(w) => w.finish().map_err(|e| OutputError::Io {
                path: self.path.clone(),
                source: e,
            }),
            None => Ok(()),
        }
    }
}

impl RowSink for CsvFile {
    /// Writes the header (once).
    fn begin(&mut self, channels: &Channels) -> Result<(), SimError> {
        if let Some(file) = self.file.take() {
            let writer =
                CsvWriter::new(file, channels).map_err(|e| SimError::sink(self.error(e)))?;
            self.writer = Some(writer);
        }
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), SimError> {
        let result = match &mut self.writer {
            Some(w) => w.write_row(row),
            None => Err(io::Error::other(
                "a row before the header (begin was not called)",
            )),
        };
        result.map_err(|e| SimError::sink(self.error(e)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sea_sim::{Channel, CustomChannel};

    /// A recording written as CSV reads back to the same numbers, and its columns are found
    /// by channel and by name.
    #[test]
    fn csv_round_trip() {
        let channels = Channels::custom_only(vec![CustomChannel::new("q_tip", "m")]);
        let mut r = Recording::new(channels, 2);
        r.push_row(&[0.0, 1.5]);
        r.push_row(&[0.001, -2.25e-7]);
        let mut text = Vec::new();
        write_recording(&r, &mut text).unwrap();
        let text = String::from_utf8(text).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "time,q_tip");
        let back: Vec<f64> = lines[2].split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(back, vec![0.001, -2.25e-7]);
        assert_eq!(r.column("q_tip").unwrap(), &[1.5, -2.25e-7]);
        assert_eq!(r.get(Channel::Custom(0)).unwrap(), &[1.5, -2.25e-7]);
        assert_eq!(r.time(), &[0.0, 0.001]);
        assert!(r.column("tau_j[j]").is_err());
    }

    /// A name with a comma, a quote or a line break is quoted with inner quotes doubled;
    /// plain names are not; a standard CSV parse of the header gives back the names.
    #[test]
    fn header_fields_are_quoted_as_rfc_4180_says() {
        assert_eq!(quoted("q[a1]"), "q[a1]");
        assert_eq!(quoted("q[a,1]"), "\"q[a,1]\"");
        assert_eq!(quoted("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(quoted("two\nlines"), "\"two\nlines\"");
        let channels = Channels::new(vec!["hip,left".into()], vec![true], vec![])
            .with_custom(vec![CustomChannel::new("note \"x\"", "1")]);
        let mut out = Vec::new();
        let mut w = CsvWriter::new(&mut out, &channels).unwrap();
        w.write_row(&vec![0.5; channels.len()]).unwrap();
        w.finish().unwrap();
        let text = String::from_utf8(out).unwrap();
        let header = text.lines().next().unwrap();
        assert!(header.starts_with("time,\"q[hip,left]\",\"theta[hip,left]\""));
        assert!(header.ends_with(",\"note \"\"x\"\"\""));
        // Split by an RFC 4180 reader: as many fields as columns.
        assert_eq!(parse_fields(header).len(), channels.len());
        assert_eq!(parse_fields(header)[1], "q[hip,left]");
    }

    /// A minimal RFC 4180 field splitter for one line (the test's independent reader).
    fn parse_fields(line: &str) -> Vec<String> {
        let (mut fields, mut field, mut quoted, mut chars) =
            (Vec::new(), String::new(), false, line.chars().peekable());
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    field.push('"');
                    chars.next();
                }
                ('"', _) => quoted = !quoted,
                (',', false) => fields.push(std::mem::take(&mut field)),
                (c, _) => field.push(c),
            }
        }
        fields.push(field);
        fields
    }
}

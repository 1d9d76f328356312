//! `samples.csv`: one row per sample, the columns of [`Sample::COLUMNS`].

use super::AtomicFile;
use crate::exit::at;
use crate::record::{Outcome, Sample, Sink};
use std::io::Write;
use std::path::Path;

/// Quotes a CSV field if it needs it (a comma, a quote or a line break).
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Splits one CSV line into fields (double-quoted fields may hold commas
/// and doubled quotes, as [`csv_field`] writes them): the reader of the
/// tables drillsim writes (`branches.csv`, `runs.csv`).
pub fn csv_fields(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    out.push(field);
    out
}

/// Streams samples to a CSV file (committed on `finish`, also after a divergence).
pub struct CsvSink {
    file: AtomicFile,
}

impl CsvSink {
    /// Creates the sink and writes the header.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut file = AtomicFile::create(path)?;
        let tmp = file.tmp().to_path_buf();
        writeln!(file.writer(), "{}", Sample::COLUMNS.join(",")).map_err(at("write", &tmp))?;
        Ok(Self { file })
    }
}

impl Sink for CsvSink {
    fn sample(&mut self, s: &Sample) -> std::io::Result<()> {
        let tmp = self.file.tmp().to_path_buf();
        self.row(s).map_err(at("write", &tmp))
    }

    fn finish(&mut self, _outcome: &Outcome) -> std::io::Result<()> {
        self.file.commit()
    }
}

impl CsvSink {
    fn row(&mut self, s: &Sample) -> std::io::Result<()> {
        let w = self.file.writer();
        let v = s.values();
        for (i, x) in v.iter().enumerate() {
            if i > 0 {
                w.write_all(b",")?;
            }
            if Sample::COLUMNS[i] == "state" {
                w.write_all(s.state.as_str().as_bytes())?;
            } else {
                write!(w, "{x:e}")?;
            }
        }
        w.write_all(b"\n")
    }
}

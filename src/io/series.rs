//! CSV time series: one header line, one row per record, flushed as it goes.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A CSV file written row by row.
pub struct SeriesWriter {
    path: PathBuf,
    out: BufWriter<File>,
    columns: usize,
    rows: u64,
}

impl SeriesWriter {
    /// Creates (truncates) `path` and writes the header.
    pub fn create(path: &Path, header: &[String]) -> Result<Self> {
        let file = File::create(path).map_err(|e| Error::io(path, e))?;
        let mut w = SeriesWriter {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            columns: header.len(),
            rows: 0,
        };
        writeln!(w.out, "{}", header.join(",")).map_err(|e| Error::io(path, e))?;
        Ok(w)
    }

    /// Reopens `path` for a resumed run: keeps the header and the first `rows` rows, drops
    /// anything written after them, and appends from there.
    pub fn reopen(path: &Path, header: &[String], rows: u64) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let keep: Vec<&str> = text.lines().take(1 + rows as usize).collect();
        if keep.len() != 1 + rows as usize || keep[0] != header.join(",") {
            return Err(Error::Run(format!(
                "{}: has {} rows, the checkpoint expects {rows} under the same header",
                path.display(),
                keep.len().saturating_sub(1)
            )));
        }
        let mut body = keep.join("\n");
        body.push('\n');
        std::fs::write(path, body).map_err(|e| Error::io(path, e))?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        Ok(SeriesWriter {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            columns: header.len(),
            rows,
        })
    }

    /// Appends one row; it must have as many values as the header has columns.
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        debug_assert_eq!(values.len(), self.columns, "{}", self.path.display());
        let mut line = String::with_capacity(values.len() * 12);
        for (k, v) in values.iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            line.push_str(&v.to_string());
        }
        writeln!(self.out, "{line}").map_err(|e| Error::io(&self.path, e))?;
        self.rows += 1;
        Ok(())
    }

    /// Pushes buffered rows to the file.
    pub fn flush(&mut self) -> Result<()> {
        self.out.flush().map_err(|e| Error::io(&self.path, e))
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }
}

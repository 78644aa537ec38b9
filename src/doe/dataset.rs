//! A table of runs read from CSV: factor columns and one response column.

use std::path::{Path, PathBuf};

use super::DoeError;

/// Runs as read from a file: factor values (as written, coded or real) and responses.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Where the data came from (named in errors).
    pub path: PathBuf,
    /// Factor column names, in file order.
    pub factor_names: Vec<String>,
    /// Response column name.
    pub response_name: String,
    /// `x[i][j]`: value of factor `j` in run `i`.
    pub x: Vec<Vec<f64>>,
    /// Response of each run.
    pub y: Vec<f64>,
}

impl Dataset {
    /// Read a comma-separated table with a header line.
    ///
    /// The response is the column named `response`, or the last column if `None`; every other
    /// column is a factor. Blank lines and lines starting with `#` are skipped; cells are split
    /// at every comma (no quoted commas), trimmed, and may be wrapped in double quotes; the
    /// Unicode minus sign (−) is read as `-`. Every data cell must be a finite number; errors
    /// name the file, the 1-based line and column.
    pub fn read_csv(path: &Path, response: Option<&str>) -> Result<Self, DoeError> {
        let text = std::fs::read_to_string(path).map_err(|source| DoeError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse_csv(&text, path, response)
    }

    /// Parse CSV text as [`Dataset::read_csv`] does; `path` is used in errors only.
    pub fn parse_csv(text: &str, path: &Path, response: Option<&str>) -> Result<Self, DoeError> {
        let p = || path.to_path_buf();
        let mut lines = text
            .trim_start_matches('\u{feff}')
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l))
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (_, header) = lines
            .next()
            .ok_or_else(|| DoeError::EmptyFile { path: p() })?;
        let (names, r) = header_columns(header, path, response)?;
        let mut x = Vec::new();
        let mut y = Vec::new();
        for (line, l) in lines {
            let (row, value) = data_row(l, line, &names, r, path)?;
            x.push(row);
            y.push(value);
        }
        if y.is_empty() {
            return Err(DoeError::BadTable {
                path: p(),
                reason: "the table has a header but no data rows".into(),
            });
        }
        let response_name = names[r].clone();
        let factor_names = names
            .into_iter()
            .enumerate()
            .filter(|(i, _)| *i != r)
            .map(|(_, n)| n)
            .collect();
        Ok(Self {
            path: path.to_path_buf(),
            factor_names,
            response_name,
            x,
            y,
        })
    }
}

/// The column names of the `header` line and the index of the response column (`response`,
/// or the last).
fn header_columns(
    header: &str,
    path: &Path,
    response: Option<&str>,
) -> Result<(Vec<String>, usize), DoeError> {
    let p = || path.to_path_buf();
    let names: Vec<String> = split(header).into_iter().map(String::from).collect();
    if names.len() < 2 {
        return Err(DoeError::BadTable {
            path: p(),
            reason: "the header needs at least one factor column and a response column".into(),
        });
    }
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(DoeError::DuplicateColumn {
                path: p(),
                name: n.clone(),
            });
        }
    }
    let r = match response {
        None => names.len() - 1,
        Some(name) => {
            names
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| DoeError::UnknownColumn {
                    path: p(),
                    name: name.to_string(),
                    available: names.join(", "),
                })?
        }
    };
    Ok((names, r))
}

/// The factor values and the response (column `r` of `names`) of the data line `l`, line
/// number `line` (1-based, for errors).
fn data_row(
    l: &str,
    line: usize,
    names: &[String],
    r: usize,
    path: &Path,
) -> Result<(Vec<f64>, f64), DoeError> {
    let p = || path.to_path_buf();
    let cells = split(l);
    if cells.len() != names.len() {
        return Err(DoeError::RaggedRow {
            path: p(),
            line,
            expected: names.len(),
            found: cells.len(),
        });
    }
    let mut row = Vec::with_capacity(names.len() - 1);
    let mut response = f64::NAN;
    for (c, cell) in cells.iter().enumerate() {
        let value = number(cell).map_err(|empty| {
            if empty {
                DoeError::MissingValue {
                    path: p(),
                    line,
                    column: c + 1,
                    name: names[c].clone(),
                }
            } else {
                DoeError::NotANumber {
                    path: p(),
                    line,
                    column: c + 1,
                    name: names[c].clone(),
                    text: cell.to_string(),
                }
            }
        })?;
        if c == r {
            response = value;
        } else {
            row.push(value);
        }
    }
    Ok((row, response))
}

/// Split a CSV line on commas, trimming cells and removing surrounding double quotes.
fn split(line: &str) -> Vec<&str> {
    line.split(',')
        .map(|c| {
            let c = c.trim();
            c.strip_prefix('"')
                .and_then(|s| s.strip_suffix('"'))
                .unwrap_or(c)
                .trim()
        })
        .collect()
}

/// A finite number from a cell; `Err(true)` if the cell is empty, `Err(false)` if it is not a
/// finite number.
fn number(cell: &str) -> Result<f64, bool> {
    if cell.is_empty() {
        return Err(true);
    }
    cell.replace('\u{2212}', "-")
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or(false)
}

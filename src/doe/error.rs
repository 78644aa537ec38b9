//! Typed errors of the designed-experiments module.

use std::path::PathBuf;

use crate::plot::PlotError;

/// One aliased model term: its column is a linear combination of earlier columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Alias {
    /// The term that cannot be estimated, e.g. `"A^2"`.
    pub term: String,
    /// The earlier terms it equals, with their weights (empty: the column is zero in every run).
    pub equals: Vec<(String, f64)>,
}

impl std::fmt::Display for Alias {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.equals.is_empty() {
            return write!(f, "{} is zero in every run", self.term);
        }
        write!(f, "{} =", self.term)?;
        for (i, (name, w)) in self.equals.iter().enumerate() {
            let sign = if *w < 0.0 {
                "-"
            } else if i > 0 {
                "+"
            } else {
                ""
            };
            let mag = w.abs();
            if (mag - 1.0).abs() < 1e-9 {
                write!(f, " {sign}{name}")?;
            } else {
                write!(f, " {sign}{mag:.4}*{name}")?;
            }
        }
        Ok(())
    }
}

fn list_aliases(aliases: &[Alias]) -> String {
    aliases
        .iter()
        .map(Alias::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// Everything that can go wrong while designing, fitting, reading data or reporting.
#[derive(Debug, thiserror::Error)]
pub enum DoeError {
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The CSV file has no header line.
    #[error("{path}: the file is empty (expected a header line with factor and response names)")]
    EmptyFile {
        /// The file.
        path: PathBuf,
    },
    /// The CSV has fewer than two columns or no data rows.
    #[error("{path}: {reason}")]
    BadTable {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A row has a different number of cells than the header.
    #[error("{path}:{line}: expected {expected} cells as in the header, found {found}")]
    RaggedRow {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Cells in the header.
        expected: usize,
        /// Cells on this line.
        found: usize,
    },
    /// An empty cell.
    #[error("{path}:{line}: column {column} (\"{name}\") is empty")]
    MissingValue {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// 1-based column number.
        column: usize,
        /// Column header.
        name: String,
    },
    /// A cell that is not a number.
    #[error("{path}:{line}: column {column} (\"{name}\"): \"{text}\" is not a number")]
    NotANumber {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// 1-based column number.
        column: usize,
        /// Column header.
        name: String,
        /// The cell's text.
        text: String,
    },
    /// The named response (or factor) column is not in the header.
    #[error("{path}: no column named \"{name}\" (columns: {available})")]
    UnknownColumn {
        /// The file.
        path: PathBuf,
        /// The requested name.
        name: String,
        /// The header, comma separated.
        available: String,
    },
    /// Two columns share a name.
    #[error("{path}: column name \"{name}\" appears twice")]
    DuplicateColumn {
        /// The file.
        path: PathBuf,
        /// The repeated name.
        name: String,
    },
    /// A factor takes a single value, so it cannot be coded to [-1, 1].
    #[error("factor {name} takes the single value {value}; it cannot be coded to [-1, 1]")]
    ConstantFactor {
        /// Factor name.
        name: String,
        /// Its only value.
        value: f64,
    },
    /// A factor's low and high levels are not distinct finite numbers.
    #[error("factor {name}: low {low} and high {high} must be finite with low < high")]
    BadFactorRange {
        /// Factor name.
        name: String,
        /// Low level (real units).
        low: f64,
        /// High level (real units).
        high: f64,
    },
    /// An error about the data of a named file (wraps a model or fit error).
    #[error("{path}: {source}")]
    InFile {
        /// The data file.
        path: PathBuf,
        /// The underlying error.
        source: Box<DoeError>,
    },
    /// The model has more terms than there are runs.
    #[error("{runs} runs cannot fit a model with {terms} terms ({list})")]
    TooFewRuns {
        /// Number of runs.
        runs: usize,
        /// Number of model terms including the intercept.
        terms: usize,
        /// The terms, comma separated.
        list: String,
    },
    /// The model matrix is rank deficient: some terms are aliased.
    #[error("aliased model (the design cannot separate these terms): {}", list_aliases(.aliases))]
    Aliased {
        /// The aliased terms, in model order.
        aliases: Vec<Alias>,
    },
    /// The model uses every degree of freedom, so nothing is left to estimate the error.
    #[error("{runs} runs and {terms} terms leave no residual degrees of freedom for tests")]
    Saturated {
        /// Number of runs.
        runs: usize,
        /// Number of model terms.
        terms: usize,
    },
    /// The data and the factor list disagree in shape.
    #[error("shape mismatch: {0}")]
    Shape(String),
    /// A design that cannot be built as asked.
    #[error("design: {0}")]
    Design(String),
    /// A fractional-factorial generator such as `"D=ABC"` that cannot be parsed or used.
    #[error("generator \"{text}\": {reason}")]
    Generator {
        /// The generator as given.
        text: String,
        /// Why it is refused.
        reason: String,
    },
    /// An optimisation request that cannot be met.
    #[error("optimisation: {0}")]
    Optimize(String),
    /// A plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

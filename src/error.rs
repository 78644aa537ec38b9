//! Errors. Input errors name the file, the line where there is one, and the field.

use std::fmt;
use std::path::{Path, PathBuf};

/// Something wrong with what the user gave: a file, a field, a value.
#[derive(Clone, Debug, PartialEq)]
pub struct InputError {
    /// The file (scenario, machine, mesh, CSV) or the command-line option.
    pub file: PathBuf,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// Dotted path of the field (e.g. `interactions.0.restitution`), where known.
    pub field: Option<String>,
    /// What is wrong, in one line.
    pub message: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": {field}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl InputError {
    /// An error about a file as a whole.
    pub fn file(file: &Path, message: impl Into<String>) -> Self {
        InputError {
            file: file.to_path_buf(),
            line: None,
            field: None,
            message: message.into(),
        }
    }

    /// An error about one field.
    pub fn field(
        file: &Path,
        line: Option<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        InputError {
            file: file.to_path_buf(),
            line,
            field: Some(field.into()),
            message: message.into(),
        }
    }
}

/// Every error the library reports.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input.
    #[error("{0}")]
    Input(InputError),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A run failed (a guard tripped, a part failed); the message says why and where.
    #[error("{0}")]
    Run(String),
    /// A designed-experiment analysis failed (bad table, aliased model, …).
    #[error("{0}")]
    Doe(#[from] crate::doe::DoeError),
    /// A run was stopped by a signal after writing a final checkpoint.
    #[error("{0}")]
    Interrupted(String),
}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Error::Input(e)
    }
}

impl Error {
    /// Wraps an I/O error with its path.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// Result with the library's error.
pub type Result<T> = std::result::Result<T, Error>;

//! Plot errors.

use std::path::PathBuf;

/// Why a chart could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The bundled font could not be loaded.
    #[error("the bundled font DejaVuSans.ttf could not be registered")]
    Font,
    /// Nothing to draw (no points, or no finite values).
    #[error("{path}: nothing to plot ({what})")]
    Empty {
        /// The output file.
        path: PathBuf,
        /// What was missing.
        what: String,
    },
    /// plotters or the PNG encoder failed.
    #[error("{path}: drawing failed: {message}")]
    Draw {
        /// The output file.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

impl PlotError {
    /// Wrap any plotters error for `path`.
    pub(crate) fn draw<E: std::fmt::Display>(
        path: &std::path::Path,
    ) -> impl Fn(E) -> PlotError + '_ {
        move |e| PlotError::Draw {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }
}

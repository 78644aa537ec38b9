//! Loading RON documents (scenarios, machines, studies) with command-line overrides and
//! errors that name the file, the line and the field.

use super::ron_paths::{resolve_names, splice, RonIndex};
use crate::error::InputError;
use crate::field_check::FieldError;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// One `--set path=value` override.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Override {
    /// Dotted path, e.g. `interactions.0.restitution`.
    pub path: String,
    /// RON text of the new value, e.g. `0.7` or `Uniform(min: 1e-3, max: 2e-3)`.
    pub value: String,
}

/// `path=value`, the form [`Override::parse`] reads.
impl std::fmt::Display for Override {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}={}", self.path, self.value)
    }
}

impl Override {
    /// Parses `path=value`.
    pub fn parse(s: &str) -> Result<Self, String> {
        let (p, v) = s
            .split_once('=')
            .ok_or_else(|| format!("override '{s}' is not of the form path=value"))?;
        let path = p.trim().to_string();
        if path.is_empty() || path.split('.').any(|seg| seg.is_empty()) {
            return Err(format!("override '{s}' has an empty path segment"));
        }
        Ok(Override {
            path,
            value: v.trim().to_string(),
        })
    }

    /// Parses an example's command-line arguments: `path=value` words, each optionally after
    /// `--set`.
    pub fn parse_args(args: &[String]) -> Result<Vec<Self>, String> {
        let mut overrides = Vec::new();
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let text = if a == "--set" {
                it.next()
                    .ok_or_else(|| "--set needs a path=value after it".to_string())?
            } else {
                a
            };
            overrides.push(Override::parse(text)?);
        }
        Ok(overrides)
    }

    /// The overrides that fall under `prefix.` (for a file named by a field), with the prefix removed.
    pub fn under(overrides: &[Override], prefix: &str) -> Vec<Override> {
        let head = format!("{prefix}.");
        overrides
            .iter()
            .filter_map(|o| {
                o.path.strip_prefix(&head).map(|rest| Override {
                    path: rest.to_string(),
                    value: o.value.clone(),
                })
            })
            .collect()
    }
}

/// The text of a loaded document and its index, for locating fields in messages.
#[derive(Clone, Debug)]
pub struct Document {
    /// The file.
    pub path: PathBuf,
    /// The text after overrides.
    pub text: String,
    /// Paths → lines.
    pub index: RonIndex,
}

impl Document {
    /// An error about the field at `field` (dotted path), with its line.
    pub fn error(&self, field: &str, message: impl Into<String>) -> InputError {
        InputError::field(&self.path, self.index.line(field), field, message)
    }

    /// A check's outcome with its error located: `field` (a path from the document's root)
    /// and its line.
    pub fn check<T>(&self, checked: Result<T, FieldError>) -> Result<T, InputError> {
        checked.map_err(|e| self.error(&e.field, e.reason))
    }

    /// The directory relative paths in this document are resolved against.
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }
}

fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

fn parse<T: DeserializeOwned>(text: &str, file: &Path) -> Result<T, InputError> {
    ron_options().from_str(text).map_err(|e| InputError {
        file: file.to_path_buf(),
        line: Some(e.span.start.line),
        field: None,
        message: e.code.to_string(),
    })
}

/// Reads and parses a RON file, then applies `overrides` (paths relative to the document root)
/// and parses again. Overrides that name fields `skip` lists (files named by the document)
/// are left for the caller.
pub fn load<T: DeserializeOwned>(
    path: &Path,
    overrides: &[Override],
    skip: &[&str],
) -> Result<(T, Document), InputError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::file(path, format!("cannot read: {e}")))?;
    let value: T = parse(&text, path)?;
    let mine: Vec<&Override> = overrides
        .iter()
        .filter(|o| !skip.iter().any(|s| o.path.starts_with(&format!("{s}."))))
        .collect();
    if mine.is_empty() {
        let index = RonIndex::new(&text);
        return Ok((
            value,
            Document {
                path: path.to_path_buf(),
                text,
                index,
            },
        ));
    }
    let mut text = text;
    for o in &mine {
        let label = PathBuf::from(format!("--set {o}"));
        let at = resolve_names(&text, &o.path).map_err(|m| InputError::file(&label, m))?;
        text = splice(&text, &at, &o.value).map_err(|m| InputError::file(&label, m))?;
        // Parse after each override so a bad one is named.
        parse::<T>(&text, path).map_err(|e| InputError {
            file: label.clone(),
            line: None,
            field: Some(o.path.clone()),
            message: e.message,
        })?;
    }
    let value = parse(&text, path)?;
    let index = RonIndex::new(&text);
    Ok((
        value,
        Document {
            path: path.to_path_buf(),
            text,
            index,
        },
    ))
}

//! Typed errors of pod template building. Every message names the field of
//! [`PodParams`](super::PodParams) it is about (dotted path, e.g. `shell.sphere_radius`) and
//! prints lengths in millimetres.

use crate::field_check::{self, FieldError, Interval};

/// Everything that can go wrong while building a pod template.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PodError {
    /// A length, radius, density or factor that must be a positive finite number is not.
    #[error("{field} must be a positive finite number, got {value}")]
    NotPositive {
        /// Dotted field name.
        field: &'static str,
        /// The value given (SI units).
        value: f64,
    },
    /// A value outside its admissible range (a ratio, a tolerance, a count).
    #[error("{field} = {value} is out of range: {expected}")]
    OutOfRange {
        /// Dotted field name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The admissible range, in words.
        expected: &'static str,
    },
    /// Length is the pod's longest axis (x); a width or thickness above it is inconsistent.
    #[error(
        "shape.{field} = {value_mm:.3} mm is larger than shape.length = {length_mm:.3} mm \
         (the length is the pod's longest axis)"
    )]
    LongerThanLength {
        /// `"width"` or `"thickness"`.
        field: &'static str,
        /// The offending dimension, mm.
        value_mm: f64,
        /// The length, mm.
        length_mm: f64,
    },
    /// The suture ridge is taller than the pod can carry.
    #[error(
        "shape.suture_ridge_height = {height_mm:.3} mm must be below a quarter of \
         shape.thickness ({limit_mm:.3} mm)"
    )]
    RidgeTooTall {
        /// Ridge height, mm.
        height_mm: f64,
        /// The limit, mm.
        limit_mm: f64,
    },
    /// The shell (as modelled, see [`ShellLayer`](super::ShellLayer)) leaves no cavity.
    #[error(
        "shell.thickness: the modelled shell, {thickness_mm:.3} mm thick, fills the pod \
         (half its smallest cross-section dimension is {half_min_mm:.3} mm): no cavity is left"
    )]
    ShellFillsPod {
        /// The modelled shell thickness, mm.
        thickness_mm: f64,
        /// Half of min(width, thickness), mm.
        half_min_mm: f64,
    },
    /// Shell spheres larger than the shell is thick.
    #[error(
        "shell.sphere_radius = {radius_mm:.3} mm is larger than shell.thickness = \
         {thickness_mm:.3} mm: shell spheres cannot represent a shell thinner than their radius"
    )]
    ShellSpheresTooLarge {
        /// Shell sphere radius, mm.
        radius_mm: f64,
        /// Shell thickness, mm.
        thickness_mm: f64,
    },
    /// A sheet shell (2r thick) thinner than the shell it models.
    #[error(
        "shell.form = Sheet: a sheet of {radius_mm:.3} mm spheres is {:.3} mm thick, thinner \
         than shell.thickness = {thickness_mm:.3} mm; use larger spheres or the Lattice form",
        2.0 * radius_mm
    )]
    SheetThinnerThanShell {
        /// Shell sphere radius, mm.
        radius_mm: f64,
        /// Shell thickness, mm.
        thickness_mm: f64,
    },
    /// A kernel does not fit the cavity left by the shell and the gap.
    #[error("kernels.gap = {gap_mm:.3} mm: kernel {kernel} does not fit the cavity: {reason}")]
    KernelDoesNotFit {
        /// Kernel number (1-based, as in `TemplateSphere::part`).
        kernel: u8,
        /// The kernel gap, mm.
        gap_mm: f64,
        /// What is too small, with the numbers.
        reason: String,
    },
    /// A part's bond graph fell apart (the packing is too sparse for the bond rule).
    #[error(
        "{field}: the bonds of {part} form {pieces} separate pieces, not one \
         (the packing is too sparse for the bond rule)"
    )]
    Disconnected {
        /// The field to change (a radius or a tolerance).
        field: &'static str,
        /// `"the shell"` or `"kernel n"`.
        part: String,
        /// Number of connected components.
        pieces: usize,
    },
}

/// `Ok` when `value` is finite and > 0 (the rule of [`field_check::positive`]).
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), PodError> {
    field_check::positive(field, value).map_err(|_| PodError::NotPositive { field, value })
}

/// `Ok` when `lo <= value <= hi` (and finite).
pub(crate) fn in_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<(), PodError> {
    field_check::within(field, value, Interval::Closed(lo, hi)).map_err(|_| PodError::OutOfRange {
        field,
        value,
        expected,
    })
}

/// A pod error as a field error: the field of [`super::PodParams`] and the whole message.
impl From<PodError> for FieldError {
    fn from(e: PodError) -> Self {
        FieldError::new(e.field(), e.to_string())
    }
}

impl PodError {
    /// The dotted field of [`super::PodParams`] the error is about (for locating it in a file).
    pub fn field(&self) -> String {
        match self {
            PodError::NotPositive { field, .. }
            | PodError::OutOfRange { field, .. }
            | PodError::Disconnected { field, .. } => field.to_string(),
            PodError::LongerThanLength { field, .. } => format!("shape.{field}"),
            PodError::RidgeTooTall { .. } => "shape.suture_ridge_height".into(),
            PodError::ShellFillsPod { .. } => "shell.thickness".into(),
            PodError::ShellSpheresTooLarge { .. } => "shell.sphere_radius".into(),
            PodError::SheetThinnerThanShell { .. } => "shell.form".into(),
            PodError::KernelDoesNotFit { .. } => "kernels.gap".into(),
        }
    }
}

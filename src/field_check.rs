//! Checks of input fields: the rules every `validate` applies (positive, in a range, finite,
//! non-empty, increasing) and the typed error they return, a field path and a reason that
//! quotes the offending value. Nested structs check their own fields and the caller puts its
//! path in front ([`Nested::under`]); a [`Document`](crate::io::document::Document) turns the
//! error into a located [`InputError`](crate::error::InputError) (file, line, field).
//!
//! Every rule rejects NaN, and infinities unless it says otherwise.

use crate::Vec3;
use std::fmt;

/// A field that failed its check.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldError {
    /// Dotted path of the field relative to whoever checked it (e.g. `bond.normal_strength`).
    pub field: String,
    /// What is wrong, with the value given (e.g. `must be positive, got -1`).
    pub reason: String,
}

impl FieldError {
    /// An error about `field`; an empty `field` is the checked struct as a whole (its
    /// caller's prefix becomes the path).
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        FieldError {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// The same error with `what: ` in front of its reason, naming the item it falls in
    /// (e.g. `part 'drum'`).
    pub fn context(mut self, what: impl fmt::Display) -> Self {
        self.reason = format!("{what}: {}", self.reason);
        self
    }

    /// The same error with `prefix.` in front of its path; an empty prefix changes nothing.
    pub fn under(mut self, prefix: impl fmt::Display) -> Self {
        let prefix = prefix.to_string();
        if !prefix.is_empty() {
            self.field = if self.field.is_empty() {
                prefix
            } else {
                format!("{prefix}.{}", self.field)
            };
        }
        self
    }
}

/// `field: reason`.
impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.reason)
    }
}

impl std::error::Error for FieldError {}

/// The outcome of checking one or more fields.
pub type Checked = Result<(), FieldError>;

/// Putting the path of a nested struct in front of the fields its check names.
pub trait Nested {
    /// The result with `prefix.` in front of the error's path.
    fn under(self, prefix: impl fmt::Display) -> Self;
}

impl<T> Nested for Result<T, FieldError> {
    fn under(self, prefix: impl fmt::Display) -> Self {
        self.map_err(|e| e.under(prefix))
    }
}

/// `Ok` when `ok`, else an error about `field` built from `reason` (called only on failure).
fn require(ok: bool, field: &str, reason: impl FnOnce() -> String) -> Checked {
    if ok {
        Ok(())
    } else {
        Err(FieldError::new(field, reason()))
    }
}

/// A vector as RON writes it, `(x, y, z)`.
fn ron_vector(v: &Vec3) -> String {
    format!("({}, {}, {})", v.x, v.y, v.z)
}

/// A finite value > 0 (lengths, densities, moduli, durations).
pub fn positive(field: &str, v: f64) -> Checked {
    require(v.is_finite() && v > 0.0, field, || {
        format!("must be positive, got {v}")
    })
}

/// A finite value ≥ 0 (times that may start at once, damping, amplitudes).
pub fn zero_or_positive(field: &str, v: f64) -> Checked {
    require(v.is_finite() && v >= 0.0, field, || {
        format!("must be zero or positive, got {v}")
    })
}

/// A limit > 0 where `inf` means no limit (runaway guards).
pub fn limit(field: &str, v: f64) -> Checked {
    require(v > 0.0, field, || {
        format!("must be positive (inf for no limit), got {v}")
    })
}

/// A finite value of any sign (speeds, phases).
pub fn finite(field: &str, v: f64) -> Checked {
    require(v.is_finite(), field, || format!("must be finite, got {v}"))
}

/// A vector with finite components (points, velocities).
pub fn finite_vector(field: &str, v: &Vec3) -> Checked {
    require(v.iter().all(|c| c.is_finite()), field, || {
        format!("must be finite, got {}", ron_vector(v))
    })
}

/// A finite, non-zero vector (axes, normals, directions; normalised on use).
pub fn direction(field: &str, v: &Vec3) -> Checked {
    require(
        v.iter().all(|c| c.is_finite()) && v.norm() > 0.0,
        field,
        || format!("must be a non-zero vector, got {}", ron_vector(v)),
    )
}

/// A count of at least 1 (particles in a chain, concurrent runs, steps between checks).
pub fn at_least_one(field: &str, n: u64) -> Checked {
    require(n >= 1, field, || format!("must be at least 1, got {n}"))
}

/// A list with at least one element; `what` names one element (`material`, `point`).
pub fn not_empty<T>(field: &str, list: &[T], what: &str) -> Checked {
    require(!list.is_empty(), field, || {
        format!("needs at least one {what}")
    })
}

/// A finite value at least `bound`, another field or a quantity derived from one, named by
/// `bound_name` (e.g. `max` at least `min`).
pub fn not_below(field: &str, v: f64, bound_name: &str, bound: f64) -> Checked {
    require(v.is_finite() && v >= bound, field, || {
        format!("must be at least {bound_name} ({bound}), got {v}")
    })
}

/// A finite value above `bound`, another field or a quantity derived from one, named by
/// `bound_name` (e.g. a tip radius above the core radius).
pub fn above(field: &str, v: f64, bound_name: &str, bound: f64) -> Checked {
    require(v.is_finite() && v > bound, field, || {
        format!("must exceed {bound_name} ({bound}), got {v}")
    })
}

/// A strictly increasing finite pair `lo < hi` (window ends, profile times, box bounds);
/// `what` names the pair in the message (e.g. `times`), the error is about `field`.
pub fn increasing(field: &str, what: &str, lo: f64, hi: f64) -> Checked {
    require(lo.is_finite() && hi.is_finite() && hi > lo, field, || {
        format!("{what} must increase strictly, got {lo} then {hi}")
    })
}

/// A box's bounds `min` < `max` on every axis; the error is about `field` and names the axis.
pub fn box_bounds(field: &str, min: &Vec3, max: &Vec3) -> Checked {
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        increasing(field, &format!("box {axis} bounds"), min[k], max[k])?;
    }
    Ok(())
}

/// A finite value inside `range`.
pub fn within(field: &str, v: f64, range: Interval) -> Checked {
    require(range.contains(v), field, || match range {
        Interval::AtLeast(lo) => format!("must be at least {lo}, got {v}"),
        _ => format!("must lie in {range}, got {v}"),
    })
}

/// An admissible range of a value, with open or closed ends as the field needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interval {
    /// `(lo, hi)`.
    Open(f64, f64),
    /// `[lo, hi]`.
    Closed(f64, f64),
    /// `(lo, hi]` (fractions of a limit, restitution).
    OpenClosed(f64, f64),
    /// `[lo, hi)` (scatter half-widths, remaining fractions).
    ClosedOpen(f64, f64),
    /// `[lo, ∞)`, finite.
    AtLeast(f64),
}

impl Interval {
    /// Whether `v` is finite and inside.
    pub fn contains(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Interval::Open(lo, hi) => lo < v && v < hi,
                Interval::Closed(lo, hi) => lo <= v && v <= hi,
                Interval::OpenClosed(lo, hi) => lo < v && v <= hi,
                Interval::ClosedOpen(lo, hi) => lo <= v && v < hi,
                Interval::AtLeast(lo) => lo <= v,
            }
    }
}

/// Interval notation, e.g. `(0, 1]`.
impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Interval::Open(lo, hi) => write!(f, "({lo}, {hi})"),
            Interval::Closed(lo, hi) => write!(f, "[{lo}, {hi}]"),
            Interval::OpenClosed(lo, hi) => write!(f, "({lo}, {hi}]"),
            Interval::ClosedOpen(lo, hi) => write!(f, "[{lo}, {hi})"),
            Interval::AtLeast(lo) => write!(f, "[{lo}, inf)"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_reject_nan_and_quote_the_value() {
        for rule in [positive, zero_or_positive, finite, limit] {
            assert!(rule("x", f64::NAN).is_err());
        }
        let e = positive("radius", -1.0).unwrap_err();
        assert_eq!(e.to_string(), "radius: must be positive, got -1");
        assert!(positive("x", f64::INFINITY).is_err());
        assert!(limit("x", f64::INFINITY).is_ok());
        assert!(zero_or_positive("x", 0.0).is_ok());
    }

    #[test]
    fn intervals_honour_their_ends() {
        let r = Interval::OpenClosed(0.0, 1.0);
        assert!(!r.contains(0.0) && r.contains(1.0) && !r.contains(f64::NAN));
        let e = within("restitution", 1.3, r).unwrap_err();
        assert_eq!(e.reason, "must lie in (0, 1], got 1.3");
        assert!(Interval::ClosedOpen(0.0, 1.0).contains(0.0));
        assert!(!Interval::ClosedOpen(0.0, 1.0).contains(1.0));
        assert!(!Interval::AtLeast(1.0).contains(f64::INFINITY));
        let e = within("f", 0.5, Interval::AtLeast(1.0)).unwrap_err();
        assert_eq!(e.reason, "must be at least 1, got 0.5");
    }

    #[test]
    fn nested_paths_compose() {
        let inner: Checked = positive("normal_strength", 0.0).under("bond");
        let e = inner.under("interactions.3").unwrap_err();
        assert_eq!(e.field, "interactions.3.bond.normal_strength");
        assert_eq!(FieldError::new("", "bad").under("pod").field, "pod");
        assert_eq!(FieldError::new("a", "bad").under("").field, "a");
    }

    #[test]
    fn vectors_pairs_and_lists() {
        assert!(direction("axis", &Vec3::zeros()).is_err());
        assert!(direction("axis", &Vec3::new(f64::INFINITY, 0.0, 0.0)).is_err());
        let e = finite_vector("centre", &Vec3::new(0.0, f64::NAN, 1.0)).unwrap_err();
        assert_eq!(e.reason, "must be finite, got (0, NaN, 1)");
        assert!(increasing("points.1", "times", 0.1, 0.1).is_err());
        assert!(increasing("points.1", "times", 0.1, 0.2).is_ok());
        assert!(not_empty::<u8>("seeds", &[], "seed").is_err());
        assert!(at_least_one("count", 0).is_err());
        assert!(not_below("max", 1.0, "min", 1.0).is_ok());
        assert!(above("max", 1.0, "min", 1.0).is_err());
    }
}

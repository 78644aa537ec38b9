//! Axis ranges from data.

use std::ops::Range;

/// The span of the finite values with 5 % padding each side (±1 around a single value);
/// `None` if there is no finite value.
pub(crate) fn padded(values: impl Iterator<Item = f64>) -> Option<Range<f64>> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return None;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1.0)
    };
    Some(lo - pad..hi + pad)
}

//! Axis ranges from data.

use std::ops::Range;

/// The span of the finite values with 5 % padding each side (±1 around a single value),
/// never below zero when no value is negative (rates, counts, powers); `None` if there is no
/// finite value.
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
    let start = if lo >= 0.0 {
        (lo - pad).max(0.0)
    } else {
        lo - pad
    };
    Some(start..hi + pad)
}

#[cfg(test)]
mod tests {
    use super::padded;

    #[test]
    fn pads_five_percent_each_side() {
        let r = padded([-1.0, 3.0].into_iter()).unwrap();
        assert!((r.start + 1.2).abs() < 1e-12 && (r.end - 3.2).abs() < 1e-12);
    }

    #[test]
    fn non_negative_data_starts_at_zero() {
        let r = padded([0.0, 0.0, f64::NAN].into_iter()).unwrap();
        assert_eq!(r, 0.0..1.0);
        let r = padded([0.5, 10.5].into_iter()).unwrap();
        assert_eq!(r.start, 0.0);
        assert!(padded([f64::NAN].into_iter()).is_none());
    }
}

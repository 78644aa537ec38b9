//! Whether a response changes between the lowest and the highest drum speed of a sweep by
//! more than the seeds' scatter: the difference of the two means against twice its standard
//! error (Welch's, from each speed's own sample standard deviation).

/// One response's change from the lowest to the highest speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedTrend {
    /// Mean at the highest speed minus mean at the lowest, in the response's unit.
    pub change: f64,
    /// Standard error of that difference, √(s_lo²/n_lo + s_hi²/n_hi).
    pub std_error: f64,
}

/// What a [`SpeedTrend`] says against twice its standard error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrendVerdict {
    /// |change| > 2 SE.
    Beyond,
    /// |change| ≤ 2 SE, with some change or some scatter.
    Within,
    /// Every seed at both speeds gave the same value: no change and no scatter.
    NoChange,
}

impl SpeedTrend {
    /// The trend from the lowest speed's `(mean, sample std, seeds)` to the highest's, or
    /// `None` when either speed has fewer than two seeds (no scatter to measure) or a value
    /// is missing (NaN).
    pub fn between(lo: (f64, f64, usize), hi: (f64, f64, usize)) -> Option<SpeedTrend> {
        let ((m_lo, s_lo, n_lo), (m_hi, s_hi, n_hi)) = (lo, hi);
        if n_lo < 2 || n_hi < 2 || [m_lo, s_lo, m_hi, s_hi].iter().any(|v| v.is_nan()) {
            return None;
        }
        Some(SpeedTrend {
            change: m_hi - m_lo,
            std_error: (s_lo * s_lo / n_lo as f64 + s_hi * s_hi / n_hi as f64).sqrt(),
        })
    }

    /// The change against twice the standard error.
    pub fn verdict(&self) -> TrendVerdict {
        if self.change == 0.0 && self.std_error == 0.0 {
            TrendVerdict::NoChange
        } else if self.change.abs() > 2.0 * self.std_error {
            TrendVerdict::Beyond
        } else {
            TrendVerdict::Within
        }
    }

    /// |change| / SE (infinite for a change with no scatter; 0 for no change).
    pub fn ratio(&self) -> f64 {
        if self.change == 0.0 {
            0.0
        } else {
            self.change.abs() / self.std_error
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welch_standard_error_of_a_hand_worked_case() {
        // lo: 88, 98, 94 → mean 93.333, s² = 25.333; hi: 98, 96, 98 → mean 97.333, s² = 1.333.
        // SE = √(25.333/3 + 1.333/3) = √8.889 = 2.981; change 4.0 = 1.34 SE.
        let t = SpeedTrend::between(
            (93.333_333, 25.333_333_f64.sqrt(), 3),
            (97.333_333, 1.333_333_f64.sqrt(), 3),
        )
        .unwrap();
        assert!((t.change - 4.0).abs() < 1e-5);
        assert!((t.std_error - 8.888_889_f64.sqrt()).abs() < 1e-5);
        assert_eq!(t.verdict(), TrendVerdict::Within);
        let big = SpeedTrend::between((80.0, 1.0, 3), (95.0, 1.0, 3)).unwrap();
        assert_eq!(big.verdict(), TrendVerdict::Beyond);
    }

    #[test]
    fn identical_values_everywhere_are_no_change() {
        let t = SpeedTrend::between((0.0, 0.0, 3), (0.0, 0.0, 3)).unwrap();
        assert_eq!(t.verdict(), TrendVerdict::NoChange);
        assert_eq!(t.ratio(), 0.0);
        let jump = SpeedTrend::between((0.0, 0.0, 3), (2.0, 0.0, 3)).unwrap();
        assert_eq!(jump.verdict(), TrendVerdict::Beyond);
    }

    #[test]
    fn one_seed_or_a_missing_value_gives_no_trend() {
        assert_eq!(
            SpeedTrend::between((90.0, f64::NAN, 1), (95.0, 1.0, 3)),
            None
        );
        assert_eq!(
            SpeedTrend::between((90.0, 1.0, 3), (f64::NAN, 1.0, 3)),
            None
        );
    }
}

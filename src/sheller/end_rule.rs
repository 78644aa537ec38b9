//! When a shelling process is over: the chamber has emptied, or the shelling rate has stopped
//! moving with every pod past the inlet; the run's `duration` is the backstop.

use crate::field_check::{not_empty, positive, within, zero_or_positive, Checked, Interval};
use serde::{Deserialize, Serialize};

/// The end-of-process rule (`end` in the sheller file), judged at every row of `outcome.csv`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EndRule {
    /// Regions that make up the shelling chamber: the process is over when, with every pod
    /// fed, they hold at most `remaining` of the spheres.
    pub chamber: Vec<String>,
    /// Regions pods enter by: the steady rule waits until they hold at most `remaining` of
    /// the spheres (a rate that has not moved while pods wait above the drum is no end).
    pub inlet: Vec<String>,
    /// Share of the spheres that may stay behind (fragments caught on the bars), in [0, 1).
    pub remaining: f64,
    /// Steady rule: the window, s. With 50 pods one pod is 2 points of the rate, so a window
    /// in which the rate may move less than a point is a time in which no pod is shelled.
    /// Unshelled pods do not leave the AT60 model's chamber, so the rate a run ends on grows
    /// with this window (docs/validation.md, the end rule).
    pub steady_window: f64,
    /// Steady rule: the most the shelling rate (a fraction) may move within the window.
    pub steady_change: f64,
}

impl Default for EndRule {
    fn default() -> Self {
        EndRule {
            chamber: vec!["hopper".into(), "drum".into()],
            inlet: vec!["hopper".into()],
            remaining: 0.02,
            steady_window: 0.1,
            steady_change: 0.01,
        }
    }
}

/// What the rule reads at one row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProcessState {
    /// Time, s.
    pub time: f64,
    /// Shelled pods / pods to feed.
    pub shelling_rate: f64,
    /// Whether every pod has been fed.
    pub all_fed: bool,
    /// Share of the spheres in the chamber regions.
    pub in_chamber: f64,
    /// Share of the spheres in the inlet regions.
    pub in_inlet: f64,
}

impl EndRule {
    /// Checks the values a user gave.
    pub fn validate(&self) -> Checked {
        not_empty("chamber", &self.chamber, "region")?;
        within("remaining", self.remaining, Interval::ClosedOpen(0.0, 1.0))?;
        positive("steady_window", self.steady_window)?;
        zero_or_positive("steady_change", self.steady_change)
    }

    /// Why the process is over at `now`, given the rows before it (time, shelling rate), or
    /// `None` while it goes on.
    pub fn ended(&self, history: &[(f64, f64)], now: &ProcessState) -> Option<String> {
        if !now.all_fed {
            return None;
        }
        if now.in_chamber <= self.remaining {
            return Some(format!(
                "chamber empty: {:.1} % of the spheres left in {} at t = {:.3} s",
                100.0 * now.in_chamber,
                self.chamber.join(" + "),
                now.time
            ));
        }
        if now.in_inlet > self.remaining {
            return None;
        }
        // The last row at least a window back, and every row since.
        let start = now.time - self.steady_window * (1.0 - 1e-9);
        let from = history.iter().rposition(|&(t, _)| t <= start)?;
        let moved = history[from..]
            .iter()
            .map(|&(_, r)| (r - now.shelling_rate).abs())
            .fold(0.0, f64::max);
        (moved <= self.steady_change).then(|| {
            format!(
                "steady: the shelling rate moved {:.1} points over the last {:.2} s, the inlet \
                 empty, at t = {:.3} s",
                100.0 * moved,
                self.steady_window,
                now.time
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(time: f64, rate: f64, in_chamber: f64, in_inlet: f64) -> ProcessState {
        ProcessState {
            time,
            shelling_rate: rate,
            all_fed: true,
            in_chamber,
            in_inlet,
        }
    }

    #[test]
    fn an_empty_chamber_ends_the_process() {
        let r = EndRule::default();
        assert!(r.ended(&[], &state(0.5, 0.4, 0.01, 0.0)).is_some());
        assert!(r.ended(&[], &state(0.5, 0.4, 0.03, 0.0)).is_none());
        let mut waiting = state(0.5, 0.4, 0.0, 0.0);
        waiting.all_fed = false;
        assert!(r.ended(&[], &waiting).is_none());
    }

    #[test]
    fn a_steady_rate_ends_it_only_once_the_inlet_is_empty_and_a_window_has_passed() {
        let r = EndRule::default();
        let flat: Vec<(f64, f64)> = (0..=10).map(|k| (0.01 * k as f64, 0.8)).collect();
        assert!(r.ended(&flat, &state(0.11, 0.805, 0.5, 0.0)).is_some());
        // Pods still above the drum: no end, however flat.
        assert!(r.ended(&flat, &state(0.11, 0.805, 0.5, 0.1)).is_none());
        // Less than a window of history.
        assert!(r.ended(&flat[5..], &state(0.11, 0.8, 0.5, 0.0)).is_none());
        // A rise of 2 points within the window.
        let rising: Vec<(f64, f64)> = (0..=10)
            .map(|k| (0.01 * k as f64, 0.78 + 0.002 * k as f64))
            .collect();
        assert!(r.ended(&rising, &state(0.11, 0.8, 0.5, 0.0)).is_none());
    }
}

//! Numerical optimisation of a fitted response with Derringer–Suich desirability.

use serde::{Deserialize, Serialize};

use super::{DoeError, Factor, Fit};

/// Grid points evaluated before refinement (at most; at least 2 levels per factor).
const GRID_BUDGET: usize = 20_000;
/// Largest number of factors the grid search takes (2^14 corners fit the budget).
const MAX_FACTORS: usize = 14;
/// Nelder–Mead starts taken from the best grid points.
const STARTS: usize = 8;
/// Solutions closer than this (coded, max-norm) are the same solution.
const SAME_SOLUTION: f64 = 1e-3;

/// What the response should do.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Goal {
    /// Reach a value (response units), e.g. the physical critical load 41.85 N.
    Target(f64),
    /// As large as possible.
    Maximize,
    /// As small as possible.
    Minimize,
}

/// One optimal setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Optimum {
    /// Factor levels, coded units, each in [−1, 1].
    pub coded: Vec<f64>,
    /// Factor levels, real units.
    pub real: Vec<f64>,
    /// Fitted response there.
    pub predicted: f64,
    /// Desirability in [0, 1].
    pub desirability: f64,
}

/// Derringer–Suich desirability (weight 1) of a response `y` on the observed range [lo, hi].
///
/// Target T: (y − lo)/(T − lo) below T, (hi − y)/(hi − T) above, 0 outside [lo, hi].
/// Maximise: (y − lo)/(hi − lo) clamped to [0, 1]. Minimise: (hi − y)/(hi − lo) clamped.
pub fn desirability(goal: Goal, y: f64, lo: f64, hi: f64) -> f64 {
    let d = match goal {
        Goal::Target(t) if y <= t => {
            if t > lo {
                (y - lo) / (t - lo)
            } else if y == t {
                1.0
            } else {
                0.0
            }
        }
        Goal::Target(t) => {
            if hi > t {
                (hi - y) / (hi - t)
            } else {
                0.0
            }
        }
        Goal::Maximize => (y - lo) / (hi - lo),
        Goal::Minimize => (hi - y) / (hi - lo),
    };
    if d.is_nan() {
        0.0
    } else {
        d.clamp(0.0, 1.0)
    }
}

/// Settings in [−1, 1]^k that maximise the desirability of the fitted response, best first.
///
/// The desirability limits are the observed response range. Only factors with model terms are
/// searched (the others stay at 0). The search evaluates a regular grid (at most 20 000 points:
/// 3 or more levels per factor up to 9 factors, the corners up to 14), then refines the 8 best
/// grid points with a bounded Nelder–Mead. Where the desirability saturates (at 1 beyond the
/// observed maximum when maximising, say) the search goes on improving the response itself.
/// Distinct solutions are sorted by desirability, then by the response's distance from the
/// goal, then by distance from the design centre. The computation is sequential and
/// deterministic.
pub fn optimize(fit: &Fit, factors: &[Factor], goal: Goal) -> Result<Vec<Optimum>, DoeError> {
    let k = fit.model.factors();
    if factors.len() != k {
        return Err(DoeError::Shape(format!(
            "{} factors for a model in {k}",
            factors.len()
        )));
    }
    let (lo, hi) = fit
        .y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if let Goal::Target(t) = goal {
        if !(lo..=hi).contains(&t) {
            return Err(DoeError::Optimize(format!(
                "target {t} lies outside the observed response range [{lo}, {hi}]"
            )));
        }
    }
    // Search over the factors with terms; the others stay at their centres.
    let active = fit.model.active_factors();
    let full = |x: &[f64]| -> Vec<f64> {
        let mut p = vec![0.0; k];
        for (&i, v) in active.iter().zip(x) {
            p[i] = v.clamp(-1.0, 1.0);
        }
        p
    };
    // Objective, compared lexicographically: first −desirability, then how far the response is
    // from the goal (|ŷ − T|, or −ŷ / ŷ for maximise / minimise), which keeps improving where
    // the desirability is flat at 0 or saturated at 1.
    let score = |y: f64| -> Score {
        let further = match goal {
            Goal::Target(t) => (y - t).abs(),
            Goal::Maximize => -y,
            Goal::Minimize => y,
        };
        Score(-desirability(goal, y, lo, hi), further)
    };
    let loss = |x: &[f64]| score(fit.predict(&full(x)));

    let dims = active.len();
    if dims == 0 || dims > MAX_FACTORS {
        return Err(DoeError::Optimize(format!(
            "the grid search handles 1 to {MAX_FACTORS} factors with terms, not {dims}"
        )));
    }
    let (scored, step) = grid_search(dims, &loss);
    let mut found: Vec<Optimum> = Vec::new();
    for (_, start) in scored.into_iter().take(STARTS) {
        let x = full(&nelder_mead(&loss, &start, step));
        if found.iter().any(|o| {
            o.coded
                .iter()
                .zip(&x)
                .all(|(a, b)| (a - b).abs() < SAME_SOLUTION)
        }) {
            continue;
        }
        let predicted = fit.predict(&x);
        found.push(Optimum {
            real: x.iter().zip(factors).map(|(&c, f)| f.to_real(c)).collect(),
            desirability: desirability(goal, predicted, lo, hi),
            predicted,
            coded: x,
        });
    }
    sort_by_rank(&mut found, score);
    Ok(found)
}

/// Every point of a regular grid over the `dims` active coded factors, as many as
/// [`GRID_BUDGET`] allows, scored by `loss`, best first; and the grid step (coded units).
fn grid_search(dims: usize, loss: &impl Fn(&[f64]) -> Score) -> (Vec<(Score, Vec<f64>)>, f64) {
    let m = ((GRID_BUDGET as f64).powf(1.0 / dims as f64).floor() as usize).clamp(2, 101);
    let level = |i: usize| -1.0 + 2.0 * i as f64 / (m - 1) as f64;
    let total = m.pow(dims as u32);
    let mut scored: Vec<(Score, Vec<f64>)> = (0..total)
        .map(|mut idx| {
            let x: Vec<f64> = (0..dims)
                .map(|_| {
                    let l = level(idx % m);
                    idx /= m;
                    l
                })
                .collect();
            (loss(&x), x)
        })
        .collect();
    scored.sort_by(|a, b| a.0.cmp(&b.0));
    (scored, 2.0 / (m - 1) as f64)
}

/// Sorts `found` by the `score` of its predicted responses, on a 1e-6 resolution so that
/// equally good solutions go by distance from the centre.
fn sort_by_rank(found: &mut [Optimum], score: impl Fn(f64) -> Score) {
    let rank = |o: &Optimum| {
        let Score(d, further) = score(o.predicted);
        let norm: f64 = o.coded.iter().map(|v| v * v).sum();
        ((d * 1e6).round(), (further * 1e6).round(), norm)
    };
    found.sort_by(|a, b| {
        let (ra, rb) = (rank(a), rank(b));
        ra.0.total_cmp(&rb.0)
            .then(ra.1.total_cmp(&rb.1))
            .then(ra.2.total_cmp(&rb.2))
    });
}

/// A lexicographic objective value (smaller is better).
#[derive(Debug, Clone, Copy)]
struct Score(f64, f64);

impl Score {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.total_cmp(&other.1))
    }

    fn lt(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Less
    }
}

/// Minimise `f` from `start` with the Nelder–Mead simplex (initial edge `scale`); it only
/// compares values, so a lexicographic [`Score`] works as well as a number.
fn nelder_mead(f: &impl Fn(&[f64]) -> Score, start: &[f64], scale: f64) -> Vec<f64> {
    let k = start.len();
    let mut simplex: Vec<(Vec<f64>, Score)> = (0..=k)
        .map(|i| {
            let mut p = start.to_vec();
            if i > 0 {
                // Step inwards so the vertex stays inside the box.
                p[i - 1] += if p[i - 1] > 0.0 { -scale } else { scale };
            }
            let v = f(&p);
            (p, v)
        })
        .collect();
    let combine = |a: &[f64], b: &[f64], t: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x + t * (y - x)).collect()
    };
    for _ in 0..400 * k {
        simplex.sort_by(|a, b| a.1.cmp(&b.1));
        let size = simplex[1..]
            .iter()
            .flat_map(|(p, _)| p.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if size < 1e-10 {
            break;
        }
        let centroid: Vec<f64> = (0..k)
            .map(|j| simplex[..k].iter().map(|(p, _)| p[j]).sum::<f64>() / k as f64)
            .collect();
        let worst = simplex[k].clone();
        let reflected = combine(&centroid, &worst.0, -1.0);
        let fr = f(&reflected);
        if fr.lt(&simplex[0].1) {
            let expanded = combine(&centroid, &worst.0, -2.0);
            let fe = f(&expanded);
            simplex[k] = if fe.lt(&fr) {
                (expanded, fe)
            } else {
                (reflected, fr)
            };
        } else if fr.lt(&simplex[k - 1].1) {
            simplex[k] = (reflected, fr);
        } else {
            let contracted = combine(&centroid, &worst.0, 0.5);
            let fc = f(&contracted);
            if fc.lt(&worst.1) {
                simplex[k] = (contracted, fc);
            } else {
                let best = simplex[0].0.clone();
                for v in simplex.iter_mut().skip(1) {
                    v.0 = combine(&best, &v.0, 0.5);
                    v.1 = f(&v.0);
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.cmp(&b.1));
    simplex.swap_remove(0).0
}

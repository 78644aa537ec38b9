//! The response surface: a Box–Behnken design on the three surface factors, each from the
//! ascent's step before the best to the step after it, the other factors where the best step
//! put them; centre points replicated with their own pod packing. Its quadratic model's
//! optimum is the calibration.

use super::ascent::Ascent;
use super::factors::BondFactor;
use super::screening::Screening;
use super::Chain;
use crate::doe::{Analysis, Optimum};
use crate::error::{Error, Result};
use crate::experiments::response::PodResponse;
use crate::experiments::study::{Study, StudyDesign, StudyFactor};

/// Centre points of the design.
pub const CENTRE_POINTS: usize = 5;

/// The seed path each point sets to its own value, so centre points are replicates.
const SEED: &str = "seed";

/// The fitted response surface.
#[derive(Clone, Debug)]
pub struct Surface {
    /// The study it ran.
    pub study: Study,
    /// Its three factors.
    pub factors: Vec<StudyFactor>,
    /// The other factors' overrides (`path=value`), fixed at the ascent's best step.
    pub fixed: Vec<String>,
    /// The quadratic model and its optimum for the target.
    pub analysis: Analysis,
}

impl Surface {
    /// The best of the optimiser's solutions.
    pub fn optimum(&self) -> Result<&Optimum> {
        self.analysis
            .optimum
            .as_ref()
            .and_then(|(_, solutions)| solutions.first())
            .ok_or_else(|| Error::Run("no optimum found".into()))
    }
}

/// The design's region: the surface factors between the ascent's steps best − 1 and
/// best + 1, and the other factors' overrides at the best step.
pub fn region(
    factors: &[BondFactor],
    screening: &Screening,
    ascent: &Ascent,
) -> (Vec<StudyFactor>, Vec<String>) {
    let best = ascent.best;
    let surface: Vec<StudyFactor> = screening
        .surface
        .iter()
        .map(|&j| {
            let (lo, hi) = (ascent.level(best - 1, j), ascent.level(best + 1, j));
            StudyFactor {
                low: lo.min(hi),
                high: lo.max(hi),
                ..factors[j].study_factor()
            }
        })
        .collect();
    let fixed: Vec<String> = (0..factors.len())
        .filter(|j| !screening.surface.contains(j))
        .map(|j| {
            format!(
                "{}={:e}",
                factors[j].study_factor().path,
                ascent.level(best, j)
            )
        })
        .collect();
    (surface, fixed)
}

/// Runs the Box–Behnken study (`3_box_behnken.ron`, `3_box_behnken/`) on `factors` with the
/// other parameters at `fixed`, and fits its quadratic model.
pub fn fit_surface(
    chain: &Chain,
    factors: Vec<StudyFactor>,
    fixed: Vec<String>,
    response: &dyn PodResponse,
) -> Result<Surface> {
    chain.say(&format!(
        "3. Box–Behnken ({} factors, {CENTRE_POINTS} centre points)",
        factors.len()
    ));
    let mut study = chain.study(
        StudyDesign::BoxBehnken {
            centre_points: CENTRE_POINTS,
        },
        "quadratic",
        factors.clone(),
        fixed.clone(),
    );
    study.target = Some(chain.target);
    study.vary_seed = Some(SEED.into());
    let outcome = chain.run_study("3_box_behnken.ron", &study, response)?;
    let analysis = outcome
        .analysis
        .ok_or_else(|| Error::Run("Box–Behnken points failed; rerun to retry them".into()))?;
    if !chain.quiet {
        print!("{}", crate::doe::report::terminal_summary(&analysis));
    }
    Ok(Surface {
        study,
        factors,
        fixed,
        analysis,
    })
}

//! Steepest ascent from the screening's centre along the significant factors (the others at
//! their centres): the base factor is the most significant, one coded unit of it per step,
//! the others in proportion to their effects; the best step is the one nearest the target.

use super::factors::BondFactor;
use super::screening::Screening;
use super::Chain;
use crate::error::{Error, Result};
use crate::experiments::response::PodResponse;
use crate::experiments::study::{Study, StudyDesign};

/// Steps of the ascent after the centre.
pub const ASCENT_STEPS: usize = 8;

/// The ascent's path and what it found.
#[derive(Clone, Debug)]
pub struct Ascent {
    /// The study it ran (all eight factors, the screening's levels).
    pub study: Study,
    /// The path in coded units: the centre, then each step.
    pub points: Vec<Vec<f64>>,
    /// The load at each step, N (None: the step failed).
    pub responses: Vec<Option<f64>>,
    /// The step nearest the target, kept one step from either end so that the response
    /// surface has a step on each side.
    pub best: usize,
}

impl Ascent {
    /// The value of factor `j` at step `s` (the factor's unit).
    pub fn level(&self, s: usize, j: usize) -> f64 {
        let axis = self.study.doe_factors()[j].to_real(self.points[s][j]);
        self.study.factors[j].value(axis)
    }
}

/// The path in coded units over `n` factors: the centre and [`ASCENT_STEPS`] steps.
pub fn path(screening: &Screening, n: usize) -> Vec<Vec<f64>> {
    let b0 = screening.coefficient(screening.surface[0]).abs();
    let moving = screening.moving();
    (0..=ASCENT_STEPS)
        .map(|s| {
            let mut x = vec![0.0; n];
            for &j in &moving {
                x[j] = s as f64 * screening.coefficient(j) / b0;
            }
            x
        })
        .collect()
}

/// Runs the ascent (`2_ascent.ron`, `2_ascent/`) on the screening's `factors`.
pub fn ascend(
    chain: &Chain,
    factors: &[BondFactor],
    screening: &Screening,
    response: &dyn PodResponse,
) -> Result<Ascent> {
    let points = path(screening, factors.len());
    chain.say(&format!(
        "2. Steepest ascent (the centre and {ASCENT_STEPS} steps)"
    ));
    let study = chain.study(
        StudyDesign::Points(points.clone()),
        "none",
        factors.iter().map(BondFactor::study_factor).collect(),
        vec![],
    );
    let outcome = chain.run_study("2_ascent.ron", &study, response)?;
    let responses: Vec<Option<f64>> = outcome
        .points
        .iter()
        .map(|p| p.as_ref().map(|r| r.response))
        .collect();
    for (s, r) in responses.iter().enumerate() {
        let r = r.map_or("failed".into(), |v| format!("{v:.3} N"));
        chain.say(&format!("   step {s}: {r}"));
    }
    let best = responses
        .iter()
        .enumerate()
        .filter_map(|(s, r)| r.map(|v| (s, (v - chain.target).abs())))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(s, _)| s)
        .ok_or_else(|| Error::Run("no ascent step finished".into()))?
        .clamp(1, ASCENT_STEPS - 1);
    chain.say(&format!("   centre of the response surface: step {best}"));
    Ok(Ascent {
        study,
        points,
        responses,
        best,
    })
}

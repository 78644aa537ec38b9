//! Plackett–Burman screening (12 runs, linear model) of the eight bond parameters, and the
//! choice of the response surface's three factors: the three most significant, a critical
//! stress among them bringing its partner along (a bond's critical normal and shear stresses
//! limit it together, tension or shear, whichever is reached first).

use super::factors::{partner, BondFactor, BondField, KERNEL, SHELL};
use super::range::{RangeFinding, PAPER_SHELL_BONDS};
use super::Chain;
use crate::doe::Term;
use crate::error::{Error, Result};
use crate::experiments::response::PodResponse;
use crate::experiments::study::StudyDesign;

/// Runs of the screening design.
pub const SCREENING_RUNS: usize = 12;

/// Factors of the response surface.
pub const SURFACE_FACTORS: usize = 3;

/// Table 3's ranges (low, high), in [`BondField::ALL`]'s order: the shell's, relative to the
/// paper's centres [`PAPER_SHELL_BONDS`]; the kernel's as printed (N/m³ and Pa).
const SHELL_RANGES: [(f64, f64); 4] = [
    (6.5e10, 1.05e11),
    (7.0e8, 1.1e9),
    (1.0e5, 3.0e5),
    (1.0e5, 3.0e5),
];
const KERNEL_RANGES: [(f64, f64); 4] = [
    (6.0e7, 6.0e9),
    (5.0e7, 9.0e9),
    (8.0e5, 8.0e7),
    (8.0e5, 8.0e7),
];

/// The eight screening factors (A1 … D1, A2 … D2): the shell's about the levels range finding
/// found, with Table 3's relative widths; the kernel's as Table 3 prints them.
pub fn screening_factors(range: &RangeFinding) -> Vec<BondFactor> {
    let shell = BondField::ALL.iter().map(|&field| {
        let (lo, hi) = SHELL_RANGES[field as usize];
        let (c, mid) = (range.level(field), PAPER_SHELL_BONDS[field as usize]);
        BondFactor {
            group: SHELL,
            field,
            low: c * lo / mid,
            high: c * hi / mid,
        }
    });
    let kernel = BondField::ALL.iter().map(|&field| {
        let (low, high) = KERNEL_RANGES[field as usize];
        BondFactor {
            group: KERNEL,
            field,
            low,
            high,
        }
    });
    shell.chain(kernel).collect()
}

/// A factor's main effect in the screening.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Effect {
    /// The factor's index.
    pub factor: usize,
    /// Its coefficient, N per coded unit.
    pub estimate: f64,
    /// Its p-value.
    pub p: f64,
}

/// What the screening found.
#[derive(Clone, Debug, PartialEq)]
pub struct Screening {
    /// The main effects, most significant first.
    pub effects: Vec<Effect>,
    /// The response surface's factors (indices), the most significant first.
    pub surface: Vec<usize>,
    /// Partners brought along: (factor, factor whose coded step it copies).
    pub along: Vec<(usize, usize)>,
}

impl Screening {
    /// Chooses the surface from `effects` (most significant first) of `factors`: the three
    /// most significant; a partner brought along replaces the least significant of them.
    pub fn select(effects: Vec<Effect>, factors: &[BondFactor]) -> Self {
        let mut surface: Vec<usize> = effects
            .iter()
            .take(SURFACE_FACTORS)
            .map(|e| e.factor)
            .collect();
        let mut along: Vec<(usize, usize)> = Vec::new();
        for &j in &surface {
            if let Some(q) = partner(factors, j) {
                if !surface.contains(&q) && !along.iter().any(|a| a.0 == q) {
                    along.push((q, j));
                }
            }
        }
        if let Some(&(q, _)) = along.first() {
            surface[SURFACE_FACTORS - 1] = q;
        }
        Screening {
            effects,
            surface,
            along,
        }
    }

    /// The coefficient factor `j` moves by on the ascent (its partner's, if brought along).
    pub fn coefficient(&self, j: usize) -> f64 {
        let copied = self.along.iter().find(|a| a.0 == j).map_or(j, |a| a.1);
        self.effects
            .iter()
            .find(|e| e.factor == copied)
            .map_or(0.0, |e| e.estimate)
    }

    /// The factors the ascent moves: the three most significant and the partners.
    pub fn moving(&self) -> Vec<usize> {
        self.effects
            .iter()
            .take(SURFACE_FACTORS)
            .map(|e| e.factor)
            .chain(self.along.iter().map(|a| a.0))
            .collect()
    }
}

/// Runs the screening study (`1_pb.ron`, `1_pb/`) and chooses the surface.
pub fn screen(
    chain: &Chain,
    factors: &[BondFactor],
    response: &dyn PodResponse,
) -> Result<Screening> {
    chain.say(&format!(
        "1. Plackett–Burman screening ({SCREENING_RUNS} runs)"
    ));
    let study = chain.study(
        StudyDesign::PlackettBurman {
            runs: SCREENING_RUNS,
        },
        "linear",
        factors.iter().map(BondFactor::study_factor).collect(),
        vec![],
    );
    let outcome = chain.run_study("1_pb.ron", &study, response)?;
    let fit = &outcome
        .analysis
        .as_ref()
        .ok_or_else(|| Error::Run("screening points failed; rerun to retry them".into()))?
        .fit;
    let mut effects: Vec<Effect> = fit
        .coefficients
        .iter()
        .filter_map(|c| match c.term {
            Term::Main(factor) => Some(Effect {
                factor,
                estimate: c.estimate,
                p: c.p,
            }),
            _ => None,
        })
        .collect();
    effects.sort_by(|a, b| a.p.total_cmp(&b.p));
    let screening = Screening::select(effects, factors);
    for e in &screening.effects {
        chain.say(&format!(
            "   {}: effect {:+.4} N per coded unit, p = {:.4}",
            factors[e.factor].name(),
            e.estimate,
            e.p
        ));
    }
    let names: Vec<String> = screening
        .surface
        .iter()
        .map(|&j| factors[j].name())
        .collect();
    chain.say(&format!("   response surface on {}", names.join(", ")));
    Ok(screening)
}

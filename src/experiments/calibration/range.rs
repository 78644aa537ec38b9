//! Range finding: with the paper's bond parameters this model's pod is far weaker and more
//! compliant than a real one, so the chain starts where the paper says it started — "the
//! range of bonding parameter values that best matched the actual compression tests". The
//! shell bonds' stiffness is scaled (secant steps, to 1 %) so that an unbreakable pod carries
//! the target load at 1.2 mm, then their strength so that the pod fails near the target.

use super::factors::{BondField, SHELL};
use super::Chain;
use crate::error::Result;
use crate::experiments::response::{PodLoad, PodResponse};

/// The paper's shell–shell bonds (Table 3's centres), in [`BondField::ALL`]'s order: normal
/// and shear stiffness, N/m³, critical normal and shear stress, Pa.
pub const PAPER_SHELL_BONDS: [f64; 4] = [7.81e10, 9.0e8, 2.17e5, 2.25e5];

/// Secant passes of the stiffness.
pub const STIFFNESS_PASSES: usize = 4;

/// Secant passes of the strength.
pub const STRENGTH_PASSES: usize = 2;

/// How far the stiffness scale's load may miss the target, relative.
pub const STIFFNESS_TOLERANCE: f64 = 0.01;

/// The displacement at which the unbreakable pod carries the target load, m.
const ELASTIC_DISPLACEMENT: f64 = 1.2e-3;

/// The strength factor that makes the shell bonds unbreakable in the stiffness stage.
const UNBREAKABLE: f64 = 1e9;

/// The least slope of log F against log scale a secant step assumes (a flat stretch would
/// otherwise send the scale off by decades).
const LEAST_SLOPE: f64 = 0.05;

/// What range finding found: the scales of the paper's shell bonds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeFinding {
    /// Scale of both stiffnesses.
    pub stiffness_scale: f64,
    /// Scale of both critical stresses.
    pub strength_scale: f64,
}

impl RangeFinding {
    /// The found level of a shell bond parameter.
    pub fn level(&self, field: BondField) -> f64 {
        let scale = match field {
            BondField::NormalStiffness | BondField::ShearStiffness => self.stiffness_scale,
            BondField::NormalStrength | BondField::ShearStrength => self.strength_scale,
        };
        scale * PAPER_SHELL_BONDS[field as usize]
    }
}

/// The overrides of the shell bonds: stiffnesses `kn`, `kt` (N/m³), critical stresses `sc`,
/// `tc` (Pa).
fn shell_bonds(kn: f64, kt: f64, sc: f64, tc: f64) -> Vec<String> {
    BondField::ALL
        .iter()
        .zip([kn, kt, sc, tc])
        .map(|(&f, v)| SHELL.set(f, v))
        .collect()
}

/// Runs range finding into `0_range/` (`stiffness_k`, `strength_k`).
pub fn find_range(chain: &Chain, response: &dyn PodResponse) -> Result<RangeFinding> {
    let stiffness_scale = find_stiffness(chain, response)?;
    let strength_scale = find_strength(chain, response, stiffness_scale)?;
    Ok(RangeFinding {
        stiffness_scale,
        strength_scale,
    })
}

fn run(chain: &Chain, response: &dyn PodResponse, set: &[String], name: &str) -> Result<PodLoad> {
    chain.measure(response, set, &chain.out.join("0_range").join(name))
}

/// The stiffness scale at which an unbreakable pod pressed [`ELASTIC_DISPLACEMENT`] carries the target. The
/// pod's force is not proportional to the bond stiffness (its Hertz contacts with the plates
/// and between its spheres are in series and in parallel with the bonds), so the scale is
/// found by secant steps on log F against log scale.
fn find_stiffness(chain: &Chain, response: &dyn PodResponse) -> Result<f64> {
    let [kn0, kt0, sc0, tc0] = PAPER_SHELL_BONDS;
    let target = chain.target;
    let elastic = |scale: f64, pass: usize| -> Result<f64> {
        let (sc, tc) = (UNBREAKABLE * sc0, UNBREAKABLE * tc0);
        let mut set = shell_bonds(scale * kn0, scale * kt0, sc, tc);
        set.push(format!("test.max_displacement={ELASTIC_DISPLACEMENT}"));
        Ok(run(chain, response, &set, &format!("stiffness_{pass}"))?.load)
    };
    let f_el = elastic(1.0, 0)?;
    let mm = ELASTIC_DISPLACEMENT * 1e3;
    chain.say(&format!("   paper's stiffness: {f_el:.3} N at {mm} mm"));
    let (mut s_prev, mut f_prev) = (1.0, f_el);
    let mut sk = target / f_el;
    for pass in 1..=STIFFNESS_PASSES {
        let f = elastic(sk, pass)?;
        chain.say(&format!("   stiffness ×{sk:.4}: {f:.3} N at {mm} mm"));
        if (f / target - 1.0).abs() < STIFFNESS_TOLERANCE {
            break;
        }
        let slope = ((f / f_prev).ln() / (sk / s_prev).ln()).max(LEAST_SLOPE);
        (s_prev, f_prev) = (sk, f);
        sk *= (target / f).powf(1.0 / slope);
    }
    chain.say(&format!("   stiffness ×{sk:.4}"));
    Ok(sk)
}

/// The strength scale at which the pod of stiffness scale `sk` fails at the target: secant
/// corrections of a failure load taken as proportional to the strength.
fn find_strength(chain: &Chain, response: &dyn PodResponse, sk: f64) -> Result<f64> {
    let [kn0, kt0, sc0, tc0] = PAPER_SHELL_BONDS;
    let mut ss = 1.0;
    for pass in 0..STRENGTH_PASSES {
        let set = shell_bonds(sk * kn0, sk * kt0, ss * sc0, ss * tc0);
        // The critical load, or the highest force if the pod did not fail sharply.
        let f = run(chain, response, &set, &format!("strength_{pass}"))?.load;
        ss *= chain.target / f;
        chain.say(&format!(
            "   strength pass {pass}: critical load {f:.3} N; strength ×{ss:.1}"
        ));
    }
    Ok(ss)
}

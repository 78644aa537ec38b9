//! Verification: one more run of the pod with the surface's optimum, to see the load it
//! really carries against the model's prediction.

use super::box_behnken::Surface;
use super::Chain;
use crate::error::Result;
use crate::experiments::response::{PodLoad, PodResponse};
use crate::experiments::study::{point_overrides, Study};
use crate::io::document::Override;

/// The calibrated bonds and their run.
#[derive(Clone, Debug)]
pub struct Verification {
    /// The surface factors' values at the optimum (their units).
    pub values: Vec<f64>,
    /// The calibrated material overrides (`materials.…`), for a material file.
    pub bonds: Vec<Override>,
    /// The verification run's load.
    pub load: PodLoad,
}

/// Runs the pod at the surface's optimum into `4_verification/`.
pub fn verify(
    chain: &Chain,
    surface: &Surface,
    response: &dyn PodResponse,
) -> Result<Verification> {
    let opt = surface.optimum()?;
    let values: Vec<f64> = surface
        .factors
        .iter()
        .zip(&opt.real)
        .map(|(f, a)| f.value(*a))
        .collect();
    chain.say(&format!(
        "4. Optimum (desirability {:.3}): predicted {:.2} N",
        opt.desirability, opt.predicted
    ));
    for (f, v) in surface.factors.iter().zip(&values) {
        chain.say(&format!("   {} = {v:.4e}", f.name));
    }
    // The surface's factors at the optimum, without the study's seed.
    let at_optimum = Study {
        set: vec![],
        vary_seed: None,
        ..surface.study.clone()
    };
    let mut ov = chain.overrides(&surface.fixed)?;
    ov.extend(point_overrides(&at_optimum, 0, &opt.real));
    let bonds: Vec<Override> = ov
        .iter()
        .filter(|o| o.path.starts_with("materials."))
        .cloned()
        .collect();
    chain.say("   the calibrated bonds (for a materials file):");
    for o in &bonds {
        chain.say(&format!("   {o}"));
    }
    let dir = chain.out.join("4_verification");
    let load = response.measure(&chain.experiment, &ov, &dir, chain.orientations)?;
    report(chain, &load);
    Ok(Verification {
        values,
        bonds,
        load,
    })
}

fn report(chain: &Chain, load: &PodLoad) {
    let what = if load.sharp_drop {
        "critical load"
    } else {
        "highest force (not every run dropped sharply)"
    };
    let each = if load.by_orientation.is_empty() {
        String::new()
    } else {
        let each: Vec<String> = load
            .by_orientation
            .iter()
            .map(|f| format!("{f:.2}"))
            .collect();
        format!("; by orientation {}", each.join(", "))
    };
    chain.say(&format!(
        "   verification run: {what} {:.2} N (target {} N){each}",
        load.load, chain.target
    ));
}

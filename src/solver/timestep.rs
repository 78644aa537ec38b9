//! Time-step limits (docs/physics.md §4): the Rayleigh step of the smallest sphere of each
//! material, and (with bonds) the bond stability limits of the lightest bonded particle.

use crate::model::Material;
use crate::particles::Particles;

/// Default step as a fraction of the Rayleigh limit (common practice is 10–30 %).
pub const DEFAULT_RAYLEIGH_FRACTION: f64 = 0.2;

/// A time-step limit and what sets it.
#[derive(Clone, Debug, PartialEq)]
pub struct StepLimit {
    /// The largest stable step, s.
    pub step: f64,
    /// What sets it (for messages), e.g. "Rayleigh step of material 'glass', R = 1.5 mm".
    pub source: String,
}

/// The Rayleigh limit: the smallest Rayleigh step over the particles present.
pub fn rayleigh_limit(particles: &Particles, materials: &[Material]) -> Option<StepLimit> {
    let mut min_r = vec![f64::INFINITY; materials.len()];
    for (r, m) in particles.radius.iter().zip(&particles.material) {
        let slot = &mut min_r[*m as usize];
        *slot = slot.min(*r);
    }
    materials
        .iter()
        .zip(&min_r)
        .filter(|(_, r)| r.is_finite())
        .map(|(m, r)| StepLimit {
            step: m.rayleigh_step(*r),
            source: format!(
                "Rayleigh step of material '{}' at its smallest radius {:.4} mm",
                m.name,
                r * 1e3
            ),
        })
        .min_by(|a, b| a.step.total_cmp(&b.step))
}

/// The tightest of several limits.
pub fn tightest(limits: impl IntoIterator<Item = StepLimit>) -> Option<StepLimit> {
    limits.into_iter().min_by(|a, b| a.step.total_cmp(&b.step))
}

//! The bond stability limits on the time step (docs/physics.md §4): translational
//! Δt ≤ 2√(m/(kn A)) and rotational Δt ≤ 2√(Ip/(kn I)), for the lighter particle of each bond.

use super::NewBond;
use crate::model::Material;
use crate::particles::Particles;
use crate::solver::StepLimit;

/// Default step as a fraction of the single-bond limit. A sphere with z bonds (up to 12 in a
/// close packing) has a natural frequency about √(2z) times that of one bond, so its real
/// limit is ≈ 0.2 of the single-bond figure; 0.1 keeps a margin.
pub const DEFAULT_BOND_FRACTION: f64 = 0.1;

/// The tightest bond limit over `bonds`, naming the material that sets it.
pub fn bond_limit(bonds: &[NewBond], p: &Particles, materials: &[Material]) -> Option<StepLimit> {
    let mut best: Option<(f64, usize, &'static str)> = None;
    for b in bonds.iter().filter(|b| b.state == super::BondState::Intact) {
        let (i, j) = (b.i as usize, b.j as usize);
        let light = if p.mass[i] <= p.mass[j] { i } else { j };
        let (m, ip) = (p.mass[light], p.inertia[light]);
        let t = 2.0 * (m / b.section.kn_a).sqrt();
        let r = 2.0 * (ip / b.section.kn_i).sqrt();
        let (step, kind) = if t <= r {
            (t, "translational")
        } else {
            (r, "rotational")
        };
        if best.is_none_or(|(s, _, _)| step < s) {
            best = Some((step, light, kind));
        }
    }
    best.map(|(step, k, kind)| StepLimit {
        step,
        source: format!(
            "{kind} bond limit of material '{}' at radius {:.4} mm",
            materials[p.material[k] as usize].name,
            p.radius[k] * 1e3
        ),
    })
}

//! The time step of rigid pods. A rigid pod has no bonds and no inner waves to resolve, so
//! the Rayleigh limit of its spheres does not bind it: the step only has to resolve its
//! contacts, each of which lasts about a Hertz contact time.

use super::shape::RigidShape;
use crate::model::InteractionTable;

/// Fraction of the shortest Hertz contact time taken as the step: ten steps or more per
/// impact at the fastest speed expected.
pub const HERTZ_FRACTION: f64 = 0.1;

/// The duration of a Hertz impact, s: 2.868 (m*² / (R* E*² v))^(1/5) for reduced mass `m_star`
/// (kg), effective radius `r_star` (m), effective modulus `e_star` (Pa; F = 4/3 E* √R* δ^1.5)
/// and approach speed `v` (m/s).
pub fn hertz_time(m_star: f64, r_star: f64, e_star: f64, v: f64) -> f64 {
    2.868 * (m_star * m_star / (r_star * e_star * e_star * v)).powf(0.2)
}

/// The deepest overlap of a Hertz impact, m: (15 m* v² / (16 E* √R*))^(2/5), where the
/// approach energy ½ m* v² is all stored in the contact, for the same quantities as
/// [`hertz_time`].
pub fn hertz_overlap(m_star: f64, r_star: f64, e_star: f64, v: f64) -> f64 {
    (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4)
}

/// The deepest overlap, as a fraction of the member radius, that pods like `shape` reach
/// meeting each other or a wall at `speed` (m/s) head on: the whole pod's mass behind one
/// member sphere (the largest effective mass a contact can see; a pod striking one the pile
/// holds still moves the whole of its own mass), pod on pod or pod on wall, whichever is
/// deeper. A soft shell of coarse spheres reaches overlaps far beyond a tenth
/// of a radius at pouring speeds; this is what the contact law gives, not a runaway.
pub fn rigid_overlap(
    shape: &RigidShape,
    table: &InteractionTable,
    (pod, wall): (u16, u16),
    speed: f64,
) -> f64 {
    let r = shape
        .members
        .iter()
        .map(|s| s.radius)
        .fold(f64::INFINITY, f64::min);
    let (pair, with_wall) = moduli(table, (pod, wall));
    let m = shape.mass;
    let deepest = hertz_overlap(m, 0.5 * r, pair, speed).max(hertz_overlap(m, r, with_wall, speed));
    deepest / r
}

/// The step (s) for rigid pods like `shape`, of material `pod`, that meet each other and walls
/// of material `wall` at up to `speed` (m/s): [`HERTZ_FRACTION`] of the shorter contact time,
/// pod on pod (each with its smallest effective mass, see [`RigidShape::effective_mass`]) or
/// pod on wall, between spheres of the pod's smallest radius.
pub fn rigid_step(
    shape: &RigidShape,
    table: &InteractionTable,
    (pod, wall): (u16, u16),
    speed: f64,
) -> f64 {
    let (m, r) = shape
        .members
        .iter()
        .fold((f64::INFINITY, f64::INFINITY), |(m, r), s| {
            (m.min(shape.effective_mass(&s.position)), r.min(s.radius))
        });
    let (pair, with_wall) = moduli(table, (pod, wall));
    let t = hertz_time(0.5 * m, 0.5 * r, pair, speed).min(hertz_time(m, r, with_wall, speed));
    HERTZ_FRACTION * t
}

/// Effective Young's moduli E* (Pa) of pod material `pod` on itself and on `wall`.
fn moduli(table: &InteractionTable, (pod, wall): (u16, u16)) -> (f64, f64) {
    let e = |other: u16| table.pair(pod as usize, other as usize).e_star;
    (e(pod), e(wall))
}

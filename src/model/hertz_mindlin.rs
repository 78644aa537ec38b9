//! Hertz–Mindlin (no slip) contact with restitution damping and a Coulomb-limited tangential
//! spring, as EDEM and LIGGGHTS define it (docs/physics.md, "Particle contact").

use super::interaction::PairCoefficients;
use crate::simd::select;
use crate::Vec3;

/// 2√(5/6), the damping prefactor of the Hertz–Mindlin model.
const DAMPING_FACTOR: f64 = 1.825_741_858_350_553_8;

/// Geometry and kinematics of one contact, seen from particle i.
#[derive(Clone, Copy, Debug)]
pub struct ContactState {
    /// Overlap δn > 0, m.
    pub overlap: f64,
    /// Unit normal from j to i.
    pub normal: Vec3,
    /// Effective radius R*, m.
    pub r_eff: f64,
    /// Effective mass m*, kg.
    pub m_eff: f64,
    /// Relative velocity of i with respect to j at the contact point, m/s.
    pub v_rel: Vec3,
}

/// What the contact law returns.
#[derive(Clone, Copy, Debug)]
pub struct ContactForce {
    /// Total force on i (normal + tangential), N.
    pub force: Vec3,
    /// Signed normal force on i along the normal (elastic + damping), N.
    pub normal_force: f64,
    /// Normal contact stiffness Sn = 2E*√(R*δn), N/m.
    pub normal_stiffness: f64,
    /// Normal damping force on i along the normal, N (part of `normal_force`).
    pub normal_damping: f64,
}

impl ContactForce {
    /// The normal load that friction and rolling resistance act on: the total normal force
    /// where it presses, zero where the damping makes it pull, N.
    #[inline]
    pub fn compressive(&self) -> f64 {
        self.normal_force.max(0.0)
    }

    /// The non-conservative part of the force on i — everything but the elastic normal force
    /// (normal damping, and the whole tangential force: spring, damping and sliding), N.
    /// Energy tracking sums its power on the relative motion as the contact's dissipation.
    #[inline]
    pub fn non_conservative(&self, normal: &Vec3) -> Vec3 {
        self.force - normal * (self.normal_force - self.normal_damping)
    }

    /// Elastic energy of the normal overlap `overlap`, J: (8/15)E*√R* δn^{5/2} = (4/15) Sn δn².
    #[inline]
    pub fn normal_energy(&self, overlap: f64) -> f64 {
        (4.0 / 15.0) * self.normal_stiffness * overlap * overlap
    }
}

/// Evaluates the contact and updates the tangential spring `shear` (m), which is contact
/// history: it is first rotated into the current tangent plane (keeping its length), then
/// incremented by vt·Δt. The trial tangential force (spring and damping) is then held to the
/// Coulomb limit μs·max(Fn, 0), Fn the total normal force (elastic and damping): in gross
/// sliding the force lies on the limit along the trial force and the spring alone carries it
/// (it is reset to −Ft/St, so the next step starts from the limit and the damping, which has
/// no meaning while sliding, drops out); a contact whose total normal force pulls transmits no
/// friction. See docs/physics.md, "Coulomb limit".
#[inline(always)]
pub fn hertz_mindlin(
    c: &PairCoefficients,
    s: &ContactState,
    shear: &mut Vec3,
    dt: f64,
) -> ContactForce {
    let n = s.normal;
    let sqrt_rd = (s.r_eff * s.overlap).sqrt();
    let sn = 2.0 * c.e_star * sqrt_rd;
    let st = 8.0 * c.g_star * sqrt_rd;
    let vn = s.v_rel.dot(&n);
    let vt = s.v_rel - n * vn;

    let fn_elastic = (2.0 / 3.0) * sn * s.overlap;
    let fn_damping = DAMPING_FACTOR * c.beta * (sn * s.m_eff).sqrt() * vn;
    let fn_total = fn_elastic + fn_damping;

    // Carry the stored spring into the current tangent plane, keeping its magnitude. Both
    // sides of every choice are worked out and one is kept (selects, not branches), so that
    // the law runs on SIMD lanes ([`crate::solver::contact_lanes`]) with the same bits.
    let old_len2 = shear.norm_squared();
    let projected = *shear - n * shear.dot(&n);
    let new_len2 = projected.norm_squared();
    let turned = select(
        new_len2 > 0.0,
        projected * (old_len2 / new_len2).sqrt(),
        Vec3::zeros(),
    );
    *shear = select(old_len2 > 0.0, turned, *shear) + vt * dt;

    let gamma_t = DAMPING_FACTOR * c.beta * (st * s.m_eff).sqrt();
    let trial = *shear * (-st) + vt * gamma_t;
    let limit = c.friction * fn_total.max(0.0);
    let ft_len2 = trial.norm_squared();
    let sliding = ft_len2 > limit * limit;
    let on_limit = trial * (limit / ft_len2.sqrt());
    let spring_on_limit = select(st > 0.0, on_limit * (-1.0 / st), Vec3::zeros());
    let ft = select(sliding, on_limit, trial);
    *shear = select(sliding, spring_on_limit, *shear);
    ContactForce {
        force: n * fn_total + ft,
        normal_force: fn_total,
        normal_stiffness: sn,
        normal_damping: fn_damping,
    }
}

/// Elastic energy stored in a Hertz normal overlap, J: (8/15) E* √R* δ^{5/2}.
pub fn hertz_normal_energy(e_star: f64, r_eff: f64, overlap: f64) -> f64 {
    (8.0 / 15.0) * e_star * r_eff.sqrt() * overlap.powf(2.5)
}

//! The closing half kick of a velocity-Verlet step, for one particle: the loads that act on
//! every body (gravity, background damping) join the contact loads, and the velocities
//! advance by half a step. Shared by the kick pass and by the next step's boundary pass, which
//! applies a deferred closing kick just before its own opening kick (one walk over the
//! particles instead of two; the arithmetic, and so every bit, is the same).

use crate::particles::Fixity;
use crate::Vec3;

/// Loads that act on every particle's body: gravity and background damping.
#[derive(Clone, Copy, Debug)]
pub struct BodyForces {
    /// Gravity, m/s².
    pub gravity: Vec3,
    /// Background damping, 1/s.
    pub damping: f64,
    /// Half step of the closing kick, s (0: no kick).
    pub half_step: f64,
}

/// One particle's mass properties and constraints.
#[derive(Clone, Copy, Debug)]
pub struct MassProperties {
    /// Mass, kg.
    pub mass: f64,
    /// Moment of inertia, kg·m².
    pub inertia: f64,
    /// Prescribed motion.
    pub fixity: Fixity,
}

/// What a kick of `h` seconds gives a particle per unit load: h/m (s/kg) and h/I (s/(kg·m²)).
/// Worked out once where two kicks of the same length follow each other in one pass (the
/// same quotients, so the same bits, at half the divisions).
#[derive(Clone, Copy, Debug)]
pub struct KickScale {
    per_force: f64,
    per_torque: f64,
}

impl MassProperties {
    /// The scale of a kick of `h` seconds.
    #[inline(always)]
    pub fn kick_scale(&self, h: f64) -> KickScale {
        KickScale {
            per_force: h / self.mass,
            per_torque: h / self.inertia,
        }
    }

    /// Kicks the velocity `v` and angular velocity `w` by the force `f` and torque `t` over
    /// the kick whose scale is `s`, leaving prescribed motions as they are.
    #[inline(always)]
    pub fn kick(&self, s: &KickScale, f: &Vec3, t: &Vec3, v: &mut Vec3, w: &mut Vec3) {
        if !self.fixity.translation {
            *v += *f * s.per_force;
        }
        if !self.fixity.rotation {
            *w += *t * s.per_torque;
        }
    }
}

impl BodyForces {
    /// Adds gravity and damping to the force `f` and torque `t` (N, N·m) and kicks the velocity
    /// `v` and angular velocity `w` by the half step. Returns |v|², or NaN when a velocity is
    /// not finite.
    #[inline(always)]
    pub fn close(
        &self,
        b: &MassProperties,
        f: &mut Vec3,
        t: &mut Vec3,
        v: &mut Vec3,
        w: &mut Vec3,
    ) -> f64 {
        self.close_by(b, &b.kick_scale(self.half_step), f, t, v, w)
    }

    /// [`Self::close`] with the scale of its half step worked out already.
    #[inline(always)]
    pub fn close_by(
        &self,
        b: &MassProperties,
        s: &KickScale,
        f: &mut Vec3,
        t: &mut Vec3,
        v: &mut Vec3,
        w: &mut Vec3,
    ) -> f64 {
        let (m, c, h) = (b.mass, self.damping, self.half_step);
        *f += self.gravity * m;
        if c != 0.0 {
            *f -= *v * (c * m);
            *t -= *w * (c * b.inertia);
        }
        if h != 0.0 {
            b.kick(s, f, t, v, w);
        }
        // NaN and infinities propagate through the sum (finite values near f64::MAX, which
        // could overflow it, are far beyond any guard anyway). Positions need no test: a
        // finite velocity keeps a finite position finite.
        if (v.sum() + w.sum()).is_finite() {
            v.norm_squared()
        } else {
            f64::NAN
        }
    }
}

/// The larger of two squared speeds, NaN if either is NaN.
#[inline]
pub fn faster(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

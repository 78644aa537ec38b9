//! SIMD lanes: values of several bonds or contacts side by side, by component, so that a
//! loop over the lanes of branch-free arithmetic compiles to vector instructions (the build
//! uses `target-cpu=native`).

use crate::Vec3;

/// Lanes per batch (eight f64 lanes fill an AVX-512 register, two AVX2 ones).
pub const LANES: usize = 8;

/// One number per lane.
pub type Lane = [f64; LANES];

/// A vector per lane, by component.
#[derive(Clone, Copy, Default)]
pub struct Lanes3 {
    x: Lane,
    y: Lane,
    z: Lane,
}

impl Lanes3 {
    /// Lane `l`'s vector.
    #[inline(always)]
    pub fn get(&self, l: usize) -> Vec3 {
        Vec3::new(self.x[l], self.y[l], self.z[l])
    }

    /// Sets lane `l`'s vector.
    #[inline(always)]
    pub fn set(&mut self, l: usize, v: &Vec3) {
        (self.x[l], self.y[l], self.z[l]) = (v.x, v.y, v.z);
    }
}

/// Two spheres' relative position, radii and motions per lane: what the bond lanes and the
/// contact lanes both read of a pair.
#[derive(Clone, Copy, Default)]
pub struct PairLanes {
    /// Centre of j to centre of i, m.
    pub d: Lanes3,
    radius_i: Lane,
    radius_j: Lane,
    vel_i: Lanes3,
    vel_j: Lanes3,
    omega_i: Lanes3,
    omega_j: Lanes3,
}

impl PairLanes {
    /// Sets lane `l`: centre offset `d` (m), radii (m), velocities (m/s) and angular
    /// velocities (rad/s) of i and j.
    #[inline(always)]
    pub fn set(
        &mut self,
        l: usize,
        d: &Vec3,
        radius: (f64, f64),
        velocity: (&Vec3, &Vec3),
        omega: (&Vec3, &Vec3),
    ) {
        self.d.set(l, d);
        (self.radius_i[l], self.radius_j[l]) = radius;
        self.vel_i.set(l, velocity.0);
        self.vel_j.set(l, velocity.1);
        self.omega_i.set(l, omega.0);
        self.omega_j.set(l, omega.1);
    }

    /// Lane `l`'s radii of i and j, m.
    #[inline(always)]
    pub fn radius(&self, l: usize) -> (f64, f64) {
        (self.radius_i[l], self.radius_j[l])
    }

    /// Lane `l`'s velocities of i and j, m/s.
    #[inline(always)]
    pub fn velocity(&self, l: usize) -> (Vec3, Vec3) {
        (self.vel_i.get(l), self.vel_j.get(l))
    }

    /// Lane `l`'s angular velocities of i and j, rad/s.
    #[inline(always)]
    pub fn omega(&self, l: usize) -> (Vec3, Vec3) {
        (self.omega_i.get(l), self.omega_j.get(l))
    }

    /// Copies lane `from` into lane `to`.
    #[inline(always)]
    pub fn copy_lane(&mut self, from: usize, to: usize) {
        let (d, radius, velocity, omega) = (
            self.d.get(from),
            self.radius(from),
            self.velocity(from),
            self.omega(from),
        );
        let v = (&velocity.0, &velocity.1);
        let w = (&omega.0, &omega.1);
        self.set(to, &d, radius, v, w);
    }
}

/// `a` where `keep_a`, else `b`: both are already worked out (a select on SIMD lanes).
#[inline(always)]
pub fn select(keep_a: bool, a: Vec3, b: Vec3) -> Vec3 {
    if keep_a {
        a
    } else {
        b
    }
}

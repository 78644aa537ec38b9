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

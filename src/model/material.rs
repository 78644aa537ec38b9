//! Materials: the bulk properties EDEM asks for (density, shear modulus, Poisson ratio).

use crate::field_check::{positive, within, Checked, Interval};
use serde::{Deserialize, Serialize};

/// A material as EDEM defines it. Steel is a material too.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name that interactions, particle sets and parts refer to.
    pub name: String,
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Shear modulus G, Pa.
    pub shear_modulus: f64,
    /// Poisson ratio ν, dimensionless, in (-1, 0.5).
    pub poisson: f64,
}

impl Material {
    /// Young's modulus E = 2G(1 + ν), Pa.
    pub fn young(&self) -> f64 {
        2.0 * self.shear_modulus * (1.0 + self.poisson)
    }

    /// Rayleigh time step for a sphere of radius `radius` (m) of this material, s:
    /// Δt_R = πR √(ρ/G) / (0.1631ν + 0.8766).
    pub fn rayleigh_step(&self, radius: f64) -> f64 {
        std::f64::consts::PI * radius * (self.density / self.shear_modulus).sqrt()
            / (0.1631 * self.poisson + 0.8766)
    }

    /// Checks the values a user gave.
    pub fn validate(&self) -> Checked {
        positive("density", self.density)?;
        positive("shear_modulus", self.shear_modulus)?;
        within("poisson", self.poisson, Interval::Open(-1.0, 0.5))
    }
}

//! Materials: the bulk properties EDEM asks for (density, shear modulus, Poisson ratio).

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

    /// Checks the values a user gave; returns the offending field and the reason.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(("density", format!("must be positive, got {}", self.density)));
        }
        if !(self.shear_modulus.is_finite() && self.shear_modulus > 0.0) {
            return Err((
                "shear_modulus",
                format!("must be positive, got {}", self.shear_modulus),
            ));
        }
        if !(self.poisson.is_finite() && self.poisson > -1.0 && self.poisson < 0.5) {
            return Err((
                "poisson",
                format!("must lie in (-1, 0.5), got {}", self.poisson),
            ));
        }
        Ok(())
    }
}

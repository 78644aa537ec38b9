//! Coarse-graining: how bond stiffness, bond strength and density change with the shell
//! sphere radius so that a coarser pod keeps the critical load (and stiffness and mass) of the
//! reference pod (0.2 mm shell spheres, the paper's resolution).
//!
//! The shell is a thin plate loaded by the plates (or a drum's bars) at a few points. A
//! bonded lattice of spheres of radius r whose centres fill a band of depths w wide is, on
//! average over the lattice's orientations, a layer of thickness w (it holds the spheres of a
//! solid layer w thick at the packing's density), of modulus E ≈ c·kn·2r and strength
//! σ ≈ c'·σc (c, c' fixed by the packing and λ). A point-loaded thin shell of thickness w has
//! a stiffness ∝ E w² and a first-failure load ∝ σ w² (Reissner; bending near the load). The
//! band is t_m − 2r with t_m = max(t, κ r) (a coarse shell is modelled thicker, inwards, at
//! least κ = 5 radii by default: the reference's own t / r₀, so a coarse shell keeps the
//! reference's cross-section in radii; [`super::ShellParams::min_thickness_radii`]), and
//! w₀ = t − 2r₀ at the reference (for κ ≤ t / r₀). With the defaults w = 3r and the factors
//! below are (r₀/r)³ and (r₀/r)². Keeping E w² and σ w² gives:
//!
//! - kn, kt (shell–shell) × (r₀ / r) · (w₀ / w)²;
//! - σc, τc (shell–shell) × (w₀ / w)²;
//! - kn, kt (kernel–kernel) × (r_k₀ / r_k) (a solid body: keep E, strength unchanged);
//! - shell and kernel densities × (reference mass / coarse mass) of their spheres, so the pod
//!   weighs what the reference pod weighs (the kernels' optionally: see
//!   [`CoarseGraining::match_kernel_mass`]).
//!
//! - with [`CoarseGraining::keep_rolling_torque`], rolling friction coefficients × R*₀ / R*,
//!   the effective radii of the pair at the reference and at this resolution (r₀/r on shell
//!   pairs and shell–wall, r_k₀/r_k on kernel pairs and kernel–wall): the rolling torque's
//!   limit is μr·R*·Fn, its lever the sphere's radius, so a coarse sphere with the reference's
//!   coefficient resists rolling r/r₀ times harder than the reference's spheres did under the
//!   same force. A pod rolling on its spheres then meets the reference pod's resistance.
//!
//! At the reference radii every factor is 1. A sheet shell ([`super::ShellForm::Sheet`]) has no
//! band: its shell bonds are left as given (calibrated at the sheet's own resolution) and only
//! the densities are set.
//!
//! How closely the rule keeps the critical load across resolutions is measured by
//! `cargo run --release --example coarse_graining -- --orientations 16`; the figures, and the
//! earlier forms of the band that kept too few layers, are in docs/calibration.md (pods).

use super::shell::{ShellForm, ShellLayer};
use super::template::PodTemplate;
use super::{PodError, PodParams};
use crate::particles::Layer;
use serde::{Deserialize, Serialize};

/// Reference shell sphere radius (the paper's), m.
pub const REFERENCE_SHELL_RADIUS: f64 = 0.2e-3;

/// The reference resolution the rule keeps a coarse pod equivalent to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CoarseGraining {
    /// Apply the rule (off: use the material file's values as they are).
    pub enabled: bool,
    /// Reference shell sphere radius r₀, m.
    pub reference_shell_radius: f64,
    /// Reference kernel sphere radius r_k₀, m.
    pub reference_kernel_radius: f64,
    /// Scale the kernel density so the kernels weigh what the reference kernels weigh (true),
    /// or keep the material's density (false). A coarse shell is modelled thicker inwards, so
    /// its kernels are smaller: at 0.8 mm shell spheres matching the mass makes kernel spheres
    /// 15 times denser than the material, and at machine impact speeds such heavy, soft spheres
    /// punch through the shell (Hertz overlap grows as density^0.4). Machine runs keep the
    /// material density and report the lighter pod.
    pub match_kernel_mass: bool,
    /// Scale rolling friction coefficients by R*₀ / R* so a coarse sphere's rolling torque per
    /// unit normal force is the reference sphere's (see the module's notes). Off by default:
    /// the sheller and the compression test keep the material file's coefficients.
    pub keep_rolling_torque: bool,
}

impl Default for CoarseGraining {
    fn default() -> Self {
        CoarseGraining {
            enabled: true,
            reference_shell_radius: REFERENCE_SHELL_RADIUS,
            reference_kernel_radius: super::kernel::DEFAULT_KERNEL_SPHERE_RADIUS,
            match_kernel_mass: true,
            keep_rolling_torque: false,
        }
    }
}

/// Multipliers the rule gives for one pod resolution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScaleFactors {
    /// Shell–shell kn and kt.
    pub shell_stiffness: f64,
    /// Shell–shell σc and τc.
    pub shell_strength: f64,
    /// Kernel–kernel kn and kt.
    pub kernel_stiffness: f64,
    /// Shell density.
    pub shell_density: f64,
    /// Kernel density.
    pub kernel_density: f64,
    /// Rolling friction coefficients of shell pairs and shell–wall (R*₀/R*).
    #[serde(default = "one")]
    pub shell_rolling: f64,
    /// Rolling friction coefficients of kernel pairs and kernel–wall.
    #[serde(default = "one")]
    pub kernel_rolling: f64,
    /// Rolling friction coefficient of shell–kernel contacts.
    #[serde(default = "one")]
    pub shell_kernel_rolling: f64,
}

/// The default of a factor added after files were written with the others: no change.
fn one() -> f64 {
    1.0
}

impl ScaleFactors {
    /// No change.
    pub const IDENTITY: ScaleFactors = ScaleFactors {
        shell_stiffness: 1.0,
        shell_strength: 1.0,
        kernel_stiffness: 1.0,
        shell_density: 1.0,
        kernel_density: 1.0,
        shell_rolling: 1.0,
        kernel_rolling: 1.0,
        shell_kernel_rolling: 1.0,
    };
}

fn masses(t: &PodTemplate) -> (f64, f64) {
    let vol = |layer: Layer| -> f64 {
        t.spheres
            .iter()
            .filter(|s| s.layer == layer)
            .map(|s| s.radius.powi(3))
            .sum()
    };
    (vol(Layer::Shell), vol(Layer::Kernel))
}

impl CoarseGraining {
    /// The factors for a pod built with `params` (whose template is `template`): builds the
    /// reference template of the template's size to match the masses.
    pub fn factors(
        &self,
        params: &PodParams,
        template: &PodTemplate,
        seed: u64,
    ) -> Result<ScaleFactors, PodError> {
        if !self.enabled {
            return Ok(ScaleFactors::IDENTITY);
        }
        let r = params.shell.sphere_radius;
        let rk = params.kernels.sphere_radius;
        let at_reference = (r - self.reference_shell_radius).abs() < 1e-12
            && (rk - self.reference_kernel_radius).abs() < 1e-12;
        // The reference of the template's own size: a factory's first pod is a drawn size,
        // not the nominal one of `params`.
        let mut reference = params.sized(&template.dims);
        reference.shell.form = ShellForm::Lattice;
        reference.shell.sphere_radius = self.reference_shell_radius;
        reference.kernels.sphere_radius = self.reference_kernel_radius;
        let (ref_shell, ref_kernel) = if at_reference {
            masses(template)
        } else {
            masses(&PodTemplate::build(&reference, seed)?)
        };
        let (shell, kernel) = masses(template);
        let band = |layer: &ShellLayer| layer.centre_depths.1 - layer.centre_depths.0;
        let (shell_stiffness, shell_strength) = match template.shell.form {
            ShellForm::Lattice => {
                let thin =
                    (band(&ShellLayer::new(&reference.shell)?) / band(&template.shell)).powi(2);
                (self.reference_shell_radius / r * thin, thin)
            }
            // A sheet has no band to scale by: its bonds are calibrated at its resolution.
            ShellForm::Sheet => (1.0, 1.0),
        };
        // Effective radius of two spheres (a wall: the sphere's own radius).
        let star = |a: f64, b: f64| a * b / (a + b);
        let (r0, rk0) = (self.reference_shell_radius, self.reference_kernel_radius);
        let rolling = |reference: f64, coarse: f64| match self.keep_rolling_torque {
            true => reference / coarse,
            false => 1.0,
        };
        Ok(ScaleFactors {
            shell_rolling: rolling(r0, r),
            kernel_rolling: rolling(rk0, rk),
            shell_kernel_rolling: rolling(star(r0, rk0), star(r, rk)),
            shell_stiffness,
            shell_strength,
            kernel_stiffness: self.reference_kernel_radius / rk,
            shell_density: ref_shell / shell,
            kernel_density: if kernel > 0.0 && self.match_kernel_mass {
                ref_kernel / kernel
            } else {
                1.0
            },
        })
    }
}

impl ScaleFactors {
    /// Applies the factors to the shell and kernel materials and their bonds in `set`.
    pub fn apply(&self, set: &mut crate::scenario::MaterialSet, shell: &str, kernel: &str) {
        for m in &mut set.materials {
            if m.name == shell {
                m.density *= self.shell_density;
            } else if m.name == kernel {
                m.density *= self.kernel_density;
            }
        }
        for it in &mut set.interactions {
            let (a, b) = (&it.materials.0, &it.materials.1);
            let (shells, kernels) = (
                (a == shell) as u8 + (b == shell) as u8,
                (a == kernel) as u8 + (b == kernel) as u8,
            );
            it.rolling_friction *= match (shells, kernels) {
                (1, 1) => self.shell_kernel_rolling,
                (_, 0) if shells > 0 => self.shell_rolling,
                (0, _) if kernels > 0 => self.kernel_rolling,
                _ => 1.0,
            };
            let Some(bond) = it.bond.as_mut() else {
                continue;
            };
            if a == shell && b == shell {
                bond.normal_stiffness *= self.shell_stiffness;
                bond.shear_stiffness *= self.shell_stiffness;
                bond.normal_strength *= self.shell_strength;
                bond.shear_strength *= self.shell_strength;
            } else if a == kernel && b == kernel {
                bond.normal_stiffness *= self.kernel_stiffness;
                bond.shear_stiffness *= self.kernel_stiffness;
            }
        }
    }
}

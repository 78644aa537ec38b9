//! The layered peanut pod: geometry of one pod as spheres and bonds (a template), with no
//! dependence on the solver.
//!
//! Paper sections 2.1 and 2.2.3, Figures 1 and 3; docs/physics.md §3 and §5. One concept per file:
//!
//! - [`shape`]: the analytic two-lobed outer surface ([`PodShape`]), exact extents L × W × T;
//!   [`nearest`]: the exact nearest of its coarse surface samples;
//! - [`surface`]: the [`PodSurface`] trait the builders use, so a mesh (STL) surface can
//!   replace the analytic one;
//! - [`size`]: pod dimensions and their distribution over a batch;
//! - [`shell`]: the shell by particle replacement (a lattice clipped to the shell layer);
//! - [`sheet`]: the shell as one sheet of spheres on the outer surface (coarse spheres);
//! - [`kernel`]: the kernels, ellipsoids fitted into the lobes with a gap, filled by a seeded
//!   packing;
//! - [`template`]: spheres + layered bonds (shell–shell with a weaker suture, kernel–kernel
//!   within a kernel, no shell–kernel), summary, instancing;
//! - [`error`]: what can go wrong, naming the field.
//!
//! ```
//! use arachis::pod::{PodParams, PodTemplate};
//! let template = PodTemplate::build(&PodParams::default(), 7).unwrap();
//! let s = template.summary();
//! assert!(s.shell_spheres > 1000 && s.kernel_spheres.len() == 2);
//! ```

pub mod coarse_graining;
pub mod ellipsoid;
pub mod error;
pub mod factory;
pub mod kernel;
pub mod lattice;
pub mod nearest;
pub mod shape;
pub mod sheet;
pub mod shell;
pub mod size;
pub mod space_order;
pub mod step;
pub mod surface;
pub mod template;

pub use coarse_graining::{CoarseGraining, ScaleFactors};
pub use ellipsoid::Ellipsoid;
pub use error::PodError;
pub use factory::{FedPod, FeedSpec, PodFactory};
pub use kernel::{KernelBody, KernelParams};
pub use shape::{PodShape, ShapeParams};
pub use shell::{ShellForm, ShellLayer, ShellParams};
pub use size::{NormalDim, PodDims, SizeDistribution};
pub use step::{pod_critical_step, pod_step};
pub use surface::{Aabb, PodSurface};
pub use template::{PodSummary, PodTemplate, TemplateBond, TemplateSphere};

use serde::{Deserialize, Serialize};

/// Everything a pod template is built from. Every field has a default (the paper's values
/// where it gives them, documented assumptions otherwise); in a RON file any subset may be
/// given, e.g. `(shell: (sphere_radius: 0.0004))`. Unknown fields are refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PodParams {
    /// The outer surface.
    pub shape: ShapeParams,
    /// The shell.
    pub shell: ShellParams,
    /// The kernels.
    pub kernels: KernelParams,
}

impl PodParams {
    /// The same parameters for a pod of outer extents `dims` (a drawn size).
    pub fn sized(&self, dims: &PodDims) -> PodParams {
        let mut p = *self;
        p.shape.length = dims.length;
        p.shape.width = dims.width;
        p.shape.thickness = dims.thickness;
        p
    }

    /// Checks every field and the consistency of shape and shell (the analytic pod).
    pub fn validate(&self) -> Result<(), PodError> {
        self.shape.validate()?;
        self.shell.validate()?;
        self.kernels.validate()?;
        let layer = ShellLayer::new(&self.shell)?;
        let half_min = 0.5 * self.shape.width.min(self.shape.thickness);
        if layer.model_thickness >= half_min {
            return Err(PodError::ShellFillsPod {
                thickness_mm: layer.model_thickness * 1e3,
                half_min_mm: half_min * 1e3,
            });
        }
        Ok(())
    }

    /// How many spheres a pod of outer size `dims` will hold, from the sizes alone (nothing
    /// is built): the pod's bounding box less the cavity's box, filled with shell spheres, and
    /// the cavity's box filled with kernel spheres, each at the FCC density √2/(2r)³; an upper
    /// bound of the template's count.
    pub fn sphere_estimate(&self, dims: &PodDims) -> f64 {
        let t = ShellLayer::new(&self.shell).map_or(self.shell.thickness, |l| l.model_thickness);
        let outer = dims.length * dims.width * dims.thickness;
        let cavity = [dims.length, dims.width, dims.thickness]
            .iter()
            .map(|d| (d - 2.0 * t).max(0.0))
            .product::<f64>();
        let per_volume = |r: f64| std::f64::consts::SQRT_2 / (2.0 * r).powi(3);
        (outer - cavity) * per_volume(self.shell.sphere_radius)
            + cavity * per_volume(self.kernels.sphere_radius)
    }
}

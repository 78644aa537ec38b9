//! A rigid pod's shape: which of a template's spheres it keeps, and the mass, centre of mass
//! and principal moments of the whole pod.

use crate::particles::Layer;
use crate::pod::{PodSurface, PodTemplate, TemplateSphere};
use crate::Vec3;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// A shell sphere is an outer sphere when its centre lies at most this many radii below the
/// outer surface: 1 + 2√(2/3). Centres lie at least one radius deep, and the shell's lattice
/// (FCC, neighbours 2r apart) is cut by the surface at any angle; where its densest planes,
/// 2√(2/3)·r apart, run parallel to the surface, the outermost plane can lie up to one plane
/// spacing deeper than one radius, and its spheres are still the first thing a body meets.
pub const OUTER_DEPTH_RADII: f64 = 2.632_993_161_855_452;

/// The template spheres (indices) a rigid pod keeps: the shell spheres whose centres lie at most
/// [`OUTER_DEPTH_RADII`] radii below `surface`, the pod's outer surface in the template frame.
/// Nothing else can touch another body while the pod is whole.
pub fn outer_spheres(template: &PodTemplate, surface: &(impl PodSurface + ?Sized)) -> Vec<u32> {
    template
        .spheres
        .iter()
        .enumerate()
        .filter(|(_, s)| {
            s.layer == Layer::Shell
                && -surface.outer_distance(&s.position) <= OUTER_DEPTH_RADII * s.radius
        })
        .map(|(i, _)| i as u32)
        .collect()
}

/// A pod as one rigid body: every sphere of its template counts in its mass and inertia, the
/// outer ones are its surface.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigidShape {
    /// The surface spheres, centres in the principal frame (origin at the centre of mass), m.
    pub members: Vec<TemplateSphere>,
    /// Mass of the whole pod, kg.
    pub mass: f64,
    /// Principal moments of inertia about the centre of mass, kg·m², in the order of the
    /// principal frame's axes.
    pub inertia: Vec3,
    /// Centre of mass in the template frame, m.
    pub centre: Vec3,
    /// Rotation from the principal frame to the template frame.
    pub frame: UnitQuaternion<f64>,
}

impl RigidShape {
    /// The rigid body of `template` with the spheres `outer` (indices, see [`outer_spheres`]) as
    /// its surface, at the densities given (kg/m³; the run's materials, which coarse graining
    /// may have changed from the template's).
    pub fn new(
        template: &PodTemplate,
        outer: &[u32],
        shell_density: f64,
        kernel_density: f64,
    ) -> Self {
        let mass_of = |i: usize| template.sphere_mass_at(i, shell_density, kernel_density);
        let mass = template.mass_at(shell_density, kernel_density);
        let centre = template
            .spheres
            .iter()
            .enumerate()
            .map(|(i, s)| s.position * mass_of(i))
            .sum::<Vec3>()
            / mass;
        let tensor = template
            .spheres
            .iter()
            .enumerate()
            .map(|(i, s)| sphere_inertia(mass_of(i), s.radius, &(s.position - centre)))
            .sum::<Matrix3<f64>>();
        let (inertia, frame) = principal_axes(&tensor);
        let to_principal = frame.inverse();
        let members = outer
            .iter()
            .map(|&i| {
                let s = template.spheres[i as usize];
                TemplateSphere {
                    position: to_principal * (s.position - centre),
                    ..s
                }
            })
            .collect();
        RigidShape {
            members,
            mass,
            inertia,
            centre,
            frame,
        }
    }

    /// Smallest principal moment, kg·m².
    pub fn smallest_moment(&self) -> f64 {
        self.inertia.min()
    }

    /// The mass a point load at `offset` (m from the centre of mass) meets when it pushes
    /// along the worst direction: 1/(1/M + |d|²/I_min), kg. Member spheres carry it into the
    /// contact laws (damping) and the step check.
    pub fn effective_mass(&self, offset: &Vec3) -> f64 {
        1.0 / (1.0 / self.mass + offset.norm_squared() / self.smallest_moment())
    }
}

/// The inertia tensor of a solid sphere of mass `m` (kg) and radius `r` (m) about a point at
/// `-d` from its centre (`d`, m: the centre's offset): 2/5 m r² I + m (|d|² I − d dᵀ).
pub fn sphere_inertia(m: f64, r: f64, d: &Vec3) -> Matrix3<f64> {
    Matrix3::identity() * (0.4 * m * r * r + m * d.norm_squared()) - d * d.transpose() * m
}

/// The principal moments (kg·m²) of a symmetric inertia tensor and the rotation whose columns
/// are the principal axes (a proper rotation: its determinant is +1).
pub fn principal_axes(tensor: &Matrix3<f64>) -> (Vec3, UnitQuaternion<f64>) {
    let eig = tensor.symmetric_eigen();
    let mut axes = eig.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    let rotation = Rotation3::from_matrix_unchecked(axes);
    (
        eig.eigenvalues,
        UnitQuaternion::from_rotation_matrix(&rotation),
    )
}

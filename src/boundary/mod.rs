//! Boundaries: everything particles touch that is not a particle — analytic walls, and
//! machine parts (triangle meshes on rapier bodies, placed by [`crate::machine`]). Each
//! boundary is a body whose reaction force and torque are summed every step.

mod clearance;
pub mod contacts;
mod screen;

use crate::geometry::MeshSurface;
use crate::walls::HalfSpace;
use crate::Vec3;
use serde::{Deserialize, Serialize};

pub use clearance::{ClearanceView, MeshClearance};
pub use contacts::{BoundaryContact, BoundaryContacts};

/// A point where a particle of radius R touches a boundary surface.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceContact {
    /// Closest point on the surface, m.
    pub point: Vec3,
    /// Unit normal from the surface towards the particle centre.
    pub normal: Vec3,
    /// Overlap R − distance, m (> 0).
    pub overlap: f64,
}

/// The surface of a boundary body.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Surface {
    /// One or more half-spaces (a plane, or the six faces of a box).
    Planes(Vec<HalfSpace>),
    /// A triangle mesh at a pose (a machine part; the machine moves it).
    Mesh(Box<MeshSurface>),
}

impl Surface {
    /// `true` for a mesh that particles touch from one side only.
    pub fn one_sided(&self) -> bool {
        matches!(self, Surface::Mesh(m) if m.side() != crate::geometry::Side::Both)
    }

    /// Calls `f` with every contact of a sphere at `x` with radius `r`.
    #[inline]
    pub fn for_each_contact(&self, x: &Vec3, r: f64, mut f: impl FnMut(SurfaceContact)) {
        match self {
            Surface::Planes(planes) => {
                for p in planes {
                    let d = p.distance(x);
                    let overlap = r - d;
                    if overlap > 0.0 {
                        f(SurfaceContact {
                            point: x - p.normal * d,
                            normal: p.normal,
                            overlap,
                        });
                    }
                }
            }
            Surface::Mesh(mesh) => mesh.for_each_contact(x, r, |c| {
                f(SurfaceContact {
                    point: c.point,
                    normal: c.normal,
                    overlap: c.overlap,
                })
            }),
        }
    }
}

/// A boundary body: a surface with a material and a rigid motion.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Body {
    /// Name used in outputs.
    pub name: String,
    /// Material index.
    pub material: u16,
    /// The surface, in world coordinates.
    pub surface: Surface,
    /// Point about which the reaction torque is reported, m.
    pub reference: Vec3,
    /// Linear velocity of the reference point, m/s.
    pub velocity: Vec3,
    /// Angular velocity, rad/s.
    pub omega: Vec3,
}

impl Body {
    /// Velocity of the body's material point at `p`, m/s.
    #[inline]
    pub fn velocity_at(&self, p: &Vec3) -> Vec3 {
        self.velocity + self.omega.cross(&(p - self.reference))
    }

    /// Moves the body rigidly over `dt` with its current velocity (analytic walls only).
    pub fn advance(&mut self, dt: f64) {
        // Machine parts (meshes) are placed by their machine.
        if self.velocity == Vec3::zeros() || matches!(self.surface, Surface::Mesh(_)) {
            return;
        }
        let shift = self.velocity * dt;
        self.reference += shift;
        match &mut self.surface {
            Surface::Planes(planes) => {
                for p in planes {
                    p.point += shift;
                }
            }
            Surface::Mesh(_) => {}
        }
    }
}

/// Reaction on a body from the particles, summed over its contacts this step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BodyLoad {
    /// Force on the body, N.
    pub force: Vec3,
    /// Torque on the body about its reference point, N·m.
    pub torque: Vec3,
    /// Number of particle contacts.
    pub contacts: usize,
    /// Energy tracking: Σ (F_nc · v_wall + τ_roll · ω_body) Δt over this body's contacts, with
    /// F_nc the non-conservative part of each contact force on the particle, J (see
    /// [`Simulation::dissipated_energy`](crate::solver::Simulation::dissipated_energy)).
    pub wall_work: f64,
    /// Energy tracking: elastic energy of this body's contacts' normal overlaps, J.
    pub elastic: f64,
}

impl BodyLoad {
    /// Adds another load.
    pub fn add(&mut self, o: &BodyLoad) {
        self.force += o.force;
        self.torque += o.torque;
        self.contacts += o.contacts;
        self.wall_work += o.wall_work;
        self.elastic += o.elastic;
    }
}

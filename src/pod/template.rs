//! The pod template: spheres and bonds in the pod frame, built once, instantiated many times.
//!
//! # Bonds (layered bonding, docs/physics.md §3)
//! - **Shell–shell**: every pair of shell spheres with |xᵢ − xⱼ| ≤ (rᵢ + rⱼ)(1 + tol),
//!   tol = `shell.contact_tolerance` — the touching lattice neighbours (a sheet:
//!   [`SHEET_BOND_REACH`], its first ring of neighbours).
//! - **Suture**: the shell–shell bonds whose two spheres lie on opposite sides of the suture
//!   plane ([`PodSurface::suture_plane`], y = 0 for the analytic pod; a sphere on the plane
//!   counts as the +normal side). Their `strength_factor` is `shell.suture_strength`; every
//!   other bond has 1. The suture bonds are a complete cut between the two halves (valves).
//! - **Kernel–kernel**, within one kernel only: surface gap ≤ `kernels.bond_gap`·min(rᵢ, rⱼ)
//!   (EDEM's contact radius; see [`kernel`](super::kernel)).
//! - **No shell–kernel bonds**, none between different kernels.
//!
//! Neighbours are found with a cell grid per part (cells one bond distance wide).
//!
//! # Instances
//! [`PodTemplate::instance`] maps the pod frame to the world: **scale each axis, then rotate,
//! then translate**. Only positions are scaled; radii stay, so a scale ≠ 1 opens gaps
//! (scale > 1) or overlaps (scale < 1) of up to |1 − s|·(rᵢ + rⱼ) between bonded spheres.
//! Bonds are therefore always taken from the template, never recomputed from the scaled
//! positions; bond forces start from zero at creation (docs/physics.md §3) so a gap does not matter,
//! but overlaps do add contact forces at creation. With the default size distribution the
//! per-axis scales reach ±15 % (2.5σ of the width), i.e. bonded neighbours overlapping by up to
//! 15 % of their distance — far more than a Hertz contact should start with. Building a
//! template takes a fraction of a second, so a pod factory should build one template per drawn
//! size (set `shape.length/width/thickness` to the draw) and keep scaling to changes of a
//! percent or so.

use crate::union_find::UnionFind;
use nalgebra::UnitQuaternion;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};
use std::fmt;

use super::ellipsoid::Ellipsoid;
use super::error::PodError;
use super::kernel::{fill_kernel, fit_kernels};
use super::shape::PodShape;
use super::sheet::SHEET_BOND_REACH;
use super::shell::{ShellForm, ShellLayer};
use super::size::PodDims;
use super::space_order::morton_order;
use super::surface::{Aabb, PodSurface};
use super::PodParams;
use crate::particles::Layer;
use crate::Vec3;

/// One sphere of a pod.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TemplateSphere {
    /// Centre, m: pod frame in a template (origin at the pod's centre), world frame in an
    /// instance.
    pub position: Vec3,
    /// Radius, m.
    pub radius: f64,
    /// [`Layer::Shell`] or [`Layer::Kernel`] (never `Free`).
    pub layer: Layer,
    /// 0 for the shell, 1, 2, … for the kernels.
    pub part: u8,
}

/// One bond between two spheres of a template (indices into `spheres`, i < j).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TemplateBond {
    /// First sphere.
    pub i: u32,
    /// Second sphere (> i).
    pub j: u32,
    /// Multiplier of the bond's critical stresses (suture: `shell.suture_strength`, else 1).
    pub strength_factor: f64,
    /// `true` for a shell bond crossing the suture plane.
    pub suture: bool,
}

/// A pod built from spheres and bonds, in the pod frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PodTemplate {
    /// Shell spheres first, then kernel 1, kernel 2, …; each part's in Morton order.
    pub spheres: Vec<TemplateSphere>,
    /// Bonds sorted by (i, j).
    pub bonds: Vec<TemplateBond>,
    /// The extents of the outer surface it was built in, m.
    pub dims: PodDims,
    /// The shell layer as modelled.
    pub shell: ShellLayer,
    /// The fitted kernel bodies (kernel n is `kernels[n − 1]`).
    pub kernels: Vec<Ellipsoid>,
    /// The suture plane: a point and the unit normal, m.
    pub suture_plane: (Vec3, Vec3),
    /// Shell density, kg/m³.
    pub shell_density: f64,
    /// Kernel density, kg/m³.
    pub kernel_density: f64,
    /// The seed it was built with.
    pub seed: u64,
}

/// Counts and totals of a template.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PodSummary {
    /// Number of shell spheres.
    pub shell_spheres: usize,
    /// Number of spheres of each kernel.
    pub kernel_spheres: Vec<usize>,
    /// Shell–shell bonds, suture included.
    pub shell_bonds: usize,
    /// Suture bonds (a subset of the shell bonds).
    pub suture_bonds: usize,
    /// Kernel–kernel bonds of each kernel.
    pub kernel_bonds: Vec<usize>,
    /// Mass of the shell spheres, kg.
    pub shell_mass: f64,
    /// Mass of the kernel spheres, kg.
    pub kernel_mass: f64,
    /// Total mass, kg.
    pub mass: f64,
    /// Total volume of the spheres, m³.
    pub solid_volume: f64,
    /// Centre of mass in the pod frame, m.
    pub centre_of_mass: Vec3,
    /// Bounding box of the spheres (radii included), m.
    pub bounds: Aabb,
    /// Modelled shell thickness, m.
    pub model_shell_thickness: f64,
}

impl PodSummary {
    /// Number of spheres.
    pub fn spheres(&self) -> usize {
        self.shell_spheres + self.kernel_spheres.iter().sum::<usize>()
    }

    /// Number of bonds.
    pub fn bonds(&self) -> usize {
        self.shell_bonds + self.kernel_bonds.iter().sum::<usize>()
    }
}

impl fmt::Display for PodSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = self.bounds.extents() * 1e3;
        writeln!(
            f,
            "spheres {} (shell {}, kernels {:?}); bonds {} (shell {} incl. suture {}, kernels {:?})",
            self.spheres(),
            self.shell_spheres,
            self.kernel_spheres,
            self.bonds(),
            self.shell_bonds,
            self.suture_bonds,
            self.kernel_bonds
        )?;
        write!(
            f,
            "mass {:.4} g (shell {:.4}, kernels {:.4}); solid volume {:.1} mm³; envelope \
             {:.3} × {:.3} × {:.3} mm; shell modelled {:.3} mm thick",
            self.mass * 1e3,
            self.shell_mass * 1e3,
            self.kernel_mass * 1e3,
            self.solid_volume * 1e9,
            e.x,
            e.y,
            e.z,
            self.model_shell_thickness * 1e3
        )
    }
}

impl PodTemplate {
    /// Builds the template of the analytic pod described by `params`; `seed` drives the kernel
    /// packings. Same parameters and seed give the same template, bit for bit.
    pub fn build(params: &PodParams, seed: u64) -> Result<PodTemplate, PodError> {
        params.validate()?;
        let shape = PodShape::new(&params.shape)?;
        Self::build_with_surface(&shape, params, seed)
    }

    /// Builds the template for another outer surface (e.g. one read from a mesh); `params.shape`
    /// is not used.
    pub fn build_with_surface(
        surface: &(impl PodSurface + ?Sized),
        params: &PodParams,
        seed: u64,
    ) -> Result<PodTemplate, PodError> {
        params.shell.validate()?;
        params.kernels.validate()?;
        let layer = ShellLayer::new(&params.shell)?;
        let ext = surface.bounds().extents();
        let half_min = 0.5 * ext.y.min(ext.z);
        if layer.model_thickness >= half_min {
            return Err(PodError::ShellFillsPod {
                thickness_mm: layer.model_thickness * 1e3,
                half_min_mm: half_min * 1e3,
            });
        }
        let kernels = fit_kernels(surface, &layer, &params.kernels)?;

        let mut spheres: Vec<TemplateSphere> = layer
            .sphere_centres(surface, params.shell.lattice_orientation())
            .into_iter()
            .map(|position| TemplateSphere {
                position,
                radius: layer.sphere_radius,
                layer: Layer::Shell,
                part: 0,
            })
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for (k, kernel) in kernels.iter().enumerate() {
            let part = (k + 1) as u8;
            let centres = fill_kernel(surface, &layer, &params.kernels, kernel, &mut rng);
            if centres.is_empty() {
                return Err(PodError::KernelDoesNotFit {
                    kernel: part,
                    gap_mm: params.kernels.gap * 1e3,
                    reason: "no kernel sphere fits its room".to_string(),
                });
            }
            spheres.extend(centres.into_iter().map(|position| TemplateSphere {
                position,
                radius: params.kernels.sphere_radius,
                layer: Layer::Kernel,
                part,
            }));
        }

        let spheres = in_space_order(spheres);
        let suture_plane = surface.suture_plane();
        let bonds = build_bonds(&spheres, params, suture_plane);
        let template = PodTemplate {
            spheres,
            bonds,
            dims: PodDims {
                length: ext.x,
                width: ext.y,
                thickness: ext.z,
            },
            shell: layer,
            kernels: kernels.iter().map(|k| k.body).collect(),
            suture_plane,
            shell_density: params.shell.density,
            kernel_density: params.kernels.density,
            seed,
        };
        template.check_connected()?;
        Ok(template)
    }

    /// Number of parts (1 + number of kernels).
    pub fn parts(&self) -> usize {
        1 + self.kernels.len()
    }

    /// Mass of sphere `i`, kg.
    pub fn sphere_mass(&self, i: usize) -> f64 {
        self.sphere_mass_at(i, self.shell_density, self.kernel_density)
    }

    /// Mass of sphere `i` at the shell and kernel densities given (kg/m³; a run's materials,
    /// which coarse graining may have changed from the template's), kg.
    pub fn sphere_mass_at(&self, i: usize, shell_density: f64, kernel_density: f64) -> f64 {
        let s = &self.spheres[i];
        let rho = match s.layer {
            Layer::Kernel => kernel_density,
            _ => shell_density,
        };
        rho * sphere_volume(s.radius)
    }

    /// Mass of the whole pod at the shell and kernel densities given (kg/m³), kg.
    pub fn mass_at(&self, shell_density: f64, kernel_density: f64) -> f64 {
        (0..self.spheres.len())
            .map(|i| self.sphere_mass_at(i, shell_density, kernel_density))
            .sum()
    }

    /// Counts, masses, volume and bounds.
    pub fn summary(&self) -> PodSummary {
        let parts = self.parts();
        let mut count = vec![0usize; parts];
        let mut bonds = vec![0usize; parts];
        let mut suture = 0;
        let mut mass = vec![0.0; parts];
        let mut moment = Vec3::zeros();
        let mut solid = 0.0;
        for (i, s) in self.spheres.iter().enumerate() {
            let m = self.sphere_mass(i);
            count[s.part as usize] += 1;
            mass[s.part as usize] += m;
            moment += s.position * m;
            solid += sphere_volume(s.radius);
        }
        for b in &self.bonds {
            bonds[self.spheres[b.i as usize].part as usize] += 1;
            suture += b.suture as usize;
        }
        let total: f64 = mass.iter().sum();
        PodSummary {
            shell_spheres: count[0],
            kernel_spheres: count[1..].to_vec(),
            shell_bonds: bonds[0],
            suture_bonds: suture,
            kernel_bonds: bonds[1..].to_vec(),
            shell_mass: mass[0],
            kernel_mass: mass[1..].iter().sum(),
            mass: total,
            solid_volume: solid,
            centre_of_mass: if total > 0.0 {
                moment / total
            } else {
                Vec3::zeros()
            },
            bounds: Aabb::of_spheres(self.spheres.iter().map(|s| (&s.position, s.radius)))
                .unwrap_or(Aabb {
                    min: Vec3::zeros(),
                    max: Vec3::zeros(),
                }),
            model_shell_thickness: self.shell.model_thickness,
        }
    }

    /// Per-axis scale that maps this template onto a pod of dimensions `dims` (drawn / template).
    pub fn scale_to(&self, dims: &PodDims) -> Vec3 {
        dims.as_vec().component_div(&self.dims.as_vec())
    }

    /// The spheres placed in the world: position ↦ rotation · (scale ⊙ position) + translation;
    /// radii, layers and parts unchanged, same order (so `bonds` index the result).
    pub fn instance(
        &self,
        rotation: UnitQuaternion<f64>,
        translation: Vec3,
        scale: Vec3,
    ) -> Vec<TemplateSphere> {
        self.spheres
            .iter()
            .map(|s| TemplateSphere {
                position: rotation * s.position.component_mul(&scale) + translation,
                ..*s
            })
            .collect()
    }

    /// Fails when the bonds of the shell or of any kernel form more than one piece.
    fn check_connected(&self) -> Result<(), PodError> {
        let mut uf = UnionFind::new(self.spheres.len());
        for b in &self.bonds {
            uf.union(b.i as usize, b.j as usize);
        }
        let mut roots: Vec<FxHashMap<usize, ()>> = vec![FxHashMap::default(); self.parts()];
        for (i, s) in self.spheres.iter().enumerate() {
            roots[s.part as usize].insert(uf.find(i), ());
        }
        for (part, r) in roots.iter().enumerate() {
            if r.len() > 1 {
                return Err(PodError::Disconnected {
                    field: if part == 0 {
                        "shell.sphere_radius"
                    } else {
                        "kernels.bond_gap"
                    },
                    part: if part == 0 {
                        "the shell".to_string()
                    } else {
                        format!("kernel {part}")
                    },
                    pieces: r.len(),
                });
            }
        }
        Ok(())
    }
}

/// Volume of a sphere of radius `r`, m³.
fn sphere_volume(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

/// The spheres of each part (the shell first, then kernel 1, 2, …) in Morton order
/// ([`morton_order`]). The order is not part of the model; it places bonded and touching
/// neighbours close in the particle store, where a lattice row by row puts the next layer's
/// neighbours a whole layer of spheres away.
fn in_space_order(spheres: Vec<TemplateSphere>) -> Vec<TemplateSphere> {
    let mut out = Vec::with_capacity(spheres.len());
    for part in spheres.chunk_by(|a, b| a.part == b.part) {
        let centres: Vec<Vec3> = part.iter().map(|s| s.position).collect();
        out.extend(morton_order(&centres).into_iter().map(|k| part[k]));
    }
    out
}

/// All bonds, sorted by (i, j): per part, a cell grid one bond distance wide.
fn build_bonds(
    spheres: &[TemplateSphere],
    params: &PodParams,
    suture_plane: (Vec3, Vec3),
) -> Vec<TemplateBond> {
    let rule = BondRule {
        shell_tolerance: match params.shell.form {
            ShellForm::Lattice => params.shell.contact_tolerance,
            ShellForm::Sheet => SHEET_BOND_REACH,
        },
        kernel_gap: params.kernels.bond_gap,
        suture_plane,
        suture_strength: params.shell.suture_strength,
    };
    let mut bonds = Vec::new();
    for list in part_members(spheres) {
        if list.is_empty() {
            continue;
        }
        bonds.extend(rule.part_bonds(spheres, &list));
    }
    bonds.sort_by_key(|b| (b.i, b.j));
    bonds
}

/// The indices of each part's spheres, in order, part 0 (the shell) first.
fn part_members(spheres: &[TemplateSphere]) -> Vec<Vec<u32>> {
    let parts = spheres
        .iter()
        .map(|s| s.part as usize)
        .max()
        .map_or(0, |m| m + 1);
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); parts];
    for (i, s) in spheres.iter().enumerate() {
        members[s.part as usize].push(i as u32);
    }
    members
}

/// Which pairs of a part are bonded, and how strongly.
struct BondRule {
    /// Relative contact tolerance of shell pairs.
    shell_tolerance: f64,
    /// Kernel bond gap, in the smaller radius.
    kernel_gap: f64,
    /// The suture plane: a point and the unit normal, m.
    suture_plane: (Vec3, Vec3),
    /// Strength factor of shell bonds crossing the suture plane.
    suture_strength: f64,
}

impl BondRule {
    /// Largest centre distance, m, at which `a` and `b` (of one part) are bonded.
    fn reach(&self, a: &TemplateSphere, b: &TemplateSphere) -> f64 {
        if a.layer == Layer::Shell {
            (a.radius + b.radius) * (1.0 + self.shell_tolerance)
        } else {
            a.radius + b.radius + self.kernel_gap * a.radius.min(b.radius)
        }
    }

    /// `true` on the normal's side of the suture plane.
    fn side(&self, p: &Vec3) -> bool {
        let (origin, normal) = self.suture_plane;
        (p - origin).dot(&normal) >= 0.0
    }

    /// The bond between `i` and `j` (i < j), if they are close enough.
    fn bond(&self, spheres: &[TemplateSphere], i: u32, j: u32) -> Option<TemplateBond> {
        let (a, b) = (&spheres[i as usize], &spheres[j as usize]);
        if (a.position - b.position).norm() > self.reach(a, b) {
            return None;
        }
        let suture = a.layer == Layer::Shell && self.side(&a.position) != self.side(&b.position);
        Some(TemplateBond {
            i,
            j,
            strength_factor: if suture { self.suture_strength } else { 1.0 },
            suture,
        })
    }

    /// The bonds among the spheres `list` (one part, not empty), sorted by (i, j): a cell grid
    /// one largest bond distance wide, so only the 27 cells around a sphere are searched.
    fn part_bonds(&self, spheres: &[TemplateSphere], list: &[u32]) -> Vec<TemplateBond> {
        let rmax = list
            .iter()
            .map(|&i| spheres[i as usize].radius)
            .fold(0.0, f64::max);
        let probe = TemplateSphere {
            radius: rmax,
            ..spheres[list[0] as usize]
        };
        let cell = self.reach(&probe, &probe);
        let key = |p: &Vec3| -> (i64, i64, i64) {
            (
                (p.x / cell).floor() as i64,
                (p.y / cell).floor() as i64,
                (p.z / cell).floor() as i64,
            )
        };
        let mut grid: FxHashMap<(i64, i64, i64), Vec<u32>> = FxHashMap::default();
        for &i in list {
            grid.entry(key(&spheres[i as usize].position))
                .or_default()
                .push(i);
        }
        let found: Vec<Vec<TemplateBond>> = list
            .par_iter()
            .map(|&i| {
                let (cx, cy, cz) = key(&spheres[i as usize].position);
                let mut mine = Vec::new();
                for dz in -1..=1 {
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            let Some(cands) = grid.get(&(cx + dx, cy + dy, cz + dz)) else {
                                continue;
                            };
                            let later = cands.iter().filter(|&&j| j > i);
                            mine.extend(later.filter_map(|&j| self.bond(spheres, i, j)));
                        }
                    }
                }
                mine.sort_by_key(|b| b.j);
                mine
            })
            .collect();
        found.into_iter().flatten().collect()
    }
}

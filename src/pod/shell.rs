//! The shell by particle replacement: a close-packed lattice clipped to the shell layer.
//!
//! # Method
//! Spheres of radius r sit on a face-centred cubic lattice whose nearest-neighbour distance
//! is exactly 2r (touching neighbours, so bonds can use a tight contact tolerance). A site is
//! kept when the **whole sphere lies in the modelled shell layer**: its depth below the outer
//! surface is between r and t_m − r, where t_m is the modelled shell thickness (below). The
//! outer envelope of the shell is thus tangent to the outer surface from inside and the
//! extents of the pod are kept.
//!
//! # At least one full layer
//! A slab of a lattice only forms a closed, connected sheet at every orientation if the
//! band of centre depths is at least one sphere diameter wide (over 1000 random orientations
//! and offsets of an FCC slab, a band of 1.9r left a disconnected piece twice, 2r never;
//! `tests/pod_lattice.rs` checks 2r at 300 orientations). So the modelled thickness is
//! t_m = max(t, κ r) with κ ≥ 4 ([`ShellParams::min_thickness_radii`]). The default κ = 5 is
//! the default shell's t / r at the paper's 0.2 mm spheres: a coarse shell then keeps the
//! reference's cross-section in radii (a band of centres 3r wide, about three lattice planes
//! along the cube axes) instead of thinning to two planes, which keeps the coarse pods' mean
//! critical load closer to the reference pod's (docs/calibration.md, pods). (A κ above t / r₀
//! thickens the reference shell too.) A shell thinner than κ r is
//! therefore modelled thicker than it is, inwards (the cavity shrinks accordingly);
//! [`ShellLayer::model_thickness`] reports the value. With the defaults (t = 1 mm,
//! r = 0.2 mm) t_m = t. A sphere radius above the thickness is refused
//! ([`PodError::ShellSpheresTooLarge`]).
//!
//! # Only spheres of the sheet
//! A clipped lattice can leave a sphere alone on top of the layer, in a hollow of the plane
//! below: a plane spacing r√2 proud of all its neighbours, held by 3 or 4 bonds. At coarse
//! radii the lattice placement below favoured such pimples, since they reach the pod's
//! extremes: at 0.8 mm spheres the compression plates met two of them per side, 1.13 mm
//! before the rest of the shell. A site whose every kept neighbour lies more than half a
//! plane spacing below it, along the surface normal, is removed (repeated until none is
//! left), and the placement judges each face by sites that would stay. (Bond counts alone
//! cannot tell a pimple: where the band holds a single lattice plane, spheres of the sheet
//! also have only 4.)
//!
//! # Lattice placement
//! Cube axes along the pod axes (or turned by [`ShellParams::lattice_rotation`]: the lattice
//! is an artefact of the model, and a study over its orientations separates what the lattice
//! does from what the pod does), centred on the centre of the bounds up to a shift: of the 64
//! shifts by multiples of half the axis plane spacing (r/√2) along each cube axis, the one
//! whose kept spheres reach closest to all six faces of the bounds is used (judged on the
//! sites near the faces only), so the envelope of the shell follows L, W and T as closely as
//! the lattice allows.
//!
//! # Cost
//! Exact distances are evaluated only for sites in coarse cells that can reach the band
//! (the distance is 1-Lipschitz, so one evaluation at a cell centre bounds the whole cell).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::error::{in_range, positive, PodError};
use super::lattice::{axis_plane_spacing, PlacedLattice};
use super::surface::{outward_normal, Aabb, PodSurface};
use crate::Vec3;
use rustc_hash::FxHashMap;

/// Default shell (hull) thickness, m. The paper gives none. Schüler et al. (PLoS ONE 9(8)
/// e102913, 2014, Table 1) measured a mean 1.2 mm on peanut pods 15.9 mm in diameter and
/// 47.9 mm long; scaled by diameter to this variety's ≈ 13.5 mm (mean of width and thickness)
/// that is 1.0 mm, which is also the middle of the commonly quoted 0.6–1.2 mm for hulls and
/// five shell-sphere diameters at the paper's 0.2 mm radius.
pub const DEFAULT_SHELL_THICKNESS: f64 = 1.0e-3;
/// Default shell sphere radius, m (paper section 2.1: "uniform radius … 0.2 mm").
pub const DEFAULT_SHELL_SPHERE_RADIUS: f64 = 0.2e-3;
/// Default relative contact tolerance: a shell pair is bonded when its centre distance is at
/// most (rᵢ + rⱼ)(1 + tol). The lattice neighbours touch to rounding error (~1e-16), next
/// neighbours are √2 further, so anything from ~1e-12 to 0.4 gives the same bonds; 1e-3 is a
/// comfortable middle.
pub const DEFAULT_CONTACT_TOLERANCE: f64 = 1e-3;
/// Default suture strength factor (bond strength multiplier of shell bonds crossing the
/// suture plane). An assumption: the pod splits along the suture first, so its bonds are
/// weaker; half strength is a moderate starting point (the paper does not model it
/// separately).
pub const DEFAULT_SUTURE_STRENGTH: f64 = 0.5;
/// Shell density, kg/m³ (paper Table 1).
pub const SHELL_DENSITY: f64 = 1400.0;
/// Default least modelled thickness, in shell sphere radii: the default 1.0 mm shell at the
/// paper's 0.2 mm spheres is 5 radii, so a coarser shell keeps the reference's lattice
/// cross-section (the same band of centres in radii), scaled.
pub const DEFAULT_MIN_THICKNESS_RADII: f64 = 5.0;
/// Smallest least thickness allowed, in radii: a band of centres one diameter wide (module
/// doc, "At least one full layer").
pub const MIN_THICKNESS_RADII_FLOOR: f64 = 4.0;

/// Parameters of the shell.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShellParams {
    /// Physical shell thickness, m (default [`DEFAULT_SHELL_THICKNESS`]).
    pub thickness: f64,
    /// Shell sphere radius, m, at most the thickness (default [`DEFAULT_SHELL_SPHERE_RADIUS`]).
    pub sphere_radius: f64,
    /// Relative contact tolerance for shell bonds, in [0, 0.2]
    /// (default [`DEFAULT_CONTACT_TOLERANCE`]).
    pub contact_tolerance: f64,
    /// Strength factor of suture bonds, > 0 (default [`DEFAULT_SUTURE_STRENGTH`]).
    pub suture_strength: f64,
    /// Density of shell spheres, kg/m³, used for the template's mass
    /// (default [`SHELL_DENSITY`]).
    pub density: f64,
    /// Orientation of the lattice's cube axes against the pod's axes: a rotation vector
    /// (axis × angle), degrees (default none: cube axes along length, width, thickness).
    pub lattice_rotation: [f64; 3],
    /// Least modelled thickness in sphere radii, κ: the shell is modelled t_m = max(t, κ r)
    /// thick, inwards; at least 4 (default [`DEFAULT_MIN_THICKNESS_RADII`]). A lattice shell
    /// only.
    pub min_thickness_radii: f64,
    /// How the spheres are laid out (default [`ShellForm::Lattice`]).
    pub form: ShellForm,
}

/// How the shell's spheres are laid out.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShellForm {
    /// A close-packed lattice clipped to the shell layer, at least κ radii thick (this
    /// module's doc): the paper's particle replacement, for spheres much smaller than the
    /// shell is thick.
    #[default]
    Lattice,
    /// One sheet of spheres on the surface one radius below the outer surface, 2r thick
    /// ([`super::sheet`]): for coarse spheres, 2r at least the shell thickness. Its bonds are
    /// not scaled by the coarse-graining rule: a sheet is calibrated at its own resolution.
    Sheet,
}

impl Default for ShellParams {
    fn default() -> Self {
        ShellParams {
            thickness: DEFAULT_SHELL_THICKNESS,
            sphere_radius: DEFAULT_SHELL_SPHERE_RADIUS,
            contact_tolerance: DEFAULT_CONTACT_TOLERANCE,
            suture_strength: DEFAULT_SUTURE_STRENGTH,
            density: SHELL_DENSITY,
            lattice_rotation: [0.0; 3],
            min_thickness_radii: DEFAULT_MIN_THICKNESS_RADII,
            form: ShellForm::Lattice,
        }
    }
}

impl ShellParams {
    /// The orientation of the lattice's cube axes ([`ShellParams::lattice_rotation`]) as a
    /// rotation.
    pub fn lattice_orientation(&self) -> nalgebra::Rotation3<f64> {
        nalgebra::Rotation3::new(Vec3::from(self.lattice_rotation) * std::f64::consts::PI / 180.0)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), PodError> {
        positive("shell.thickness", self.thickness)?;
        positive("shell.sphere_radius", self.sphere_radius)?;
        if self.sphere_radius > self.thickness {
            return Err(PodError::ShellSpheresTooLarge {
                radius_mm: self.sphere_radius * 1e3,
                thickness_mm: self.thickness * 1e3,
            });
        }
        in_range(
            "shell.contact_tolerance",
            self.contact_tolerance,
            0.0,
            0.2,
            "between 0 and 0.2",
        )?;
        positive("shell.suture_strength", self.suture_strength)?;
        positive("shell.density", self.density)?;
        for a in self.lattice_rotation {
            in_range(
                "shell.lattice_rotation",
                a,
                -360.0,
                360.0,
                "degrees, each component between -360 and 360",
            )?;
        }
        in_range(
            "shell.min_thickness_radii",
            self.min_thickness_radii,
            MIN_THICKNESS_RADII_FLOOR,
            20.0,
            "sphere radii, between 4 (one sheet) and 20",
        )?;
        if self.form == ShellForm::Sheet && 2.0 * self.sphere_radius < self.thickness {
            return Err(PodError::SheetThinnerThanShell {
                radius_mm: self.sphere_radius * 1e3,
                thickness_mm: self.thickness * 1e3,
            });
        }
        Ok(())
    }
}

/// The shell layer between the outer surface and the cavity, as modelled.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShellLayer {
    /// Physical thickness t, m.
    pub thickness: f64,
    /// Modelled thickness t_m = max(t, κ r), m: the cavity starts this deep.
    pub model_thickness: f64,
    /// Sphere radius r, m.
    pub sphere_radius: f64,
    /// Depth range of sphere centres below the outer surface, m: [r, t_m − r].
    pub centre_depths: (f64, f64),
    /// The layout (a sheet: t_m = 2r, every centre r deep).
    #[serde(default)]
    pub form: ShellForm,
}

impl ShellLayer {
    /// The layer for validated shell parameters.
    pub fn new(params: &ShellParams) -> Result<Self, PodError> {
        params.validate()?;
        let r = params.sphere_radius;
        let model_thickness = match params.form {
            ShellForm::Lattice => params.thickness.max(params.min_thickness_radii * r),
            ShellForm::Sheet => 2.0 * r,
        };
        Ok(ShellLayer {
            thickness: params.thickness,
            model_thickness,
            sphere_radius: r,
            centre_depths: (r, model_thickness - r),
            form: params.form,
        })
    }

    /// Depth of `p` below the outer surface, m (negative outside).
    pub fn depth(&self, surface: &(impl PodSurface + ?Sized), p: &Vec3) -> f64 {
        -surface.outer_distance(p)
    }

    /// Signed distance to the inner (cavity) surface, m: negative inside the cavity.
    pub fn inner_distance(&self, surface: &(impl PodSurface + ?Sized), p: &Vec3) -> f64 {
        surface.outer_distance(p) + self.model_thickness
    }

    /// `true` strictly inside the inner (cavity) surface.
    pub fn inside_inner(&self, surface: &(impl PodSurface + ?Sized), p: &Vec3) -> bool {
        self.inner_distance(surface, p) < 0.0
    }

    /// `true` in the shell layer: inside the outer surface and outside the inner one.
    pub fn in_layer(&self, surface: &(impl PodSurface + ?Sized), p: &Vec3) -> bool {
        let d = self.depth(surface, p);
        (0.0..=self.model_thickness).contains(&d)
    }

    /// Centres of the shell spheres, m, in a fixed order, for a lattice whose cube axes are
    /// turned by `rotation` against the pod's axes (a sheet's sampling lattice).
    pub fn sphere_centres(
        &self,
        surface: &(impl PodSurface + ?Sized),
        rotation: nalgebra::Rotation3<f64>,
    ) -> Vec<Vec3> {
        match self.form {
            ShellForm::Lattice => self.lattice_centres(surface, rotation),
            ShellForm::Sheet => super::sheet::sheet_centres(surface, self.sphere_radius, rotation),
        }
    }

    /// The clipped lattice's centres (module doc).
    fn lattice_centres(
        &self,
        surface: &(impl PodSurface + ?Sized),
        rotation: nalgebra::Rotation3<f64>,
    ) -> Vec<Vec3> {
        let fit = LatticeFit::new(surface, self.sphere_radius, self.centre_depths, rotation);
        let placed = fit.lattice(fit.best_offset());
        let bounds = fit.band.bounds;
        let kept: Vec<Vec3> = placed
            .sites(bounds.min, bounds.max)
            .into_par_iter()
            .filter(|p| fit.band.accept(p))
            .collect();
        remove_pimples(kept, &placed, |p| fit.normal(p))
    }
}

/// Coarse cells over the pod's bounds, each marked when it can hold a centre of the band:
/// one exact distance at a cell's centre bounds the whole cell (module doc, "Cost").
struct BandCells<'s, S: PodSurface + ?Sized> {
    surface: &'s S,
    /// The pod's bounds, m.
    bounds: Aabb,
    /// Cell edge, m.
    cell: f64,
    /// Cells along x, y, z.
    n: [usize; 3],
    /// Per cell, x fastest: `true` when the cell can reach the band.
    candidate: Vec<bool>,
    /// Depth range of sphere centres below the outer surface, m.
    depths: (f64, f64),
}

impl<'s, S: PodSurface + ?Sized> BandCells<'s, S> {
    /// Cells of edge `cell` (m) over the bounds of `surface`, for centre depths `depths` (m).
    fn new(surface: &'s S, cell: f64, depths: (f64, f64)) -> Self {
        let bounds = surface.bounds();
        let dims = bounds.extents() / cell;
        let n = [
            dims.x.ceil().max(1.0) as usize,
            dims.y.ceil().max(1.0) as usize,
            dims.z.ceil().max(1.0) as usize,
        ];
        let (lo_depth, hi_depth) = depths;
        let reach = 0.5 * 3f64.sqrt() * cell;
        let candidate: Vec<bool> = (0..n[0] * n[1] * n[2])
            .into_par_iter()
            .map(|idx| {
                let ix = idx % n[0];
                let iy = (idx / n[0]) % n[1];
                let iz = idx / (n[0] * n[1]);
                let c = bounds.min
                    + Vec3::new(ix as f64 + 0.5, iy as f64 + 0.5, iz as f64 + 0.5) * cell;
                let depth = -surface.outer_distance(&c);
                depth + reach >= lo_depth && depth - reach <= hi_depth
            })
            .collect();
        BandCells {
            surface,
            bounds,
            cell,
            n,
            candidate,
            depths,
        }
    }

    /// `true` when the cell holding `p` (m) can reach the band.
    fn may_hold(&self, p: &Vec3) -> bool {
        let n = self.n;
        let c = (p - self.bounds.min) / self.cell;
        let ix = (c.x.floor().max(0.0) as usize).min(n[0] - 1);
        let iy = (c.y.floor().max(0.0) as usize).min(n[1] - 1);
        let iz = (c.z.floor().max(0.0) as usize).min(n[2] - 1);
        self.candidate[(iz * n[1] + iy) * n[0] + ix]
    }

    /// `true` when a sphere centred at `p` (m) lies wholly in the shell layer.
    fn accept(&self, p: &Vec3) -> bool {
        self.may_hold(p) && {
            let depth = -self.surface.outer_distance(p);
            depth >= self.depths.0 && depth <= self.depths.1
        }
    }
}

/// Placing the lattice in the layer: its spacing and orientation, and the band it is
/// clipped to.
struct LatticeFit<'s, S: PodSurface + ?Sized> {
    band: BandCells<'s, S>,
    /// Sphere radius r, m.
    radius: f64,
    /// Nearest-neighbour distance 2r, m.
    spacing: f64,
    /// Plane spacing along a cube axis, m.
    plane: f64,
    rotation: nalgebra::Rotation3<f64>,
    /// Offsets of a site's twelve neighbours, m.
    neighbours: [Vec3; 12],
}

impl<'s, S: PodSurface + ?Sized> LatticeFit<'s, S> {
    /// The fit for spheres of radius `r` (m) centred `depths` (m) below `surface`, cube axes
    /// turned by `rotation`.
    fn new(surface: &'s S, r: f64, depths: (f64, f64), rotation: nalgebra::Rotation3<f64>) -> Self {
        let spacing = 2.0 * r;
        let band = BandCells::new(surface, 2.0 * spacing, depths);
        let mut fit = LatticeFit {
            band,
            radius: r,
            spacing,
            plane: axis_plane_spacing(spacing),
            rotation,
            neighbours: [Vec3::zeros(); 12],
        };
        fit.neighbours = fit.lattice(fit.band.bounds.centre()).neighbour_offsets();
        fit
    }

    /// The lattice through `offset` (m).
    fn lattice(&self, offset: Vec3) -> PlacedLattice {
        PlacedLattice {
            spacing: self.spacing,
            offset,
            rotation: self.rotation,
        }
    }

    /// Outward surface normal at `p` (m).
    fn normal(&self, p: &Vec3) -> Vec3 {
        outward_normal(self.band.surface, p, 0.01 * self.radius)
    }

    /// `true` when a sphere at `p` (m) would be kept and is not [`proud`] of its kept
    /// neighbours.
    fn seated(&self, p: &Vec3) -> bool {
        self.band.accept(p) && {
            let around = self
                .neighbours
                .iter()
                .map(|d| p + d)
                .filter(|q| self.band.accept(q));
            !proud(p, &self.normal(p), around, self.plane)
        }
    }

    /// The lattice offset, m: of the 64 shifts by multiples of half the plane spacing, the one
    /// whose kept spheres come closest to all six faces of the bounds (the first of equals).
    fn best_offset(&self) -> Vec3 {
        let centre = self.band.bounds.centre();
        let mut best = (f64::INFINITY, centre);
        for code in 0..64usize {
            let (a, b, c) = (code % 4, (code / 4) % 4, code / 16);
            let shift = Vec3::new(a as f64, b as f64, c as f64) * (0.5 * self.plane);
            let offset = centre + self.rotation * shift;
            let worst = self.worst_face_gap(offset, best.0);
            if worst < best.0 {
                best = (worst, offset);
            }
        }
        best.1
    }

    /// The largest gap, m, between a face of the bounds and the kept spheres of the lattice
    /// through `offset` (m). For each face only the sites in a slab a few planes deep are
    /// looked at, outermost first, until one is kept; the search stops as soon as the gap
    /// reaches `give_up` (m), the best so far.
    fn worst_face_gap(&self, offset: Vec3, give_up: f64) -> f64 {
        let bounds = self.band.bounds;
        let centre = bounds.centre();
        let half = 0.5 * bounds.extents();
        let slab = self.band.depths.0 + 3.0 * self.plane;
        let mut worst: f64 = 0.0;
        for k in 0..3 {
            for sign in [-1.0, 1.0] {
                let (mut lo, mut hi) = (bounds.min, bounds.max);
                if sign > 0.0 {
                    lo[k] = hi[k] - slab;
                } else {
                    hi[k] = lo[k] + slab;
                }
                let mut sites: Vec<(f64, Vec3)> = self
                    .lattice(offset)
                    .sites(lo, hi)
                    .into_iter()
                    .filter(|p| self.band.may_hold(p))
                    .map(|p| (sign * (p[k] - centre[k]), p))
                    .collect();
                sites.sort_by(|x, y| y.0.total_cmp(&x.0));
                let reach = sites
                    .iter()
                    .find(|(_, p)| self.seated(p))
                    .map_or(half[k] - slab, |(h, _)| *h)
                    + self.radius;
                worst = worst.max(half[k] - reach);
                if worst >= give_up {
                    return worst;
                }
            }
        }
        worst
    }
}

/// `true` when a sphere at `p` (m) with outward surface normal `normal` and neighbours at
/// `neighbours` sits proud of the sheet: every neighbour lies more than half a plane spacing
/// `plane` (m) below it along the normal. A sphere of the sheet has neighbours beside it or
/// above it.
fn proud(p: &Vec3, normal: &Vec3, mut neighbours: impl Iterator<Item = Vec3>, plane: f64) -> bool {
    neighbours.all(|q| (q - p).dot(normal) < -0.5 * plane)
}

/// Removes, until none is left, the sites that sit [`proud`] of the others (the order of the
/// rest is kept). `lattice` is the sites' lattice, `normal` the outward normal at a site.
fn remove_pimples(
    sites: Vec<Vec3>,
    lattice: &PlacedLattice,
    normal: impl Fn(&Vec3) -> Vec3 + Sync,
) -> Vec<Vec3> {
    let h = axis_plane_spacing(lattice.spacing);
    let key = |p: &Vec3| lattice.key(p);
    let index: FxHashMap<(i64, i64, i64), usize> =
        sites.iter().enumerate().map(|(i, p)| (key(p), i)).collect();
    let steps: Vec<(i64, i64, i64)> = lattice
        .neighbour_offsets()
        .iter()
        .map(|d| key(&(lattice.offset + d)))
        .collect();
    let normals: Vec<Vec3> = sites.par_iter().map(&normal).collect();
    let mut alive = vec![true; sites.len()];
    loop {
        let pimples: Vec<usize> = (0..sites.len())
            .filter(|&i| alive[i])
            .filter(|&i| {
                let (a, b, c) = key(&sites[i]);
                let around = steps
                    .iter()
                    .filter_map(|(x, y, z)| index.get(&(a + x, b + y, c + z)))
                    .filter(|&&j| alive[j])
                    .map(|&j| sites[j]);
                proud(&sites[i], &normals[i], around, h)
            })
            .collect();
        if pimples.is_empty() {
            break;
        }
        for i in pimples {
            alive[i] = false;
        }
    }
    sites
        .into_iter()
        .zip(alive)
        .filter_map(|(p, a)| a.then_some(p))
        .collect()
}

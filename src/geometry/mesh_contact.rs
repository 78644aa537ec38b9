//! Sphere–triangle-mesh contact through parry: the mesh is a parry [`TriMesh`] (with its BVH)
//! in the part's local frame; a sphere is brought into that frame, the BVH gives the triangles
//! whose boxes meet the sphere's box, and parry projects the centre on each of them (closest
//! point on the face, an edge or a vertex, with the feature it lies on).
//!
//! One contact per particle per smooth region. Where triangles share an edge or a vertex
//! (welded), several triangles report the same closest point, or points on features that
//! bound a face already touched. Candidates are therefore taken faces first, then edges, then
//! vertices, and a candidate is dropped when
//! - its feature was already taken (the same welded edge or vertex reported by two triangles);
//! - it is an edge (a vertex) of a face already taken, or a vertex of an edge already taken;
//! - it is not a local minimum of the distance over the surface: moving from its point into
//!   one of the faces adjacent to the edge (along one of the edges leaving the vertex) brings
//!   the surface closer to the centre, so the contact of that region is found elsewhere;
//! - its point coincides with a contact already taken (ties of the projection at a shared
//!   edge or vertex), or, for an edge or a vertex, lies on a face already taken (a seam whose
//!   vertices differ by rounding and were not welded, as `mkdrum.py`'s drum has at angle 0).
//!
//! A sphere in a concave corner keeps one contact per face it touches; on a flat or convex
//! region exactly one. Contact is two-sided unless the part declares a side: the normal is
//! the direction from the closest point to the centre, whichever way the triangles are wound.

use crate::Vec3;
use nalgebra::{Matrix3, UnitQuaternion};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose as PPose, Vector as PVec};
use parry3d_f64::query::{PointQuery, PointQueryWithLocation};
use parry3d_f64::shape::{Cuboid, TriMesh, TrianglePointLocation};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

use super::mesh_import::TriangleMesh;

/// Two candidate points closer than this × radius are the same contact.
const SAME_POINT: f64 = 1e-6;
/// A move into a neighbouring face or along a neighbouring edge must bring the surface closer
/// by more than this (cosine between the contact normal and the move) to disqualify a contact.
const DESCENT_COS: f64 = 1e-9;
/// Candidates held on the stack before spilling to the heap.
const INLINE: usize = 16;
/// Largest number of cells of a part's cell index (5 bytes each).
const MAX_CELLS: usize = 1 << 22;
/// A cell index outgrown by the particles is rebuilt for this × their largest radius.
const INDEX_HEADROOM: f64 = 1.25;
/// Largest clearance a cell records, in cells (farther cells record this).
const MAX_CLEAR_CELLS: u8 = u8::MAX;
/// Relative safety on clearance bounds, against rounding in the contact search.
const CLEAR_SAFETY: f64 = 1e-9;
/// Relative safety on a pose change's travel bound, against rounding.
const TRAVEL_SAFETY: f64 = 1e-6;

/// Which side of a mesh particles touch.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Side {
    /// Both sides (the default: winding does not matter).
    #[default]
    Both,
    /// Only the side the triangle normals (counter-clockwise winding) point to.
    Front,
    /// Only the side opposite to the triangle normals.
    Back,
}

/// The feature of the mesh a contact lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    /// The interior of a triangle (index).
    Face(u32),
    /// An edge (index into the mesh's edge list; welded, so shared by its faces).
    Edge(u32),
    /// A vertex (index).
    Vertex(u32),
}

impl Feature {
    fn rank(&self) -> (u8, u32) {
        match *self {
            Feature::Face(i) => (0, i),
            Feature::Edge(i) => (1, i),
            Feature::Vertex(i) => (2, i),
        }
    }
}

/// A contact of a sphere with the mesh, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshContact {
    /// Closest point on the mesh, m.
    pub point: Vec3,
    /// Unit normal from the mesh towards the sphere centre.
    pub normal: Vec3,
    /// Overlap R − distance, m (> 0).
    pub overlap: f64,
    /// The feature the point lies on.
    pub feature: Feature,
}

#[derive(Clone, Copy, Debug)]
struct Candidate {
    feature: Feature,
    /// Reporting triangle.
    tri: u32,
    /// Closest point, local frame.
    point: Vec3,
    dist2: f64,
}

const NO_CANDIDATE: Candidate = Candidate {
    feature: Feature::Face(0),
    tri: 0,
    point: Vec3::new(0.0, 0.0, 0.0),
    dist2: 0.0,
};

/// A uniform grid over the mesh's local bounding box (grown by `margin`) listing, for each
/// cell, the triangles within `margin` of it. For a sphere of radius ≤ `margin` the triangles
/// it can touch are then those of the cell holding its centre: one lookup instead of a BVH
/// descent, and none at all for the particles away from the walls. Built from the BVH (which
/// gives the triangles near each cell) and parry's exact box–triangle distance.
///
/// Each cell also records its clearance: how many cells (in the 26-neighbourhood) separate it
/// from the nearest cell that lists a triangle. A point in a cell of clearance k ≥ 1 lies at
/// least (k − 1)·h + margin from the mesh: the straight path to its closest point on the mesh
/// leaves the block of 2k − 1 cells around it, all empty, after at least (k − 1)·h, and from
/// the block's surface (which belongs to an empty cell) the mesh is farther than the margin.
#[derive(Clone, Debug)]
struct CellIndex {
    origin: Vec3,
    inv_h: f64,
    dims: [usize; 3],
    margin: f64,
    /// One bit per cell: whether it lists any triangle (small enough to stay in cache, so
    /// the particles away from the walls never touch `offsets`).
    occupied: Vec<u64>,
    offsets: Vec<u32>,
    triangles: Vec<u32>,
    /// Clearance of each cell, in cells (0: lists triangles; capped at [`MAX_CLEAR_CELLS`]).
    clear: Vec<u8>,
}

/// A surface's cell index and the margin it is built for. Checkpoints store the margin only:
/// the cells follow from the mesh and the margin, so a restored surface builds the same
/// cells again at its first query (tens of megabytes a part not written to every checkpoint).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct IndexSlot {
    /// Largest sphere radius the cells serve, m.
    margin: f64,
    #[serde(skip)]
    cells: OnceLock<CellIndex>,
}

impl CellIndex {
    fn build(mesh: &TriMesh, lo: Vec3, hi: Vec3, margin: f64) -> CellIndex {
        let origin = lo - Vec3::repeat(margin);
        let ext = hi - lo + Vec3::repeat(2.0 * margin);
        let mut h = 2.0 * margin;
        let cells = |h: f64| {
            ext.iter()
                .map(|e| (e / h).ceil().max(1.0) as usize)
                .product::<usize>()
        };
        while cells(h) > MAX_CELLS {
            h *= 1.25;
        }
        let dims = [0, 1, 2].map(|k| (ext[k] / h).ceil().max(1.0) as usize);
        let half = Cuboid::new(PVec::splat(0.5 * h));
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        for t in 0..mesh.indices().len() as u32 {
            let tri = mesh.triangle(t);
            let (tlo, thi) = (
                nv(tri.a.min(tri.b).min(tri.c)) - Vec3::repeat(margin),
                nv(tri.a.max(tri.b).max(tri.c)) + Vec3::repeat(margin),
            );
            let first = [0, 1, 2]
                .map(|k| (((tlo[k] - origin[k]) / h).floor().max(0.0) as usize).min(dims[k] - 1));
            let last = [0, 1, 2]
                .map(|k| (((thi[k] - origin[k]) / h).floor().max(0.0) as usize).min(dims[k] - 1));
            // Cells whose centre is farther from the triangle's plane than the margin plus
            // half the cell's diagonal cannot be within reach (spares the exact distance).
            let (a, normal) = (
                nv(tri.a),
                nv((tri.b - tri.a).cross(tri.c - tri.a)).normalize(),
            );
            let reach = margin + 0.5 * 3f64.sqrt() * h;
            for iz in first[2]..=last[2] {
                for iy in first[1]..=last[1] {
                    for ix in first[0]..=last[0] {
                        let centre = origin
                            + Vec3::new(ix as f64 + 0.5, iy as f64 + 0.5, iz as f64 + 0.5) * h;
                        if (centre - a).dot(&normal).abs() > reach {
                            continue;
                        }
                        let d = parry3d_f64::query::distance(
                            &PPose::from_translation(pv(&centre)),
                            &half,
                            &PPose::IDENTITY,
                            &tri,
                        )
                        .map_or(0.0, |d| d.distance);
                        if d <= margin {
                            let cell = ix + dims[0] * (iy + dims[1] * iz);
                            pairs.push((cell as u32, t));
                        }
                    }
                }
            }
        }
        pairs.sort_unstable();
        let n = dims[0] * dims[1] * dims[2];
        let mut offsets = vec![0u32; n + 1];
        for (c, _) in &pairs {
            offsets[*c as usize + 1] += 1;
        }
        let mut occupied = vec![0u64; n.div_ceil(64)];
        for (c, _) in &pairs {
            occupied[*c as usize / 64] |= 1 << (*c % 64);
        }
        for k in 0..n {
            offsets[k + 1] += offsets[k];
        }
        let clear = clearances(&occupied, dims);
        CellIndex {
            origin,
            inv_h: 1.0 / h,
            dims,
            margin,
            occupied,
            offsets,
            triangles: pairs.into_iter().map(|(_, t)| t).collect(),
            clear,
        }
    }

    /// The cell holding `x` (local), if inside the grid.
    #[inline]
    fn cell(&self, x: &Vec3) -> Option<usize> {
        let f = (x - self.origin) * self.inv_h;
        let d = &self.dims;
        if !(f.x >= 0.0
            && f.y >= 0.0
            && f.z >= 0.0
            && f.x < d[0] as f64
            && f.y < d[1] as f64
            && f.z < d[2] as f64)
        {
            return None;
        }
        Some(f.x as usize + d[0] * (f.y as usize + d[1] * f.z as usize))
    }

    /// A lower bound on the distance from `x` (local) to the mesh, m. Inside the grid, from
    /// the clearance of the cell holding `x`; outside, from the cell holding its projection
    /// P(x) on the grid's box: the mesh lies in that box, so for every mesh point q,
    /// |x − q|² ≥ |x − P(x)|² + |P(x) − q|².
    fn distance_lower_bound(&self, x: &Vec3) -> f64 {
        let (p, cell) = self.locate(x);
        self.bound_from(x, &p, self.clearance_at(cell))
    }

    /// The point P(`x`) of the grid's box nearest `x` (local), and the cell holding it.
    #[inline(always)]
    fn locate(&self, x: &Vec3) -> (Vec3, usize) {
        let h = 1.0 / self.inv_h;
        let hi = self.origin
            + Vec3::new(
                self.dims[0] as f64,
                self.dims[1] as f64,
                self.dims[2] as f64,
            ) * h;
        let p = x.sup(&self.origin).inf(&hi);
        let f = (p - self.origin) * self.inv_h;
        let [i, j, k] = [0, 1, 2].map(|a| (f[a].max(0.0) as usize).min(self.dims[a] - 1));
        (p, i + self.dims[0] * (j + self.dims[1] * k))
    }

    /// The clearance of `cell` as stored (in cells plus one; 0: the cell lists triangles).
    #[inline(always)]
    fn clearance_at(&self, cell: usize) -> u8 {
        self.clear.get(cell).copied().unwrap_or(0)
    }

    /// [`Self::distance_lower_bound`] from `x`, its P(x) and that cell's `clear`.
    #[inline(always)]
    fn bound_from(&self, x: &Vec3, p: &Vec3, clear: u8) -> f64 {
        let h = 1.0 / self.inv_h;
        let inside = if clear > 0 {
            f64::from(clear - 1) * h + self.margin
        } else {
            0.0
        };
        ((x - p).norm_squared() + inside * inside).sqrt() * (1.0 - CLEAR_SAFETY)
    }

    /// The triangles that a sphere centred at `x` (local) of radius ≤ `margin` can touch.
    #[inline]
    fn near(&self, x: &Vec3) -> &[u32] {
        let Some(cell) = self.cell(x) else {
            return &[];
        };
        if self.occupied[cell / 64] & (1 << (cell % 64)) == 0 {
            return &[];
        }
        &self.triangles[self.offsets[cell] as usize..self.offsets[cell + 1] as usize]
    }
}

/// The clearance of every cell of a grid of `dims` cells whose `occupied` bits mark the cells
/// that list triangles: the number of steps to the nearest occupied cell, each step to one of
/// the 26 neighbours (breadth first, so exact), capped at [`MAX_CLEAR_CELLS`]. All
/// [`MAX_CLEAR_CELLS`] when no cell is occupied.
fn clearances(occupied: &[u64], dims: [usize; 3]) -> Vec<u8> {
    let n = dims[0] * dims[1] * dims[2];
    let mut clear = vec![MAX_CLEAR_CELLS; n];
    let mut front: Vec<u32> = (0..n)
        .filter(|&c| occupied[c / 64] & (1 << (c % 64)) != 0)
        .map(|c| c as u32)
        .collect();
    for &c in &front {
        clear[c as usize] = 0;
    }
    let mut next = Vec::new();
    let mut depth = 0u8;
    while !front.is_empty() && depth + 1 < MAX_CLEAR_CELLS {
        depth += 1;
        for &c in &front {
            let c = c as usize;
            let (x, y, z) = (
                c % dims[0],
                (c / dims[0]) % dims[1],
                c / (dims[0] * dims[1]),
            );
            for nz in z.saturating_sub(1)..(z + 2).min(dims[2]) {
                for ny in y.saturating_sub(1)..(y + 2).min(dims[1]) {
                    for nx in x.saturating_sub(1)..(x + 2).min(dims[0]) {
                        let m = nx + dims[0] * (ny + dims[1] * nz);
                        if clear[m] > depth {
                            clear[m] = depth;
                            next.push(m as u32);
                        }
                    }
                }
            }
        }
        std::mem::swap(&mut front, &mut next);
        next.clear();
    }
    clear
}

/// A triangle mesh surface: the parry mesh and its topology in the local frame, and the
/// current pose (local → world).
#[derive(Clone, Serialize, Deserialize)]
pub struct MeshSurface {
    mesh: TriMesh,
    /// Unit normal of each triangle by its winding, local frame.
    face_normal: Vec<Vec3>,
    /// Edge ids of each triangle in parry's order (AB, BC, CA).
    tri_edges: Vec<[u32; 3]>,
    /// Vertex pairs of each edge (lower index first).
    edges: Vec<[u32; 2]>,
    /// For each edge, its faces and the unit in-plane direction from the edge into each face.
    edge_face_offsets: Vec<u32>,
    edge_faces: Vec<(u32, Vec3)>,
    /// For each vertex, the unit directions of the edges leaving it.
    vertex_offsets: Vec<u32>,
    vertex_dirs: Vec<Vec3>,
    side: Side,
    local_min: Vec3,
    local_max: Vec3,
    /// Cells of the local frame listing the triangles within reach (see [`CellIndex`]).
    index: Option<IndexSlot>,
    rotation: Matrix3<f64>,
    translation: Vec3,
    world_min: Vec3,
    world_max: Vec3,
    /// Largest distance of a vertex from the local origin, m.
    #[serde(default)]
    reach: f64,
    /// Running bound on how far any point of the surface has moved since it was built: the
    /// sum over pose changes of |Δtranslation| + ‖Δrotation‖_F · reach, m.
    #[serde(default)]
    travel: f64,
}

impl std::fmt::Debug for MeshSurface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshSurface")
            .field("triangles", &self.mesh.indices().len())
            .field("vertices", &self.mesh.vertices().len())
            .field("edges", &self.edges.len())
            .field("side", &self.side)
            .field("translation", &self.translation)
            .finish_non_exhaustive()
    }
}

#[inline]
fn pv(v: &Vec3) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

#[inline]
fn nv(v: PVec) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// The edge (lower vertex first) of a triangle opposite to nothing: parry's edge `e` of
/// triangle `[a, b, c]` is AB (0), BC (1) or AC (2).
#[inline]
fn tri_edge(t: &[u32; 3], e: usize) -> [u32; 2] {
    let (p, q) = match e {
        0 => (t[0], t[1]),
        1 => (t[1], t[2]),
        _ => (t[0], t[2]),
    };
    [p.min(q), p.max(q)]
}

/// The edges of a mesh and the faces along each.
struct EdgeTable {
    /// Sorted unique vertex pairs.
    edges: Vec<[u32; 2]>,
    /// Edge `k`'s faces are `faces[face_offsets[k]..face_offsets[k + 1]]`.
    face_offsets: Vec<u32>,
    /// A face and the unit direction in its plane from the edge towards its third vertex.
    faces: Vec<(u32, Vec3)>,
}

/// The edge table of the triangles `tris` over `verts` (m).
fn edge_table(verts: &[Vec3], tris: &[[u32; 3]]) -> EdgeTable {
    let mut all: Vec<([u32; 2], u32)> = Vec::with_capacity(tris.len() * 3);
    for (k, t) in tris.iter().enumerate() {
        for e in 0..3 {
            all.push((tri_edge(t, e), k as u32));
        }
    }
    all.sort_unstable();
    let mut edges: Vec<[u32; 2]> = Vec::new();
    let mut edge_face_offsets = vec![0u32];
    let mut edge_faces = Vec::new();
    for (pair, face) in &all {
        if edges.last() != Some(pair) {
            if !edges.is_empty() {
                edge_face_offsets.push(edge_faces.len() as u32);
            }
            edges.push(*pair);
        }
        let t = tris[*face as usize];
        let third = t.iter().copied().find(|v| !pair.contains(v)).unwrap();
        let (p, q, o) = (
            verts[pair[0] as usize],
            verts[pair[1] as usize],
            verts[third as usize],
        );
        let e = (q - p).normalize();
        let u = (o - p) - e * (o - p).dot(&e);
        edge_faces.push((*face, u.normalize()));
    }
    edge_face_offsets.push(edge_faces.len() as u32);
    EdgeTable {
        edges,
        face_offsets: edge_face_offsets,
        faces: edge_faces,
    }
}

/// For each vertex of `verts` (m), the unit directions of its `edges`:
/// `dirs[offsets[v]..offsets[v + 1]]`.
fn vertex_directions(verts: &[Vec3], edges: &[[u32; 2]]) -> (Vec<u32>, Vec<Vec3>) {
    let mut count = vec![0u32; verts.len() + 1];
    for e in edges {
        count[e[0] as usize + 1] += 1;
        count[e[1] as usize + 1] += 1;
    }
    for k in 0..verts.len() {
        count[k + 1] += count[k];
    }
    let mut fill = count.clone();
    let mut vertex_dirs = vec![Vec3::zeros(); *count.last().unwrap() as usize];
    for e in edges {
        let (a, b) = (verts[e[0] as usize], verts[e[1] as usize]);
        let d = (b - a).normalize();
        vertex_dirs[fill[e[0] as usize] as usize] = d;
        fill[e[0] as usize] += 1;
        vertex_dirs[fill[e[1] as usize] as usize] = -d;
        fill[e[1] as usize] += 1;
    }
    (count, vertex_dirs)
}

impl MeshSurface {
    /// Builds the surface of `mesh` (local frame = the mesh's coordinates) at the identity pose.
    /// The mesh must be welded and free of degenerate triangles (as [`super::load_mesh`]
    /// returns it).
    pub fn new(mesh: &TriangleMesh, side: Side) -> Self {
        let verts = &mesh.vertices;
        let tris = &mesh.triangles;
        let trimesh = TriMesh::new(verts.iter().map(pv).collect(), tris.clone())
            .expect("a mesh with at least one triangle");
        let face_normal: Vec<Vec3> = tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| verts[i as usize]);
                (b - a).cross(&(c - a)).normalize()
            })
            .collect();
        let EdgeTable {
            edges,
            face_offsets: edge_face_offsets,
            faces: edge_faces,
        } = edge_table(verts, tris);
        let edge_id = |pair: [u32; 2]| edges.binary_search(&pair).unwrap() as u32;
        let tri_edges = tris
            .iter()
            .map(|t| [0, 1, 2].map(|e| edge_id(tri_edge(t, e))))
            .collect();
        let (count, vertex_dirs) = vertex_directions(verts, &edges);
        let aabb = trimesh.local_aabb();
        let reach = verts.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let mut s = MeshSurface {
            mesh: trimesh,
            face_normal,
            tri_edges,
            edges,
            edge_face_offsets,
            edge_faces,
            vertex_offsets: count,
            vertex_dirs,
            side,
            local_min: nv(aabb.mins),
            local_max: nv(aabb.maxs),
            index: None,
            rotation: Matrix3::identity(),
            translation: Vec3::zeros(),
            world_min: Vec3::zeros(),
            world_max: Vec3::zeros(),
            reach,
            travel: 0.0,
        };
        s.set_pose(&UnitQuaternion::identity(), &Vec3::zeros());
        s
    }

    /// Builds the cell index for spheres of radius up to `max_radius` (m): contact queries
    /// of such spheres then look up one cell instead of descending the BVH (larger spheres
    /// still use the BVH).
    pub fn build_index(&mut self, max_radius: f64) {
        if max_radius > 0.0 && max_radius.is_finite() {
            let cells = CellIndex::build(&self.mesh, self.local_min, self.local_max, max_radius);
            self.index = Some(IndexSlot {
                margin: max_radius,
                cells: OnceLock::from(cells),
            });
        }
    }

    /// The cell index, built again first if the surface was just restored from a checkpoint.
    #[inline]
    fn index(&self) -> Option<&CellIndex> {
        self.index.as_ref().map(|slot| {
            slot.cells.get_or_init(|| {
                CellIndex::build(&self.mesh, self.local_min, self.local_max, slot.margin)
            })
        })
    }

    /// Builds the cell index (see [`MeshSurface::build_index`]) unless one already serves
    /// spheres of radius `max_radius` (m). A grown index gets [`INDEX_HEADROOM`] × the
    /// radius, so that a feed of slightly larger spheres does not rebuild it each time.
    pub fn ensure_index(&mut self, max_radius: f64) {
        match &self.index {
            Some(ix) if ix.margin >= max_radius => {}
            Some(_) => self.build_index(max_radius * INDEX_HEADROOM),
            None => self.build_index(max_radius),
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.mesh.indices().len()
    }

    /// The parry mesh (local frame).
    pub fn trimesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// Which side particles touch.
    pub fn side(&self) -> Side {
        self.side
    }

    /// Places the mesh: world = rotation · local + translation.
    pub fn set_pose(&mut self, rotation: &UnitQuaternion<f64>, translation: &Vec3) {
        let rotation = *rotation.to_rotation_matrix().matrix();
        // A point p (local) moves by ΔR·p + Δt: at most ‖ΔR‖₂·|p| + |Δt|. ΔR = (Q − I)·R
        // with Q a rotation, whose two nonzero singular values are equal, so ‖ΔR‖₂ is
        // ‖ΔR‖_F / √2 (the Frobenius norm computed from the difference keeps its accuracy
        // at small angles; TRAVEL_SAFETY covers its rounding).
        let spin = (rotation - self.rotation).norm() * std::f64::consts::FRAC_1_SQRT_2;
        self.travel +=
            ((translation - self.translation).norm() + spin * self.reach) * (1.0 + TRAVEL_SAFETY);
        self.rotation = rotation;
        self.translation = *translation;
        let (lo, hi) = (self.local_min, self.local_max);
        let mut wmin = Vec3::repeat(f64::INFINITY);
        let mut wmax = Vec3::repeat(f64::NEG_INFINITY);
        for k in 0..8 {
            let c = Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let w = self.rotation * c + self.translation;
            wmin = wmin.inf(&w);
            wmax = wmax.sup(&w);
        }
        self.world_min = wmin;
        self.world_max = wmax;
    }

    /// Running bound on how far any point of the surface has moved since it was built, m:
    /// between two readings, no point moved farther than their difference.
    pub fn travel(&self) -> f64 {
        self.travel
    }

    /// A lower bound on the distance from `x` (world) to the surface at its pose, m: from
    /// the cell index's clearances (see [`CellIndex`]) and the local bounding box.
    pub fn distance_lower_bound(&self, x: &Vec3) -> f64 {
        self.coarse_bound(&self.to_local(x), f64::INFINITY)
    }

    /// A lower bound on the distance from `x` (world) to the surface at its pose, m, that is
    /// the distance itself (to rounding) where that is below `exact_below` (m). The bounding
    /// box and the cell index settle the far points; only the near ones pay for the exact
    /// distance (a descent of the mesh's BVH).
    pub fn distance_lower_bound_within(&self, x: &Vec3, exact_below: f64) -> f64 {
        let xl = self.to_local(x);
        let bound = self.coarse_bound(&xl, exact_below);
        self.exact_within(&xl, bound, exact_below)
    }

    /// [`Self::distance_lower_bound_within`] of each point of `xs` (world), point q's exact
    /// distance below `exact_below[q]` (m), into `out`: the same bits, but the cell
    /// clearances of a block of points are read first, in a short loop whose cache misses
    /// overlap (a large part's cells are tens of megabytes), and the bounds worked out after.
    pub fn distance_lower_bounds_within(&self, xs: &[Vec3], exact_below: &[f64], out: &mut [f64]) {
        const BLOCK: usize = 64;
        let index = self.index();
        let blocks = xs.chunks(BLOCK).zip(exact_below.chunks(BLOCK));
        for ((xs, beats), out) in blocks.zip(out.chunks_mut(BLOCK)) {
            // Per point: its local position, the box's bound, and (where the box's bound is
            // below the point's `exact_below`) P(x) and the cell holding it.
            let mut cells = [(Vec3::zeros(), 0.0, None); BLOCK];
            for ((x, &beat), cell) in xs.iter().zip(beats).zip(&mut cells) {
                let xl = self.to_local(x);
                let outside = self.box_bound(&xl);
                let lookup = match index {
                    Some(ix) if outside < beat => Some(ix.locate(&xl)),
                    _ => None,
                };
                *cell = (xl, outside, lookup);
            }
            // The cells' clearances alone: a loop of a few instructions a point, so that many
            // of their cache misses are in flight at once.
            let mut clear = [0u8; BLOCK];
            if let Some(ix) = index {
                for (c, (_, _, lookup)) in clear.iter_mut().zip(&cells) {
                    *c = lookup.map_or(0, |(_, cell)| ix.clearance_at(cell));
                }
            }
            for ((o, &beat), ((xl, outside, lookup), c)) in
                out.iter_mut().zip(beats).zip(cells.iter().zip(clear))
            {
                let bound = match (index, lookup) {
                    (Some(ix), Some((p, _))) => outside.max(ix.bound_from(xl, p, c)),
                    _ => *outside,
                };
                *o = self.exact_within(xl, bound, beat);
            }
        }
    }

    /// `bound` (m) from the coarse bounds at `xl` (local), or the exact distance where that
    /// is below `exact_below` (m).
    #[inline(always)]
    fn exact_within(&self, xl: &Vec3, bound: f64, exact_below: f64) -> f64 {
        if !(bound < exact_below) {
            return bound;
        }
        let exact = self.mesh.distance_to_local_point(pv(xl), false);
        bound.max(exact * (1.0 - CLEAR_SAFETY))
    }

    /// The local-frame point of `x` (world).
    #[inline]
    fn to_local(&self, x: &Vec3) -> Vec3 {
        self.rotation.tr_mul(&(x - self.translation))
    }

    /// The bounding box's bound on the distance from `xl` (local), m, raised by the cell
    /// index's where the box's is below `beat` (m): the box alone spares the index's lookup
    /// (a cache miss in a large grid) when it already reaches `beat`.
    fn coarse_bound(&self, xl: &Vec3, beat: f64) -> f64 {
        let outside = self.box_bound(xl);
        match self.index() {
            Some(ix) if outside < beat => outside.max(ix.distance_lower_bound(xl)),
            _ => outside,
        }
    }

    /// The local bounding box's bound on the distance from `xl` (local), m.
    #[inline(always)]
    fn box_bound(&self, xl: &Vec3) -> f64 {
        (self.local_min - xl)
            .sup(&(xl - self.local_max))
            .sup(&Vec3::zeros())
            .norm()
            * (1.0 - CLEAR_SAFETY)
    }

    /// World-frame bounding box of the mesh at its pose (conservative), m.
    pub fn world_aabb(&self) -> (Vec3, Vec3) {
        (self.world_min, self.world_max)
    }

    /// World positions of the vertices at the current pose (outputs).
    pub fn world_vertices(&self) -> Vec<Vec3> {
        self.mesh
            .vertices()
            .iter()
            .map(|v| self.rotation * nv(*v) + self.translation)
            .collect()
    }

    /// Triangles as vertex indices.
    pub fn triangles(&self) -> &[[u32; 3]] {
        self.mesh.indices()
    }

    /// Calls `f` with every contact of a sphere at `x` (world) of radius `r`: one per smooth
    /// region of the mesh it touches.
    #[inline]
    pub fn for_each_contact(&self, x: &Vec3, r: f64, mut f: impl FnMut(MeshContact)) {
        if sphere_outside_box(&self.world_min, &self.world_max, x, r) {
            return;
        }
        let xl = self.to_local(x);
        match self.index() {
            Some(ix) if r <= ix.margin => {
                let near = ix.near(&xl);
                if !near.is_empty() {
                    self.contacts_among(near.iter().copied(), &xl, r, &mut f);
                }
            }
            _ => {
                let query = Aabb::new(
                    PVec::new(xl.x - r, xl.y - r, xl.z - r),
                    PVec::new(xl.x + r, xl.y + r, xl.z + r),
                );
                self.contacts_among(self.mesh.bvh().intersect_aabb(&query), &xl, r, &mut f);
            }
        }
    }

    /// The contacts of a sphere at `xl` (local) of radius `r` with the triangles `near`.
    #[inline]
    fn contacts_among(
        &self,
        near: impl Iterator<Item = u32>,
        xl: &Vec3,
        r: f64,
        f: &mut impl FnMut(MeshContact),
    ) {
        let xl = *xl;
        let r2 = r * r;
        let mut inline = [NO_CANDIDATE; INLINE];
        let mut spill: Vec<Candidate> = Vec::new();
        let mut n = 0;
        let px = pv(&xl);
        for t in near {
            let Some(c) = self.candidate(t, &xl, px, r2) else {
                continue;
            };
            if n < INLINE {
                inline[n] = c;
            } else {
                if n == INLINE {
                    spill.extend_from_slice(&inline);
                }
                spill.push(c);
            }
            n += 1;
        }
        let list: &mut [Candidate] = if n > INLINE {
            &mut spill
        } else {
            &mut inline[..n]
        };
        if list.len() > 1 {
            list.sort_unstable_by_key(|c| (c.feature.rank(), c.tri));
        }
        let same = (SAME_POINT * r).powi(2);
        let mut taken = 0;
        for k in 0..list.len() {
            let c = list[k];
            if list.len() > 1 && !self.keeps(&c, &list[..taken], &xl, same) {
                continue;
            }
            list[taken] = c;
            taken += 1;
            f(self.contact(&c, &xl, r));
        }
    }

    /// The closest point of triangle `t` to the sphere at `xl` (local frame, `px` the same
    /// point for parry) with squared radius `r2` (m²), if the sphere reaches it from a side
    /// the mesh takes contacts on.
    #[inline(always)]
    fn candidate(&self, t: u32, xl: &Vec3, px: PVec, r2: f64) -> Option<Candidate> {
        let xl = *xl;
        // The sphere must reach the triangle's plane (one dot product spares the projection
        // for most of the triangles a cell lists).
        let idx = self.mesh.indices()[t as usize];
        let a = nv(self.mesh.vertices()[idx[0] as usize]);
        let h = (xl - a).dot(&self.face_normal[t as usize]);
        if h * h >= r2 {
            return None;
        }
        let tri = self.mesh.triangle(t);
        let (proj, loc) = tri.project_local_point_and_get_location(px, false);
        let p = nv(proj.point);
        let d2 = (xl - p).norm_squared();
        if d2 >= r2 {
            return None;
        }
        if self.side != Side::Both {
            let s = (xl - p).dot(&self.face_normal[t as usize]);
            let keep = match self.side {
                Side::Front => s > 0.0,
                _ => s < 0.0,
            };
            if !keep {
                return None;
            }
        }
        let feature = match loc {
            TrianglePointLocation::OnVertex(i) => Feature::Vertex(idx[i as usize]),
            TrianglePointLocation::OnEdge(e, _) => {
                Feature::Edge(self.tri_edges[t as usize][e as usize])
            }
            _ => Feature::Face(t),
        };
        Some(Candidate {
            feature,
            tri: t,
            point: p,
            dist2: d2,
        })
    }

    /// The contact of the sphere at `xl` (local frame) of radius `r` (m) with kept candidate
    /// `c`, in the world frame.
    #[inline(always)]
    fn contact(&self, c: &Candidate, xl: &Vec3, r: f64) -> MeshContact {
        let d = c.dist2.sqrt();
        let local_normal = if d > 0.0 {
            (xl - c.point) / d
        } else {
            match self.side {
                Side::Back => -self.face_normal[c.tri as usize],
                _ => self.face_normal[c.tri as usize],
            }
        };
        MeshContact {
            point: self.rotation * c.point + self.translation,
            normal: self.rotation * local_normal,
            overlap: r - d,
            feature: c.feature,
        }
    }

    /// Whether candidate `c` is a contact of its own, given the contacts already taken.
    fn keeps(&self, c: &Candidate, taken: &[Candidate], xl: &Vec3, same: f64) -> bool {
        if taken
            .iter()
            .any(|t| t.feature == c.feature || (t.point - c.point).norm_squared() <= same)
        {
            return false;
        }
        if !matches!(c.feature, Feature::Face(_))
            && taken.iter().any(|t| match t.feature {
                Feature::Face(f) => self.on_face(f, &c.point, same),
                _ => false,
            })
        {
            // On a face already taken: the same smooth region, across an unwelded seam.
            return false;
        }
        let n = xl - c.point;
        let len = n.norm();
        match c.feature {
            Feature::Face(_) => true,
            Feature::Edge(e) => {
                let faces = self.edge_faces(e);
                if taken.iter().any(
                    |t| matches!(t.feature, Feature::Face(f) if faces.iter().any(|(g, _)| *g == f)),
                ) {
                    return false;
                }
                faces.iter().all(|(_, u)| n.dot(u) <= DESCENT_COS * len)
            }
            Feature::Vertex(v) => {
                let on = |t: &Candidate| match t.feature {
                    Feature::Face(f) => self.mesh.indices()[f as usize].contains(&v),
                    Feature::Edge(e) => self.edges[e as usize].contains(&v),
                    Feature::Vertex(_) => false,
                };
                if taken.iter().any(on) {
                    return false;
                }
                let (a, b) = (
                    self.vertex_offsets[v as usize] as usize,
                    self.vertex_offsets[v as usize + 1] as usize,
                );
                self.vertex_dirs[a..b]
                    .iter()
                    .all(|d| n.dot(d) <= DESCENT_COS * len)
            }
        }
    }

    /// Whether `p` (local) lies on triangle `f` to within √`tol2`.
    fn on_face(&self, f: u32, p: &Vec3, tol2: f64) -> bool {
        let (proj, _) = self
            .mesh
            .triangle(f)
            .project_local_point_and_get_location(pv(p), false);
        (nv(proj.point) - p).norm_squared() <= tol2
    }

    fn edge_faces(&self, e: u32) -> &[(u32, Vec3)] {
        let (a, b) = (
            self.edge_face_offsets[e as usize] as usize,
            self.edge_face_offsets[e as usize + 1] as usize,
        );
        &self.edge_faces[a..b]
    }
}

/// Whether a sphere at `x` of radius `r` lies wholly outside the axis-aligned box `lo`–`hi`
/// along some axis (m): then it touches nothing inside the box.
#[inline]
pub fn sphere_outside_box(lo: &Vec3, hi: &Vec3, x: &Vec3, r: f64) -> bool {
    (0..3).any(|k| x[k] + r < lo[k] || x[k] - r > hi[k])
}

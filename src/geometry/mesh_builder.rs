//! Building triangle meshes from simple solids (boxes, cylinder shells, annuli, frusta) and
//! writing them as binary STL: the generated machine parts (the AT60, the repose tube).

use crate::error::{Error, Result};
use crate::plot::Segment;
use crate::Vec3;
use std::path::Path;

/// A triangle soup with shared vertices, in the units the builder was given (mm here).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshBuilder {
    /// Vertex coordinates.
    pub vertices: Vec<Vec3>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl MeshBuilder {
    fn vertex(&mut self, p: Vec3) -> u32 {
        self.vertices.push(p);
        (self.vertices.len() - 1) as u32
    }

    /// Adds a quad a-b-c-d (counter-clockwise seen from outside) as two triangles.
    pub fn quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3) {
        let (ia, ib, ic, id) = (
            self.vertex(a),
            self.vertex(b),
            self.vertex(c),
            self.vertex(d),
        );
        self.triangles.push([ia, ib, ic]);
        self.triangles.push([ia, ic, id]);
    }

    /// Adds a triangle.
    pub fn triangle(&mut self, a: Vec3, b: Vec3, c: Vec3) {
        let (ia, ib, ic) = (self.vertex(a), self.vertex(b), self.vertex(c));
        self.triangles.push([ia, ib, ic]);
    }

    /// Appends another mesh.
    pub fn append(&mut self, other: &MeshBuilder) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }

    /// A closed box given by its centre, its three unit axes and half extents.
    pub fn oriented_box(centre: Vec3, axes: [Vec3; 3], half: [f64; 3]) -> Self {
        let mut m = MeshBuilder::default();
        let corner = |sx: f64, sy: f64, sz: f64| {
            centre + axes[0] * (sx * half[0]) + axes[1] * (sy * half[1]) + axes[2] * (sz * half[2])
        };
        // Six faces, each counter-clockwise seen from outside.
        let faces = [
            [(1., -1., -1.), (1., 1., -1.), (1., 1., 1.), (1., -1., 1.)],
            [
                (-1., -1., -1.),
                (-1., -1., 1.),
                (-1., 1., 1.),
                (-1., 1., -1.),
            ],
            [(-1., 1., -1.), (-1., 1., 1.), (1., 1., 1.), (1., 1., -1.)],
            [
                (-1., -1., -1.),
                (1., -1., -1.),
                (1., -1., 1.),
                (-1., -1., 1.),
            ],
            [(-1., -1., 1.), (1., -1., 1.), (1., 1., 1.), (-1., 1., 1.)],
            [
                (-1., -1., -1.),
                (-1., 1., -1.),
                (1., 1., -1.),
                (1., -1., -1.),
            ],
        ];
        for f in faces {
            let [a, b, c, d] = f.map(|(x, y, z)| corner(x, y, z));
            m.quad(a, b, c, d);
        }
        m
    }

    /// An axis-aligned box.
    pub fn aabb(min: Vec3, max: Vec3) -> Self {
        MeshBuilder::oriented_box(
            (min + max) * 0.5,
            [Vec3::x(), Vec3::y(), Vec3::z()],
            [
                (max.x - min.x) / 2.0,
                (max.y - min.y) / 2.0,
                (max.z - min.z) / 2.0,
            ],
        )
    }

    /// A cylindrical shell (surface only) about the y axis through `centre` (x, z), radius
    /// `r`, from y0 to y1, over angles a0..a1 (rad, measured from +x towards +z), in `n`
    /// segments.
    pub fn cylinder_y(centre: (f64, f64), r: f64, y: (f64, f64), a: (f64, f64), n: usize) -> Self {
        let mut m = MeshBuilder::default();
        let p =
            |ang: f64, yy: f64| Vec3::new(centre.0 + r * ang.cos(), yy, centre.1 + r * ang.sin());
        for k in 0..n {
            let a0 = a.0 + (a.1 - a.0) * k as f64 / n as f64;
            let a1 = a.0 + (a.1 - a.0) * (k + 1) as f64 / n as f64;
            m.quad(p(a0, y.0), p(a0, y.1), p(a1, y.1), p(a1, y.0));
        }
        m
    }

    /// A flat annulus (or disk when `r_in` = 0) in the plane y = `y` about (x, z) = `centre`.
    pub fn annulus_y(centre: (f64, f64), r_in: f64, r_out: f64, y: f64, n: usize) -> Self {
        let mut m = MeshBuilder::default();
        let p = |r: f64, ang: f64| Vec3::new(centre.0 + r * ang.cos(), y, centre.1 + r * ang.sin());
        let tau = std::f64::consts::TAU;
        for k in 0..n {
            let a0 = tau * k as f64 / n as f64;
            let a1 = tau * (k + 1) as f64 / n as f64;
            if r_in > 0.0 {
                m.quad(p(r_in, a0), p(r_out, a0), p(r_out, a1), p(r_in, a1));
            } else {
                m.triangle(p(0.0, 0.0), p(r_out, a0), p(r_out, a1));
            }
        }
        m
    }

    /// Rotates the mesh about the y axis through (x, z) = `centre` by `angle` (rad).
    pub fn rotated_y(mut self, centre: (f64, f64), angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        for v in &mut self.vertices {
            let (dx, dz) = (v.x - centre.0, v.z - centre.1);
            v.x = centre.0 + c * dx - s * dz;
            v.z = centre.1 + s * dx + c * dz;
        }
        self
    }

    /// Segments where the plane y = `y` cuts the mesh, as (x, z) pairs.
    pub fn section_y(&self, y: f64) -> Vec<Segment> {
        section_y(
            self.triangles
                .iter()
                .map(|t| t.map(|i| self.vertices[i as usize])),
            y,
        )
    }

    /// Writes the mesh as binary STL.
    pub fn write_stl(&self, path: &Path) -> Result<()> {
        let tris: Vec<stl_io::Triangle> = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                let n = (b - a)
                    .cross(&(c - a))
                    .try_normalize(0.0)
                    .unwrap_or(Vec3::z());
                let v = |p: Vec3| stl_io::Vertex::new([p.x as f32, p.y as f32, p.z as f32]);
                stl_io::Triangle {
                    normal: stl_io::Normal::new([n.x as f32, n.y as f32, n.z as f32]),
                    vertices: [v(a), v(b), v(c)],
                }
            })
            .collect();
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        let mut f = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        stl_io::write_stl(&mut f, tris.iter()).map_err(|e| Error::io(path, e))
    }
}

/// Segments where the plane y = `y` cuts `triangles`, as (x, z) pairs.
pub fn section_y(triangles: impl Iterator<Item = [Vec3; 3]>, y: f64) -> Vec<Segment> {
    let mut out = Vec::new();
    for t in triangles {
        let d = t.map(|v| v.y - y);
        let mut pts = Vec::with_capacity(2);
        for k in 0..3 {
            let (a, b) = (k, (k + 1) % 3);
            if (d[a] < 0.0) != (d[b] < 0.0) {
                let s = d[a] / (d[a] - d[b]);
                let p = t[a] + (t[b] - t[a]) * s;
                pts.push((p.x, p.z));
            }
        }
        if pts.len() == 2 {
            out.push((pts[0], pts[1]));
        }
    }
    out
}

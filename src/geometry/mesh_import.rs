//! Mesh import: STL (binary and ASCII, through `stl_io`) and OBJ (through `tobj`), scaled to
//! metres, with duplicate vertices welded so that the mesh has topology (shared edges and
//! vertices), degenerate triangles dropped with a warning, and non-finite or empty meshes
//! refused.

use crate::field_check;
use crate::Vec3;
use rustc_hash::FxHashMap;
use std::path::{Path, PathBuf};

/// A triangle is degenerate when |AB × AC| ≤ this × (longest edge)², i.e. its vertices are
/// collinear to about single-precision rounding (CAD exports are f32).
const DEGENERATE_RELATIVE_AREA: f64 = 1e-12;

/// A welded triangle mesh in metres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions, m (each distinct position once).
    pub vertices: Vec<Vec3>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// A mesh as read from a file, with what was dropped on the way.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImportedMesh {
    /// The mesh.
    pub mesh: TriangleMesh,
    /// Warnings (degenerate triangles dropped), one line each.
    pub warnings: Vec<String>,
}

/// Why a mesh could not be imported. Each names the mesh file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The file could not be opened or read.
    #[error("mesh file {}: cannot read: {message}", path.display())]
    Read {
        /// The mesh file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
    /// The file is not a valid STL or OBJ file.
    #[error("mesh file {}: cannot parse: {message}", path.display())]
    Parse {
        /// The mesh file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
    /// The extension is neither `.stl` nor `.obj`.
    #[error("mesh file {}: unknown format (expected .stl or .obj)", path.display())]
    Format {
        /// The mesh file.
        path: PathBuf,
    },
    /// The unit scale is not a positive finite number.
    #[error("mesh file {}: scale must be positive and finite, got {scale}", path.display())]
    Scale {
        /// The mesh file.
        path: PathBuf,
        /// The scale given.
        scale: f64,
    },
    /// A vertex has a NaN or infinite coordinate.
    #[error("mesh file {}: non-finite coordinate: {detail}", path.display())]
    NonFinite {
        /// The mesh file.
        path: PathBuf,
        /// Where (triangle and vertex, or the reader's words).
        detail: String,
    },
    /// No triangle with a non-zero area is left.
    #[error(
        "mesh file {}: no valid triangle ({total} triangles read, all of zero area)",
        path.display()
    )]
    Empty {
        /// The mesh file.
        path: PathBuf,
        /// Triangles read.
        total: usize,
    },
}

/// Reads `path` (`.stl` binary or ASCII, or `.obj`) and scales its coordinates by `scale`
/// (e.g. 0.001 for a CAD export in millimetres).
pub fn load_mesh(path: &Path, scale: f64) -> Result<ImportedMesh, MeshError> {
    field_check::positive("scale", scale).map_err(|_| MeshError::Scale {
        path: path.to_path_buf(),
        scale,
    })?;
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let soup = match ext.as_str() {
        "stl" => read_stl(path)?,
        "obj" => read_obj(path)?,
        _ => {
            return Err(MeshError::Format {
                path: path.to_path_buf(),
            })
        }
    };
    weld(path, &soup, scale)
}

/// Triangles of an STL file, as single-precision corners in file order.
fn read_stl(path: &Path) -> Result<Vec<[[f32; 3]; 3]>, MeshError> {
    let read_err = |e: std::io::Error| MeshError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    // stl_io refuses NaN and infinite ASCII coordinates itself; say so in our words.
    let parse_err = |e: std::io::Error| {
        let message = e.to_string();
        if message.contains("finite") {
            MeshError::NonFinite {
                path: path.to_path_buf(),
                detail: message,
            }
        } else {
            MeshError::Parse {
                path: path.to_path_buf(),
                message,
            }
        }
    };
    let file = std::fs::File::open(path).map_err(read_err)?;
    let mut reader = std::io::BufReader::new(file);
    let triangles = stl_io::create_stl_reader(&mut reader).map_err(parse_err)?;
    let mut out = Vec::new();
    for t in triangles {
        let t = t.map_err(parse_err)?;
        out.push([t.vertices[0].0, t.vertices[1].0, t.vertices[2].0]);
    }
    Ok(out)
}

/// Triangles of an OBJ file (every object, faces triangulated), in file order.
fn read_obj(path: &Path) -> Result<Vec<[[f32; 3]; 3]>, MeshError> {
    let file = std::fs::File::open(path).map_err(|e| MeshError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut reader = std::io::BufReader::new(file);
    let options = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| MeshError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut out = Vec::new();
    for m in &models {
        let p = &m.mesh.positions;
        let corner = |k: u32| -> Result<[f32; 3], MeshError> {
            let k = k as usize * 3;
            p.get(k..k + 3)
                .map(|s| [s[0], s[1], s[2]])
                .ok_or_else(|| MeshError::Parse {
                    path: path.to_path_buf(),
                    message: format!("face index {} out of range", k / 3),
                })
        };
        for f in m.mesh.indices.chunks_exact(3) {
            out.push([corner(f[0])?, corner(f[1])?, corner(f[2])?]);
        }
    }
    Ok(out)
}

/// Bit pattern of a coordinate for exact welding (−0 and +0 are the same point).
#[inline]
fn key(x: f64) -> u64 {
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

/// Scales the corners, then welds them (see [`weld_corners`]).
fn weld(path: &Path, soup: &[[[f32; 3]; 3]], scale: f64) -> Result<ImportedMesh, MeshError> {
    let corners: Vec<[Vec3; 3]> = soup
        .iter()
        .map(|tri| tri.map(|c| Vec3::new(c[0] as f64, c[1] as f64, c[2] as f64) * scale))
        .collect();
    weld_corners(path, &corners)
}

/// Builds a mesh from triangles given as corner coordinates in metres (tests, generated
/// geometry), with the same checks and welding as a file; `name` stands for the file.
pub fn mesh_from_triangles(name: &str, triangles: &[[Vec3; 3]]) -> Result<ImportedMesh, MeshError> {
    weld_corners(Path::new(name), triangles)
}

/// Refuses non-finite corners, drops zero-area triangles (with a warning) and welds corners
/// that coincide exactly into one vertex, numbering vertices in first-occurrence order.
fn weld_corners(path: &Path, triangles: &[[Vec3; 3]]) -> Result<ImportedMesh, MeshError> {
    let mut index: FxHashMap<[u64; 3], u32> = FxHashMap::default();
    let mut mesh = TriangleMesh::default();
    let mut degenerate = Vec::new();
    for (t, corners) in triangles.iter().enumerate() {
        if let Some(bad) = corners.iter().find(|c| !c.iter().all(|x| x.is_finite())) {
            return Err(MeshError::NonFinite {
                path: path.to_path_buf(),
                detail: format!(
                    "triangle {t} (0-based) has the vertex ({}, {}, {})",
                    bad.x, bad.y, bad.z
                ),
            });
        }
        let [a, b, c] = *corners;
        let longest = (b - a)
            .norm_squared()
            .max((c - a).norm_squared())
            .max((c - b).norm_squared());
        if !((b - a).cross(&(c - a)).norm() > DEGENERATE_RELATIVE_AREA * longest) {
            degenerate.push(t);
            continue;
        }
        let ids = corners.map(|p| {
            let k = [key(p.x), key(p.y), key(p.z)];
            *index.entry(k).or_insert_with(|| {
                mesh.vertices.push(p);
                (mesh.vertices.len() - 1) as u32
            })
        });
        if ids[0] == ids[1] || ids[1] == ids[2] || ids[0] == ids[2] {
            degenerate.push(t);
            continue;
        }
        mesh.triangles.push(ids);
    }
    if mesh.triangles.is_empty() {
        return Err(MeshError::Empty {
            path: path.to_path_buf(),
            total: triangles.len(),
        });
    }
    let mut warnings = Vec::new();
    if !degenerate.is_empty() {
        let shown: Vec<String> = degenerate.iter().take(5).map(|t| t.to_string()).collect();
        warnings.push(format!(
            "mesh file {}: dropped {} degenerate (zero-area) triangle(s) of {} (triangle {}{})",
            path.display(),
            degenerate.len(),
            triangles.len(),
            shown.join(", "),
            if degenerate.len() > 5 { ", …" } else { "" }
        ));
    }
    Ok(ImportedMesh { mesh, warnings })
}

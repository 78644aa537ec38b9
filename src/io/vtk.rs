//! VTK XML output for ParaView: unstructured grids (`.vtu`, base64 binary) of particles as
//! vertex cells (and, optionally, bonds as line cells), and the `.pvd` index of a series.

use crate::error::{Error, Result};
use base64::Engine;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A data array of a `.vtu` file.
pub enum Array<'a> {
    /// One f64 per item.
    Scalar(&'a str, Vec<f64>),
    /// Three f64 per item.
    Vector(&'a str, Vec<[f64; 3]>),
    /// One i32 per item.
    Int(&'a str, Vec<i32>),
}

impl Array<'_> {
    fn write(&self, xml: &mut String) {
        let (name, ty, comps, bytes): (&str, &str, usize, Vec<u8>) = match self {
            Array::Scalar(n, v) => (
                n,
                "Float64",
                1,
                v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            ),
            Array::Vector(n, v) => (
                n,
                "Float64",
                3,
                v.iter()
                    .flat_map(|x| x.iter().flat_map(|c| c.to_le_bytes()))
                    .collect(),
            ),
            Array::Int(n, v) => (
                n,
                "Int32",
                1,
                v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            ),
        };
        let _ = writeln!(
            xml,
            r#"        <DataArray type="{ty}" Name="{name}" NumberOfComponents="{comps}" format="binary">{}</DataArray>"#,
            encode(&bytes)
        );
    }
}

fn encode(bytes: &[u8]) -> String {
    let mut block = Vec::with_capacity(bytes.len() + 8);
    block.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
    block.extend_from_slice(bytes);
    base64::engine::general_purpose::STANDARD.encode(block)
}

/// One snapshot: points, optional line cells between point pairs, and their data.
pub struct Snapshot<'a> {
    /// Point coordinates, m.
    pub points: Vec<[f64; 3]>,
    /// Line cells as point-index pairs (after the one vertex cell per point).
    pub lines: Vec<[u32; 2]>,
    /// Data per point.
    pub point_data: Vec<Array<'a>>,
    /// Data per line cell (vertex cells get zeros).
    pub line_data: Vec<Array<'a>>,
}

impl Snapshot<'_> {
    /// Writes the `.vtu` file.
    pub fn write(&self, path: &Path) -> Result<()> {
        let np = self.points.len();
        let nl = self.lines.len();
        let mut xml = String::new();
        xml.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n");
        let _ = writeln!(
            xml,
            "    <Piece NumberOfPoints=\"{np}\" NumberOfCells=\"{}\">",
            np + nl
        );
        xml.push_str("      <Points>\n");
        Array::Vector("Points", self.points.clone()).write(&mut xml);
        xml.push_str("      </Points>\n      <Cells>\n");
        let mut conn: Vec<i32> = (0..np as i32).collect();
        conn.extend(self.lines.iter().flat_map(|l| [l[0] as i32, l[1] as i32]));
        let mut offsets: Vec<i32> = (1..=np as i32).collect();
        offsets.extend((1..=nl as i32).map(|k| np as i32 + 2 * k));
        let mut types = vec![1i32; np];
        types.extend(std::iter::repeat_n(3i32, nl));
        Array::Int("connectivity", conn).write(&mut xml);
        Array::Int("offsets", offsets).write(&mut xml);
        let type_bytes: Vec<u8> = types.iter().map(|t| *t as u8).collect();
        let _ = writeln!(
            xml,
            r#"        <DataArray type="UInt8" Name="types" format="binary">{}</DataArray>"#,
            encode(&type_bytes)
        );
        xml.push_str("      </Cells>\n      <PointData>\n");
        for a in &self.point_data {
            a.write(&mut xml);
        }
        xml.push_str("      </PointData>\n      <CellData>\n");
        for a in &self.line_data {
            let padded = match a {
                Array::Scalar(n, v) => Array::Scalar(
                    n,
                    std::iter::repeat_n(0.0, np)
                        .chain(v.iter().cloned())
                        .collect(),
                ),
                Array::Vector(n, v) => Array::Vector(
                    n,
                    std::iter::repeat_n([0.0; 3], np)
                        .chain(v.iter().cloned())
                        .collect(),
                ),
                Array::Int(n, v) => Array::Int(
                    n,
                    std::iter::repeat_n(0, np)
                        .chain(v.iter().cloned())
                        .collect(),
                ),
            };
            padded.write(&mut xml);
        }
        xml.push_str("      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        std::fs::write(path, xml).map_err(|e| Error::io(path, e))
    }
}

/// Triangle meshes as one `.vtu` (the machine's parts at their poses), with an integer per
/// triangle (the part index).
pub struct TriangleSnapshot {
    /// Vertex coordinates, m.
    pub points: Vec<[f64; 3]>,
    /// Triangles as vertex-index triples.
    pub triangles: Vec<[u32; 3]>,
    /// Part index of each triangle.
    pub part: Vec<i32>,
}

impl TriangleSnapshot {
    /// Writes the `.vtu` file.
    pub fn write(&self, path: &Path) -> Result<()> {
        let (np, nt) = (self.points.len(), self.triangles.len());
        let mut xml = String::new();
        xml.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n");
        let _ = writeln!(
            xml,
            "    <Piece NumberOfPoints=\"{np}\" NumberOfCells=\"{nt}\">"
        );
        xml.push_str("      <Points>\n");
        Array::Vector("Points", self.points.clone()).write(&mut xml);
        xml.push_str("      </Points>\n      <Cells>\n");
        let conn: Vec<i32> = self
            .triangles
            .iter()
            .flat_map(|t| t.map(|v| v as i32))
            .collect();
        Array::Int("connectivity", conn).write(&mut xml);
        Array::Int("offsets", (1..=nt as i32).map(|k| 3 * k).collect()).write(&mut xml);
        let _ = writeln!(
            xml,
            r#"        <DataArray type="UInt8" Name="types" format="binary">{}</DataArray>"#,
            encode(&vec![5u8; nt])
        );
        xml.push_str("      </Cells>\n      <CellData>\n");
        Array::Int("part", self.part.clone()).write(&mut xml);
        xml.push_str("      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        std::fs::write(path, xml).map_err(|e| Error::io(path, e))
    }
}

/// A `.pvd` collection that indexes a time series of `.vtu` files.
pub struct PvdIndex {
    path: PathBuf,
    entries: Vec<(f64, String)>,
}

impl PvdIndex {
    /// An index to be written at `path` (rewritten whole after each entry).
    pub fn new(path: &Path) -> Self {
        PvdIndex {
            path: path.to_path_buf(),
            entries: Vec::new(),
        }
    }

    /// An index holding `entries`, rewritten now (a resumed run); snapshot files numbered
    /// past them, left by the interrupted run, are removed (`NAME_*.vtu` for `NAME.pvd`).
    pub fn from_entries(path: &Path, entries: Vec<(f64, String)>) -> Result<Self> {
        let prefix = format!(
            "{}_",
            path.file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().into_owned())
        );
        let idx = PvdIndex {
            path: path.to_path_buf(),
            entries,
        };
        idx.write()?;
        if let Some(dir) = path.parent() {
            let keep: std::collections::HashSet<&str> =
                idx.entries.iter().map(|e| e.1.as_str()).collect();
            if let Ok(rd) = std::fs::read_dir(dir) {
                for e in rd.flatten() {
                    let name = e.file_name().to_string_lossy().into_owned();
                    if name.starts_with(&prefix)
                        && name.ends_with(".vtu")
                        && !keep.contains(name.as_str())
                    {
                        let _ = std::fs::remove_file(e.path());
                    }
                }
            }
        }
        Ok(idx)
    }

    /// Adds `file` (relative to the index) at `time` and rewrites the index.
    pub fn push(&mut self, time: f64, file: &str) -> Result<()> {
        self.entries.push((time, file.to_string()));
        self.write()
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the index is empty.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn write(&self) -> Result<()> {
        let mut xml = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (t, f) in &self.entries {
            let _ = writeln!(
                xml,
                "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{f}\"/>"
            );
        }
        xml.push_str("  </Collection>\n</VTKFile>\n");
        std::fs::write(&self.path, xml).map_err(|e| Error::io(&self.path, e))
    }
}

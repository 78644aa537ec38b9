//! Machine files (RON): parts (mesh, scale, material, side, drive), the machine's own
//! materials and interactions, and the averaging window of the per-part outputs.
//!
//! ```ron
//! Machine(
//!     materials: [(name: "steel", density: 7800, shear_modulus: 7.1e10, poisson: 0.3)],
//!     interactions: [(materials: ("glass", "steel"), restitution: 0.5, friction: 0.5)],
//!     parts: [
//!         (
//!             name: "drum",
//!             mesh: "../meshes/drum.stl",   // relative to this file
//!             scale: 0.001,                  // CAD in mm
//!             material: "steel",
//!             drive: Rotation(rpm: 60, axis: (0, 1, 0), ramp: 0.5),
//!         ),
//!     ],
//!     window: (1.0, 3.0),
//! )
//! ```

use super::drive::Drive;
use crate::error::InputError;
use crate::field_check::{
    finite_vector, increasing, not_empty, positive, Checked, FieldError, Nested,
};
use crate::geometry::{load_mesh, ImportedMesh, Side};
use crate::io::document::{self, Document, Override};
use crate::io::ron_paths::RonIndex;
use crate::model::{Interaction, Material};
use crate::scenario::region::Region;
use crate::Vec3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A machine as written in its RON file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Machine")]
pub struct MachineSpec {
    /// Materials of the parts (added to the scenario's; a name the scenario defines too must
    /// have the same values).
    #[serde(default)]
    pub materials: Vec<Material>,
    /// Interactions (added to the scenario's), typically part material × particle material.
    #[serde(default)]
    pub interactions: Vec<Interaction>,
    /// The parts.
    pub parts: Vec<PartSpec>,
    /// Time window (start, end), s, of the mean and RMS of the per-part outputs: every step's
    /// loads at the times t with start ≤ t < end count; the whole run by default.
    #[serde(default)]
    pub window: Option<(f64, f64)>,
    /// Named zones of the machine, m (for the sheller's outcome: where each pod's pieces are,
    /// e.g. "hopper", "drum", "under_concave"); a point belongs to the first zone holding it,
    /// or to "elsewhere". Empty: the sheller uses its `dimensions` (the AT60's layout).
    #[serde(default)]
    pub zones: Vec<Zone>,
}

/// A named region of a machine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Zone {
    /// Name used in the outputs.
    pub name: String,
    /// The region, m.
    pub region: Region,
}

/// One part: a mesh, its material and its drive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartSpec {
    /// Name used in outputs.
    pub name: String,
    /// Mesh file (.stl binary or ASCII, .obj), relative to the machine file.
    pub mesh: String,
    /// Unit scale of the mesh coordinates to metres (0.001 for millimetres).
    #[serde(default = "one")]
    pub scale: f64,
    /// Material name (the machine's or the scenario's).
    pub material: String,
    /// Which side particles touch (both by default).
    #[serde(default)]
    pub side: Side,
    /// Reference point of the reported torque for drives that do not turn, m (default the
    /// origin); a turning drive uses its axis centre.
    #[serde(default)]
    pub reference: Option<Vec3>,
    /// How the part moves.
    pub drive: Drive,
}

fn one() -> f64 {
    1.0
}

impl PartSpec {
    /// Checks the scale, the reference point and the drive; paths are relative to the part.
    pub fn validate(&self) -> Checked {
        positive("scale", self.scale)?;
        if let Some(r) = &self.reference {
            finite_vector("reference", r)?;
        }
        self.drive.validate().under("drive")
    }
}

/// A machine file loaded, checked and its meshes read.
pub struct LoadedMachine {
    /// The spec after overrides.
    pub spec: MachineSpec,
    /// The document (for located errors).
    pub doc: Document,
    /// Each part's mesh, in metres.
    pub meshes: Vec<ImportedMesh>,
}

impl MachineSpec {
    /// Loads a machine file with `overrides` (paths relative to the machine document).
    /// Errors name the machine file, the line and, where it can be told, the part.
    pub fn load(
        path: &Path,
        overrides: &[Override],
    ) -> Result<(MachineSpec, Document), InputError> {
        document::load::<MachineSpec>(path, overrides, &[]).map_err(|e| name_part(path, e))
    }

    /// Checks every value except materials of other files; errors name the field, its line
    /// and the part.
    pub fn validate(&self, doc: &Document) -> Result<(), InputError> {
        doc.check(self.check())
    }

    /// [`Self::validate`] with paths from the document's root.
    fn check(&self) -> Checked {
        for (k, m) in self.materials.iter().enumerate() {
            m.validate().under(format_args!("materials.{k}"))?;
        }
        for (k, it) in self.interactions.iter().enumerate() {
            it.validate().under(format_args!("interactions.{k}"))?;
        }
        not_empty("parts", &self.parts, "part")?;
        for (k, p) in self.parts.iter().enumerate() {
            let checked = if self.parts[..k].iter().any(|o| o.name == p.name) {
                Err(FieldError::new(
                    "name",
                    format!("part '{}' is defined twice", p.name),
                ))
            } else {
                p.validate()
            };
            checked
                .map_err(|e| e.context(format_args!("part '{}'", p.name)))
                .under(format_args!("parts.{k}"))?;
        }
        for (k, z) in self.zones.iter().enumerate() {
            z.region
                .validate()
                .under(format_args!("zones.{k}.region"))?;
            if self.zones[..k].iter().any(|o| o.name == z.name) {
                return Err(FieldError::new(
                    format!("zones.{k}.name"),
                    format!("zone '{}' is defined twice", z.name),
                ));
            }
        }
        match self.window {
            Some((start, end)) => increasing("window", "the window (start, end)", start, end),
            None => Ok(()),
        }
    }

    /// Reads every part's mesh (paths relative to the machine file).
    pub fn read_meshes(&self, doc: &Document) -> Result<Vec<ImportedMesh>, InputError> {
        self.parts
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let path = doc.dir().join(&p.mesh);
                load_mesh(&path, p.scale).map_err(|e| {
                    doc.error(
                        &format!("parts.{k}.mesh"),
                        format!("part '{}': {e}", p.name),
                    )
                })
            })
            .collect()
    }
}

/// Loads, validates and reads the meshes of the machine file at `path`.
pub fn load_machine(path: &Path, overrides: &[Override]) -> Result<LoadedMachine, InputError> {
    let (spec, doc) = MachineSpec::load(path, overrides)?;
    spec.validate(&doc)?;
    let meshes = spec.read_meshes(&doc)?;
    Ok(LoadedMachine { spec, doc, meshes })
}

/// Adds the name of the part an error falls in (by its line) to a parse error, so that an
/// unknown drive kind or a misspelt field names the part.
fn name_part(path: &Path, mut e: InputError) -> InputError {
    let (Some(line), None) = (e.line, &e.field) else {
        return e;
    };
    if e.file != path {
        return e;
    }
    let Ok(text) = std::fs::read_to_string(path) else {
        return e;
    };
    let index = RonIndex::new(&text);
    let line_of = |pos: usize| 1 + text[..pos.min(text.len())].matches('\n').count();
    let mut k = 0;
    while let Some(node) = index.get(&format!("parts.{k}")) {
        if line_of(node.span.start) <= line && line <= line_of(node.span.end) {
            let name = index
                .get(&format!("parts.{k}.name"))
                .map(|n| text[n.span.clone()].trim_matches('"').to_string())
                .unwrap_or_else(|| format!("#{k}"));
            let field = match index.get(&format!("parts.{k}.drive")) {
                Some(d) if line_of(d.span.start) <= line && line <= line_of(d.span.end) => {
                    e.message = format!("unknown or malformed drive: {}", e.message);
                    format!("parts.{k}.drive")
                }
                _ => format!("parts.{k}"),
            };
            e.field = Some(field);
            e.message = format!("part '{name}': {}", e.message);
            return e;
        }
        k += 1;
    }
    e
}

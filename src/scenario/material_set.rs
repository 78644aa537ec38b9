//! A set of materials with their interactions: the part of a scenario that a material file
//! (`materials/peanut.ron`) also holds, validated the same way.

use crate::error::InputError;
use crate::field_check::{not_empty, FieldError, Nested};
use crate::io::document::{self, Document, Override};
use crate::model::{Interaction, InteractionTable, Material};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Materials and the interactions between them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSet {
    /// Materials.
    pub materials: Vec<Material>,
    /// Interactions per unordered material pair.
    pub interactions: Vec<Interaction>,
}

impl MaterialSet {
    /// Loads a material file, with overrides.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<(Self, Document), InputError> {
        let (set, doc): (MaterialSet, Document) = document::load(path, overrides, &[])?;
        set.validate(&doc, "")?;
        Ok((set, doc))
    }

    /// Indices of the materials `names`, in order; a missing one is an error in `doc` (the
    /// material file) saying that `needed_by` ("a sheller") needs it.
    pub fn require(
        &self,
        doc: &Document,
        names: &[&str],
        needed_by: &str,
    ) -> Result<Vec<u16>, InputError> {
        names
            .iter()
            .map(|name| {
                self.index(name).ok_or_else(|| {
                    doc.error(
                        "materials",
                        format!("{needed_by} needs a material named '{name}'"),
                    )
                })
            })
            .collect()
    }

    /// Index of the material called `name`.
    pub fn index(&self, name: &str) -> Option<u16> {
        self.materials
            .iter()
            .position(|m| m.name == name)
            .map(|i| i as u16)
    }

    /// Checks every value; `prefix` is the dotted path of the set within its document
    /// (empty for a material file, where the fields sit at the top). Returns the material pairs
    /// that have an interaction.
    pub fn validate(&self, doc: &Document, prefix: &str) -> Result<Vec<(u16, u16)>, InputError> {
        doc.check(self.check().under(prefix))
    }

    /// [`Self::validate`] with paths relative to the set.
    fn check(&self) -> Result<Vec<(u16, u16)>, FieldError> {
        not_empty("materials", &self.materials, "material")?;
        for (k, m) in self.materials.iter().enumerate() {
            m.validate().under(format_args!("materials.{k}"))?;
            if self.materials[..k].iter().any(|o| o.name == m.name) {
                return Err(FieldError::new(
                    format!("materials.{k}.name"),
                    format!("material '{}' is defined twice", m.name),
                ));
            }
        }
        let known = |k: usize, slot: usize, name: &str| {
            self.index(name).ok_or_else(|| {
                FieldError::new(
                    format!("interactions.{k}.materials.{slot}"),
                    format!("unknown material '{name}'"),
                )
            })
        };
        let mut seen = Vec::new();
        for (k, it) in self.interactions.iter().enumerate() {
            let a = known(k, 0, &it.materials.0)?;
            let b = known(k, 1, &it.materials.1)?;
            it.validate().under(format_args!("interactions.{k}"))?;
            let key = (a.min(b), a.max(b));
            if seen.contains(&key) {
                return Err(FieldError::new(
                    format!("interactions.{k}.materials"),
                    format!(
                        "interaction between '{}' and '{}' is defined twice",
                        it.materials.0, it.materials.1
                    ),
                ));
            }
            seen.push(key);
        }
        Ok(seen)
    }

    /// Whether an interaction is defined between materials `a` and `b`.
    pub fn has_pair(&self, a: u16, b: u16) -> bool {
        self.interactions.iter().any(|it| {
            let (x, y) = (self.index(&it.materials.0), self.index(&it.materials.1));
            (x, y) == (Some(a), Some(b)) || (x, y) == (Some(b), Some(a))
        })
    }

    /// The interaction table (call after [`MaterialSet::validate`]).
    pub fn table(&self) -> InteractionTable {
        let resolved: Vec<((usize, usize), &Interaction)> = self
            .interactions
            .iter()
            .map(|it| {
                (
                    (
                        self.index(&it.materials.0).unwrap() as usize,
                        self.index(&it.materials.1).unwrap() as usize,
                    ),
                    it,
                )
            })
            .collect();
        InteractionTable::new(&self.materials, &resolved)
    }
}

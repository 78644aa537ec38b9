//! A scenario that names a machine file: the machine's materials and interactions join the
//! scenario's, its parts join the walls as boundary bodies, and its errors name the machine
//! file, the line and the part.

use super::{Prepared, Scenario};
use crate::error::InputError;
use crate::io::document::Document;
use crate::machine::{load_machine, LoadedMachine, Machine, MachineSpec, PartInput};
use crate::model::Interaction;

/// Prepares `scenario` with the machine file `path` (relative to the scenario file).
pub fn prepare_with_machine(
    scenario: &Scenario,
    doc: &Document,
    path: &str,
) -> Result<Prepared, InputError> {
    let file = doc.dir().join(path);
    if !file.is_file() {
        return Err(doc.error(
            "machine",
            format!("machine file {} not found", file.display()),
        ));
    }
    let loaded = load_machine(&file, &scenario.machine_overrides)?;
    let (spec, mdoc) = (&loaded.spec, &loaded.doc);
    let mut merged = scenario.clone();
    merged.machine = None;
    merged.machine_overrides.clear();
    merge_materials(&mut merged, spec, mdoc)?;
    let added = machine_interactions(&merged, spec, mdoc)?;
    let materials_of_parts = part_materials(&merged, spec, mdoc)?;
    merged.interactions.extend(added);
    let mut prep = merged.prepare_without_machine(doc)?;
    check_part_interactions(&prep, &merged, spec, &materials_of_parts, mdoc)?;
    prep.sim
        .attach_machine(machine_of(&loaded, &materials_of_parts));
    Ok(prep)
}

/// Adds the machine's materials to `merged`; one of the same name must have the same values.
fn merge_materials(
    merged: &mut Scenario,
    spec: &MachineSpec,
    mdoc: &Document,
) -> Result<(), InputError> {
    for (k, m) in spec.materials.iter().enumerate() {
        match merged.materials.iter().find(|o| o.name == m.name) {
            Some(o) if o != m => {
                return Err(mdoc.error(
                    &format!("materials.{k}"),
                    format!(
                        "material '{}' is also defined by the scenario, with other values",
                        m.name
                    ),
                ))
            }
            Some(_) => {}
            None => merged.materials.push(m.clone()),
        }
    }
    Ok(())
}

/// The machine's interactions, each between known materials of `merged` and defined once
/// (scenario and machine together).
fn machine_interactions(
    merged: &Scenario,
    spec: &MachineSpec,
    mdoc: &Document,
) -> Result<Vec<Interaction>, InputError> {
    let index = |name: &str| merged.material_index(name);
    let mut added = Vec::new();
    for (k, it) in spec.interactions.iter().enumerate() {
        let a = index(&it.materials.0);
        let b = index(&it.materials.1);
        for (slot, (id, name)) in [(a, &it.materials.0), (b, &it.materials.1)]
            .into_iter()
            .enumerate()
        {
            if id.is_none() {
                return Err(mdoc.error(
                    &format!("interactions.{k}.materials.{slot}"),
                    format!("unknown material '{name}'"),
                ));
            }
        }
        let key = {
            let (a, b) = (a.unwrap(), b.unwrap());
            (a.min(b), a.max(b))
        };
        let clash = merged
            .interactions
            .iter()
            .chain(&added)
            .any(
                |o: &Interaction| match (index(&o.materials.0), index(&o.materials.1)) {
                    (Some(x), Some(y)) => (x.min(y), x.max(y)) == key,
                    _ => false,
                },
            );
        if clash {
            return Err(mdoc.error(
                &format!("interactions.{k}.materials"),
                format!(
                    "interaction between '{}' and '{}' is defined twice (scenario or machine)",
                    it.materials.0, it.materials.1
                ),
            ));
        }
        added.push(it.clone());
    }
    Ok(added)
}

/// The material index in `merged` of each machine part.
fn part_materials(
    merged: &Scenario,
    spec: &MachineSpec,
    mdoc: &Document,
) -> Result<Vec<u16>, InputError> {
    let index = |name: &str| merged.material_index(name);
    let mut materials_of_parts = Vec::new();
    for (k, p) in spec.parts.iter().enumerate() {
        let m = index(&p.material).ok_or_else(|| {
            mdoc.error(
                &format!("parts.{k}.material"),
                format!("part '{}': unknown material '{}'", p.name, p.material),
            )
        })?;
        materials_of_parts.push(m);
    }
    Ok(materials_of_parts)
}

/// Every particle material of `prep` must interact with every part material.
fn check_part_interactions(
    prep: &Prepared,
    merged: &Scenario,
    spec: &MachineSpec,
    materials_of_parts: &[u16],
    mdoc: &Document,
) -> Result<(), InputError> {
    let mut present: Vec<u16> = prep.sim.particles.material.clone();
    present.sort_unstable();
    present.dedup();
    for (k, (p, &pm)) in spec.parts.iter().zip(materials_of_parts).enumerate() {
        for &m in &present {
            if !prep.sim.table.pair(m as usize, pm as usize).defined {
                return Err(mdoc.error(
                    &format!("parts.{k}.material"),
                    format!(
                        "part '{}': no interaction defined between '{}' and '{}'",
                        p.name, p.material, merged.materials[m as usize].name
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The machine of `loaded`, its parts of the materials `materials_of_parts`, with the mesh
/// import warnings.
fn machine_of(loaded: &LoadedMachine, materials_of_parts: &[u16]) -> Machine {
    let parts = loaded
        .spec
        .parts
        .iter()
        .zip(&loaded.meshes)
        .zip(materials_of_parts)
        .map(|((p, mesh), &material)| PartInput {
            name: p.name.clone(),
            mesh: mesh.mesh.clone(),
            material,
            side: p.side,
            reference: p.reference,
            drive: p.drive.clone(),
        })
        .collect();
    let mut machine = Machine::new(parts, loaded.spec.window);
    machine.add_warnings(
        loaded
            .meshes
            .iter()
            .flat_map(|m| m.warnings.iter().cloned()),
    );
    machine
}

//! `--set` paths address list elements by name: `parts[drum]` by a part's name,
//! `interactions[shell,steel]` by an interaction's material pair (either order); index paths
//! still work, and an unknown name is an error naming the override.

use arachis::io::document::Override;
use arachis::machine::spec::MachineSpec;
use arachis::scenario::MaterialSet;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn ov(s: &str) -> Vec<Override> {
    vec![Override::parse(s).unwrap()]
}

#[test]
fn interactions_by_material_pair_and_parts_by_name() {
    let file = root().join("materials/peanut.ron");
    let (set, _) =
        MaterialSet::load(&file, &ov("interactions[steel,shell].friction=0.25")).unwrap();
    let (base, _) = MaterialSet::load(&file, &[]).unwrap();
    let k = base
        .interactions
        .iter()
        .position(|i| {
            let (a, b) = (&i.materials.0, &i.materials.1);
            (a == "shell" && b == "steel") || (a == "steel" && b == "shell")
        })
        .unwrap();
    assert_eq!(set.interactions[k].friction, 0.25);
    assert_eq!(
        set.interactions
            .iter()
            .filter(|i| i.friction == 0.25)
            .count(),
        1,
        "only that pair changed"
    );
    let machine = root().join("machines/at60.ron");
    let (spec, _) = MachineSpec::load(&machine, &ov("parts[screen].scale=0.002")).unwrap();
    let screen = spec.parts.iter().find(|p| p.name == "screen").unwrap();
    assert_eq!(screen.scale, 0.002);
    // Index paths are unchanged.
    let (spec, _) = MachineSpec::load(&machine, &ov("parts.0.scale=0.002")).unwrap();
    assert_eq!(spec.parts[0].scale, 0.002);
}

#[test]
fn an_unknown_name_is_an_error_naming_the_override() {
    let machine = root().join("machines/at60.ron");
    let e = MachineSpec::load(&machine, &ov("parts[rotor].scale=0.002")).unwrap_err();
    let m = e.to_string();
    assert!(m.contains("--set parts[rotor].scale=0.002"), "{m}");
    assert!(m.contains("no element of 'parts' is named 'rotor'"), "{m}");
}

//! The VTK snapshots read back by an independent reader (vtkio): a bonded run's particle file
//! holds every sphere at its position with its radius, and one line cell per bond.

use std::path::Path;
use vtkio::model::{Attribute, DataSet, IOBuffer, VertexNumbers, Vtk};

fn grid(path: &Path) -> vtkio::model::UnstructuredGridPiece {
    let vtk = Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    match vtk.data {
        DataSet::UnstructuredGrid { pieces, .. } => match pieces.into_iter().next() {
            Some(vtkio::model::Piece::Inline(p)) => *p,
            _ => panic!("{}: no inline piece", path.display()),
        },
        _ => panic!("{}: not an unstructured grid", path.display()),
    }
}

fn f64s(b: &IOBuffer) -> Vec<f64> {
    match b {
        IOBuffer::F64(v) => v.clone(),
        IOBuffer::F32(v) => v.iter().map(|&x| x as f64).collect(),
        other => panic!("unexpected buffer {other:?}"),
    }
}

fn point_array(g: &vtkio::model::UnstructuredGridPiece, name: &str) -> Vec<f64> {
    g.data
        .point
        .iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => Some(f64s(&d.data)),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no point array {name}"))
}

#[test]
fn a_particle_snapshot_reads_back_with_an_independent_reader() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.ron");
    // A bonded 3 × 2 × 2 block resting above a floor, one snapshot at t = 0.
    std::fs::write(
        &path,
        r#"Scenario(
    materials: [(name: "shell", density: 1400.0, shear_modulus: 1.589e7, poisson: 0.35)],
    interactions: [(materials: ("shell", "shell"), restitution: 0.5, friction: 0.4,
        bond: (normal_stiffness: 7.81e10, shear_stiffness: 9.0e8, normal_strength: 2.17e5,
               shear_strength: 2.25e5))],
    particles: [Block(material: "shell", corner: (0, 0, 0.001), counts: (3, 2, 2), radius: 0.0002)],
    walls: [Plane(name: "floor", point: (0, 0, 0), normal: (0, 0, 1), material: "shell")],
    duration: 1e-5,
    output: (snapshot_every: 1.0),
)"#,
    )
    .unwrap();
    let (sc, doc) = arachis::scenario::Scenario::load(&path, &[]).unwrap();
    let prep = sc.prepare(&doc).unwrap();
    let sim = &prep.sim;
    let (n, bonds) = (sim.particles.len(), sim.bonds.list.len());
    assert_eq!(n, 12);
    let file = dir.path().join("p.vtu");
    arachis::run::particle_snapshot(sim).write(&file).unwrap();
    let g = grid(&file);
    let points = f64s(&g.points);
    assert_eq!(points.len(), 3 * n);
    for i in 0..n {
        let p = sim.particles.position[i];
        assert_eq!(&points[3 * i..3 * i + 3], p.as_slice(), "point {i}");
    }
    assert_eq!(point_array(&g, "radius"), sim.particles.radius);
    // One vertex cell per sphere, then one line per bond joining its two spheres.
    let (conn, offsets) = match &g.cells.cell_verts {
        VertexNumbers::XML {
            connectivity,
            offsets,
        } => (connectivity.clone(), offsets.clone()),
        other => panic!("{other:?}"),
    };
    assert_eq!(offsets.len(), n + bonds);
    assert!(bonds > 0);
    for (k, b) in sim.bonds.list.iter().enumerate() {
        let end = offsets[n + k] as usize;
        assert_eq!(conn[end - 2..end], [b.i as u64, b.j as u64], "bond {k}");
    }
}

//! Bonded clusters: energy conservation without damping, breakage rising with impact speed,
//! and bad bond input.

mod common;
use arachis::Vec3;
use common::*;

fn block(restitution: f64, friction: f64, strength: &str, scatter: &str, extra: &str) -> String {
    format!(
        r#"Scenario(
    materials: [
        (name: "shell", density: 1400.0, shear_modulus: 1.589e7, poisson: 0.35),
        (name: "steel", density: 7800.0, shear_modulus: 7.1e10, poisson: 0.3),
    ],
    interactions: [
        (materials: ("shell", "shell"), restitution: {restitution}, friction: {friction},
         bond: (normal_stiffness: 7.81e10, shear_stiffness: 9.0e8,
                normal_strength: {strength}, shear_strength: {strength}, {scatter})),
        (materials: ("shell", "steel"), restitution: 0.57, friction: 0.378),
    ],
    {extra}
    duration: 1.0,
)"#
    )
}

#[test]
fn undamped_bonded_cluster_keeps_its_energy() {
    // Tolerance: kinetic + rotational + bond + contact energy within 1e-3 relative over
    // 100 000 steps (no damping: e = 1, frictionless contacts, unbreakable bonds). The step is
    // 2 % of the single-bond limit: velocity Verlet's bounded energy error scales as Δt²
    // (measured 7.3e-3, 2.2e-3, 5.4e-4, 1.3e-4 at 10, 5, 2, 1 %).
    let text = block(
        1.0,
        0.0,
        "1e12",
        "",
        r#"particles: [Block(material: "shell", corner: (0, 0, 0), counts: (3, 3, 3), radius: 0.0002)],
    gravity: (0, 0, 0), bond_step_fraction: 0.02,"#,
    );
    let (_dir, mut prep) = prepare_scenario(&text);
    let s = &mut prep.sim;
    assert_eq!(s.bonds.len(), 54);
    // A seeded random vibration: ±0.05 m/s on every sphere, net momentum removed.
    let mut state = 99u64;
    let n = s.particles.len();
    for v in s.particles.velocity.iter_mut() {
        for c in v.iter_mut() {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *c = 0.05 * (((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0);
        }
    }
    let mean: Vec3 = s.particles.velocity.iter().sum::<Vec3>() / n as f64;
    for v in s.particles.velocity.iter_mut() {
        *v -= mean;
    }
    s.invalidate();
    let energy = |s: &arachis::solver::Simulation| {
        s.particles.kinetic_energy()
            + s.particles.rotational_energy()
            + s.bonds.energy()
            + s.contact_energy()
    };
    s.step();
    let e0 = energy(s);
    let mut worst: f64 = 0.0;
    for k in 0..100_000 {
        s.step();
        if k % 1000 == 0 {
            worst = worst.max((energy(s) / e0 - 1.0).abs());
        }
    }
    assert!(s.bonds.energy() > 0.1 * e0, "the bonds should be loaded");
    assert!(worst < 1e-3, "energy drift {worst:e}");
}

/// An 8 × 8 × 8 block of shell spheres with the paper's shell–shell bonds (strength scattered
/// ±30 %, so that the lattice does not fail layer by layer), dropped on a steel plate.
fn broken_fraction(speed: f64) -> f64 {
    let text = block(
        0.38,
        0.42,
        "2.17e5",
        "scatter: (stiffness: 0.1, strength: 0.3)",
        r#"particles: [Block(material: "shell", corner: (0, 0, 0.0004), counts: (8, 8, 8), radius: 0.0002)],
    walls: [Plane(name: "plate", point: (0, 0, 0), normal: (0, 0, 1), material: "steel")],
    gravity: (0, 0, -9.81),"#,
    );
    let (_dir, mut prep) = prepare_scenario(&text);
    let s = &mut prep.sim;
    for v in s.particles.velocity.iter_mut() {
        *v = Vec3::new(0.0, 0.0, -speed);
    }
    s.invalidate();
    let formed = s.bonds.len();
    // Long enough for the impact to end at every speed.
    while s.time < 2e-3 {
        s.step();
    }
    s.bonds.broken.len() as f64 / formed as f64
}

#[test]
fn broken_bond_fraction_rises_with_impact_speed() {
    let f: Vec<f64> = [4.0, 8.0, 16.0]
        .iter()
        .map(|&v| broken_fraction(v))
        .collect();
    assert!(f[0] < f[1] && f[1] < f[2], "broken fractions {f:?}");
    assert!(f[2] > 0.05, "the fastest impact should break bonds: {f:?}");
}

#[test]
fn bad_bond_input_is_named() {
    let cases = [
        (
            "normal_stiffness: 7.81e10",
            "normal_stiffness: -1.0",
            "bond.normal_stiffness",
        ),
        (
            "normal_strength: 1e5",
            "normal_strength: -2",
            "bond.normal_strength",
        ),
        (
            "shear_strength: 1e5,",
            "shear_strength: 1e5, disk_scale: 0.0,",
            "bond.disk_scale",
        ),
        (
            "(materials: (\"shell\", \"shell\")",
            "(materials: (\"shell\", \"kernel\")",
            "unknown material 'kernel'",
        ),
    ];
    for (from, to, expect) in cases {
        let original = block(0.5, 0.5, "1e5", "", "");
        let text = original.replacen(from, to, 1);
        assert_ne!(text, original, "case {from} did not apply");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.ron");
        std::fs::write(&path, &text).unwrap();
        let (sc, doc) = arachis::scenario::Scenario::load(&path, &[]).unwrap();
        let err = sc
            .prepare(&doc)
            .err()
            .expect("should be refused")
            .to_string();
        assert!(err.contains(expect), "'{err}' should mention {expect}");
        assert!(
            err.contains("s.ron:"),
            "'{err}' should name the file and line"
        );
    }
}

/// Bond parameters for the bond store's bookkeeping tests (their values do not matter there).
fn plain_bond_params() -> arachis::model::bond_law::BondParams {
    arachis::model::bond_law::BondParams {
        normal_stiffness: 1e10,
        shear_stiffness: 1e9,
        normal_strength: 1e5,
        shear_strength: 1e5,
        disk_scale: 1.0,
        scatter: None,
    }
}

#[test]
fn bond_layout_depends_only_on_strip_labels_and_ids() {
    // The bond pass runs bonds in memory order; the layout must follow from the particles'
    // strip labels and the bonds' ids alone (not from the layout before), or a rebuild would
    // change the order of the force sums and so the bits.
    use arachis::bonds::{Bond, BondState, Bonds, NewBond};
    use arachis::model::bond_law::{BondLoad, BondSection};
    use rand::{RngExt, SeedableRng};
    let params = plain_bond_params();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let particles = 400;
    let bonds: Vec<NewBond> = (0..3000)
        .map(|_| {
            let i = rng.random_range(0..particles);
            let j = (i + rng.random_range(1..particles)) % particles;
            NewBond {
                i: i as u32,
                j: j as u32,
                id: 0,
                section: BondSection::new(&params, 1e-3, 1e-3, 1.0, 1.0),
                load: BondLoad::default(),
                state: BondState::Intact,
            }
        })
        .collect();
    let labels = |seed: u64| -> Vec<u32> {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..particles).map(|_| r.random_range(0..9u32)).collect()
    };
    let group = |b: &Bond, l: &[u32]| {
        let (a, c) = (l[b.i as usize], l[b.j as usize]);
        if a.abs_diff(c) <= 1 {
            a.min(c)
        } else {
            u32::MAX
        }
    };
    let ids = |s: &Bonds| s.list.iter().map(|b| b.id).collect::<Vec<u32>>();

    let mut moved = Bonds::default();
    moved.extend(bonds.iter().copied());
    let mut fresh = moved.clone();
    let (first, second) = (labels(1), labels(2));
    moved.schedule(&first);
    // Laid out by (strip, id), every bond once.
    let keys: Vec<(u32, u32)> = moved
        .list
        .iter()
        .map(|b| (group(b, &first), b.id))
        .collect();
    assert!(
        keys.windows(2).all(|w| w[0] < w[1]),
        "not in (strip, id) order"
    );
    let mut seen = ids(&moved);
    seen.sort_unstable();
    assert_eq!(seen, (0..3000).collect::<Vec<u32>>());
    assert!(moved
        .list
        .iter()
        .all(|b| bonds[b.id as usize].i == b.i && bonds[b.id as usize].j == b.j));
    // A second rebuild from the first layout equals one from creation order.
    moved.schedule(&second);
    fresh.schedule(&second);
    assert_eq!(ids(&moved), ids(&fresh));
    // Scheduling again with the same labels moves nothing.
    let before = ids(&moved);
    moved.schedule(&second);
    assert_eq!(ids(&moved), before);
    // Bonds added to a laid-out store (a pod fed in) are numbered on and laid out as if
    // the store had been built in creation order.
    let more: Vec<NewBond> = bonds[..500].to_vec();
    moved.extend(more.iter().copied());
    let mut built = Bonds::default();
    built.extend(bonds.iter().chain(&more).copied());
    moved.schedule(&first);
    built.schedule(&first);
    assert_eq!(ids(&moved), ids(&built));
    assert_eq!(moved.len(), 3500);
}

#[test]
fn bond_store_shares_sections_idles_broken_bonds_and_keeps_the_checkpoint_form() {
    use arachis::bonds::{BondState, Bonds, BrokenBond, NewBond};
    use arachis::model::bond_law::{BondLoad, BondSection};
    let params = plain_bond_params();
    // Six bonds along a chain of seven particles, two strength factors: two sections.
    let made: Vec<NewBond> = (0..6u32)
        .map(|k| NewBond {
            i: k,
            j: k + 1,
            id: 0,
            section: BondSection::new(&params, 1e-3, 1e-3, 1.0, if k % 2 == 0 { 1.0 } else { 0.5 }),
            load: BondLoad {
                normal_force: f64::from(k),
                ..BondLoad::default()
            },
            state: if k == 3 {
                BondState::Broken
            } else {
                BondState::Intact
            },
        })
        .collect();
    let mut bonds = Bonds::default();
    bonds.extend(made.iter().copied());
    assert_eq!(bonds.sections.len(), 2, "equal sections are shared");
    for (b, m) in bonds.list.iter().zip(&made) {
        assert_eq!(bonds.section(b).bits(), m.section.bits());
    }

    // The broken bond is laid out but never run.
    bonds.schedule(&[0, 0, 1, 1, 2, 2, 3]);
    let ran = bonds.strips.run(|_| 1);
    assert_eq!((ran, bonds.strips.len()), (5, 6));

    // Checkpoints hold every bond with its section written out, in creation order of the
    // fields, as before the sections were shared: old checkpoints stay readable.
    #[derive(serde::Serialize)]
    struct Written<'a> {
        list: Vec<NewBond>,
        broken: &'a [BrokenBond],
    }
    let config = bincode::config::standard();
    let bytes = bincode::serde::encode_to_vec(&bonds, config).unwrap();
    let mut expected: Vec<NewBond> = bonds
        .list
        .iter()
        .map(|b| NewBond {
            i: b.i,
            j: b.j,
            id: b.id,
            section: *bonds.section(b),
            load: b.load,
            state: b.state,
        })
        .collect();
    let written = Written {
        list: std::mem::take(&mut expected),
        broken: &bonds.broken,
    };
    assert_eq!(
        bytes,
        bincode::serde::encode_to_vec(&written, config).unwrap()
    );
    let (back, _): (Bonds, usize) = bincode::serde::decode_from_slice(&bytes, config).unwrap();
    assert_eq!(back.sections.len(), 2);
    let key = |s: &Bonds| {
        s.list
            .iter()
            .map(|b| {
                (
                    b.id,
                    b.i,
                    b.j,
                    s.section(b).bits(),
                    b.load.normal_force.to_bits(),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(key(&back), key(&bonds));
}

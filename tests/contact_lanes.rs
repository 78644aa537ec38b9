//! The pair pass on SIMD lanes gives every contact the bits of the one-by-one law: the same
//! forces and torques summed on every particle, the same tangential and rolling springs, the
//! same contact count and deepest overlap. The pairs mix touching and apart, with and without
//! stored springs and spin, loose and in pods, and every rolling law: none, type A (capped,
//! capped in pods, uncapped) on the lanes and type C, which runs alone in its place. The
//! one-by-one path is the energy-tracking pass, which never takes the lanes.

use arachis::boundary::BoundaryContacts;
use arachis::model::{Interaction, InteractionTable, Material, RollingModel};
use arachis::neighbors::strips::PairLoads;
use arachis::particles::NO_CLUSTER;
use arachis::solver::pair_forces::{Kinematics, NonConservative, PairPass, PairTotals};
use arachis::Vec3;

mod common;
use common::Draw;

fn material(name: &str, shear_modulus: f64) -> Material {
    Material {
        name: name.into(),
        density: 1100.0,
        shear_modulus,
        poisson: 0.3,
    }
}

fn interaction(a: &str, b: &str, rolling_friction: f64, rolling: RollingModel) -> Interaction {
    Interaction {
        materials: (a.into(), b.into()),
        restitution: 0.4,
        friction: 0.5,
        rolling_friction,
        rolling,
        bond: None,
    }
}

/// Four materials; every pair of them meets by another rolling law.
fn table() -> InteractionTable {
    let materials = [
        material("a", 5e6),
        material("b", 2e7),
        material("c", 8e6),
        material("d", 1e7),
    ];
    let laws = [
        (0, 0, 0.0, RollingModel::ConstantTorque),
        (0, 1, 0.1, RollingModel::ConstantTorque),
        (1, 1, 0.05, RollingModel::ConstantTorqueCapped),
        (0, 2, 0.2, RollingModel::ConstantTorqueUncapped),
        (1, 2, 0.1, RollingModel::ElasticPlastic { damping: 0.3 }),
        (2, 2, 0.0, RollingModel::ElasticPlastic { damping: 0.3 }),
        (0, 3, 0.1, RollingModel::ConstantTorque),
        (1, 3, 0.1, RollingModel::ConstantTorque),
        (2, 3, 0.1, RollingModel::ConstantTorqueCapped),
        (3, 3, 0.1, RollingModel::ElasticPlastic { damping: 0.3 }),
    ];
    let names = ["a", "b", "c", "d"];
    let its: Vec<((usize, usize), Interaction)> = laws
        .iter()
        .map(|&(a, b, mu_r, model)| ((a, b), interaction(names[a], names[b], mu_r, model)))
        .collect();
    let refs: Vec<((usize, usize), &Interaction)> = its.iter().map(|(ab, it)| (*ab, it)).collect();
    InteractionTable::new(&materials, &refs)
}

/// Spheres scattered so that about half of the listed pairs touch.
struct Bed {
    position: Vec<Vec3>,
    velocity: Vec<Vec3>,
    omega: Vec<Vec3>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    inertia: Vec<f64>,
    material: Vec<u16>,
    cluster: Vec<u32>,
    degree: Vec<u32>,
    owner: Vec<u32>,
    partner: Vec<u32>,
    shear: Vec<Vec3>,
    roll: Vec<Vec3>,
}

fn bed() -> Bed {
    let mut draw = Draw(0x9e37_79b9_7f4a_7c15);
    let n = 400;
    let mut b = Bed {
        position: vec![],
        velocity: vec![],
        omega: vec![],
        radius: vec![],
        mass: vec![],
        inertia: vec![],
        material: vec![],
        cluster: vec![],
        degree: vec![0; n],
        owner: vec![],
        partner: vec![],
        shear: vec![],
        roll: vec![],
    };
    for k in 0..n {
        let r = 1e-3 * (1.0 + 0.2 * draw.next());
        let m = 1100.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        b.position.push(draw.vector(8e-3));
        b.velocity.push(draw.vector(0.5));
        // Every seventh sphere does not spin: its pairs with another such have no relative spin.
        b.omega.push(if k % 7 == 0 {
            Vec3::zeros()
        } else {
            draw.vector(200.0)
        });
        b.radius.push(r);
        b.mass.push(m);
        b.inertia.push(0.4 * m * r * r);
        b.material.push(((draw.next() + 1.0) * 2.0) as u16);
        b.cluster.push(if k % 3 == 0 {
            (k / 30) as u32
        } else {
            NO_CLUSTER
        });
    }
    for i in 0..n {
        for j in i + 1..n {
            if (b.position[i] - b.position[j]).norm() < 1.2 * (b.radius[i] + b.radius[j]) {
                b.owner.push(i as u32);
                b.partner.push(j as u32);
                b.degree[i] += 1;
                b.degree[j] += 1;
                // Some springs are stored, some not; some near the Coulomb limit.
                let stored = draw.next() < 0.4;
                let scale = if draw.next() < -0.4 { 1e-4 } else { 1e-7 };
                b.shear.push(if stored {
                    draw.vector(scale)
                } else {
                    Vec3::zeros()
                });
                b.roll.push(if stored {
                    draw.vector(1e-7)
                } else {
                    Vec3::zeros()
                });
            }
        }
    }
    b
}

/// Runs the pairs as one group, on the lanes (`TRACK` false) or one by one (true): the
/// forces and torques on every particle, and the totals.
fn run<const TRACK: bool>(
    b: &mut Bed,
    table: &InteractionTable,
) -> (Vec<Vec3>, Vec<Vec3>, PairTotals) {
    let n = b.position.len();
    let walls = BoundaryContacts::default();
    let kin = Kinematics {
        position: &b.position,
        velocity: &b.velocity,
        omega: &b.omega,
        radius: &b.radius,
        mass: &b.mass,
        inertia: &b.inertia,
        material: &b.material,
        cluster: &b.cluster,
        pair_degree: &b.degree,
        walls: &walls,
    };
    let (mut nc_f, mut nc_t) = (vec![Vec3::zeros(); n], vec![Vec3::zeros(); n]);
    let mut nc = NonConservative {
        force: &mut nc_f,
        torque: &mut nc_t,
    };
    let pass = PairPass::new(
        (&b.owner, &b.partner),
        (&mut b.shear, &mut b.roll),
        kin,
        table,
        7e-7,
        &mut nc,
    );
    let (mut f, mut t) = (vec![Vec3::zeros(); n], vec![Vec3::zeros(); n]);
    let group: Vec<u32> = (0..b.owner.len() as u32).collect();
    let totals = pass.group::<TRACK>(
        &PairLoads::new(&mut f, &mut t),
        &group,
        PairTotals::default(),
    );
    (f, t, totals)
}

fn bits(v: &Vec3) -> [u64; 3] {
    [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
}

#[test]
fn contacts_on_lanes_get_the_bits_of_the_law_one_by_one() {
    let table = table();
    let mut lanes = bed();
    let mut alone = bed();
    let (f_lanes, t_lanes, tot_lanes) = run::<false>(&mut lanes, &table);
    let (f_alone, t_alone, tot_alone) = run::<true>(&mut alone, &table);

    // The case must exercise both sides of every choice.
    let pairs = lanes.owner.len();
    assert!(
        tot_alone.contacts > pairs / 4 && tot_alone.contacts < 3 * pairs / 4,
        "{} of {pairs} pairs touch",
        tot_alone.contacts
    );
    let sliding = (0..pairs)
        .filter(|&k| lanes.shear[k] != Vec3::zeros())
        .count();
    assert!(sliding > 10, "{sliding} springs left");

    assert_eq!(tot_lanes.contacts, tot_alone.contacts);
    assert_eq!(tot_lanes.worst, tot_alone.worst);
    for k in 0..pairs {
        assert_eq!(
            bits(&lanes.shear[k]),
            bits(&alone.shear[k]),
            "pair {k}'s spring"
        );
        assert_eq!(
            bits(&lanes.roll[k]),
            bits(&alone.roll[k]),
            "pair {k}'s rolling spring"
        );
    }
    for p in 0..f_lanes.len() {
        assert_eq!(bits(&f_lanes[p]), bits(&f_alone[p]), "force on sphere {p}");
        assert_eq!(bits(&t_lanes[p]), bits(&t_alone[p]), "torque on sphere {p}");
    }
}

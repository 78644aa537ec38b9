//! The bond pass on SIMD lanes gives every bond the bits of the one-by-one law: the same
//! loads, the same breaks and the same force and torque sums, for bonds far from and near
//! their strengths, with small and large spins, broken ones among them, in a group whose
//! length is not a multiple of the lane count.

use arachis::bonds::lanes::PairState;
use arachis::bonds::{Bond, BondPass, BondState};
use arachis::model::bond_law::{BondKinematics, BondLoad, BondParams, BondSection};
use arachis::neighbors::strips::PairLoads;
use arachis::Vec3;

mod common;
use common::Draw;

struct Case {
    position: Vec<Vec3>,
    velocity: Vec<Vec3>,
    omega: Vec<Vec3>,
    radius: Vec<f64>,
    bonds: Vec<Bond>,
    sections: Vec<BondSection>,
}

/// `n` bonds, each between its own two spheres.
fn case(n: usize) -> Case {
    let mut draw = Draw(0x9e37_79b9_7f4a_7c15);
    let params = BondParams {
        normal_stiffness: 7.8e10,
        shear_stiffness: 9.0e8,
        normal_strength: 1.0,
        shear_strength: 1.0,
        disk_scale: 1.0,
        scatter: None,
    };
    let mut c = Case {
        position: vec![],
        velocity: vec![],
        omega: vec![],
        radius: vec![],
        bonds: vec![],
        sections: vec![],
    };
    for k in 0..n {
        let (ri, rj) = (2e-4 * (1.0 + 0.5 * draw.next()), 2e-4);
        let n_now = draw.unit();
        let n_then = (n_now + draw.vector(1e-3)).normalize();
        let len = (ri + rj) * (1.0 + 0.05 * draw.next());
        let xj = draw.vector(1e-2);
        c.position.extend([xj + n_now * len, xj]);
        c.velocity.extend([draw.vector(1.0), draw.vector(1.0)]);
        // Every fifth bond spins about its normal by more than the series covers.
        let spin = if k % 5 == 0 {
            n_now * 3e3
        } else {
            Vec3::zeros()
        };
        c.omega
            .extend([draw.vector(100.0) + spin, draw.vector(100.0) + spin]);
        c.radius.extend([ri, rj]);
        let tangent = |v: Vec3| v - n_then * v.dot(&n_then);
        let load = BondLoad {
            normal_force: 0.1 * draw.next(),
            shear_force: tangent(draw.vector(0.05)),
            twist: 1e-6 * draw.next(),
            bending: tangent(draw.vector(2e-6)),
            normal: n_then,
        };
        let mut sec = BondSection::new(&params, ri, rj, 1.0, 1.0);
        // Strengths around the bond's present stresses, so that some break and many are
        // near their strength.
        let (sigma, tau) = load.stresses(&sec);
        sec.sigma_c = sigma.abs() * (1.15 + 0.15 * draw.next()) + 1.0;
        sec.tau_c = tau * (1.15 + 0.15 * draw.next()) + 1.0;
        let state = if k % 17 == 3 {
            BondState::Broken
        } else {
            BondState::Intact
        };
        c.bonds.push(Bond {
            i: 2 * k as u32,
            j: 2 * k as u32 + 1,
            id: k as u32,
            section: k as u32,
            load,
            state,
        });
        c.sections.push(sec);
    }
    c
}

/// The law one bond at a time, as docs/physics.md states it: returns how many broke, and
/// adds the loads to `force` and `torque`.
fn one_by_one(c: &mut Case, dt: f64, force: &mut [Vec3], torque: &mut [Vec3]) -> usize {
    let mut broke = 0;
    for b in c.bonds.iter_mut().filter(|b| b.state == BondState::Intact) {
        let (i, j) = (b.i as usize, b.j as usize);
        let d = c.position[i] - c.position[j];
        let len = d.norm();
        let n = d * (1.0 / len);
        let arm_i = len * c.radius[i] / (c.radius[i] + c.radius[j]);
        let (lever_i, lever_j) = (n * (-arm_i), n * (len - arm_i));
        let kin = BondKinematics {
            normal: n,
            v_rel: (c.velocity[i] + c.omega[i].cross(&lever_i))
                - (c.velocity[j] + c.omega[j].cross(&lever_j)),
            omega_rel: c.omega[i] - c.omega[j],
            omega_mean: (c.omega[i] + c.omega[j]) * 0.5,
        };
        let sec = &c.sections[b.section as usize];
        b.load.advance(sec, &kin, dt);
        if let Some(mode) = b.load.failure(sec) {
            b.state = BondState::BrokeNow(mode);
            broke += 1;
            continue;
        }
        let l = &b.load;
        let f = n * l.normal_force + l.shear_force;
        let moment = n * l.twist + l.bending;
        force[i] += f;
        force[j] -= f;
        torque[i] += moment + lever_i.cross(&l.shear_force);
        torque[j] += lever_j.cross(&(-l.shear_force)) - moment;
    }
    broke
}

fn bits(v: &Vec3) -> [u64; 3] {
    [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
}

fn load_bits(l: &BondLoad) -> Vec<u64> {
    let mut all = vec![l.normal_force.to_bits(), l.twist.to_bits()];
    for v in [&l.shear_force, &l.bending, &l.normal] {
        all.extend(bits(v));
    }
    all
}

#[test]
fn bonds_on_lanes_get_the_bits_of_the_law_one_by_one() {
    let n = 203;
    let dt = 1e-6;
    let mut want = case(n);
    let np = want.position.len();
    let (mut f_want, mut t_want) = (vec![Vec3::zeros(); np], vec![Vec3::zeros(); np]);
    let broke_want = one_by_one(&mut want, dt, &mut f_want, &mut t_want);

    let mut got = case(n);
    let (mut f_got, mut t_got) = (vec![Vec3::zeros(); np], vec![Vec3::zeros(); np]);
    let group: Vec<u32> = (0..n as u32).collect();
    let state = PairState {
        position: &got.position,
        velocity: &got.velocity,
        omega: &got.omega,
        radius: &got.radius,
    };
    let pass = BondPass::new(&mut got.bonds, &got.sections, state, dt);
    let broke_got = pass.group(&PairLoads::new(&mut f_got, &mut t_got), &group, 0);

    // The case must exercise every path: breaks, survivors, large spins, broken bonds.
    assert!(
        broke_want > 10 && broke_want < n / 2,
        "{broke_want} of {n} broke"
    );
    assert_eq!(broke_got, broke_want);
    for (k, (a, b)) in got.bonds.iter().zip(&want.bonds).enumerate() {
        assert_eq!(a.state, b.state, "bond {k}'s state");
        assert_eq!(load_bits(&a.load), load_bits(&b.load), "bond {k}'s loads");
    }
    for p in 0..np {
        assert_eq!(bits(&f_got[p]), bits(&f_want[p]), "force on sphere {p}");
        assert_eq!(bits(&t_got[p]), bits(&t_want[p]), "torque on sphere {p}");
    }
}

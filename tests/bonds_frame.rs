//! A bond's stored loads turn with the pair: under rigid rotation of a bonded pair nothing in
//! the bond changes but its frame.

use arachis::model::bond_law::{BondKinematics, BondLoad, BondSection};
use arachis::Vec3;
use nalgebra::{Rotation3, Unit};

#[test]
fn a_bonded_pair_under_rigid_spin_keeps_its_bond_loads_in_the_turning_frame() {
    // The pair turns rigidly at Ω (a tumble across the bond and a spin about it), so the
    // relative velocity at the bond centre and the relative spin are zero. Stored loads —
    // a compression, a shear force and a bending moment in the tangent plane, a twist — must
    // keep their magnitudes, and the tangential ones must follow the pair: after time t they
    // equal R(Ωt) applied to their start values. 20 000 steps of Ω·Δt = 1e-4 (two radians).
    // Tolerance: 1e-6 of each load's magnitude (the per-step turn is exact to second order).
    let sec = BondSection {
        radius: 1e-4,
        kn_a: 1e3,
        kt_a: 1e3,
        kt_j: 1e-5,
        kn_i: 1e-5,
        sigma_c: f64::INFINITY,
        tau_c: f64::INFINITY,
        inv_area: 1.0,
        radius_over_i: 1.0,
    };
    let n0 = Vec3::new(1.0, 0.0, 0.0);
    let f0 = Vec3::new(0.0, 0.3, -0.4);
    let m0 = Vec3::new(0.0, -2e-6, 1e-6);
    let mut load = BondLoad {
        normal_force: 0.7,
        shear_force: f0,
        twist: 3e-6,
        bending: m0,
        normal: n0,
    };
    let omega = Vec3::new(0.6, 0.0, 0.8) * 100.0; // |Ω| = 100 rad/s
    let dt = 1e-6;
    let steps = 20_000;
    for k in 1..=steps {
        let turn = Rotation3::from_scaled_axis(omega * (k as f64 * dt));
        let kin = BondKinematics {
            normal: turn * n0,
            v_rel: Vec3::zeros(),
            omega_rel: Vec3::zeros(),
            omega_mean: omega,
        };
        load.advance(&sec, &kin, dt);
    }
    let turn = Rotation3::from_axis_angle(
        &Unit::new_normalize(omega),
        omega.norm() * steps as f64 * dt,
    );
    let (f_expected, m_expected) = (turn * f0, turn * m0);
    assert!(
        (load.shear_force - f_expected).norm() < 1e-6 * f0.norm(),
        "shear force {:?}, expected {:?}",
        load.shear_force,
        f_expected
    );
    assert!(
        (load.bending - m_expected).norm() < 1e-6 * m0.norm(),
        "bending moment {:?}, expected {:?}",
        load.bending,
        m_expected
    );
    assert_eq!(load.normal_force, 0.7, "normal force changed");
    assert_eq!(load.twist, 3e-6, "twist changed");
}

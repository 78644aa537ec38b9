//! Tangential contact and rolling resistance against closed forms.

mod common;
use arachis::model::{Material, RollingModel};
use arachis::particles::Sphere;
use arachis::Vec3;
use common::*;

/// A stiff material (E ≈ 1 GPa) so that overlaps stay below 1 % of the radius and rigid-body
/// closed forms apply.
fn stiff() -> Material {
    Material {
        name: "a".into(),
        density: 2500.0,
        shear_modulus: 1.0e9 / 2.6,
        poisson: 0.3,
    }
}

/// Impact on the floor with normal speed `vn` and tangential speed `vt`; returns the
/// velocity and angular velocity after the rebound.
fn oblique(e: f64, mu: f64, vn: f64, vt: f64) -> (Vec3, Vec3) {
    let r = 1e-3;
    let it = interaction(e, mu, 0.0, RollingModel::ConstantTorque);
    let mut a = Sphere::new(Vec3::new(0.0, 0.0, r * 1.0001), r, 0);
    a.velocity = Vec3::new(vt, 0.0, -vn);
    let mats = vec![stiff()];
    let table = arachis::model::InteractionTable::new(&mats, &[((0, 0), &it)]);
    let p = particles(&[a], &mats);
    let dt = mats[0].rayleigh_step(r) * 0.02;
    let mut s =
        arachis::solver::Simulation::new(mats, table, p, vec![floor(0.0)], Vec3::zeros(), dt, None);
    let mut touched = false;
    for _ in 0..10_000_000 {
        s.step();
        if s.boundary_contacts() > 0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    assert!(touched, "never touched the floor");
    (s.particles.velocity[0], s.particles.omega[0])
}

#[test]
fn gross_sliding_matches_coulomb_closed_form() {
    // Rigid sphere, Coulomb impulse Jt = μ Jn with Jn = m(1 + e)vn:
    // vt' = vt − μ(1 + e)vn, ω' = (5 / 2R) μ(1 + e)vn, when vt/vn > (7/2) μ (1 + e).
    // e = 0.9: with the EDEM/LIGGGHTS Coulomb limit μ|Fn| on the total normal force, the
    // damping's brief tensile tail adds to ∫|Fn|dt (0.2 % at e = 0.9, 15 % at e = 0.3), so the
    // rigid closed form is a fair reference only for lightly damped impacts.
    // Tolerance: 2 % on vt' and ω'.
    let (e, mu, vn, r) = (0.9, 0.3, 0.5, 1e-3);
    for ratio in [3.0, 5.0, 8.0] {
        let vt = ratio * vn;
        assert!(ratio > 3.5 * mu * (1.0 + e));
        let (v, w) = oblique(e, mu, vn, vt);
        let vt_cf = vt - mu * (1.0 + e) * vn;
        let w_cf = 2.5 / r * mu * (1.0 + e) * vn;
        assert!(
            (v.x / vt_cf - 1.0).abs() < 0.02,
            "vt/vn={ratio}: vt' {} vs {vt_cf}",
            v.x
        );
        assert!(
            (w.y / w_cf - 1.0).abs() < 0.02,
            "vt/vn={ratio}: ω' {} vs {w_cf}",
            w.y
        );
        assert!(
            (v.z / (e * vn) - 1.0).abs() < 0.02,
            "normal rebound {}",
            v.z
        );
    }
}

#[test]
fn below_gross_sliding_the_contact_point_rebounds_backwards() {
    // Mindlin no-slip: below the gross-sliding threshold (vt/vn < 3.5 μ(1 + e) = 2.0 here) the
    // tangential spring stores energy and returns it, so in the partial-slip range the contact
    // point's tangential velocity reverses: e_t = u'/u < 0 (Maw, Barber & Fawcett 1976). A
    // rigid Coulomb model can only bring u to zero (e_t ≥ 0). At the smallest angles (vt/vn ≲ 0.3)
    // the contact sticks throughout and this model gives e_t ≈ +0.67 (ν = 0.3, e = 0.9): the
    // tangential oscillation is then almost a whole period long — measured, not asserted.
    let (e, mu, vn, r) = (0.9, 0.3, 0.5, 1e-3);
    for ratio in [0.8, 1.0, 1.2] {
        let vt = ratio * vn;
        let (v, w) = oblique(e, mu, vn, vt);
        let et = (v.x - w.y * r) / vt;
        assert!(
            et < -0.1,
            "vt/vn={ratio}: tangential restitution {et} not negative"
        );
        assert!(
            et > -1.0,
            "vt/vn={ratio}: tangential restitution {et} gains energy"
        );
    }
    // Sticking throughout at a very small angle: the contact point comes back forwards, slower.
    let (v, w) = oblique(e, mu, vn, 0.05 * vn);
    let et = (v.x - w.y * r) / (0.05 * vn);
    assert!(et > 0.0 && et < 1.0, "full stick: e_t {et}");
}

#[test]
fn type_a_rolling_friction_decelerates_at_five_sevenths_mu_r_g() {
    // Rolling without slipping under a constant resisting moment μr·N·R:
    // a = −(5/7) μr g. Tolerance: 2 % on the fitted deceleration.
    let (r, g, mu_r): (f64, f64, f64) = (1e-3, 9.81, 0.05);
    let it = interaction(0.5, 0.5, mu_r, RollingModel::ConstantTorque);
    // Start at the static overlap so there is no bounce: δ = (3mg / (4E*√R))^(2/3).
    let mat = soft_material("a");
    let m = mat.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let e_star = mat.young() / (1.0 - mat.poisson.powi(2));
    let d = (3.0 * m * g / (4.0 * e_star * r.sqrt())).powf(2.0 / 3.0);
    let mut a = Sphere::new(Vec3::new(0.0, 0.0, r - d), r, 0);
    let v0 = 0.1;
    a.velocity = Vec3::new(v0, 0.0, 0.0);
    a.omega = Vec3::new(0.0, v0 / r, 0.0);
    let dt = mat.rayleigh_step(r) * 0.1;
    let mut s = sim(&[a], &it, vec![floor(0.0)], Vec3::new(0.0, 0.0, -g), dt);
    let mut samples = Vec::new();
    while s.time < 0.1 {
        s.step();
        if s.steps.is_multiple_of(100) {
            samples.push((s.time, s.particles.velocity[0].x));
        }
    }
    // Least-squares slope of v(t).
    let n = samples.len() as f64;
    let (st, sv) = samples
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, v)| (a + t, b + v));
    let (mt, mv) = (st / n, sv / n);
    let (num, den) = samples.iter().fold((0.0, 0.0), |(a, b), (t, v)| {
        (a + (t - mt) * (v - mv), b + (t - mt).powi(2))
    });
    let decel = -num / den;
    let expected = 5.0 / 7.0 * mu_r * g;
    assert!(
        (decel / expected - 1.0).abs() < 0.02,
        "deceleration {decel} vs {expected}"
    );
    // Still rolling, not sliding.
    let slip = s.particles.velocity[0].x - s.particles.omega[0].y * r;
    assert!(slip.abs() < 1e-3 * v0, "slip {slip}");
}

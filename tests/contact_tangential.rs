//! Tangential contact and rolling resistance against closed forms.

mod common;
use arachis::boundary::{Body, Surface};
use arachis::model::{Material, RollingModel};
use arachis::particles::{Fixity, Sphere};
use arachis::walls::HalfSpace;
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

/// A plane body of material 0 through `point` with unit `normal` towards the particles.
fn plane(point: Vec3, normal: Vec3) -> Body {
    Body {
        surface: Surface::Planes(vec![HalfSpace {
            point,
            normal,
            velocity: Vec3::zeros(),
        }]),
        ..floor(0.0)
    }
}

/// Spins a sphere held in place (free to turn) among `neighbours` (held fixed) and `walls`,
/// with type A rolling friction only (no sliding friction), and checks it against the closed
/// form: each contact c resists with the constant moment μr Fc ac, so |ω| falls linearly at
/// α = Σ μr Fc ac / I and stops at t = ω0 / α — never growing, never reversing. `contacts`
/// gives each contact's Hertz force Fc = 4/3 E* √R* δ^1.5 (R*, δ) and lever ac.
fn spin_down_under_rolling_friction(
    neighbours: &[Vec3],
    walls: Vec<Body>,
    contacts: &[(f64, f64, f64)],
) {
    let (r, mu_r): (f64, f64) = (1e-3, 0.3);
    let it = interaction(0.5, 0.0, mu_r, RollingModel::ConstantTorque);
    let mat = soft_material("a");
    let e_star = mat.young() / (2.0 * (1.0 - mat.poisson.powi(2)));
    let m = mat.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let inertia = 0.4 * m * r * r;
    let alpha: f64 = contacts
        .iter()
        .map(|&(r_eff, delta, arm)| {
            mu_r * 4.0 / 3.0 * e_star * r_eff.sqrt() * delta.powf(1.5) * arm
        })
        .sum::<f64>()
        / inertia;
    let dt = mat.rayleigh_step(r) * 0.2;
    let stop_steps = 300.0;
    let w0 = alpha * stop_steps * dt;
    let mut centre = Sphere::new(Vec3::zeros(), r, 0);
    centre.omega = Vec3::new(0.8, -0.36, 0.48) * w0;
    let mut spheres = vec![centre];
    spheres.extend(neighbours.iter().map(|x| Sphere::new(*x, r, 0)));
    let mut s = sim(&spheres, &it, walls, Vec3::zeros(), dt);
    s.particles.fixity[0] = Fixity {
        translation: true,
        rotation: false,
    };
    for f in &mut s.particles.fixity[1..] {
        *f = Fixity {
            translation: true,
            rotation: true,
        };
    }
    let mut last = w0;
    for step in 1..=(1.1 * stop_steps) as u64 {
        s.step();
        let w = s.particles.omega[0].norm();
        // Tolerance: rounding only.
        assert!(
            w <= last * (1.0 + 1e-12),
            "step {step}: |ω| grew from {last} to {w}"
        );
        if step == stop_steps as u64 / 2 {
            // Half way the closed form gives ω0 / 2. Tolerance 1 %.
            assert!(
                (w / (0.5 * w0) - 1.0).abs() < 0.01,
                "half way: |ω| {w} vs closed form {}",
                0.5 * w0
            );
        }
        last = w;
    }
    assert!(
        last < 1e-6 * w0,
        "still spinning at {last} rad/s after the stop time"
    );
}

#[test]
fn type_a_rolling_friction_stops_a_sphere_squeezed_by_six_neighbours() {
    // Before the cap was shared among a sphere's contacts, each of the six undid the whole
    // spin on its own and |ω| tripled every step (1 rad/s to 14 000 rad/s in 10 steps).
    let r = 1e-3;
    let d = 1.8 * r;
    let axes = [
        Vec3::x(),
        -Vec3::x(),
        Vec3::y(),
        -Vec3::y(),
        Vec3::z(),
        -Vec3::z(),
    ];
    let neighbours: Vec<Vec3> = axes.iter().map(|a| a * d).collect();
    let delta = 2.0 * r - d;
    spin_down_under_rolling_friction(&neighbours, vec![], &[(0.5 * r, delta, r - 0.5 * delta); 6]);
}

#[test]
fn type_a_rolling_friction_stops_a_sphere_pressed_into_a_corner() {
    // Three walls and two neighbours: the cap is shared between boundary and particle
    // contacts.
    let r = 1e-3;
    let (dw, dp) = (0.9 * r, 1.85 * r);
    let walls = vec![
        plane(Vec3::new(0.0, 0.0, -dw), Vec3::z()),
        plane(Vec3::new(0.0, 0.0, dw), -Vec3::z()),
        plane(Vec3::new(-dw, 0.0, 0.0), Vec3::x()),
    ];
    let neighbours = [Vec3::new(0.0, dp, 0.0), Vec3::new(0.0, -dp, 0.0)];
    let (delta_w, delta_p) = (r - dw, 2.0 * r - dp);
    let wall = (r, delta_w, r - delta_w);
    let pair = (0.5 * r, delta_p, r - 0.5 * delta_p);
    spin_down_under_rolling_friction(&neighbours, walls, &[wall, wall, wall, pair, pair]);
}

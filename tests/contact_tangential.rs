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

/// What an impact on the floor left behind.
struct Impact {
    /// Velocity after the rebound, m/s.
    velocity: Vec3,
    /// Angular velocity after the rebound, rad/s.
    omega: Vec3,
    /// ∫|Fn| dt over the contact, the normal force read from the floor's reaction, N·s.
    abs_normal_impulse: f64,
    /// Largest tangential force seen on the floor over μ·max(Fn, 0) at the same step.
    worst_ratio: f64,
}

/// Impact of a sphere of radius `r` and material `mat` on a floor of the same material, with
/// normal speed `vn` and tangential speed `vt` (along x); the step is `step_fraction` of the
/// Rayleigh step.
fn impact(mat: Material, r: f64, e: f64, mu: f64, vn: f64, vt: f64, step_fraction: f64) -> Impact {
    let it = interaction(e, mu, 0.0, RollingModel::ConstantTorque);
    let mut a = Sphere::new(Vec3::new(0.0, 0.0, r * 1.0001), r, 0);
    a.velocity = Vec3::new(vt, 0.0, -vn);
    let dt = mat.rayleigh_step(r) * step_fraction;
    let mats = vec![mat];
    let table = arachis::model::InteractionTable::new(&mats, &[((0, 0), &it)]);
    let p = particles(&[a], &mats);
    let mut s =
        arachis::solver::Simulation::new(mats, table, p, vec![floor(0.0)], Vec3::zeros(), dt, None);
    let (mut touched, mut abs_jn, mut worst) = (false, 0.0, 0.0_f64);
    for _ in 0..10_000_000 {
        s.step();
        if s.boundary_contacts() > 0 {
            touched = true;
            let f = s.body_loads()[0].force;
            abs_jn += f.z.abs() * dt;
            let ft = (f.x * f.x + f.y * f.y).sqrt();
            let limit = mu * (-f.z).max(0.0);
            if ft > 0.0 {
                worst = worst.max(if limit > 0.0 {
                    ft / limit
                } else {
                    f64::INFINITY
                });
            }
        } else if touched {
            break;
        }
    }
    assert!(touched, "never touched the floor");
    Impact {
        velocity: s.particles.velocity[0],
        omega: s.particles.omega[0],
        abs_normal_impulse: abs_jn,
        worst_ratio: worst,
    }
}

/// [`impact`] of a 1 mm sphere of the stiff material at 2 % of the Rayleigh step.
fn oblique(e: f64, mu: f64, vn: f64, vt: f64) -> (Vec3, Vec3) {
    let i = impact(stiff(), 1e-3, e, mu, vn, vt, 0.02);
    (i.velocity, i.omega)
}

#[test]
fn gross_sliding_matches_coulomb_closed_form() {
    // Rigid sphere, Coulomb impulse Jt = μ Jn with Jn = m(1 + e)vn:
    // vt' = vt − μ(1 + e)vn, ω' = (5 / 2R) μ(1 + e)vn, when vt/vn > (7/2) μ (1 + e).
    // e = 0.9: friction acts on max(Fn, 0), so the friction impulse exceeds μ Jn by the
    // damping's brief tensile tail only (well under 1 % at e = 0.9; see the next test for the
    // bounds at the paper's restitutions). Tolerance: 2 % on vt' and ω'.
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
fn gross_sliding_friction_impulse_lies_between_mu_jn_and_mu_abs_fn() {
    // Coulomb friction on a compressive normal force: in gross sliding the friction impulse
    // Jt is at least μ Jn (Jn = ∫Fn dt, the signed normal impulse m(vn + vn')) and at most
    // μ ∫|Fn| dt. The upper bound is reached only if friction also acted on the tensile tail of
    // the damped normal force, the lower one only if friction stopped wherever Fn < 0 and the
    // pull did not count. The paper's restitutions (0.38–0.57) and a light 0.9; 75° from the
    // normal, the glass-like case of the issue (R 5 mm, E 48 GPa, ν 0.2, μ 0.35) and the stiff
    // 1 mm sphere. Tolerances: the bounds hold to 0.5 % of μ Jn (the spring's first steps and
    // the floor reaction's sampling), and the tangential force never exceeds the limit
    // μ·max(Fn, 0) by more than rounding.
    let glass = Material {
        name: "a".into(),
        density: 2800.0,
        shear_modulus: 4.8e10 / 2.4,
        poisson: 0.2,
    };
    let cases: [(Material, f64, f64, f64); 2] =
        [(glass, 5e-3, 0.35, 3.9), (stiff(), 1e-3, 0.3, 0.5)];
    for (mat, r, mu, speed) in cases {
        let m = mat.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let angle = 75f64.to_radians();
        let (vn, vt) = (speed * angle.cos(), speed * angle.sin());
        for e in [0.38, 0.5, 0.57, 0.9] {
            let i = impact(mat.clone(), r, e, mu, vn, vt, 0.02);
            let jn = m * (vn + i.velocity.z);
            let jt = m * (vt - i.velocity.x);
            let lo = mu * jn;
            let hi = mu * i.abs_normal_impulse;
            eprintln!(
                "e {e}, r {r}: vt' {:.4}, ωR {:.4}, vn' {:.4}; Jt/(μJn) {:.4}, Jt/(μ∫|Fn|) {:.4}",
                i.velocity.x,
                i.omega.y * r,
                i.velocity.z,
                jt / lo,
                jt / hi
            );
            assert!(
                jt > lo * (1.0 - 0.005) && jt < hi + 0.005 * lo,
                "e {e}, r {r}: friction impulse {jt} outside [μJn {lo}, μ∫|Fn| {hi}]"
            );
            // Spin from the same impulse: ωR = (5/2) Jt / m, less the lever's shortening to
            // R − δ/2 at the contact point (under 0.5 % at these overlaps).
            let spin = i.omega.y * r;
            assert!(
                (spin / (2.5 * jt / m) - 1.0).abs() < 5e-3,
                "e {e}: spin × R {spin} vs (5/2)Jt/m {}",
                2.5 * jt / m
            );
            assert!(
                i.worst_ratio < 1.0 + 1e-9,
                "e {e}: tangential force {} × the Coulomb limit",
                i.worst_ratio
            );
        }
    }
}

#[test]
fn tangential_force_opposes_a_fast_slip_whatever_the_spring_holds() {
    // One call of the contact law: a large tangential velocity, and a stored spring left over
    // from a slip the other way or across it. The tangential force must point against the slip
    // (negative along it) and sit on the Coulomb limit μ·max(Fn, 0).
    use arachis::model::hertz_mindlin::{hertz_mindlin, ContactState};
    let mat = soft_material("a");
    for e in [0.38, 0.5, 0.9] {
        let it = interaction(e, 0.4, 0.0, RollingModel::ConstantTorque);
        let table =
            arachis::model::InteractionTable::new(std::slice::from_ref(&mat), &[((0, 0), &it)]);
        let c = table.pair(0, 0);
        let n = Vec3::z();
        let r: f64 = 1e-3;
        let m = mat.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let dt = mat.rayleigh_step(r) * 0.1;
        let slip = Vec3::new(3.0, 0.0, 0.0);
        for (vn, old) in [
            (-0.5, Vec3::zeros()),
            (-0.5, Vec3::new(-1e-5, 0.0, 0.0)),
            (0.3, Vec3::new(1e-5, 0.0, 0.0)),
            (0.3, Vec3::new(0.0, 2e-5, 0.0)),
        ] {
            let s = ContactState {
                overlap: 1e-5,
                normal: n,
                r_eff: r,
                m_eff: m,
                v_rel: slip + n * vn,
            };
            let mut shear = old;
            let cf = hertz_mindlin(c, &s, &mut shear, dt);
            let ft = cf.force - n * cf.force.dot(&n);
            let limit = 0.4 * cf.normal_force.max(0.0);
            assert!(
                ft.dot(&slip) <= 0.0,
                "e {e}, vn {vn}, spring {old:?}: friction {ft:?} pushes along the slip"
            );
            assert!(
                ft.norm() <= limit * (1.0 + 1e-12),
                "e {e}, vn {vn}: |Ft| {} above the limit {limit}",
                ft.norm()
            );
            // The stored spring now carries the force on its own.
            let spring = shear * (-8.0 * c.g_star * (r * 1e-5_f64).sqrt());
            assert!(
                (spring - ft).norm() <= 1e-12 * limit.max(1e-30),
                "e {e}, vn {vn}: spring {spring:?} does not carry the sliding force {ft:?}"
            );
        }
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
/// α = Σ μr Fc ac / I and stops at t = ω0 / α — never growing. With the cap it never
/// reverses and stops; EDEM's uncapped torque chatters after the stop, within one step's
/// change of spin α·Δt. `contacts` gives each contact's Hertz force Fc = 4/3 E* √R* δ^1.5
/// (R*, δ) and lever ac.
fn spin_down_under_rolling_friction(
    model: RollingModel,
    neighbours: &[Vec3],
    walls: Vec<Body>,
    contacts: &[(f64, f64, f64)],
) {
    let (r, mu_r): (f64, f64) = (1e-3, 0.3);
    let it = interaction(0.5, 0.0, mu_r, model);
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
        rigid: false,
    };
    for f in &mut s.particles.fixity[1..] {
        *f = Fixity {
            translation: true,
            rotation: true,
            rigid: false,
        };
    }
    let mut last = w0;
    let chatter = alpha * dt;
    for step in 1..=(1.1 * stop_steps) as u64 {
        s.step();
        let w = s.particles.omega[0].norm();
        // Tolerance: rounding only; past the stop, the uncapped torque's one-step chatter.
        assert!(
            w <= last * (1.0 + 1e-12) || w <= chatter * (1.0 + 1e-9),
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
    let left = if model == RollingModel::ConstantTorqueCapped {
        1e-6 * w0
    } else {
        chatter * (1.0 + 1e-9)
    };
    assert!(
        last <= left,
        "still spinning at {last} rad/s after the stop time (allowed {left})"
    );
}

#[test]
fn type_a_rolling_friction_stops_a_sphere_squeezed_by_six_neighbours() {
    // EDEM's torque and the capped one. Before the cap was shared among a sphere's contacts,
    // each of the six undid the whole spin on its own and |ω| tripled every step (1 rad/s to
    // 14 000 rad/s in 10 steps).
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
    let contacts = [(0.5 * r, delta, r - 0.5 * delta); 6];
    for model in [
        RollingModel::ConstantTorque,
        RollingModel::ConstantTorqueCapped,
    ] {
        spin_down_under_rolling_friction(model, &neighbours, vec![], &contacts);
    }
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
    for model in [
        RollingModel::ConstantTorque,
        RollingModel::ConstantTorqueCapped,
    ] {
        let walls = walls.clone();
        spin_down_under_rolling_friction(
            model,
            &neighbours,
            walls,
            &[wall, wall, wall, pair, pair],
        );
    }
}

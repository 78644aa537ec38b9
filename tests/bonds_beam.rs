//! The bond law against beam theory: axial chains, cantilevers and torsion, with breakage at
//! the critical stresses (docs/physics.md §3).

mod common;
use arachis::bonds::BondCreation;
use arachis::model::{BondParams, Interaction, InteractionTable, Material, RollingModel};
use arachis::particles::{Fixity, Particles, Sphere};
use arachis::solver::{PointLoad, Simulation};
use arachis::Vec3;
use std::f64::consts::PI;

const R: f64 = 1e-3;
const KN: f64 = 1e10;
const KT: f64 = 4e9;

fn material() -> Material {
    Material {
        name: "m".into(),
        density: 1000.0,
        shear_modulus: 1e7,
        poisson: 0.25,
    }
}

fn bond(sigma_c: f64, tau_c: f64) -> BondParams {
    BondParams {
        normal_stiffness: KN,
        shear_stiffness: KT,
        normal_strength: sigma_c,
        shear_strength: tau_c,
        disk_scale: 1.0,
        scatter: None,
    }
}

/// A bonded chain of `n` touching spheres along x; sphere 0 clamped.
fn chain(n: usize, sigma_c: f64, tau_c: f64, dt_fraction: f64) -> Simulation {
    let mats = vec![material()];
    let it = Interaction {
        materials: ("m".into(), "m".into()),
        restitution: 0.5,
        friction: 0.5,
        rolling_friction: 0.0,
        rolling: RollingModel::ConstantTorque,
        bond: Some(bond(sigma_c, tau_c)),
    };
    let table = InteractionTable::new(&mats, &[((0, 0), &it)]);
    let mut p = Particles::default();
    for k in 0..n {
        let mut s = Sphere::new(Vec3::new(2.0 * R * k as f64, 0.0, 0.0), R, 0);
        s.cluster = 0;
        p.push(&s, mats[0].density);
    }
    p.fixity[0] = Fixity {
        translation: true,
        rotation: true,
        rigid: false,
    };
    let m = p.mass[0];
    let dt = dt_fraction * 2.0 * (m / (KN * PI * R * R)).sqrt();
    let mut sim = Simulation::new(mats, table, p, vec![], Vec3::zeros(), dt, None);
    let made = sim.create_bonds(&BondCreation::default(), 0);
    assert_eq!(made, n - 1);
    sim
}

#[test]
fn axial_chain_is_a_series_of_kn_a_springs_and_breaks_at_sigma_c() {
    // Tolerances: stiffness within 1 % of kn·A/(N − 1); peak force within 1 % of σc·A.
    let n = 5;
    let sigma_c = 1e6;
    let mut sim = chain(n, sigma_c, 1e9, 0.05);
    let last = n - 1;
    let v = 0.01;
    sim.particles.fixity[last].translation = true;
    sim.particles.velocity[last] = Vec3::new(v, 0.0, 0.0);
    let x0 = sim.particles.position[last].x;
    let mut samples = Vec::new();
    let mut peak: f64 = 0.0;
    while sim.bonds.broken.is_empty() && sim.time < 1.0 {
        sim.step();
        let pull = sim.particles.force[0].x; // the bonds pull the clamped end towards +x
        peak = peak.max(pull);
        if sim.steps.is_multiple_of(50) {
            samples.push((sim.particles.position[last].x - x0, pull));
        }
    }
    assert!(!sim.bonds.broken.is_empty(), "chain never broke");
    // Least-squares slope through the middle of the loading (skip the start-up transient).
    let mid: Vec<_> = samples
        .iter()
        .filter(|(_, f)| *f > 0.1 * peak && *f < 0.9 * peak)
        .collect();
    let m = mid.len() as f64;
    let (sx, sy) = mid.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / m, sy / m);
    let (num, den) = mid.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx).powi(2))
    });
    let k = num / den;
    let a = PI * R * R;
    let k_series = KN * a / (n - 1) as f64;
    assert!(
        (k / k_series - 1.0).abs() < 0.01,
        "stiffness {k} vs {k_series}"
    );
    assert!(
        (peak / (sigma_c * a) - 1.0).abs() < 0.01,
        "peak force {peak} vs σc·A {}",
        sigma_c * a
    );
    assert_eq!(sim.bonds.broken[0].mode, arachis::model::BreakMode::Tension);
}

/// Tip deflection of a cantilever chain of `n` spheres (sphere 0 clamped) under tip load `p`,
/// summing rotational (kn·I) and shear (kt·A) springs bond by bond.
fn discrete_cantilever(n: usize, p: f64) -> f64 {
    let (l, a) = (2.0 * R, PI * R * R);
    let i = a * R * R / 4.0;
    let (mut y, mut theta) = (0.0, 0.0);
    for k in 0..n - 1 {
        let moment = p * ((n - 1 - k) as f64 - 0.5) * l;
        let next = theta + moment / (KN * i);
        y += p / (KT * a) + (theta + next) * l / 2.0;
        theta = next;
    }
    y
}

/// Euler–Bernoulli: δ = P ℓ³ / (3 E I) with E = kn·L (one bond per length L = 2R) and
/// ℓ = (n − 1)·L from the clamped centre to the tip centre.
fn euler_bernoulli(n: usize, p: f64) -> f64 {
    let l = 2.0 * R;
    let i = PI * R.powi(4) / 4.0;
    let span = (n - 1) as f64 * l;
    p * span.powi(3) / (3.0 * KN * l * i)
}

/// Static tip deflection under load `p`, reached with background damping.
fn simulated_cantilever(n: usize, p: f64) -> f64 {
    let mut sim = chain(n, 1e12, 1e12, 0.1);
    let last = n - 1;
    sim.loads.push(PointLoad {
        particle: last,
        force: Vec3::new(0.0, p, 0.0),
        torque: Vec3::zeros(),
    });
    // Near-critical damping of the first bending mode.
    let l = 2.0 * R;
    let ei = KN * l * PI * R.powi(4) / 4.0;
    let mu = sim.particles.mass[0] / l;
    let span = (n - 1) as f64 * l;
    let w1 = 3.516 * (ei / (mu * span.powi(4))).sqrt();
    sim.damping = 2.0 * w1;
    let settle = 40.0 / w1;
    while sim.time < settle {
        sim.step();
    }
    sim.particles.position[last].y
}

#[test]
fn cantilever_matches_the_spring_chain_and_tends_to_euler_bernoulli() {
    // Tolerance: simulated tip deflection within 2 % of the discrete closed form.
    let p = 1e-4;
    for n in [5, 10] {
        let sim = simulated_cantilever(n, p);
        let cf = discrete_cantilever(n, p);
        assert!((sim / cf - 1.0).abs() < 0.02, "n={n}: {sim:e} vs {cf:e}");
    }
    // The spring chain tends to Euler–Bernoulli as it grows (shear and the discrete moment
    // sum vanish as 1/n²): within 2 % by n = 20, 0.2 % by n = 80.
    let dev = |n: usize| (discrete_cantilever(n, p) / euler_bernoulli(n, p) - 1.0).abs();
    assert!(dev(5) > dev(10) && dev(10) > dev(20) && dev(20) > dev(40));
    assert!(dev(20) < 0.02 && dev(80) < 0.002, "{} {}", dev(20), dev(80));
}

#[test]
fn cantilever_breaks_when_the_bending_stress_reaches_sigma_c() {
    // Tolerance: tip load at break within 2 % of σc·I / (R (n − 3/2) L) (bond 0, Fn = 0).
    let n = 5;
    let sigma_c = 2e5;
    let mut sim = chain(n, sigma_c, 1e12, 0.1);
    let (l, i) = (2.0 * R, PI * R.powi(4) / 4.0);
    let p_break = sigma_c * i / (R * (n as f64 - 1.5) * l);
    let span = (n - 1) as f64 * l;
    let ei = KN * l * i;
    let w1 = 3.516 * (ei / (sim.particles.mass[0] / l * span.powi(4))).sqrt();
    sim.damping = 2.0 * w1;
    // Ramp the load from 0 to 2 P_break over 400 periods of the first mode.
    let ramp = 400.0 * 2.0 * PI / w1;
    sim.loads.push(PointLoad {
        particle: n - 1,
        force: Vec3::zeros(),
        torque: Vec3::zeros(),
    });
    let mut load = 0.0;
    while sim.bonds.broken.is_empty() && sim.time < ramp {
        load = 2.0 * p_break * sim.time / ramp;
        sim.loads[0].force = Vec3::new(0.0, load, 0.0);
        sim.step();
    }
    assert!(!sim.bonds.broken.is_empty(), "never broke");
    let b = &sim.bonds.broken[0];
    assert_eq!((b.id_i, b.id_j), (0, 1), "the clamped bond breaks first");
    assert_eq!(b.mode, arachis::model::BreakMode::Tension);
    assert!(
        (load / p_break - 1.0).abs() < 0.02,
        "broke at {load} vs {p_break}"
    );
}

#[test]
fn torsion_twists_as_kt_j_springs_and_breaks_at_tau_c() {
    // Tolerances: tip twist within 1 % of (n − 1) T / (kt J); breaking torque within 1 % of
    // τc J / R.
    let n = 5;
    let j = PI * R.powi(4) / 2.0;
    let t = 1e-6;
    let mut sim = chain(n, 1e12, 1e12, 0.1);
    sim.loads.push(PointLoad {
        particle: n - 1,
        force: Vec3::zeros(),
        torque: Vec3::new(t, 0.0, 0.0),
    });
    let w = (KT * j / sim.particles.inertia[0]).sqrt();
    sim.damping = 0.5 * w;
    let mut twist = 0.0;
    while sim.time < 2000.0 / w {
        sim.step();
        twist += sim.particles.omega[n - 1].x * sim.dt;
    }
    let expected = (n - 1) as f64 * t / (KT * j);
    assert!(
        (twist / expected - 1.0).abs() < 0.01,
        "twist {twist:e} vs {expected:e}"
    );

    let tau_c = 1e5;
    let mut sim = chain(n, 1e12, tau_c, 0.1);
    sim.damping = 0.5 * w;
    sim.loads.push(PointLoad {
        particle: n - 1,
        force: Vec3::zeros(),
        torque: Vec3::zeros(),
    });
    let t_break = tau_c * j / R;
    let ramp = 4000.0 / w;
    let mut torque = 0.0;
    while sim.bonds.broken.is_empty() && sim.time < ramp {
        torque = 2.0 * t_break * sim.time / ramp;
        sim.loads[0].torque = Vec3::new(torque, 0.0, 0.0);
        sim.step();
    }
    assert!(!sim.bonds.broken.is_empty(), "never broke");
    assert_eq!(sim.bonds.broken[0].mode, arachis::model::BreakMode::Shear);
    assert!(
        (torque / t_break - 1.0).abs() < 0.01,
        "broke at {torque} vs {t_break}"
    );
}

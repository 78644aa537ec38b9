//! Normal contact against closed forms: Hertz impact of two spheres and restitution on a wall.

mod common;
use arachis::model::RollingModel;
use arachis::particles::Sphere;
use arachis::Vec3;
use common::*;

/// Hertz: δmax = (15 m* v² / (16 E* √R*))^(2/5), contact time tc = 2.9432 δmax / v.
fn hertz_closed_form(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> (f64, f64) {
    let dmax = (15.0 * m_eff * v * v / (16.0 * e_star * r_eff.sqrt())).powf(0.4);
    (dmax, 2.943_2 * dmax / v)
}

#[test]
fn elastic_impact_of_two_equal_spheres_matches_hertz() {
    // Tolerance: 2 % on both peak overlap and contact duration, at two impact speeds.
    let r = 1e-3;
    for v in [0.1, 1.0] {
        let it = interaction(1.0, 0.0, 0.0, RollingModel::ConstantTorque);
        let mut a = Sphere::new(Vec3::new(-r * 1.0001, 0.0, 0.0), r, 0);
        let mut b = Sphere::new(Vec3::new(r * 1.0001, 0.0, 0.0), r, 0);
        a.velocity = Vec3::new(0.5 * v, 0.0, 0.0);
        b.velocity = Vec3::new(-0.5 * v, 0.0, 0.0);
        let mat = soft_material("a");
        let e_star = mat.young() / (2.0 * (1.0 - mat.poisson.powi(2)));
        let mass = mat.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let (dmax, tc) = hertz_closed_form(mass / 2.0, r / 2.0, e_star, v);
        let dt = tc / 2000.0;
        let mut s = sim(&[a, b], &it, vec![], Vec3::zeros(), dt);
        let mut peak: f64 = 0.0;
        let mut t_in = None;
        let mut t_out = None;
        for _ in 0..200_000 {
            s.step();
            let d = 2.0 * r - (s.particles.position[1] - s.particles.position[0]).norm();
            if d > 0.0 && t_in.is_none() {
                t_in = Some(s.time);
            }
            if d <= 0.0 && t_in.is_some() {
                t_out = Some(s.time);
                break;
            }
            peak = peak.max(d);
        }
        let duration = t_out.expect("spheres separate") - t_in.unwrap();
        assert!(
            (peak / dmax - 1.0).abs() < 0.02,
            "v={v}: peak overlap {peak:e} vs Hertz {dmax:e}"
        );
        assert!(
            (duration / tc - 1.0).abs() < 0.02,
            "v={v}: contact time {duration:e} vs Hertz {tc:e}"
        );
        // Elastic: the spheres leave with the speed they came in (energy conserved).
        let v_out = s.particles.velocity[0].x - s.particles.velocity[1].x;
        assert!((v_out / v + 1.0).abs() < 1e-3, "rebound {v_out} for {v}");
    }
}

#[test]
fn normal_rebound_on_a_wall_gives_the_restitution_coefficient() {
    // Tolerance: rebound / impact speed within 2 % of e, for e = 0.3, 0.5, 0.9.
    let r = 1e-3;
    for e in [0.3, 0.5, 0.9] {
        let it = interaction(e, 0.0, 0.0, RollingModel::ConstantTorque);
        let mut a = Sphere::new(Vec3::new(0.0, 0.0, r * 1.001), r, 0);
        a.velocity = Vec3::new(0.0, 0.0, -0.5);
        let mut s = sim(&[a], &it, vec![floor(0.0)], Vec3::zeros(), 2e-7);
        let mut touched = false;
        for _ in 0..1_000_000 {
            s.step();
            let gap = s.particles.position[0].z - r;
            if gap < 0.0 {
                touched = true;
            } else if touched {
                break;
            }
        }
        let ratio = s.particles.velocity[0].z / 0.5;
        assert!(
            (ratio / e - 1.0).abs() < 0.02,
            "e={e}: rebound ratio {ratio}"
        );
    }
}

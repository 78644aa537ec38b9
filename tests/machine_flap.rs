//! A one-sided part (a check flap) lets a sphere through from its back and turns back a
//! sphere that arrives at its front: the passing sphere keeps its velocity to rounding, the
//! arriving one rebounds at the pair's restitution, as from a two-sided plate.

mod machine_common;
use arachis::geometry::Side;
use arachis::machine::Drive;
use arachis::particles::Sphere;
use arachis::Vec3;
use machine_common::*;

const R: f64 = 1e-3;
const DT: f64 = 2e-7;
const E: f64 = 0.5;

/// The velocity of a sphere thrown at 1 m/s along `dir` (±z) through the plane z = 0 from
/// z = −2.5 R·dir, after 4 ms, without gravity, on a plate of `side`.
fn throw(side: Side, dir: f64) -> Vec3 {
    let it = interaction(E, 0.3);
    let mut plate = part(
        "flap",
        &grid_plane(4, 0.02, &rotation(Vec3::x(), 0.0)),
        Drive::Fixed,
    );
    plate.side = side;
    let mut s = Sphere::new(Vec3::new(0.0013, 0.0007, -2.5 * R * dir), R, 0);
    s.velocity = Vec3::new(0.0, 0.0, dir);
    let mut sim = machine_sim(&[s], &it, vec![plate], Vec3::zeros(), DT);
    for _ in 0..20_000 {
        sim.step();
    }
    sim.particles.velocity[0]
}

#[test]
fn a_flap_passes_spheres_from_its_back_and_turns_back_those_at_its_front() {
    // The grid's triangles are wound with normals along +z: the front is z > 0.
    let passed = throw(Side::Front, 1.0);
    assert!(
        (passed - Vec3::z()).norm() < 1e-12,
        "from the back: velocity {passed:?}, expected (0, 0, 1) m/s"
    );
    let turned = throw(Side::Front, -1.0);
    let both = throw(Side::Both, -1.0);
    assert!(
        turned.z > 0.0 && (turned - both).norm() < 1e-12,
        "at the front: {turned:?}, a two-sided plate gives {both:?}"
    );
    // The rebound speed against the restitution (Hertz with viscous damping calibrated to e:
    // within 2 % at this overlap).
    assert!(
        (turned.z - E).abs() < 0.02 * E,
        "rebound {:.4} m/s for e = {E}",
        turned.z
    );
}

//! The repose test's angle measurement on synthetic piles of known slope, and its bad input.

use arachis::error::Error;
use arachis::experiments::repose::{pile_angle, sample_count, ReposeConfig};
use arachis::io::document::Override;
use arachis::Vec3;
use std::path::Path;

/// Spheres of radius r on the surface of a cone of slope `deg` and base radius `base`
/// (gravity along −y), with a flat layer beyond the toe.
fn cone(deg: f64, base: f64, r: f64) -> (Vec<Vec3>, Vec<f64>) {
    let tan = deg.to_radians().tan();
    let (mut p, mut rad) = (Vec::new(), Vec::new());
    let mut d = 0.0;
    while d < base + 0.01 {
        let n = ((std::f64::consts::TAU * d / (2.0 * r)).ceil() as usize).max(1);
        for k in 0..n {
            let a = std::f64::consts::TAU * (k as f64 + 0.37) / n as f64;
            let h = (tan * (base - d)).max(0.0) + r;
            p.push(Vec3::new(d * a.cos(), h - r, d * a.sin()));
            rad.push(r);
        }
        d += r;
    }
    (p, rad)
}

#[test]
fn the_angle_of_a_cone_is_recovered() {
    for deg in [15.0, 25.47, 35.0] {
        let (p, r) = cone(deg, 0.06, 0.0009);
        let (angle, quadrants, _, _) = pile_angle(&p, &r);
        // Ring tops sample the surface at the ring's outer edge: the slope is exact, so the
        // tolerance only covers the sampling of the circles.
        assert!((angle - deg).abs() < 0.5, "{deg}°: measured {angle}°");
        for q in quadrants {
            assert!((q - deg).abs() < 1.0, "{deg}°: quadrant {q}°");
        }
    }
}

#[test]
fn a_flat_layer_has_no_angle_to_speak_of() {
    let (p, r) = cone(0.0, 0.06, 0.0009);
    let (angle, _, _, _) = pile_angle(&p, &r);
    assert!(angle.is_nan() || angle.abs() < 1.0, "{angle}");
}

#[test]
fn bad_repose_input_is_named() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/repose.ron");
    for (set, field) in [
        ("lift_speed=-0.1", "lift_speed"),
        ("inner_diameter=0.0", "inner_diameter"),
        ("pods=Some(0)", "pods"),
        ("settle_time=-1.0", "settle_time"),
        ("pour_batch=Some(0)", "pour_batch"),
        ("pour_bottom=Some(0.9)", "pour_bottom"),
        ("pour_interval=0.0", "pour_interval"),
        ("skin=Some(0.0)", "skin"),
        (
            "pod_pod=Some((restitution: 0.0, friction: 0.64, rolling_friction: 0.62))",
            "pod_pod.restitution",
        ),
        (
            "pod_pod=Some((restitution: 0.57, friction: -0.1, rolling_friction: 0.62))",
            "pod_pod.friction",
        ),
        (
            "pod_steel=Some((restitution: 1.5, friction: 0.38, rolling_friction: 0.22))",
            "pod_steel.restitution",
        ),
    ] {
        let e = ReposeConfig::load(&file, &[Override::parse(set).unwrap()])
            .err()
            .unwrap_or_else(|| panic!("{set} accepted"));
        match e {
            Error::Input(i) => assert_eq!(i.field.as_deref(), Some(field), "{set}: {i}"),
            other => panic!("{set}: {other}"),
        }
    }
}

/// The paper's 396.6 g sample, counted in mean pods at the reference resolution: the count's
/// mass is the sample's to within half a pod, and the mean pod weighs what a pod of the
/// paper's drawn size at its densities can weigh (its envelope's volume at the shell's density
/// at most).
#[test]
fn the_sample_is_counted_from_the_mean_pods_mass() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/repose.ron");
    let (c, _) = ReposeConfig::load(&file, &[]).unwrap();
    let (n, m) = c.sample_pods().unwrap();
    assert!(
        (n as f64 * m - c.sample_mass).abs() <= 0.5 * m,
        "{n} pods of {m} kg for {} kg",
        c.sample_mass
    );
    let s = c.pod.shape;
    let envelope = std::f64::consts::PI / 6.0 * s.length * s.width * s.thickness;
    assert!(m > 0.0 && m < envelope * c.pod.shell.density, "{m} kg");
}

/// The sample counted from the drawn pods' masses: the count whose total is nearest the
/// sample's mass.
#[test]
fn the_sample_count_is_the_total_nearest_the_sample() {
    let masses = [1.0, 0.8, 1.2, 0.9, 1.1];
    assert_eq!(sample_count(&masses, 3.0), 3); // 3.0 exactly
    assert_eq!(sample_count(&masses, 3.4), 3); // 3.0 is nearer than 3.9
    assert_eq!(sample_count(&masses, 3.5), 4); // 3.9 is nearer than 3.0
    assert_eq!(sample_count(&masses, 0.1), 1); // never none
    assert_eq!(sample_count(&masses, 50.0), 5); // as many as were drawn
}

/// Pods that rolled away from the pile, beyond an empty ring, do not change its angle.
#[test]
fn pods_rolled_away_beyond_the_toe_are_not_part_of_the_slope() {
    let (mut p, mut r) = cone(25.47, 0.06, 0.0009);
    let (clean, _, _, _) = pile_angle(&p, &r);
    for k in 0..8 {
        let a = k as f64 * 0.8;
        // Lone pods 0.5–1.8 m out, about a quarter of the peak high.
        let d = 0.5 + 0.18 * k as f64;
        p.push(Vec3::new(d * a.cos(), 0.006, d * a.sin()));
        r.push(0.0009);
    }
    let (angle, _, _, _) = pile_angle(&p, &r);
    assert!((angle - clean).abs() < 1e-9, "{clean}° became {angle}°");
}

/// The lift ends once the tube's rim has passed above every sphere top, `settle_time` has
/// gone by since, and the pods are at rest (rms speed under 1 mm/s); not before: a sphere whose
/// top is 1 µm above the rim keeps the tube lifting, and moving pods keep the run going.
#[test]
fn the_lift_ends_with_the_pile_at_rest_after_the_tube_has_cleared_it() {
    use arachis::experiments::repose::LiftEnd;
    use arachis::run::Flow;
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/repose.ron");
    let (c, _) = ReposeConfig::load(&file, &[]).unwrap();
    let mut rule = LiftEnd::new(&c);
    let radius = [1e-3, 1e-3];
    // The rim starts 0.5 mm above the plate; 60 mm into the lift it is at 60.5 mm.
    let lifted = 0.06;
    let t = c.fill_time + lifted / c.lift_speed;
    let high = |top: f64| [Vec3::new(0.0, 0.01, 0.0), Vec3::new(0.0, top - 1e-3, 0.0)];
    // 0.4 kg of pods: at rest below 0.5 · 0.4 · (1 mm/s)² = 2e-7 J.
    let moving = || (3e-7, 0.4);
    let still = || (1e-7, 0.4);
    let asked = std::cell::Cell::new(false);
    let watched = || {
        asked.set(true);
        still()
    };
    let mut look = |time: f64, steps: u64, top: f64, m: &dyn Fn() -> (f64, f64)| {
        rule.after_step(time, steps, (&high(top), &radius, &[Vec3::zeros(); 2]), m)
    };
    assert_eq!(look(0.5 * c.fill_time, 0, 0.01, &still), Flow::Continue);
    assert_eq!(look(t, 50, 0.060_501, &watched), Flow::Continue);
    assert!(
        !asked.get(),
        "the pods' motion is not needed before the clearance"
    );
    assert_eq!(look(t, 100, 0.060_499, &still), Flow::Continue);
    let settled = t + c.settle_time;
    assert_eq!(
        look(t + 0.99 * c.settle_time, 150, 0.0, &still),
        Flow::Continue
    );
    assert_eq!(look(settled, 200, 0.0, &moving), Flow::Continue);
    assert_eq!(
        look(settled, 201, 0.0, &still),
        Flow::Continue,
        "between looks"
    );
    assert_eq!(look(settled, 250, 0.0, &still), Flow::End);
    assert_eq!(rule.cleared, Some(t));
    assert_eq!(rule.rest, Some(settled));
}

/// A pod that landed on the tube's top rim rises with the tube: its spheres, at the tube's
/// upper end, neither keep the lift going nor count as a jammed column; a sphere inside the
/// bore just below the riding height still does both.
#[test]
fn a_pod_riding_on_the_tubes_upper_end_is_not_part_of_the_pile() {
    use arachis::experiments::repose::{held_in_tube, LiftEnd};
    use arachis::run::Flow;
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/repose.ron");
    let (c, _) = ReposeConfig::load(&file, &[]).unwrap();
    // 0.1 m into the lift: the rim is at 100.5 mm and the upper end at 500 mm.
    let t = c.fill_time + 0.1 / c.lift_speed;
    let upper = c.tube_height + 0.1;
    let riding = upper - 2.0 * c.pod.shape.length;
    assert!((c.riding_height(t) - riding).abs() < 1e-12);
    let r = [1e-3; 3];
    let pile = Vec3::new(0.0, 0.02, 0.0);
    let rider = [
        Vec3::new(0.034, upper + 0.9e-3, 0.0), // on the top rim
        Vec3::new(0.03, upper - 0.01, 0.0),    // a sphere of the same pod, hanging into the bore
    ];
    let p = [pile, rider[0], rider[1]];
    assert_eq!(held_in_tube(&c, t, &p, &r), 0);
    let mut rule = LiftEnd::new(&c);
    let still = [Vec3::zeros(); 3];
    assert_eq!(
        rule.after_step(t, 50, (&p, &r, &still), || (0.0, 0.4)),
        Flow::Continue
    );
    assert_eq!(rule.cleared, Some(t), "the rider kept the lift going");
    // Just below the riding height, inside the bore: held, and the rim has not cleared it.
    let low = [pile, Vec3::new(0.0, riding - 1e-6, 0.0)];
    assert_eq!(held_in_tube(&c, t, &low, &r[..2]), 1);
    let mut rule = LiftEnd::new(&c);
    rule.after_step(t, 50, (&low, &r[..2], &still[..2]), || (0.0, 0.4));
    assert_eq!(rule.cleared, None);
}

/// After a lift the pile is what lies below the tube's rim: a pod riding on the tube 0.5 m up
/// would otherwise set the pile's peak, and the slope fits between 20 and 80 % of it would
/// find no rings.
#[test]
fn the_pile_of_a_lift_is_what_lies_below_the_tubes_rim() {
    use arachis::experiments::repose::below_rim;
    let r = [1e-3; 3];
    let p = [
        Vec3::new(0.0, 0.08, 0.0),   // the pile's peak sphere
        Vec3::new(0.0, 0.0995, 0.0), // top 0.5 mm above a 0.1 m rim: not the pile
        Vec3::new(0.034, 0.55, 0.0), // riding on the tube
    ];
    let (kept, radius) = below_rim(0.1, &p, &r);
    assert_eq!(kept, vec![p[0]]);
    assert_eq!(radius, vec![1e-3]);
}

/// A column held in the tube that rises with it ends the lift as jammed once the tube has
/// risen two pod lengths with it rising at every look; a column falling through the tube (it
/// drains) or rising for a while and then falling does not.
#[test]
fn a_column_rising_with_the_tube_ends_the_lift_as_jammed() {
    use arachis::experiments::repose::LiftEnd;
    use arachis::run::Flow;
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/repose.ron");
    let (c, _) = ReposeConfig::load(&file, &[]).unwrap();
    let r = [1e-3; 2];
    // A sphere in the pile and one held in the bore 50 mm above the rim.
    let at = |t: f64| {
        [
            Vec3::new(0.0, 0.01, 0.0),
            Vec3::new(0.0, c.rim_height(t) + 0.05, 0.0),
        ]
    };
    let rising = [Vec3::zeros(), Vec3::new(0.0, 0.6 * c.lift_speed, 0.0)];
    let falling = [Vec3::zeros(), Vec3::new(0.0, -0.1, 0.0)];
    // One look every 50 steps of 10 µs.
    let every = 5e-4;
    let jam_time = LiftEnd::JAM_LENGTHS * c.pod.shape.length / c.lift_speed;
    let mut rule = LiftEnd::new(&c);
    let mut steps = 0;
    let mut look = |rule: &mut LiftEnd, t: f64, v: &[Vec3; 2]| {
        steps += 50;
        rule.after_step(t, steps, (&at(t), &r, v), || (0.0, 0.4))
    };
    // Rising for less than the jam's lift, then falling: never jammed.
    let start = c.fill_time + 0.5;
    let mut t = start;
    while t < start + 0.9 * jam_time {
        assert_eq!(look(&mut rule, t, &rising), Flow::Continue);
        t += every;
    }
    assert_eq!(look(&mut rule, t, &falling), Flow::Continue);
    // Rising from the next look on: jammed once the tube has risen two pod lengths.
    let from = t + every;
    t = from;
    while t < from + jam_time - 0.5 * every {
        assert_eq!(look(&mut rule, t, &rising), Flow::Continue, "at {t} s");
        t += every;
    }
    assert_eq!(look(&mut rule, from + jam_time, &rising), Flow::End);
    assert_eq!(rule.jammed, Some(from + jam_time));
    assert_eq!(rule.cleared, None);
}

/// A column jammed in the tube is seen: spheres inside the bore and wholly above the lifted rim
/// count as held; a sphere outside the bore, or touching the rim's height, does not.
#[test]
fn spheres_carried_up_inside_the_tube_are_counted_as_held() {
    use arachis::experiments::repose::held_in_tube;
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/repose.ron");
    let (c, _) = ReposeConfig::load(&file, &[]).unwrap();
    // 0.1 m into the lift the rim is at 100.5 mm.
    let t = c.fill_time + 0.1 / c.lift_speed;
    let r = [1e-3; 4];
    let p = [
        Vec3::new(0.0, 0.2, 0.0),     // in the bore, high up: held
        Vec3::new(0.03, 0.1016, 0.0), // in the bore, 0.1 mm clear of the rim: held
        Vec3::new(0.0, 0.1014, 0.01), // touching the rim's height: not held
        Vec3::new(0.036, 0.2, 0.0),   // outside the 35 mm bore: not held
    ];
    assert_eq!(held_in_tube(&c, t, &p, &r), 2);
    assert_eq!(
        held_in_tube(&c, c.fill_time, &p[2..], &r[2..]),
        1,
        "before the lift"
    );
}

//! Design generation: Plackett–Burman, factorial, Box–Behnken, steepest ascent, coding.

use arachis::doe::{
    box_behnken, box_behnken_blocks, fit, fractional_factorial, full_factorial, plackett_burman,
    plackett_burman_generator, steepest_ascent, Design, Direction, DoeError, Factor, Model,
    ModelKind, StepSize,
};

fn column(d: &Design, j: usize) -> Vec<f64> {
    d.runs.iter().map(|r| r[j]).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[test]
fn plackett_burman_designs_are_orthogonal_and_balanced() {
    for n in [8, 12, 16, 20] {
        let d = plackett_burman(n, n - 1).unwrap();
        assert_eq!((d.len(), d.factors()), (n, n - 1));
        for i in 0..n - 1 {
            let ci = column(&d, i);
            assert!(ci.iter().all(|v| v.abs() == 1.0));
            assert_eq!(ci.iter().sum::<f64>(), 0.0, "N={n}: column {i} unbalanced");
            for j in 0..n - 1 {
                // XᵀX = nI exactly (integer arithmetic in f64).
                let expect = if i == j { n as f64 } else { 0.0 };
                assert_eq!(dot(&ci, &column(&d, j)), expect, "N={n}: columns {i},{j}");
            }
        }
    }
}

#[test]
fn twelve_run_generator_is_the_standard_one() {
    // Plackett & Burman (1946): + + − + + + − − − + −.
    let g = plackett_burman_generator(12).unwrap();
    assert_eq!(g, [1., 1., -1., 1., 1., 1., -1., -1., -1., 1., -1.]);
    let d = plackett_burman(12, 11).unwrap();
    assert_eq!(d.runs[0], g);
    // Each later row is the previous one shifted right by one place; the last row is all −1.
    assert_eq!(d.runs[1][0], g[10]);
    assert_eq!(d.runs[1][1..], g[..10]);
    assert_eq!(d.runs[11], vec![-1.0; 11]);
}

#[test]
fn plackett_burman_columns_are_a_prefix_and_sizes_are_checked() {
    let full = plackett_burman(12, 11).unwrap();
    let eight = plackett_burman(12, 8).unwrap();
    for (a, b) in eight.runs.iter().zip(&full.runs) {
        assert_eq!(a[..], b[..8]);
    }
    assert!(matches!(plackett_burman(10, 5), Err(DoeError::Design(_))));
    assert!(matches!(plackett_burman(12, 12), Err(DoeError::Design(_))));
    assert!(matches!(plackett_burman(8, 0), Err(DoeError::Design(_))));
}

#[test]
fn box_behnken_run_counts_match_the_published_designs() {
    for (k, edges) in [(3, 12), (4, 24), (5, 40), (6, 48), (7, 56)] {
        for c in [0, 1, 3, 6] {
            let d = box_behnken(k, c).unwrap();
            assert_eq!(d.len(), edges + c, "k={k}, centres {c}");
            assert_eq!(d.factors(), k);
            let zeros = d
                .runs
                .iter()
                .filter(|r| r.iter().all(|&v| v == 0.0))
                .count();
            assert_eq!(zeros, c);
        }
    }
    assert!(box_behnken(2, 3).is_err() && box_behnken(8, 3).is_err());
}

#[test]
fn box_behnken_blocks_are_balanced_and_the_quadratic_model_is_estimable() {
    for k in 3..=7 {
        let blocks = box_behnken_blocks(k).unwrap();
        let size = if k <= 5 { 2 } else { 3 };
        assert!(blocks.iter().all(|b| b.len() == size));
        // Every factor moves in the same number of blocks.
        let counts: Vec<usize> = (0..k)
            .map(|f| blocks.iter().filter(|b| b.contains(&f)).count())
            .collect();
        assert!(counts.iter().all(|&c| c == counts[0]), "k={k}: {counts:?}");
        // Every pair of factors moves together at least once (7 factors: exactly once).
        for i in 0..k {
            for j in i + 1..k {
                let together = blocks
                    .iter()
                    .filter(|b| b.contains(&i) && b.contains(&j))
                    .count();
                assert!(together >= 1, "k={k}: pair {i},{j} never together");
                if k == 7 {
                    assert_eq!(together, 1);
                }
            }
        }
        // Levels are −1, 0, +1 and a full quadratic fits (not aliased) with 3 centre points.
        let d = box_behnken(k, 3).unwrap();
        assert!(d
            .runs
            .iter()
            .flatten()
            .all(|v| [-1.0, 0.0, 1.0].contains(v)));
        let y: Vec<f64> = (0..d.len()).map(|i| (i as f64 * 0.37).sin()).collect();
        let names = arachis::doe::letter_names(k);
        fit(&Model::new(ModelKind::Quadratic, names), &d.runs, &y).unwrap();
    }
}

#[test]
fn three_factor_box_behnken_in_standard_order() {
    let d = box_behnken(3, 1).unwrap();
    let expect = [
        [-1., -1., 0.],
        [1., -1., 0.],
        [-1., 1., 0.],
        [1., 1., 0.],
        [-1., 0., -1.],
        [1., 0., -1.],
        [-1., 0., 1.],
        [1., 0., 1.],
        [0., -1., -1.],
        [0., 1., -1.],
        [0., -1., 1.],
        [0., 1., 1.],
        [0., 0., 0.],
    ];
    assert_eq!(d.runs, expect.map(|r| r.to_vec()));
}

#[test]
fn full_factorial_is_in_standard_order() {
    let d = full_factorial(3).unwrap();
    assert_eq!(d.len(), 8);
    assert_eq!(column(&d, 0), [-1., 1., -1., 1., -1., 1., -1., 1.]);
    assert_eq!(column(&d, 2), [-1., -1., -1., -1., 1., 1., 1., 1.]);
}

#[test]
fn fractional_factorial_generators_define_the_extra_columns() {
    let d = fractional_factorial(5, &["E=ABCD"]).unwrap();
    assert_eq!((d.len(), d.factors()), (16, 5));
    for r in &d.runs {
        assert_eq!(r[4], r[0] * r[1] * r[2] * r[3]);
    }
    // Negative generators, spaces and lower case; 2^(7−4) resolution III.
    let d = fractional_factorial(7, &["D = -AB", "e=ac", "F=BC", "G=ABC"]).unwrap();
    assert_eq!(d.len(), 8);
    for r in &d.runs {
        assert_eq!(r[3], -r[0] * r[1]);
        assert_eq!(r[4], r[0] * r[2]);
        assert_eq!(r[5], r[1] * r[2]);
        assert_eq!(r[6], r[0] * r[1] * r[2]);
    }
    // Main-effect columns stay orthogonal and balanced.
    for i in 0..7 {
        assert_eq!(column(&d, i).iter().sum::<f64>(), 0.0);
        for j in 0..i {
            assert_eq!(dot(&column(&d, i), &column(&d, j)), 0.0);
        }
    }
    // The fraction is half of the full 2^5: every run of it is a run of the full design.
    let full = full_factorial(5).unwrap();
    let half = fractional_factorial(5, &["E=ABCD"]).unwrap();
    assert!(half.runs.iter().all(|r| full.runs.contains(r)));
}

#[test]
fn bad_generators_are_refused_with_the_generator_named() {
    for g in ["E=ABC", "D=AX", "D=A", "D=AAB", "DABC", "D=ABD"] {
        match fractional_factorial(4, &[g]) {
            Err(DoeError::Generator { text, .. }) => assert_eq!(text, g),
            other => panic!("{g}: {other:?}"),
        }
    }
    assert!(fractional_factorial(3, &["A=B", "B=C", "C=A"]).is_err());
}

#[test]
fn coded_and_real_levels_round_trip() {
    // Table 3, A1: 6.50e10 to 1.05e11 N/m³.
    let a1 = Factor::new("A1", 6.5e10, 1.05e11).unwrap();
    assert_eq!(a1.to_coded(6.5e10), -1.0);
    assert_eq!(a1.to_coded(1.05e11), 1.0);
    assert_eq!(a1.to_coded(8.5e10), 0.0);
    assert_eq!(a1.to_real(-1.0), 6.5e10);
    assert_eq!(a1.to_real(1.0), 1.05e11);
    for c in [-1.0, -0.37, 0.0, 0.5, 1.0, 1.682] {
        // Tolerance: a few ulps of the real value.
        assert!((a1.to_coded(a1.to_real(c)) - c).abs() < 1e-14, "{c}");
    }
    for x in [6.5e10, 7.1e10, 1.0e11] {
        assert!((a1.to_real(a1.to_coded(x)) - x).abs() <= 1e-15 * x, "{x}");
    }
    assert!(Factor::new("bad", 1.0, 1.0).is_err());
    assert!(Factor::new("bad", 2.0, 1.0).is_err());
    assert!(Factor::new("bad", f64::NAN, 1.0).is_err());
    let d = plackett_burman(12, 2).unwrap();
    let real = d
        .to_real(&[a1.clone(), Factor::new("C1", 1e5, 3e5).unwrap()])
        .unwrap();
    assert!(real.iter().all(|r| [6.5e10, 1.05e11].contains(&r[0])));
    assert!(d.to_real(&[a1]).is_err());
}

#[test]
fn steepest_ascent_moves_in_proportion_to_the_coefficients() {
    // The PB main effects of A1, C1, D1 (coded), base factor C1 moving 0.5 coded per step.
    let f = [
        Factor::new("A1", 6.5e10, 1.05e11).unwrap(),
        Factor::new("C1", 1e5, 3e5).unwrap(),
        Factor::new("D1", 1e5, 3e5).unwrap(),
    ];
    let b = [-7.165, 19.7233, 6.4733];
    let path = steepest_ascent(&f, &b, 1, StepSize::Coded(0.5), 4, Direction::Ascent).unwrap();
    assert_eq!(path.coded.len(), 5);
    assert_eq!(path.coded[0], [0.0, 0.0, 0.0]);
    assert_eq!(path.step_coded[1], 0.5);
    for j in 0..3 {
        // Δⱼ / Δ_base = bⱼ / b_base, to rounding.
        assert!((path.step_coded[j] / 0.5 - b[j] / b[1]).abs() < 1e-15);
        assert!((path.step_real[j] - path.step_coded[j] * f[j].half_range()).abs() < 1e-6);
        for s in 0..5 {
            assert!((path.coded[s][j] - s as f64 * path.step_coded[j]).abs() < 1e-15);
            assert!((path.real[s][j] - f[j].to_real(path.coded[s][j])).abs() <= 1e-15 * f[j].high);
        }
    }
    // C1 real step 5e4 Pa = 0.5 coded (half-range 1e5 Pa): the same path.
    let real = steepest_ascent(&f, &b, 1, StepSize::Real(5e4), 4, Direction::Ascent).unwrap();
    assert_eq!(real.step_coded, path.step_coded);
    // Descent reverses every step.
    let down = steepest_ascent(&f, &b, 0, StepSize::Coded(0.25), 2, Direction::Descent).unwrap();
    assert_eq!(down.step_coded[0], 0.25); // b_A1 < 0: descending raises A1
    assert!(down.step_coded[1] < 0.0 && down.step_coded[2] < 0.0);
    assert!(steepest_ascent(
        &f,
        &[0.0, 1.0, 1.0],
        0,
        StepSize::Coded(1.0),
        3,
        Direction::Ascent
    )
    .is_err());
    assert!(steepest_ascent(&f, &b[..2], 0, StepSize::Coded(1.0), 3, Direction::Ascent).is_err());
}

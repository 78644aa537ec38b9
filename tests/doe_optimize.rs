//! Desirability optimisation of fitted responses.

#[path = "fixtures/doe/compare.rs"]
mod compare;

use arachis::doe::{
    analyze_csv, desirability, fit, full_factorial, letter_names, optimize, Factor, Goal, Levels,
    Model, ModelKind,
};

#[test]
fn desirability_for_a_target_is_one_there_and_falls_linearly_to_the_observed_bounds() {
    let d = |y| desirability(Goal::Target(40.0), y, 30.0, 45.0);
    assert_eq!(d(40.0), 1.0);
    assert_eq!(d(30.0), 0.0);
    assert_eq!(d(45.0), 0.0);
    assert_eq!(d(35.0), 0.5);
    assert_eq!(d(42.5), 0.5);
    assert_eq!(d(29.0), 0.0);
    assert_eq!(d(46.0), 0.0);
    assert_eq!(desirability(Goal::Maximize, 37.5, 30.0, 45.0), 0.5);
    assert_eq!(desirability(Goal::Minimize, 33.0, 30.0, 45.0), 0.8);
}

#[test]
fn the_paper_bbd_reaches_the_physical_critical_load() {
    // Target 41.85 N (the physical critical load) lies inside the observed 26.2–46.1 N.
    let a = analyze_csv(
        &compare::fixture_path("paper_table7.csv"),
        None,
        ModelKind::Quadratic,
        Levels::Coded,
    )
    .unwrap()
    .with_optimum(Goal::Target(41.85))
    .unwrap();
    let (_, sols) = a.optimum.as_ref().unwrap();
    let best = &sols[0];
    // Tolerance: the simplex stops within 1e-6 N of the target.
    assert!((best.predicted - 41.85).abs() < 1e-6, "{}", best.predicted);
    assert!(best.desirability > 1.0 - 1e-6);
    assert!(best.coded.iter().all(|c| (-1.0..=1.0).contains(c)));
    assert!((a.fit.predict(&best.coded) - best.predicted).abs() < 1e-12);
    // Sorted: desirability first, then closeness to the centre.
    for w in sols.windows(2) {
        assert!(w[0].desirability >= w[1].desirability);
    }
    // Deterministic: the same bits again.
    let again = optimize(&a.fit, &a.factors, Goal::Target(41.85)).unwrap();
    assert_eq!(&again, sols);
    // Outside the observed range the target is refused.
    assert!(optimize(&a.fit, &a.factors, Goal::Target(60.0)).is_err());
}

#[test]
fn maximising_a_concave_quadratic_finds_its_peak_in_real_units() {
    // y = 10 − (x1 − 0.3)² − 2(x2 + 0.5)², exact on a 3² factorial (noise free).
    let mut runs = full_factorial(2).unwrap();
    runs.runs
        .extend([[0., -1.], [0., 1.], [-1., 0.], [1., 0.], [0., 0.], [0., 0.]].map(|r| r.to_vec()));
    let y: Vec<f64> = runs
        .runs
        .iter()
        .map(|r| 10.0 - (r[0] - 0.3).powi(2) - 2.0 * (r[1] + 0.5).powi(2))
        .collect();
    let f = fit(
        &Model::new(ModelKind::Quadratic, letter_names(2)),
        &runs.runs,
        &y,
    )
    .unwrap();
    let factors = [
        Factor::new("A", 100.0, 200.0).unwrap(),
        Factor::new("B", 0.0, 4.0).unwrap(),
    ];
    let best = &optimize(&f, &factors, Goal::Maximize).unwrap()[0];
    // Tolerance 1e-4 coded: the objective is flat (quadratic) near the peak.
    assert!(
        (best.coded[0] - 0.3).abs() < 1e-4 && (best.coded[1] + 0.5).abs() < 1e-4,
        "{:?}",
        best.coded
    );
    assert!((best.real[0] - 165.0).abs() < 1e-2 && (best.real[1] - 1.0).abs() < 1e-3);
    assert!((best.predicted - 10.0).abs() < 1e-7);
    // The peak exceeds the observed maximum, so the desirability is 1.
    assert_eq!(best.desirability, 1.0);
    // Minimising goes to a corner of the box: (−1, +1) gives 10 − 1.69 − 4.5.
    let low = &optimize(&f, &factors, Goal::Minimize).unwrap()[0];
    assert_eq!(low.coded, [-1.0, 1.0]);
    assert!((low.predicted - 3.81).abs() < 1e-9);
}

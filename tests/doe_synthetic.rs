//! Synthetic data sets made by tests/fixtures/doe/make_fixtures.py (numpy, seeded noise):
//! coefficient recovery on a 4-factor Box–Behnken, and full ANOVA agreement with statsmodels
//! (1e-8 relative) on a 2^(5−1) fractional factorial with centre points and on a 3-factor
//! Box–Behnken with lack of fit.

#[path = "fixtures/doe/compare.rs"]
mod compare;

use std::collections::BTreeMap;

use arachis::doe::{analyze_csv, box_behnken, fractional_factorial, Analysis, Levels, ModelKind};

fn load(name: &str, model: ModelKind, levels: Levels) -> Analysis {
    analyze_csv(
        &compare::fixture_path(&format!("{name}.csv")),
        None,
        model,
        levels,
    )
    .unwrap()
}

fn sorted_rows(rows: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut r = rows.to_vec();
    r.sort_by(|a, b| a.partial_cmp(b).unwrap());
    r
}

#[test]
fn bbd4_quadratic_recovers_the_true_coefficients_within_four_standard_errors() {
    let a = load("bbd4_synthetic", ModelKind::Quadratic, Levels::Real);
    let text = std::fs::read_to_string(compare::fixture_path("bbd4_true.csv")).unwrap();
    let truth: BTreeMap<&str, f64> = text
        .lines()
        .skip(1)
        .map(|l| {
            let (k, v) = l.split_once(',').unwrap();
            (k, v.parse().unwrap())
        })
        .collect();
    assert_eq!(a.fit.coefficients.len(), 15);
    for c in &a.fit.coefficients {
        let b = truth[c.label.as_str()];
        // Tolerance from the noise: 4 standard errors of the estimate.
        assert!(
            (c.estimate - b).abs() <= 4.0 * c.std_error,
            "{}: estimate {} vs true {b} (se {})",
            c.label,
            c.estimate,
            c.std_error
        );
    }
    // The residual standard deviation estimates the noise σ = 0.2: within a factor 2 on 12 df.
    let sd = a.anova.stats.std_dev;
    assert!((0.1..0.4).contains(&sd), "std dev {sd}");
}

#[test]
fn bbd4_design_in_the_data_is_our_box_behnken() {
    // The script builds its own BBD; ours must hold the same runs (order aside).
    let a = load("bbd4_synthetic", ModelKind::Quadratic, Levels::Real);
    // Coded from real units, so compare to 1e-12 (the ends ±1 are exact by construction).
    let ours = box_behnken(4, 3).unwrap();
    let (theirs, ours) = (sorted_rows(&a.fit.runs), sorted_rows(&ours.runs));
    assert_eq!(theirs.len(), ours.len());
    for (t, o) in theirs.iter().zip(&ours) {
        assert!(
            t.iter().zip(o).all(|(a, b)| (a - b).abs() < 1e-12),
            "{t:?} vs {o:?}"
        );
        assert!(t
            .iter()
            .all(|v| (v.abs() - 1.0).abs() > 1e-6 || v.abs() == 1.0));
    }
}

#[test]
fn bbd4_anova_and_real_equation_agree_with_statsmodels() {
    let a = load("bbd4_synthetic", ModelKind::Quadratic, Levels::Real);
    let bad = compare::mismatches(&a, &compare::reference("bbd4_synthetic"), 1e-8);
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn bbd4_real_equation_reproduces_the_fitted_values() {
    // Tolerance 1e-9 relative: the expansion is exact up to rounding.
    let a = load("bbd4_synthetic", ModelKind::Quadratic, Levels::Real);
    for (row, yhat) in a.table.iter().zip(&a.fit.fitted) {
        let v = a.real_equation.eval(row);
        assert!(compare::close(v, *yhat, 1e-9), "{v} vs {yhat}");
    }
}

#[test]
fn fractional_factorial_with_centres_agrees_with_statsmodels() {
    let a = load("ff5_1_centre", ModelKind::Interaction, Levels::Coded);
    assert_eq!(a.fit.coefficients.len(), 16);
    assert_eq!(a.anova.residual.df, 4);
    let bad = compare::mismatches(&a, &compare::reference("ff5_1_centre"), 1e-8);
    assert!(bad.is_empty(), "{bad:#?}");
    // Curvature (A²) is invisible to the interaction model: the centre points flag it.
    let lof = a.anova.lack_of_fit.as_ref().unwrap();
    assert_eq!((lof.df, a.anova.pure_error.as_ref().unwrap().df), (1, 3));
    assert!(lof.p.unwrap() < 0.01);
}

#[test]
fn fractional_factorial_data_is_our_generator_design() {
    let a = load("ff5_1_centre", ModelKind::Interaction, Levels::Coded);
    let ours = fractional_factorial(5, &["E=ABCD"])
        .unwrap()
        .with_centre_points(4);
    assert_eq!(a.fit.runs, ours.runs);
}

#[test]
fn box_behnken_with_lack_of_fit_agrees_with_statsmodels() {
    let a = load("bbd3_lack_of_fit", ModelKind::Quadratic, Levels::Coded);
    let bad = compare::mismatches(&a, &compare::reference("bbd3_lack_of_fit"), 1e-8);
    assert!(bad.is_empty(), "{bad:#?}");
    let lof = a.anova.lack_of_fit.as_ref().unwrap();
    assert_eq!(lof.df, 3);
    assert!(lof.p.unwrap() < 0.001, "lack of fit p {}", lof.p.unwrap());
}

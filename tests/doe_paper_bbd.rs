//! The paper's Box–Behnken table (Table 7) under the full quadratic model, against an
//! independent statsmodels computation (tests/fixtures/doe/make_fixtures.py), 1e-8 relative.
//!
//! Not compared with the regression equation or Table 8 printed in the paper: they do not follow
//! from Table 7 as printed (docs/physics.md §7).

#[path = "fixtures/doe/compare.rs"]
mod compare;

use arachis::doe::{analyze_csv, Levels, ModelKind};

fn table7() -> arachis::doe::Analysis {
    analyze_csv(
        &compare::fixture_path("paper_table7.csv"),
        None,
        ModelKind::Quadratic,
        Levels::Coded,
    )
    .unwrap()
}

#[test]
fn quadratic_fit_and_anova_agree_with_statsmodels() {
    let a = table7();
    assert_eq!(a.fit.coefficients.len(), 10);
    assert_eq!(a.anova.residual.df, 7);
    let bad = compare::mismatches(&a, &compare::reference("paper_table7"), 1e-8);
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn pure_error_comes_from_the_five_centre_points() {
    // Centre responses 36, 38.8, 37.7, 36.5, 37: mean 37.2, SS 4.78 on 4 df (exact arithmetic).
    let a = table7();
    let pe = a.anova.pure_error.as_ref().unwrap();
    assert_eq!(pe.df, 4);
    assert!((pe.ss - 4.78).abs() < 1e-12, "{}", pe.ss);
    assert_eq!(a.anova.lack_of_fit.as_ref().unwrap().df, 3);
}

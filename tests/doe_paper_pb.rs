//! Table 5 of the paper (Plackett–Burman significance analysis) from its Table 4.
//!
//! Table 5 reports a first-order model in A1, B1, C1, D1 only (Model df 4 with residual df 7:
//! the critical t 2.36462 quoted for the Pareto chart is t(0.975, 7)). The other four columns
//! of the 8-factor design stay design factors. Each printed value is compared exactly after
//! rounding ours to the printed number of decimals.

#[path = "fixtures/doe/compare.rs"]
mod compare;

use arachis::doe::{analyze_factors, Analysis, Dataset, Levels, ModelKind};

fn table5() -> Analysis {
    let data = Dataset::read_csv(&compare::fixture_path("paper_table4.csv"), None).unwrap();
    assert_eq!(data.factor_names.len(), 8);
    assert_eq!(data.y.len(), 12);
    analyze_factors(
        &data,
        &["A1", "B1", "C1", "D1"],
        ModelKind::Linear,
        Levels::Coded,
    )
    .unwrap()
}

fn printed(x: f64, decimals: usize) -> String {
    format!("{x:.decimals$}")
}

#[test]
fn table5_model_row_reproduces() {
    let a = table5();
    let m = &a.anova.model;
    assert_eq!(m.df, 4);
    assert_eq!(a.anova.residual.df, 7);
    assert_eq!(printed(m.ss, 2), "6163.78");
    assert_eq!(printed(m.f.unwrap(), 2), "19.66");
    assert_eq!(printed(m.p.unwrap(), 4), "0.0007");
}

#[test]
fn table5_term_rows_reproduce() {
    // (term, SS, F, p) exactly as printed in Table 5.
    let expected = [
        ("A1", "616.05", "7.86", "0.0264"),
        ("B1", "376.77", "4.81", "0.0644"),
        ("C1", "4668.12", "59.57", "0.0001"),
        ("D1", "502.85", "6.42", "0.0391"),
    ];
    let a = table5();
    for (term, ss, f, p) in expected {
        let r = a.anova.row(term).unwrap();
        assert_eq!(r.df, 1, "{term}");
        assert_eq!(printed(r.ss, 2), ss, "{term} SS");
        assert_eq!(printed(r.f.unwrap(), 2), f, "{term} F");
        assert_eq!(printed(r.p.unwrap(), 4), p, "{term} p");
    }
}

#[test]
fn table5_significance_ranks_reproduce() {
    // The last column of Table 5 ranks the factors by p: C1 1, A1 2, D1 3, B1 4.
    let a = table5();
    let mut by_p: Vec<_> = a.anova.terms.iter().collect();
    by_p.sort_by(|x, y| x.p.unwrap().total_cmp(&y.p.unwrap()));
    let order: Vec<&str> = by_p.iter().map(|r| r.source.as_str()).collect();
    assert_eq!(order, ["C1", "A1", "D1", "B1"]);
}

#[test]
fn r2_adjusted_r2_and_critical_t_reproduce() {
    let a = table5();
    assert_eq!(printed(a.anova.stats.r2, 4), "0.9183");
    assert_eq!(printed(a.anova.stats.adj_r2, 4), "0.8716");
    assert_eq!(printed(a.fit.critical_t(0.05), 5), "2.36462");
}

#[test]
fn no_pure_error_because_runs_differ_in_the_kernel_factors() {
    // Runs 2 and 3 agree in A1..D1 (and both gave 71.3 N) but differ in A2, B2, C2, D2.
    let a = table5();
    assert!(a.anova.pure_error.is_none() && a.anova.lack_of_fit.is_none());
}

#[test]
fn whole_table_agrees_with_statsmodels() {
    // Tolerance 1e-8 relative on every value of the fixture.
    let bad = compare::mismatches(&table5(), &compare::reference("paper_table4"), 1e-8);
    assert!(bad.is_empty(), "{bad:#?}");
}

//! Bad input gives typed errors that name the file, the line and the column.

use std::io::Write;
use std::path::{Path, PathBuf};

use arachis::doe::{
    analyze_csv, fractional_factorial, full_factorial, plackett_burman, Design, DoeError, Levels,
    ModelKind,
};

/// Write `text` to `name` in a fresh temporary directory; keep the directory alive.
fn csv(name: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::File::create(&path)
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    (dir, path)
}

/// A CSV of a coded design with the response y = 1 + 0.1·run + 0.01·run².
fn design_csv(d: &Design, names: &[&str]) -> String {
    let mut s = format!("{},Y\n", names.join(","));
    for (i, r) in d.runs.iter().enumerate() {
        let cells: Vec<String> = r.iter().map(|v| v.to_string()).collect();
        let y = 1.0 + 0.1 * i as f64 + 0.01 * (i * i) as f64;
        s.push_str(&format!("{},{y}\n", cells.join(",")));
    }
    s
}

fn inner(e: DoeError, path: &Path) -> DoeError {
    match e {
        DoeError::InFile { path: p, source } => {
            assert_eq!(p, path);
            *source
        }
        other => panic!("expected an error naming the file, got {other:?}"),
    }
}

#[test]
fn quadratic_model_on_a_two_level_design_is_aliased_and_names_the_terms() {
    let (_d, path) = csv(
        "ff4.csv",
        &design_csv(&full_factorial(4).unwrap(), &["A", "B", "C", "D"]),
    );
    let e = analyze_csv(&path, None, ModelKind::Quadratic, Levels::Coded).unwrap_err();
    let msg = e.to_string();
    match inner(e, &path) {
        DoeError::Aliased { aliases } => {
            let terms: Vec<&str> = aliases.iter().map(|a| a.term.as_str()).collect();
            assert_eq!(terms, ["A^2", "B^2", "C^2", "D^2"]);
            for a in &aliases {
                assert_eq!(a.equals.len(), 1);
                assert_eq!(a.equals[0].0, "Intercept");
                assert!((a.equals[0].1 - 1.0).abs() < 1e-12);
            }
        }
        other => panic!("{other:?}"),
    }
    assert!(
        msg.contains("ff4.csv") && msg.contains("A^2 = Intercept"),
        "{msg}"
    );
}

#[test]
fn interactions_of_a_resolution_four_fraction_are_aliased_in_pairs() {
    // 2^(4−1), D = ABC, plus 4 centre points: 12 runs ≥ 11 terms, but AB = CD, AC = BD, AD = BC.
    let d = fractional_factorial(4, &["D=ABC"])
        .unwrap()
        .with_centre_points(4);
    let (_d, path) = csv("ff4_1.csv", &design_csv(&d, &["A", "B", "C", "D"]));
    let e = analyze_csv(&path, None, ModelKind::Interaction, Levels::Coded).unwrap_err();
    match inner(e, &path) {
        DoeError::Aliased { aliases } => {
            let pairs: Vec<(String, String)> = aliases
                .iter()
                .map(|a| (a.term.clone(), a.equals[0].0.clone()))
                .collect();
            let expect = [("B*C", "A*D"), ("B*D", "A*C"), ("C*D", "A*B")];
            assert_eq!(pairs.len(), 3);
            for ((t, e), (xt, xe)) in pairs.iter().zip(expect) {
                assert_eq!((t.as_str(), e.as_str()), (xt, xe));
            }
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn interaction_model_on_a_twelve_run_screening_design_has_too_few_runs() {
    let names = ["A", "B", "C", "D", "E", "F", "G", "H"];
    let (_d, path) = csv(
        "pb12.csv",
        &design_csv(&plackett_burman(12, 8).unwrap(), &names),
    );
    let e = analyze_csv(&path, None, ModelKind::Interaction, Levels::Coded).unwrap_err();
    match inner(e, &path) {
        DoeError::TooFewRuns { runs, terms, .. } => assert_eq!((runs, terms), (12, 37)),
        other => panic!("{other:?}"),
    }
    // Eleven factors in twelve runs: the first-order model is saturated.
    let names: Vec<String> = (1..=11).map(|i| format!("X{i}")).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let (_d, path) = csv(
        "pb12_11.csv",
        &design_csv(&plackett_burman(12, 11).unwrap(), &names),
    );
    let e = analyze_csv(&path, None, ModelKind::Linear, Levels::Coded).unwrap_err();
    assert!(matches!(
        inner(e, &path),
        DoeError::Saturated {
            runs: 12,
            terms: 12
        }
    ));
}

#[test]
fn a_missing_response_names_file_line_and_column() {
    let (_d, path) = csv(
        "missing.csv",
        "# comment line\nA,B,Y\n-1,-1,3.0\n1,-1,4.5\n\n-1,1,\n1,1,7\n",
    );
    let e = analyze_csv(&path, None, ModelKind::Linear, Levels::Coded).unwrap_err();
    let msg = e.to_string();
    match e {
        DoeError::MissingValue {
            path: p,
            line,
            column,
            name,
        } => {
            assert_eq!(p, path);
            assert_eq!((line, column, name.as_str()), (6, 3, "Y"));
        }
        other => panic!("{other:?}"),
    }
    assert!(
        msg.contains("missing.csv:6:") && msg.contains("column 3"),
        "{msg}"
    );
}

#[test]
fn a_non_numeric_cell_names_file_line_column_and_text() {
    let (_d, path) = csv("text.csv", "A,B,Y\n-1,-1,3.0\n1,high,4.5\n");
    let e = analyze_csv(&path, None, ModelKind::Linear, Levels::Coded).unwrap_err();
    let msg = e.to_string();
    match e {
        DoeError::NotANumber {
            line,
            column,
            name,
            text,
            ..
        } => assert_eq!(
            (line, column, name.as_str(), text.as_str()),
            (3, 2, "B", "high")
        ),
        other => panic!("{other:?}"),
    }
    assert!(
        msg.contains("text.csv:3:") && msg.contains("\"high\""),
        "{msg}"
    );
    let (_d, path) = csv("nan.csv", "A,Y\n-1,NaN\n1,2\n");
    assert!(matches!(
        analyze_csv(&path, None, ModelKind::Linear, Levels::Coded),
        Err(DoeError::NotANumber {
            line: 2,
            column: 2,
            ..
        })
    ));
}

#[test]
fn other_table_errors() {
    let (_d, path) = csv("r.csv", "A,B,Y\n-1,-1,3.0\n1,1\n");
    assert!(matches!(
        analyze_csv(&path, None, ModelKind::Linear, Levels::Coded),
        Err(DoeError::RaggedRow {
            line: 3,
            expected: 3,
            found: 2,
            ..
        })
    ));
    let (_d, path) = csv("u.csv", "A,B,Y\n-1,-1,3.0\n1,1,4\n");
    let e = analyze_csv(&path, Some("Force"), ModelKind::Linear, Levels::Coded).unwrap_err();
    assert!(matches!(&e, DoeError::UnknownColumn { name, .. } if name == "Force"));
    assert!(e.to_string().contains("A, B, Y"));
    let (_d, path) = csv("e.csv", "\n# nothing\n");
    assert!(matches!(
        analyze_csv(&path, None, ModelKind::Linear, Levels::Coded),
        Err(DoeError::EmptyFile { .. })
    ));
    let (_d, path) = csv("dup.csv", "A,A,Y\n1,1,1\n");
    assert!(matches!(
        analyze_csv(&path, None, ModelKind::Linear, Levels::Coded),
        Err(DoeError::DuplicateColumn { .. })
    ));
    let (_d, path) = csv("c.csv", "A,B,Y\n5,-1,3.0\n5,1,4\n5,0,4.2\n");
    let e = analyze_csv(&path, None, ModelKind::Linear, Levels::Real).unwrap_err();
    assert!(matches!(
        inner(e, &path),
        DoeError::ConstantFactor { value: 5.0, .. }
    ));
    let nowhere = Path::new("/nonexistent/arachis/data.csv");
    let e = analyze_csv(nowhere, None, ModelKind::Linear, Levels::Coded).unwrap_err();
    assert!(matches!(&e, DoeError::Io { path, .. } if path == nowhere));
}

#[test]
fn a_named_response_column_need_not_be_last() {
    // The response column Y comes first and is chosen by name.
    let (_d, path) = csv(
        "named.csv",
        "Y,A,B\n1.0,-1,-1\n3.0,1,-1\n2.0,-1,1\n4.1,1,1\n2.5,0,0\n",
    );
    let a = analyze_csv(&path, Some("Y"), ModelKind::Linear, Levels::Coded).unwrap();
    assert_eq!(a.response, "Y");
    assert_eq!(a.fit.model.factor_names, ["A", "B"]);
    // b_A = (3.0 + 4.1 − 1.0 − 2.0)/4 on the orthogonal factorial part.
    assert!((a.fit.coefficients[1].estimate - 1.025).abs() < 1e-12);
}

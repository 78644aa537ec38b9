//! Report files (Markdown, CSV, PNG) and the plotting helpers.

#[path = "fixtures/doe/compare.rs"]
mod compare;

use std::path::Path;

use arachis::doe::{analyze_and_report, report, Goal, Levels, ModelKind};
use arachis::plot::{bar_chart_horizontal, line_chart, Bar, PlotError, ReferenceLine, Series};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

/// A PNG of the chart size whose pixels are not all one colour.
fn assert_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(bytes[..8], PNG_SIGNATURE, "{}", path.display());
    // IHDR: width and height, big endian, at bytes 16..24.
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), arachis::plot::SIZE);
    assert!(
        bytes.len() > 10_000,
        "{} is only {} bytes",
        path.display(),
        bytes.len()
    );
}

#[test]
fn analyze_and_report_writes_every_file_and_a_terminal_summary() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("bbd");
    let mut terminal = Vec::new();
    let a = analyze_and_report(
        &compare::fixture_path("paper_table7.csv"),
        None,
        ModelKind::Quadratic,
        Levels::Coded,
        Some(Goal::Target(41.85)),
        &dir,
        &mut terminal,
    )
    .unwrap();
    let names = [
        "report.md",
        "anova.csv",
        "coefficients.csv",
        "pareto.png",
        "predicted_vs_actual.png",
        "contour_A1_C1.png",
        "contour_A1_D1.png",
        "contour_C1_D1.png",
    ];
    for n in names {
        assert!(dir.join(n).is_file(), "{n} missing");
    }
    for n in names.iter().filter(|n| n.ends_with(".png")) {
        assert_png(&dir.join(n));
    }
    let text = String::from_utf8(terminal).unwrap();
    assert!(
        text.contains("Lack of Fit") && text.contains("R² 0.9818"),
        "{text}"
    );
    assert!(text.contains("optimum for Target(41.85)"), "{text}");
    assert!(text.contains("contour_C1_D1.png"));

    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for needle in [
        "## ANOVA",
        "| Pure Error | 4.78000 | 4 |",
        "| Lack of Fit |",
        "not significant",
        "## Optimisation",
        "CriticalLoad = 37.2 - 2.0625*A1 + 6.7625*C1",
        "| Adjusted R² | 0.9585 |",
    ] {
        assert!(md.contains(needle), "report.md lacks {needle:?}");
    }

    // The CSVs hold the analysis' numbers at full (round-trip) precision.
    let csv = std::fs::read_to_string(dir.join("anova.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), a.anova.rows().len());
    for (cells, row) in rows.iter().zip(a.anova.rows()) {
        assert_eq!(cells[0], row.source);
        assert_eq!(cells[1].parse::<f64>().unwrap(), row.ss);
        assert_eq!(cells[2].parse::<usize>().unwrap(), row.df);
        assert_eq!(cells[5].parse::<f64>().ok(), row.p);
    }
    let coef = std::fs::read_to_string(dir.join("coefficients.csv")).unwrap();
    let first: Vec<&str> = coef.lines().nth(2).unwrap().split(',').collect();
    assert_eq!(first[0], "A1");
    assert_eq!(
        first[1].parse::<f64>().unwrap(),
        a.fit.coefficients[1].estimate
    );
}

#[test]
fn real_unit_reports_carry_the_real_equation() {
    let a = arachis::doe::analyze_csv(
        &compare::fixture_path("bbd4_synthetic.csv"),
        None,
        ModelKind::Quadratic,
        Levels::Real,
    )
    .unwrap();
    let md = report::markdown(&a);
    assert!(
        md.contains("Real factors:") && md.contains("| T | 20 | 60 |"),
        "{md}"
    );
    let summary = report::terminal_summary(&a);
    assert!(
        summary.contains("real:  Y = 36.5444 + 0.602403*T"),
        "{summary}"
    );
}

#[test]
fn plot_helpers_draw_pngs_and_report_errors_with_the_path() {
    let out = tempfile::tempdir().unwrap();
    let lines = out.path().join("lines.png");
    line_chart(
        &lines,
        "Force–displacement",
        "displacement (mm)",
        "force (N)",
        &[
            Series::new(
                "sim",
                (0..50)
                    .map(|i| (i as f64 * 0.03, (i as f64 * 0.1).sin() * 40.0))
                    .collect(),
            ),
            Series::new("test", vec![(0.0, 0.0), (1.2, 41.85), (1.5, 10.0)]),
        ],
    )
    .unwrap();
    assert_png(&lines);
    let bars = out.path().join("bars.png");
    bar_chart_horizontal(
        &bars,
        "bars",
        "value",
        &[
            Bar {
                label: "a".into(),
                value: 3.0,
                rgb: (200, 0, 0),
            },
            Bar {
                label: "b".into(),
                value: -1.0,
                rgb: (0, 0, 200),
            },
        ],
        &[ReferenceLine {
            label: "limit".into(),
            value: 2.0,
        }],
        &[],
    )
    .unwrap();
    assert_png(&bars);

    let empty = out.path().join("empty.png");
    match line_chart(&empty, "t", "x", "y", &[Series::new("none", vec![])]) {
        Err(PlotError::Empty { path, .. }) => assert_eq!(path, empty),
        other => panic!("{other:?}"),
    }
    let nowhere = Path::new("/nonexistent/arachis/plot.png");
    let e = line_chart(
        nowhere,
        "t",
        "x",
        "y",
        &[Series::new("s", vec![(0.0, 1.0), (1.0, 2.0)])],
    )
    .unwrap_err();
    assert!(
        matches!(&e, PlotError::Draw { path, .. } if path == nowhere),
        "{e:?}"
    );
    assert!(e.to_string().contains("/nonexistent/arachis/plot.png"));
}

//! Pod size distribution: the paper's means, the estimated spreads, seeded and truncated
//! sampling.

use arachis::pod::size::{PAPER_SD_LENGTH, PAPER_SD_THICKNESS, PAPER_SD_WIDTH};
use arachis::pod::{NormalDim, PodDims, PodError, SizeDistribution};

#[test]
fn defaults_are_the_paper_means_with_the_estimated_spreads() {
    let d = SizeDistribution::default();
    assert_eq!(d.means(), PodDims::default());
    assert_eq!(
        (d.length.mean, d.width.mean, d.thickness.mean),
        (18.75e-3, 12.54e-3, 14.44e-3)
    );
    // Length and width: half the "mainly between" ranges (±1σ reading).
    assert!((PAPER_SD_LENGTH - 0.5 * (19.5e-3 - 17.5e-3)).abs() < 1e-15);
    assert!((PAPER_SD_WIDTH - 0.5 * (13.25e-3 - 11.75e-3)).abs() < 1e-15);
    // Thickness: the mean CV of the other two, 5.66 %.
    assert!((PAPER_SD_THICKNESS / 14.44e-3 - 0.05657).abs() < 1e-4);
}

#[test]
fn sampling_is_seeded_and_matches_the_distribution() {
    let d = SizeDistribution::default();
    let a = d.sample_n(11, 20_000).unwrap();
    assert_eq!(a, d.sample_n(11, 20_000).unwrap(), "same seed, same draws");
    assert_ne!(
        a[..10],
        d.sample_n(12, 10).unwrap()[..],
        "another seed, other draws"
    );
    let n = a.len() as f64;
    for (name, dim, get) in [
        (
            "length",
            d.length,
            (|p: &PodDims| p.length) as fn(&PodDims) -> f64,
        ),
        ("width", d.width, |p: &PodDims| p.width),
        ("thickness", d.thickness, |p: &PodDims| p.thickness),
    ] {
        let xs: Vec<f64> = a.iter().map(get).collect();
        let mean = xs.iter().sum::<f64>() / n;
        let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        // Mean within 4 standard errors; the sd of a normal truncated at ±2.5σ is 0.9546σ
        // (within 3 %); no draw beyond the truncation.
        assert!(
            (mean - dim.mean).abs() < 4.0 * dim.sd / n.sqrt(),
            "{name} mean {mean}"
        );
        assert!(
            (sd / (0.9546 * dim.sd) - 1.0).abs() < 0.03,
            "{name} sd {sd}"
        );
        let lim = d.truncation * dim.sd;
        assert!(
            xs.iter().all(|x| (x - dim.mean).abs() <= lim),
            "{name} truncation"
        );
    }
    assert!(a.iter().all(|p| p.validate().is_ok()));
}

#[test]
fn zero_spread_gives_the_mean() {
    let d = SizeDistribution {
        length: NormalDim {
            mean: 20e-3,
            sd: 0.0,
        },
        ..SizeDistribution::default()
    };
    assert!(d.sample_n(3, 50).unwrap().iter().all(|p| p.length == 20e-3));
}

#[test]
fn bad_distributions_are_refused_naming_the_field() {
    let neg = SizeDistribution {
        width: NormalDim {
            mean: 12e-3,
            sd: -1e-3,
        },
        ..SizeDistribution::default()
    };
    let e = neg.sample_n(1, 1).unwrap_err();
    assert!(e.to_string().contains("size.width.sd"), "{e}");
    // A spread so wide the truncated normal would reach zero.
    let wide = SizeDistribution {
        length: NormalDim {
            mean: 18e-3,
            sd: 10e-3,
        },
        ..SizeDistribution::default()
    };
    assert!(matches!(
        wide.validate(),
        Err(PodError::OutOfRange {
            field: "size.length.sd",
            ..
        })
    ));
    // Mean thickness above the mean length.
    let thick = SizeDistribution {
        thickness: NormalDim {
            mean: 20e-3,
            sd: 0.5e-3,
        },
        ..SizeDistribution::default()
    };
    let e = thick.validate().unwrap_err();
    assert!(
        matches!(
            e,
            PodError::LongerThanLength {
                field: "thickness",
                ..
            }
        ),
        "{e}"
    );
}

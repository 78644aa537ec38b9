//! The calibration chain's stages driven by known analytic pods (tests/calibration_common):
//! range finding's secant steps reach the target, the screening picks the factors that
//! matter, the ascent moves toward the target, the Box–Behnken optimum lands on a quadratic
//! response's known optimum, and the whole chain calibrates a pod and continues from its
//! stored points.

mod calibration_common;

use arachis::experiments::calibration::ascent::ascend;
use arachis::experiments::calibration::box_behnken::fit_surface;
use arachis::experiments::calibration::factors::{BondFactor, BondField, KERNEL, SHELL};
use arachis::experiments::calibration::range::{
    find_range, RangeFinding, PAPER_SHELL_BONDS, STIFFNESS_TOLERANCE,
};
use arachis::experiments::calibration::run_chain;
use arachis::experiments::calibration::screening::{screen, screening_factors};
use arachis::experiments::calibration::PHYSICAL_CRITICAL_LOAD as TARGET;
use calibration_common::{chain, overrides, Asked, Synthetic};
use BondField::*;

/// An unbreakable pod's load at 1.2 mm, N, for shell stiffness scale `s`: not a power law,
/// so a secant step on log–log does not land in one.
fn elastic(s: f64) -> f64 {
    2.0 * s.powf(0.6) + 0.5 * s.powf(0.9)
}

/// The failure load, N: rising with the shell's critical stresses (nearly in proportion),
/// a little with its stiffness and the kernel's strength.
fn failure(a: &Asked) -> f64 {
    let [kn0, _, sc0, tc0] = PAPER_SHELL_BONDS;
    let s = a.bond(SHELL, NormalStiffness, kn0) / kn0;
    let sn = a.bond(SHELL, NormalStrength, sc0) / sc0;
    let st = a.bond(SHELL, ShearStrength, tc0) / tc0;
    let c2 = a.bond(KERNEL, NormalStrength, 8.0e6) / 8.0e6;
    0.2 * s.powf(0.1) * sn.powf(0.6) * st.powf(0.37) * c2.powf(0.03) * (1.0 + 0.002 * a.scatter())
}

fn pod(a: &Asked) -> f64 {
    if a.elastic() {
        elastic(a.bond(SHELL, NormalStiffness, PAPER_SHELL_BONDS[0]) / PAPER_SHELL_BONDS[0])
    } else {
        failure(a)
    }
}

#[test]
fn range_finding_reaches_the_target() {
    let dir = tempfile::tempdir().unwrap();
    let r = Synthetic::new(pod);
    let found = find_range(&chain(dir.path()), &r).unwrap();
    assert!(r.calls() <= 1 + 4 + 2, "{} runs", r.calls());
    let f_el = elastic(found.stiffness_scale);
    assert!(
        (f_el / TARGET - 1.0).abs() < STIFFNESS_TOLERANCE,
        "elastic load {f_el} N at scale {}",
        found.stiffness_scale
    );
    let set: Vec<String> = BondField::ALL
        .iter()
        .map(|&f| SHELL.set(f, found.level(f)))
        .collect();
    let f = r.at(&overrides(&set));
    assert!((f / TARGET - 1.0).abs() < 0.01, "failure load {f} N");
}

/// The factors at the paper's shell centres.
fn paper_factors() -> Vec<BondFactor> {
    screening_factors(&RangeFinding {
        stiffness_scale: 1.0,
        strength_scale: 1.0,
    })
}

/// A pod below the target whose load rises with A1, C2 and B2 (in that order of effect) and
/// hardly with the others.
fn linear(a: &Asked) -> f64 {
    let f = paper_factors();
    30.0 + 5.0 * a.coded(&f[0]) + 3.0 * a.coded(&f[6]) + 2.0 * a.coded(&f[5]) + 0.02 * a.scatter()
}

#[test]
fn screening_picks_the_factors_that_matter() {
    let dir = tempfile::tempdir().unwrap();
    let factors = paper_factors();
    let names: Vec<String> = factors.iter().map(BondFactor::name).collect();
    assert_eq!(names, ["A1", "B1", "C1", "D1", "A2", "B2", "C2", "D2"]);
    let s = screen(&chain(dir.path()), &factors, &Synthetic::new(linear)).unwrap();
    let top: Vec<usize> = s.effects.iter().take(3).map(|e| e.factor).collect();
    assert_eq!(top, [0, 6, 5], "{:?}", s.effects);
    for (e, b) in s.effects.iter().zip([5.0, 3.0, 2.0]) {
        assert!((e.estimate - b).abs() < 0.05, "{e:?}");
    }
    // C2 brings its partner D2 along, which replaces the least significant (B2).
    assert_eq!(s.surface, [0, 6, 7]);
    assert_eq!(s.along, [(7, 6)]);
}

#[test]
fn the_ascent_moves_toward_the_target() {
    let dir = tempfile::tempdir().unwrap();
    let c = chain(dir.path());
    let factors = paper_factors();
    let r = Synthetic::new(linear);
    let s = screen(&c, &factors, &r).unwrap();
    let a = ascend(&c, &factors, &s, &r).unwrap();
    let loads: Vec<f64> = a.responses.iter().map(|r| r.unwrap()).collect();
    // One coded unit of the base factor per step.
    for (k, p) in a.points.iter().enumerate() {
        assert!((p[0] - k as f64).abs() < 1e-12, "{p:?}");
        // D2 moves with its partner C2, whose coefficient it takes.
        assert!((p[7] - p[6]).abs() < 1e-12, "{p:?}");
    }
    assert!(
        a.points.last().is_some_and(|p| p[6] > 0.0),
        "{:?}",
        a.points
    );
    assert!(loads.windows(2).all(|w| w[1] > w[0]), "{loads:?}");
    let nearest = (0..loads.len())
        .min_by(|&i, &j| {
            (loads[i] - TARGET)
                .abs()
                .total_cmp(&(loads[j] - TARGET).abs())
        })
        .unwrap();
    assert_eq!(a.best, nearest.clamp(1, loads.len() - 2));
    assert!((loads[a.best] - TARGET).abs() < 0.5 * (loads[0] - TARGET).abs());
}

/// For a target the optimum is where the load equals it: here the ellipsoid about an
/// interior peak 3 N above the target, which no design point lies on. The optimiser's point,
/// taken back to bond parameters, must carry the target on the analytic response.
#[test]
fn the_box_behnken_optimum_carries_the_target_on_a_quadratic_response() {
    let dir = tempfile::tempdir().unwrap();
    let all = paper_factors();
    let f: Vec<BondFactor> = [0, 2, 6].iter().map(|&j| all[j].clone()).collect();
    let peak = [0.3, -0.4, 0.2];
    let quadratic = {
        let f = f.clone();
        move |a: &Asked| {
            let d: Vec<f64> = f.iter().zip(peak).map(|(f, o)| a.coded(f) - o).collect();
            TARGET + 3.0 - 6.0 * d[0] * d[0] - 4.0 * d[1] * d[1] - 5.0 * d[2] * d[2]
                + 0.01 * a.scatter()
        }
    };
    let r = Synthetic::new(quadratic);
    let study_factors = f.iter().map(BondFactor::study_factor).collect();
    let s = fit_surface(&chain(dir.path()), study_factors, vec![], &r).unwrap();
    assert_eq!(r.calls(), 17, "12 edge points and 5 centre points");
    let o = s.optimum().unwrap();
    assert!(o.coded.iter().all(|x| x.abs() <= 1.0), "{:?}", o.coded);
    assert!((o.predicted - TARGET).abs() < 0.01, "{}", o.predicted);
    let set: Vec<String> = s
        .factors
        .iter()
        .zip(&o.real)
        .map(|(f, a)| format!("{}={:e}", f.path, f.value(*a)))
        .collect();
    let load = r.at(&overrides(&set));
    assert!((load - TARGET).abs() < 0.05, "{load} N at {:?}", o.coded);
    // And it is not the peak by chance.
    let d2: f64 = o.coded.iter().zip(peak).map(|(x, p)| (x - p).powi(2)).sum();
    assert!(d2 > 0.1, "{:?}", o.coded);
}

#[test]
fn the_chain_calibrates_the_pod_and_continues_from_stored_points() {
    let dir = tempfile::tempdir().unwrap();
    let c = chain(dir.path());
    let r = Synthetic::new(pod);
    let cal = run_chain(&c, &r).unwrap();
    let f = cal.verification.load.load;
    assert!((f / TARGET - 1.0).abs() < 0.02, "verification {f} N");
    for file in [
        "1_pb.ron",
        "1_pb/data.csv",
        "2_ascent.ron",
        "2_ascent/points.csv",
        "3_box_behnken.ron",
        "3_box_behnken/report.md",
    ] {
        assert!(dir.path().join(file).exists(), "{file}");
    }
    // A rerun repeats range finding and the verification only.
    let first = r.calls();
    let again = run_chain(&c, &r).unwrap();
    let studies = 12 + cal.ascent.points.len() + 17;
    assert_eq!(r.calls() - first, first - studies);
    assert_eq!(again.verification.bonds, cal.verification.bonds);
}

#[test]
fn a_chain_that_could_not_finish_is_refused_before_its_first_run() {
    let dir = tempfile::tempdir().unwrap();
    let r = Synthetic::new(|a: &Asked| failure(a));
    for (orientations, target, word) in [(0, TARGET, "--orientations"), (1, -1.0, "target")] {
        let mut c = chain(dir.path());
        c.orientations = orientations;
        c.target = target;
        let e = run_chain(&c, &r).err().expect("refused").to_string();
        assert!(e.contains(word) && e.contains("got"), "{e}");
    }
    assert!(!dir.path().join("0_range").exists(), "nothing run");
}

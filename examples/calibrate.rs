//! The paper's calibration chain (section 2.2.3), run end to end on a coarse pod (0.6 mm shell
//! spheres): Plackett–Burman screening of the eight bond parameters → steepest ascent along
//! the significant ones → Box–Behnken around the best step → the quadratic model's optimum for
//! the physical critical load (41.85 N) → a verification run at the optimum.
//!
//! `cargo run --release --example calibrate` (outputs and reports in `out/calibrate`).
//!
//! The coarse-graining rule does not keep a pod's critical load across resolutions (docs/calibration.md,
//! validation), so a machine run should use bonds calibrated at its own resolution:
//! `cargo run --release --example calibrate -- --sheet --shell-radius 0.0008 --kernel-radius
//! 0.0008 --orientations 8 --out out/calibrate_sheet_0.8mm` calibrates the sheller's pod: a
//! sheet shell, each design point the mean critical load over 8 lattice orientations.
//!
//! With the paper's bond parameters this model's pod is far weaker and more compliant than a
//! real pod (it fails at ≈0.15 N, docs/calibration.md's validation section says why), so the chain starts
//! where the paper says it started — "the range of bonding parameter values that best matched
//! the actual compression tests" — with a range-finding stage: the shell bonds' stiffness is
//! scaled (secant steps, to 1 %) so an unbreakable pod carries 41.85 N at 1.2 mm, then their
//! strength so the pod fails near 41.85 N. The screening ranges are centred there (the paper's
//! relative widths); the kernel ranges are the paper's. Factors are on log scales (bond
//! parameters span decades).

use arachis::doe::Term;
use arachis::error::{Error, Result};
use arachis::experiments::study::{
    compress_oriented, point_overrides, run_study, Study, StudyDesign, StudyFactor,
};
use arachis::io::document::Override;
use clap::Parser;
use std::path::{Path, PathBuf};

/// The calibration chain on a pod of the resolution given.
#[derive(Parser)]
struct Args {
    /// Shell sphere radius, m (the study file's 0.6 mm if not given).
    #[arg(long)]
    shell_radius: Option<f64>,
    /// Kernel sphere radius, m (the pod model's default if not given).
    #[arg(long)]
    kernel_radius: Option<f64>,
    /// Keep the kernel material's density instead of matching the reference kernels' mass
    /// (`coarse_graining.match_kernel_mass: false`, as the sheller's pods).
    #[arg(long)]
    kernel_density_kept: bool,
    /// Lattice orientations per design point: each point's response is the mean critical load
    /// over this many uniformly random orientations of the shell's lattice (1: the lattice as
    /// the pod file places it).
    #[arg(long, default_value_t = 1)]
    orientations: usize,
    /// Build the shell as one sheet of spheres on the outer surface (`pod.shell.form=Sheet`)
    /// instead of a clipped lattice.
    #[arg(long)]
    sheet: bool,
    /// Output directory.
    #[arg(long, default_value = "out/calibrate")]
    out: PathBuf,
}

/// The physical critical load (paper, section 2.2.3), N.
const TARGET: f64 = 41.85;
/// Steps of the ascent.
const ASCENT_STEPS: usize = 8;
/// Secant passes of the range-finding stiffness.
const STIFFNESS_PASSES: usize = 4;

fn factor(name: &str, pair: usize, field: &str, low: f64, high: f64) -> StudyFactor {
    StudyFactor {
        name: name.into(),
        path: format!("materials.interactions.{pair}.bond.{field}"),
        low,
        high,
        log: true,
    }
}

fn write_study(dir: &Path, name: &str, study: &Study) -> Result<PathBuf> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let path = dir.join(name);
    let text = ron::ser::to_string_pretty(study, Default::default()).expect("serialisable");
    std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    Ok(path)
}

fn main() -> std::process::ExitCode {
    let args = Args::parse();
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .expect("thread pool");
    match pool.install(|| chain(&args)) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn chain(args: &Args) -> Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let experiment = root.join("examples/studies/compression_coarse.ron");
    let out = args.out.as_path();
    // The pod's resolution, applied to every run of the chain.
    let mut resolution = Vec::new();
    if let Some(r) = args.shell_radius {
        resolution.push(format!("pod.shell.sphere_radius={r:e}"));
    }
    if let Some(r) = args.kernel_radius {
        resolution.push(format!("pod.kernels.sphere_radius={r:e}"));
    }
    if args.kernel_density_kept {
        resolution.push("coarse_graining.match_kernel_mass=false".into());
    }
    if args.sheet {
        resolution.push("pod.shell.form=Sheet".into());
    }
    let orientations = args.orientations;
    let overrides = |set: &[String]| -> Vec<Override> {
        resolution
            .iter()
            .chain(set)
            .map(|s| Override::parse(s).unwrap())
            .collect()
    };
    // 0. Range finding.
    println!("0. Range finding");
    let run = |set: &[String], name: &str| -> Result<(Option<f64>, f64)> {
        let ov = overrides(set);
        let (f, sharp, _) = compress_oriented(
            &experiment,
            &ov,
            &out.join("0_range").join(name),
            orientations,
        )?;
        Ok((sharp.then_some(f), f))
    };
    let shell = |kn: f64, kt: f64, sc: f64, tc: f64| {
        vec![
            format!("materials.interactions.2.bond.normal_stiffness={kn:e}"),
            format!("materials.interactions.2.bond.shear_stiffness={kt:e}"),
            format!("materials.interactions.2.bond.normal_strength={sc:e}"),
            format!("materials.interactions.2.bond.shear_strength={tc:e}"),
        ]
    };
    let (kn0, kt0, sc0, tc0) = (7.81e10, 9.0e8, 2.17e5, 2.25e5);
    // Stiffness: an unbreakable pod pressed 1.2 mm.
    // The pod's force is not proportional to the bond stiffness (its Hertz contacts with the
    // plates and between its spheres are in series and in parallel with the bonds), so the
    // scale is found by secant steps on log F against log scale.
    let elastic = |scale: f64, pass: usize| -> Result<f64> {
        let mut set = shell(scale * kn0, scale * kt0, 1e9 * sc0, 1e9 * tc0);
        set.push("test.max_displacement=0.0012".into());
        Ok(run(&set, &format!("stiffness_{pass}"))?.1)
    };
    let f_el = elastic(1.0, 0)?;
    println!("   paper's stiffness: {f_el:.3} N at 1.2 mm");
    let (mut s_prev, mut f_prev) = (1.0, f_el);
    let mut sk = TARGET / f_el;
    for pass in 1..=STIFFNESS_PASSES {
        let f = elastic(sk, pass)?;
        println!("   stiffness ×{sk:.4}: {f:.3} N at 1.2 mm");
        if (f / TARGET - 1.0).abs() < 0.01 {
            break;
        }
        let slope = ((f / f_prev).ln() / (sk / s_prev).ln()).max(0.05);
        (s_prev, f_prev) = (sk, f);
        sk *= (TARGET / f).powf(1.0 / slope);
    }
    println!("   stiffness ×{sk:.4}");
    // Strength: two secant corrections of a failure load proportional to the strength.
    let mut ss = 1.0;
    for pass in 0..2 {
        let (crit, peak) = run(
            &shell(sk * kn0, sk * kt0, ss * sc0, ss * tc0),
            &format!("strength_{pass}"),
        )?;
        let f = crit.unwrap_or(peak);
        ss *= TARGET / f;
        println!("   strength pass {pass}: critical load {f:.3} N; strength ×{ss:.1}");
    }
    // Table 3's relative ranges about the found levels; the kernel's as printed.
    let about = |c: f64, lo: f64, hi: f64, mid: f64| (c * lo / mid, c * hi / mid);
    let (a1, b1) = (
        about(sk * kn0, 6.5e10, 1.05e11, kn0),
        about(sk * kt0, 7.0e8, 1.1e9, kt0),
    );
    let (c1, d1) = (
        about(ss * sc0, 1.0e5, 3.0e5, sc0),
        about(ss * tc0, 1.0e5, 3.0e5, tc0),
    );
    let factors = vec![
        factor("A1", 2, "normal_stiffness", a1.0, a1.1),
        factor("B1", 2, "shear_stiffness", b1.0, b1.1),
        factor("C1", 2, "normal_strength", c1.0, c1.1),
        factor("D1", 2, "shear_strength", d1.0, d1.1),
        factor("A2", 4, "normal_stiffness", 6.0e7, 6.0e9),
        factor("B2", 4, "shear_stiffness", 5.0e7, 9.0e9),
        factor("C2", 4, "normal_strength", 8.0e5, 8.0e7),
        factor("D2", 4, "shear_strength", 8.0e5, 8.0e7),
    ];
    let base = |design, model: &str, factors: Vec<StudyFactor>, set: Vec<String>| Study {
        experiment: experiment.display().to_string(),
        set: resolution.iter().cloned().chain(set).collect(),
        factors,
        design,
        model: model.into(),
        model_factors: Vec::new(),
        target: None,
        concurrent: 2,
        vary_seed: None,
        orientations,
    };

    // 1. Plackett–Burman screening, linear model in all eight factors.
    println!("1. Plackett–Burman screening (12 runs)");
    let pb = base(
        StudyDesign::PlackettBurman { runs: 12 },
        "linear",
        factors.clone(),
        vec![],
    );
    let pb_out = run_study(
        &write_study(out, "1_pb.ron", &pb)?,
        &[],
        &out.join("1_pb"),
        false,
    )?;
    let fit = &pb_out
        .analysis
        .as_ref()
        .ok_or_else(|| Error::Run("screening points failed; rerun to retry them".into()))?
        .fit;
    let mut effects: Vec<(usize, f64, f64)> = fit
        .coefficients
        .iter()
        .filter_map(|c| match c.term {
            Term::Main(j) => Some((j, c.estimate, c.p)),
            _ => None,
        })
        .collect();
    effects.sort_by(|a, b| a.2.total_cmp(&b.2));
    // The three most significant factors; a bond's critical normal and shear stresses limit
    // it together (tension or shear, whichever is reached first), so a critical stress on the
    // path brings its partner along with the same coded step.
    let mut significant: Vec<usize> = effects.iter().take(3).map(|e| e.0).collect();
    let partner = |j: usize| match j {
        2 => Some(3),
        3 => Some(2),
        6 => Some(7),
        7 => Some(6),
        _ => None,
    };
    let mut along: Vec<(usize, usize)> = Vec::new(); // (factor, factor whose step it copies)
    for &j in &significant {
        if let Some(q) = partner(j) {
            if !significant.contains(&q) && !along.iter().any(|a| a.0 == q) {
                along.push((q, j));
            }
        }
    }
    if let Some(&(q, _)) = along.first() {
        // The partner replaces the least significant of the three in the response surface.
        significant[2] = q;
    }
    for &(j, b, p) in &effects {
        println!(
            "   {}: effect {b:+.4} N per coded unit, p = {p:.4}",
            factors[j].name
        );
    }
    println!(
        "   response surface on {}",
        significant
            .iter()
            .map(|&j| factors[j].name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );

    // 2. Steepest ascent from the centre along the significant factors (others at centre),
    // base factor the most significant, one coded unit of it per step.
    let coef = |j: usize| {
        let copied = along.iter().find(|a| a.0 == j).map_or(j, |a| a.1);
        effects.iter().find(|e| e.0 == copied).unwrap().1
    };
    let b0 = coef(significant[0]).abs();
    let moving: Vec<usize> = effects
        .iter()
        .take(3)
        .map(|e| e.0)
        .chain(along.iter().map(|a| a.0))
        .collect();
    let points: Vec<Vec<f64>> = (0..=ASCENT_STEPS)
        .map(|s| {
            let mut x = vec![0.0; factors.len()];
            for &j in &moving {
                x[j] = s as f64 * coef(j) / b0;
            }
            x
        })
        .collect();
    println!("2. Steepest ascent (the centre and {ASCENT_STEPS} steps)");
    let sa = base(
        StudyDesign::Points(points.clone()),
        "none",
        factors.clone(),
        vec![],
    );
    let sa_out = run_study(
        &write_study(out, "2_ascent.ron", &sa)?,
        &[],
        &out.join("2_ascent"),
        false,
    )?;
    let responses: Vec<Option<f64>> = sa_out
        .points
        .iter()
        .map(|p| p.as_ref().map(|r| r.response))
        .collect();
    for (s, r) in responses.iter().enumerate() {
        println!(
            "   step {s}: {}",
            r.map_or("failed".into(), |v| format!("{v:.3} N"))
        );
    }
    let best = responses
        .iter()
        .enumerate()
        .filter_map(|(s, r)| r.map(|v| (s, (v - TARGET).abs())))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(s, _)| s)
        .ok_or_else(|| Error::Run("no ascent step finished".into()))?;
    // The response surface needs a step on each side.
    let best = best.clamp(1, ASCENT_STEPS - 1);
    println!("   centre of the response surface: step {best}");

    // 3. Box–Behnken on the three significant factors, from step best−1 to best+1; the other
    // factors at their centres; centre points replicated with their own pod packing.
    let dfs = sa.doe_factors();
    let at = |s: usize, j: usize| dfs[j].to_real(points[s][j]);
    let bb_factors: Vec<StudyFactor> = significant
        .iter()
        .map(|&j| {
            let (lo, hi) = (
                factors[j].value(at(best - 1, j)),
                factors[j].value(at(best + 1, j)),
            );
            StudyFactor {
                low: lo.min(hi),
                high: lo.max(hi),
                ..factors[j].clone()
            }
        })
        .collect();
    // The other factors stay where the best ascent step put them.
    let fixed: Vec<String> = (0..factors.len())
        .filter(|j| !significant.contains(j))
        .map(|j| format!("{}={:e}", factors[j].path, factors[j].value(at(best, j))))
        .collect();
    println!("3. Box–Behnken (3 factors, 5 centre points)");
    let mut bb = base(
        StudyDesign::BoxBehnken { centre_points: 5 },
        "quadratic",
        bb_factors.clone(),
        fixed.clone(),
    );
    bb.target = Some(TARGET);
    bb.vary_seed = Some("seed".into());
    let bb_out = run_study(
        &write_study(out, "3_box_behnken.ron", &bb)?,
        &[],
        &out.join("3_box_behnken"),
        false,
    )?;
    let analysis = bb_out
        .analysis
        .ok_or_else(|| Error::Run("Box–Behnken points failed; rerun to retry them".into()))?;
    print!("{}", arachis::doe::report::terminal_summary(&analysis));

    // 4. The optimum and a verification run.
    let (_, solutions) = analysis.optimum.as_ref().expect("target set");
    let opt = solutions
        .first()
        .ok_or_else(|| Error::Run("no optimum found".into()))?;
    let values: Vec<f64> = bb_factors
        .iter()
        .zip(&opt.real)
        .map(|(f, a)| f.value(*a))
        .collect();
    println!(
        "4. Optimum (desirability {:.3}): predicted {:.2} N",
        opt.desirability, opt.predicted
    );
    for (f, v) in bb_factors.iter().zip(&values) {
        println!("   {} = {v:.4e}", f.name);
    }
    let mut ov = overrides(&fixed);
    ov.extend(point_overrides(
        &Study {
            set: vec![],
            vary_seed: None,
            ..bb.clone()
        },
        0,
        &opt.real,
    ));
    println!("   the calibrated bonds (for a materials file):");
    for o in ov.iter().filter(|o| o.path.starts_with("materials.")) {
        println!("   {o}");
    }
    let (f, sharp, each) =
        compress_oriented(&experiment, &ov, &out.join("4_verification"), orientations)?;
    println!(
        "   verification run: {} {f:.2} N (target {TARGET} N){}",
        if sharp {
            "critical load"
        } else {
            "highest force (not every run dropped sharply)"
        },
        if each.is_empty() {
            String::new()
        } else {
            format!(
                "; by orientation {}",
                each.iter()
                    .map(|f| format!("{f:.2}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    );
    Ok(())
}

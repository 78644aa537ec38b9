//! The cylinder-lifting repose test (`examples/repose.ron`) for three seeds; prints mean ± std
//! beside the physical 25.47°. Outputs in `out/repose/`.
//!
//! `cargo run --release --example repose [-- --seeds 1,4,5 --set pods=Some(40)]`
//!
//! With `--lift-speeds 0.2,0.1,0.05`, the lift-speed study instead: the first seed's pile is
//! poured once, then lifted at each speed from that same pile (`--pile DIR`: one poured
//! before, so that several processes can share the speeds).

use arachis::experiments::repose::{pile_profile, run_stage, ReposeReport, Stage};
use arachis::io::document::Override;
use arachis::io::progress::ProgressMode;
use clap::Parser;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The cylinder-lifting test.
#[derive(Parser)]
struct Options {
    /// Seeds (comma-separated). At the default 0.9 mm lattice pods, seeds 2 and 3 are refused
    /// at construction (a kernel's bonds form separate pieces; docs/validation.md).
    #[arg(long, value_delimiter = ',', default_value = "1,4,5")]
    seeds: Vec<u64>,
    /// Lift the first seed's pile at each of these speeds, m/s (the lift-speed study).
    #[arg(long, value_delimiter = ',')]
    lift_speeds: Vec<f64>,
    /// With `--lift-speeds`: lift the pile an earlier study poured in this directory instead of
    /// pouring one (to run the speeds in several processes).
    #[arg(long)]
    pile: Option<PathBuf>,
    /// Measure the pile of an earlier run's last snapshot (its directory) with this build's
    /// estimator, writing its profile.csv and profile.png again, and run nothing.
    #[arg(long)]
    measure: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "out/repose")]
    out: PathBuf,
    /// Any value of the repose file.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

/// The pile of the last particle snapshot in `dir` (its highest-numbered particles_*.vtu),
/// measured and plotted into `dir`.
fn measure(dir: &Path) -> Result<String, String> {
    use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, Vtk};
    let last = std::fs::read_dir(dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.starts_with("particles_") && name.ends_with(".vtu")
        })
        .max()
        .ok_or("no particles_*.vtu snapshot")?;
    let vtk = Vtk::import(&last).map_err(|e| format!("{}: {e:?}", last.display()))?;
    let piece = match vtk.data {
        DataSet::UnstructuredGrid { pieces, .. } => match pieces.into_iter().next() {
            Some(Piece::Inline(p)) => *p,
            _ => return Err(format!("{}: no inline piece", last.display())),
        },
        _ => return Err(format!("{}: not an unstructured grid", last.display())),
    };
    let f64s = |b: &IOBuffer| match b {
        IOBuffer::F64(v) => Some(v.clone()),
        _ => None,
    };
    let points = f64s(&piece.points).ok_or("points are not f64")?;
    let radius = piece
        .data
        .point
        .iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == "radius" => f64s(&d.data),
            _ => None,
        })
        .ok_or("no radius array")?;
    let position: Vec<arachis::Vec3> = points
        .chunks(3)
        .map(|c| arachis::Vec3::new(c[0], c[1], c[2]))
        .collect();
    let pile = pile_profile(&position, &radius);
    std::fs::write(dir.join("profile.csv"), pile.csv()).map_err(|e| e.to_string())?;
    pile.plot(&dir.join("profile.png"))
        .map_err(|e| e.to_string())?;
    Ok(format!(
        "{}: {:.2}° (quadrants {:.1}, {:.1}, {:.1}, {:.1}), peak {:.0} mm",
        last.display(),
        pile.angle,
        pile.quadrants[0],
        pile.quadrants[1],
        pile.quadrants[2],
        pile.quadrants[3],
        pile.peak * 1e3
    ))
}

fn line(name: &str, r: &ReposeReport) -> String {
    format!(
        "{name}: {:.2}° (quadrants {:.1}, {:.1}, {:.1}, {:.1}), {} of {} pods placed ({:.1} g), peak {:.0} mm, {} of {} shell bonds broken, {:.0} s",
        r.angle,
        r.quadrants[0],
        r.quadrants[1],
        r.quadrants[2],
        r.quadrants[3],
        r.pods,
        r.poured,
        r.mass * 1e3,
        r.peak * 1e3,
        r.shell_bonds.1,
        r.shell_bonds.0,
        r.wall_seconds
    )
}

fn main() -> ExitCode {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let o = Options::parse();
    let mut base = Vec::new();
    for t in &o.set {
        match Override::parse(t) {
            Ok(v) => base.push(v),
            Err(e) => {
                eprintln!("error: --set {t}: {e}");
                return ExitCode::from(2);
            }
        }
    }
    if let Some(dir) = &o.measure {
        return match measure(dir) {
            Ok(text) => {
                println!("{text}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {}: {e}", dir.display());
                ExitCode::FAILURE
            }
        };
    }
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/repose.ron");
    let with = |extra: &[String]| {
        let mut v = base.clone();
        v.extend(extra.iter().map(|t| Override::parse(t).expect("valid")));
        v
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .expect("thread pool");
    let run = |name: &str, ov: &[Override], stage: Stage| {
        let dir = o.out.join(name);
        let r = pool.install(|| run_stage(&file, ov, &dir, ProgressMode::Auto, stage));
        match &r {
            Ok(r) => println!("{}", line(name, r)),
            Err(e) => eprintln!("error: {name}: {e}"),
        }
        r.ok()
    };
    if !o.lift_speeds.is_empty() {
        let seed = format!("seed={}", o.seeds[0]);
        let pour = format!("pour_seed_{}", o.seeds[0]);
        let pile = match &o.pile {
            Some(p) => p.clone(),
            None => {
                if run(&pour, &with(std::slice::from_ref(&seed)), Stage::Pour).is_none() {
                    return ExitCode::FAILURE;
                }
                o.out.join(&pour)
            }
        };
        let mut rows = Vec::new();
        for v in &o.lift_speeds {
            let ov = with(&[seed.clone(), format!("lift_speed={v:e}")]);
            let Some(r) = run(&format!("lift_{v}"), &ov, Stage::Lift(&pile)) else {
                return ExitCode::FAILURE;
            };
            rows.push(format!(
                "| {v} | {:.2} | {:.1}, {:.1}, {:.1}, {:.1} |",
                r.angle, r.quadrants[0], r.quadrants[1], r.quadrants[2], r.quadrants[3]
            ));
        }
        println!(
            "| lift speed, m/s | angle, ° | quadrants, ° |\n|---|---|---|\n{}",
            rows.join("\n")
        );
        return ExitCode::SUCCESS;
    }
    let mut angles = Vec::new();
    for s in &o.seeds {
        match run(
            &format!("seed_{s}"),
            &with(&[format!("seed={s}")]),
            Stage::Whole,
        ) {
            Some(r) => angles.push(r.angle),
            None => return ExitCode::FAILURE,
        }
    }
    let n = angles.len() as f64;
    let mean = angles.iter().sum::<f64>() / n;
    let std = if angles.len() > 1 {
        (angles.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    println!(
        "angle of repose over {} seeds: {mean:.2} ± {std:.2}° (physical 25.47°, paper's simulation 24.99°)",
        angles.len()
    );
    ExitCode::SUCCESS
}

//! The cylinder-lifting repose test (`examples/repose.ron`) for three seeds; prints mean ± std
//! beside the physical 25.47°. Outputs in `out/repose/`.
//!
//! `cargo run --release --example repose [-- --seeds 1,2,3 --set pods=Some(40)]`
//!
//! With `--lift-speeds 0.1,0.05,0.02`, the lift-speed study instead: each seed's pile is
//! poured once (`pour_seed_S/`), then lifted at each speed from that same pile
//! (`lift_V_seed_S/`); `lift_speeds.csv` and `lift_speeds.png` gather the angles (a lift's
//! last snapshot measured afresh). `--collect` gathers the finished lifts and runs nothing.
//!
//! The default test's seeds run side by side, one thread each on a two-core machine. A run
//! already finished in its directory with the same values (the repose file after `--set`, the
//! material file, the pile a lift starts from) returns its stored result; one stopped part way
//! (Ctrl-C writes a checkpoint; a killed process has one every 10 minutes) continues from its
//! last checkpoint when the same command is given again; one with other values starts afresh
//! in its place. So a study stopped part way goes on where it is, and processes given
//! different seeds can share one output directory.

use arachis::experiments::repose::{
    below_rim, pile_profile, run_stage, PileProfile, ReposeReport, Stage, TUBE_RIM,
};
use arachis::experiments::repose_resume::is_finished;
use arachis::io::document::Override;
use arachis::io::progress::ProgressMode;
use arachis::plot::{chart, Series};
use clap::Parser;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// The cylinder-lifting test.
#[derive(Parser)]
struct Options {
    /// Seeds (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    seeds: Vec<u64>,
    /// Lift each seed's pile at each of these speeds, m/s (the lift-speed study).
    #[arg(long, value_delimiter = ',')]
    lift_speeds: Vec<f64>,
    /// With `--lift-speeds`: gather the finished lifts among those asked and run nothing.
    #[arg(long)]
    collect: bool,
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

/// Points and (when asked) the `radius` array of an inline unstructured grid (.vtu).
fn read_vtu(path: &Path, radius: bool) -> Result<(Vec<arachis::Vec3>, Vec<f64>), String> {
    use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, Vtk};
    let vtk = Vtk::import(path).map_err(|e| format!("{}: {e:?}", path.display()))?;
    let piece = match vtk.data {
        DataSet::UnstructuredGrid { pieces, .. } => match pieces.into_iter().next() {
            Some(Piece::Inline(p)) => *p,
            _ => return Err(format!("{}: no inline piece", path.display())),
        },
        _ => return Err(format!("{}: not an unstructured grid", path.display())),
    };
    let f64s = |b: &IOBuffer| match b {
        IOBuffer::F64(v) => Some(v.clone()),
        IOBuffer::F32(v) => Some(v.iter().map(|&x| x as f64).collect()),
        _ => None,
    };
    let points = f64s(&piece.points).ok_or("points are not floats")?;
    let radii = match radius {
        false => Vec::new(),
        true => piece
            .data
            .point
            .iter()
            .find_map(|a| match a {
                Attribute::DataArray(d) if d.name == "radius" => f64s(&d.data),
                _ => None,
            })
            .ok_or("no radius array")?,
    };
    let position = points
        .chunks(3)
        .map(|c| arachis::Vec3::new(c[0], c[1], c[2]))
        .collect();
    Ok((position, radii))
}

/// The pile of the last particle snapshot in `dir` (its highest-numbered particles_*.vtu),
/// measured and plotted into `dir`. When the tube of the same snapshot (parts_*.vtu) has
/// been lifted, only the spheres below its rim are the pile.
fn measure(dir: &Path) -> Result<(PathBuf, PileProfile), String> {
    let last = std::fs::read_dir(dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.starts_with("particles_") && name.ends_with(".vtu")
        })
        .max()
        .ok_or("no particles_*.vtu snapshot")?;
    let (mut position, mut radius) = read_vtu(&last, true)?;
    let name = last.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let tube = dir.join(name.replacen("particles_", "parts_", 1));
    if tube.is_file() {
        let (mesh, _) = read_vtu(&tube, false)?;
        let rim = mesh.iter().map(|x| x.y).fold(f64::INFINITY, f64::min);
        // The tube stands TUBE_RIM above the plate until it is lifted (a micrometre for the
        // snapshot's rounding).
        if rim > TUBE_RIM + 1e-6 {
            (position, radius) = below_rim(rim, &position, &radius);
        }
    }
    let pile = pile_profile(&position, &radius);
    std::fs::write(dir.join("profile.csv"), pile.csv()).map_err(|e| e.to_string())?;
    pile.plot(&dir.join("profile.png"))
        .map_err(|e| e.to_string())?;
    Ok((last, pile))
}

/// One study row: the seed, the lift speed (m/s) and the pile.
struct Row {
    seed: u64,
    speed: f64,
    pile: PileProfile,
}

/// Writes the study's `lift_speeds.csv` and `lift_speeds.png` (angle against the lift speed on
/// a log scale, each seed and their mean, beside the physical 25.47°) into `out`; returns the
/// Markdown table.
fn study_outputs(out: &Path, rows: &[Row]) -> Result<String, String> {
    if rows.is_empty() {
        return Err("no seeds to study".into());
    }
    let mut csv =
        String::from("seed,lift_speed_mps,angle_deg,q_px_deg,q_pz_deg,q_mx_deg,q_mz_deg,peak_m\n");
    for r in rows {
        let q = r.pile.quadrants;
        csv += &format!(
            "{},{},{},{},{},{},{},{}\n",
            r.seed, r.speed, r.pile.angle, q[0], q[1], q[2], q[3], r.pile.peak
        );
    }
    let path = out.join("lift_speeds.csv");
    std::fs::write(&path, csv).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut speeds: Vec<f64> = rows.iter().map(|r| r.speed).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let mut seeds: Vec<u64> = rows.iter().map(|r| r.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let x = |v: f64| v.log10();
    let scatter: Vec<Series> = seeds
        .iter()
        .map(|&s| {
            let points = rows
                .iter()
                .filter(|r| r.seed == s)
                .map(|r| (x(r.speed), r.pile.angle))
                .collect();
            Series::new(format!("seed {s}"), points)
        })
        .collect();
    let mut table = String::from(
        "| lift speed, m/s | seeds | angle, ° (mean ± std) | each seed, ° |\n|---|---|---|---|\n",
    );
    let mut mean = Vec::new();
    for &v in &speeds {
        let a: Vec<f64> = rows
            .iter()
            .filter(|r| r.speed == v)
            .map(|r| r.pile.angle)
            .collect();
        let (m, sd) = mean_std(&a);
        mean.push((x(v), m));
        let each: Vec<String> = a.iter().map(|a| format!("{a:.2}")).collect();
        table += &format!(
            "| {v} | {} | {m:.2} ± {sd:.2} | {} |\n",
            a.len(),
            each.join(", ")
        );
    }
    let span = (x(speeds[0]), x(speeds[speeds.len() - 1]));
    let lines = [
        Series::new("mean over seeds", mean),
        Series::new("physical 25.47°", vec![(span.0, 25.47), (span.1, 25.47)]),
    ];
    let png = out.join("lift_speeds.png");
    chart(
        &png,
        "angle of repose against lift speed",
        "log10 of the lift speed (m/s)",
        "angle of repose, °",
        &scatter,
        &lines,
    )
    .map_err(|e| format!("{}: {e}", png.display()))?;
    Ok(table)
}

/// Keeps the first of each repeated value, in order.
fn first_of_each<T: PartialEq + Copy>(values: &mut Vec<T>) {
    let mut seen = Vec::new();
    values.retain(|v| {
        let new = !seen.contains(v);
        seen.push(*v);
        new
    });
}

/// Mean and sample standard deviation (0 for one value).
fn mean_std(a: &[f64]) -> (f64, f64) {
    let n = a.len() as f64;
    let mean = a.iter().sum::<f64>() / n;
    let std = match a.len() {
        0 | 1 => 0.0,
        _ => (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt(),
    };
    (mean, std)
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
    let mut o = Options::parse();
    first_of_each(&mut o.seeds);
    first_of_each(&mut o.lift_speeds);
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
            Ok((last, p)) => {
                let q = p.quadrants;
                println!(
                    "{}: {:.2}° (quadrants {:.1}, {:.1}, {:.1}, {:.1}), peak {:.0} mm",
                    last.display(),
                    p.angle,
                    q[0],
                    q[1],
                    q[2],
                    q[3],
                    p.peak * 1e3
                );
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
    // Ctrl-C stops every run with a checkpoint (a second one ends the process at once); the
    // same command continues them.
    let stop = match arachis::io::stop_signal::stop_flag() {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    // The default test's seeds run side by side, each with a line of progress now and then.
    let cores = pool.current_num_threads().max(1);
    let side_by_side = match o.lift_speeds.is_empty() {
        true => o.seeds.len().clamp(1, cores),
        false => 1,
    };
    let mode = match side_by_side > 1 {
        true => ProgressMode::Lines,
        false => ProgressMode::Auto,
    };
    let run_on = |pool: &rayon::ThreadPool, name: &str, ov: &[Override], stage: Stage| {
        if stop.load(Ordering::SeqCst) {
            return None;
        }
        let dir = o.out.join(name);
        let halt = Some(Arc::clone(&stop));
        let r = pool.install(|| run_stage(&file, ov, &dir, mode, stage, halt));
        match &r {
            Ok(r) => println!("{}", line(name, r)),
            Err(e) => eprintln!("error: {name}: {e}"),
        }
        r.ok()
    };
    let run = |name: &str, ov: &[Override], stage: Stage| run_on(&pool, name, ov, stage);
    if !o.lift_speeds.is_empty() {
        let mut rows = Vec::new();
        for &s in &o.seeds {
            let seed = format!("seed={s}");
            let pour = format!("pour_seed_{s}");
            let pile = o.out.join(&pour);
            if o.collect && !is_finished(&pile) {
                continue;
            }
            // A pour or lift already finished with these values returns its stored report.
            if !o.collect && run(&pour, &with(std::slice::from_ref(&seed)), Stage::Pour).is_none() {
                return ExitCode::FAILURE;
            }
            for &v in &o.lift_speeds {
                let name = format!("lift_{v}_seed_{s}");
                let dir = o.out.join(&name);
                if o.collect && !is_finished(&dir) {
                    continue;
                }
                if !o.collect {
                    let ov = with(&[seed.clone(), format!("lift_speed={v:e}")]);
                    if run(&name, &ov, Stage::Lift(&pile)).is_none() {
                        return ExitCode::FAILURE;
                    }
                }
                match measure(&dir) {
                    Ok((_, pile)) => rows.push(Row {
                        seed: s,
                        speed: v,
                        pile,
                    }),
                    Err(e) => {
                        eprintln!("error: {}: {e}", dir.display());
                        return ExitCode::FAILURE;
                    }
                }
            }
        }
        return match study_outputs(&o.out, &rows) {
            Ok(table) => {
                println!("{table}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        };
    }
    // One thread per seed side by side, each with its own pool (a pool shared by the seeds
    // would let a thread waiting inside one seed's step take up another whole seed).
    let next = AtomicUsize::new(0);
    let reports: Vec<Mutex<Option<ReposeReport>>> =
        o.seeds.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..side_by_side {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads((cores / side_by_side).max(1))
                    .build()
                    .expect("thread pool");
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some(s) = o.seeds.get(k) else { break };
                    let ov = with(&[format!("seed={s}")]);
                    let r = run_on(&pool, &format!("seed_{s}"), &ov, Stage::Whole);
                    *reports[k].lock().expect("no panic while held") = r;
                }
            });
        }
    });
    let reports = reports
        .into_iter()
        .map(|m| m.into_inner().expect("no panic while held"));
    let (mut angles, mut jammed, mut unmeasured) = (Vec::new(), Vec::new(), Vec::new());
    for (s, r) in o.seeds.iter().zip(reports) {
        match r {
            Some(r) if r.held > 0 => {
                println!(
                    "seed {s}: {} spheres still held in the tube at the end (the column jammed); left out of the mean",
                    r.held
                );
                jammed.push(*s);
            }
            Some(r) if r.angle.is_nan() => {
                println!("seed {s}: no angle (fewer than three rings of slope in every quadrant); left out of the mean");
                unmeasured.push(*s);
            }
            Some(r) => angles.push(r.angle),
            None => return ExitCode::FAILURE,
        }
    }
    let (mean, std) = mean_std(&angles);
    println!(
        "angle of repose over {} seeds: {mean:.2} ± {std:.2}° (physical 25.47°, paper's simulation 24.99°){}",
        angles.len(),
        match jammed.is_empty() {
            true => String::new(),
            false => format!("; jammed in the tube: seed {jammed:?}"),
        } + &match unmeasured.is_empty() {
            true => String::new(),
            false => format!("; no angle: seed {unmeasured:?}"),
        }
    );
    ExitCode::SUCCESS
}

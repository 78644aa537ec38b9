//! A sheller run: pods fed into the machine over time, the drum driven by its motor, and at
//! the end the outcome of every pod, the shelling and kernel breakage rates, the drum's torque
//! and power, where pods and fragments went, section-view PNGs and the tables.

use super::config::{PreparedSheller, ShellerConfig};
use super::outcome::{pod_result, pods_present, rates, PodResult};
use super::timeline::Timeline;
use crate::error::{Error, Result};
use crate::experiments::release::{kernel_release, pod_outcome, PodOutcome};
use crate::geometry::mesh_builder::MeshBuilder;
use crate::io::document::Override;
use crate::io::progress::ProgressMode;
use crate::particles::Layer;
use crate::plot::{line_chart, section_view, Disk, Series};
use crate::run::{Flow, RunSummary, Runner};
use crate::scenario::Scenario;
use crate::solver::Simulation;
use crate::Vec3;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// What a sheller run measured.
#[derive(Clone, Debug)]
pub struct ShellerReport {
    /// Outcome of every pod fed.
    pub pods: Vec<PodResult>,
    /// Pods fed.
    pub fed: usize,
    /// Shelled pods / pods fed.
    pub shelling_rate: f64,
    /// Broken kernels / kernels fed.
    pub breakage_rate: f64,
    /// Mean torque the particles put on the drum about its axis, N·m (sign: against the
    /// drum's turn is negative).
    pub drum_torque: f64,
    /// Mean power the drum delivers to the pods, W.
    pub drum_power: f64,
    /// Mean drum speed, rpm.
    pub drum_rpm: f64,
    /// Throughput: pods fed per hour at the feed rate, kg/h.
    pub throughput_kg_h: f64,
    /// The run's summary.
    pub run: RunSummary,
    /// What ended the run: the end rule that held, the backstop, or the fixed duration.
    pub ended: String,
    /// Machine time simulated, s.
    pub machine_time: f64,
    /// Steps the step control split (deep overlaps, many contacts).
    pub shortened: crate::solver::simulation::ShortenedSteps,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// The regions of the AT60 (a machine file without zones).
pub const AT60_REGIONS: [&str; 6] = [
    "drum",
    "hopper",
    "screen",
    "under_concave",
    "discharged",
    "floor",
];

/// The names [`region`] can return for a machine with `zones`.
pub fn region_names(zones: &[crate::machine::spec::Zone]) -> Vec<String> {
    if zones.is_empty() {
        AT60_REGIONS.iter().map(|s| s.to_string()).collect()
    } else {
        zones
            .iter()
            .map(|z| z.name.clone())
            .chain(["elsewhere".to_string()])
            .collect()
    }
}

/// Which region of the machine holds a point (m): the first of the machine file's zones that
/// holds it (else "elsewhere"), or, without zones, the AT60 regions of `dimensions`.
pub fn region(c: &ShellerConfig, x: &Vec3) -> String {
    if !c.zones.is_empty() {
        return c
            .zones
            .iter()
            .find(|z| z.region.contains(x, 0.0))
            .map_or_else(|| "elsewhere".into(), |z| z.name.clone());
    }
    let d = &c.dimensions;
    let mm = 1e-3;
    let r = (x.x * x.x + x.z * x.z).sqrt();
    let rc = (d.concave_radius() + d.concave_bar_thickness) * mm;
    let s = d.screen_slope.to_radians();
    let sc = d.screen_centre() * mm;
    let along = (x.x - sc.x) * s.cos() - (x.z - sc.z) * s.sin();
    let height = (x.x - sc.x) * s.sin() + (x.z - sc.z) * s.cos();
    let half = d.screen_length * mm / 2.0;
    if r <= rc {
        "drum".into()
    } else if x.z > 0.0 {
        "hopper".into()
    } else if height > -0.005 && along.abs() <= half {
        if x.z < -rc * 0.9 && height < 0.06 {
            "screen".into()
        } else {
            "under_concave".into()
        }
    } else if along > half {
        "discharged".into()
    } else {
        "floor".into()
    }
}

/// A view's extent ((x0, x1), (z0, z1)), mm.
type ViewBounds = ((f64, f64), (f64, f64));

/// The section of a machine described by its parts, at their poses: the plane y (mm) through
/// the middle of the drum's extent along y, the parts' cuts by it, and the view's bounds (the
/// parts' extent in x and z, mm, with a margin).
fn parts_section(
    c: &ShellerConfig,
    sim: &Simulation,
) -> (f64, Vec<crate::plot::Segment>, ViewBounds) {
    let snap = crate::run::parts_snapshot(sim);
    let range = |pick: &dyn Fn(&[f64; 3]) -> f64, only: Option<i32>| {
        let mut r = (f64::INFINITY, f64::NEG_INFINITY);
        for (t, &part) in snap.triangles.iter().zip(&snap.part) {
            if only.is_some_and(|p| p != part) {
                continue;
            }
            for &v in t {
                let x = pick(&snap.points[v as usize]) * 1e3;
                r = (r.0.min(x), r.1.max(x));
            }
        }
        r
    };
    let (y0, y1) = range(&|p| p[1], Some(c.drum_part as i32));
    let ((x0, x1), (z0, z1)) = (range(&|p| p[0], None), range(&|p| p[2], None));
    let m = 0.05 * (x1 - x0).max(z1 - z0);
    let y = 0.5 * (y0 + y1);
    let mm = |i: u32| Vec3::from(snap.points[i as usize]) * 1e3;
    let segments =
        crate::geometry::mesh_builder::section_y(snap.triangles.iter().map(|t| t.map(mm)), y);
    (y, segments, ((x0 - m, x1 + m), (z0 - m, z1 + m)))
}

/// Static section of the machine at y = L/2 (mm), and the drum's section at its pose.
fn machine_section(c: &ShellerConfig, sim: &Simulation) -> Vec<crate::plot::Segment> {
    let d = &c.dimensions;
    let y = d.drum_length / 2.0 + 0.3;
    let mut segs = Vec::new();
    for m in [d.concave(), d.cover(), d.hopper(), d.screen(), d.casing()] {
        segs.extend(m.section_y(y));
    }
    let mut drum: MeshBuilder = d.drum(d.bar_count);
    if let Some(m) = &sim.machine {
        let q = m.state(c.drum_part).rotation;
        for v in &mut drum.vertices {
            *v = q * *v;
        }
    }
    segs.extend(drum.section_y(y));
    segs
}

/// Colours of the section views.
const SHELL_HELD: (u8, u8, u8) = (150, 100, 50);
const SHELL_OPEN: (u8, u8, u8) = (215, 185, 130);
const KERNEL_HELD: (u8, u8, u8) = (200, 40, 40);
const KERNEL_FREE: (u8, u8, u8) = (240, 200, 0);

/// A PNG section view of the machine at y = L/2 with the particles within 15 mm of it,
/// coloured by pod state.
pub fn write_section(c: &ShellerConfig, sim: &Simulation, path: &Path) -> Result<()> {
    let p = &sim.particles;
    let d = &c.dimensions;
    // A machine with zones is drawn from its own parts; the AT60 from its dimensions.
    let (y_mm, segments, bounds) = if c.zones.is_empty() {
        let y = d.drum_length / 2.0;
        let x = d.screen_length / 2.0 + 70.0;
        let top = d.concave_radius() + d.hopper_height + 70.0;
        let bounds = ((-x, x), (d.floor_height() - 10.0, top));
        (y, machine_section(c, sim), bounds)
    } else {
        parts_section(c, sim)
    };
    let y0 = y_mm * 1e-3;
    let mut state = std::collections::HashMap::new();
    for pod in pods_present(sim) {
        let k = kernel_release(sim, pod);
        state.insert(pod, (pod_outcome(&k), k));
    }
    let disks: Vec<Disk> = (0..p.len())
        .filter(|&i| (p.position[i].y - y0).abs() < 0.015)
        .map(|i| {
            let (outcome, ks) = &state[&p.cluster[i]];
            let color = match p.layer[i] {
                Layer::Kernel => {
                    if ks.iter().any(|k| k.kernel == p.part[i] && k.released) {
                        KERNEL_FREE
                    } else {
                        KERNEL_HELD
                    }
                }
                _ if *outcome == PodOutcome::Unshelled => SHELL_HELD,
                _ => SHELL_OPEN,
            };
            Disk {
                x: p.position[i].x * 1e3,
                y: p.position[i].z * 1e3,
                r: p.radius[i] * 1e3,
                color,
            }
        })
        .collect();
    let legend = vec![
        ("shell of an unshelled pod".to_string(), SHELL_HELD),
        ("shell of a (partly) shelled pod".to_string(), SHELL_OPEN),
        ("kernel held by its shell".to_string(), KERNEL_HELD),
        ("kernel released".to_string(), KERNEL_FREE),
    ];
    section_view(
        path,
        &if c.zones.is_empty() {
            format!("AT60 section at y = L/2, t = {:.3} s (mm)", sim.time)
        } else {
            format!("Section at y = {y_mm:.1} mm, t = {:.3} s (mm)", sim.time)
        },
        &segments,
        &disks,
        &legend,
        bounds,
    )?;
    Ok(())
}

/// What `arachis resume` needs to finish a sheller run: the file and overrides it was started
/// with (written as `sheller_run.ron` in the output directory).
#[derive(PartialEq, Serialize, Deserialize)]
struct ShellerInvocation {
    /// The sheller file, absolute.
    config: PathBuf,
    /// The `--set` overrides, as `path=value`.
    set: Vec<String>,
}

impl ShellerInvocation {
    /// The invocation of sheller file `path` with `overrides`.
    fn of(path: &Path, overrides: &[Override]) -> Self {
        ShellerInvocation {
            config: path.canonicalize().unwrap_or_else(|_| path.to_path_buf()),
            set: overrides.iter().map(|o| o.to_string()).collect(),
        }
    }

    /// The invocation stored in run directory `out`.
    fn read(out: &Path) -> Result<Self> {
        let ipath = out.join(INVOCATION);
        let text = std::fs::read_to_string(&ipath).map_err(|e| Error::io(&ipath, e))?;
        ron::from_str(&text).map_err(|e| {
            Error::Input(crate::error::InputError::file(
                &ipath,
                format!("not a sheller invocation: {e}"),
            ))
        })
    }
}

/// The file in an output directory that marks a sheller run.
const INVOCATION: &str = "sheller_run.ron";

/// Whether `out` holds a sheller run (so that `arachis resume` finishes it as one).
pub fn is_sheller_run(out: &Path) -> bool {
    out.join(INVOCATION).is_file()
}

/// Whether `out` holds a stopped run of this sheller file with these overrides and at least
/// one checkpoint, so that [`resume_sheller`] continues it instead of starting again.
pub fn can_resume(out: &Path, path: &Path, overrides: &[Override]) -> bool {
    ShellerInvocation::read(out).is_ok_and(|inv| inv == ShellerInvocation::of(path, overrides))
        && crate::checkpoint::list(out).is_ok_and(|l| !l.is_empty())
}

/// Loads, prepares and runs a sheller file; outputs in `out`.
pub fn run_sheller(
    path: &Path,
    overrides: &[Override],
    out: &Path,
    mode: ProgressMode,
    stop: Option<Arc<AtomicBool>>,
) -> Result<(PreparedSheller, ShellerReport)> {
    let (c, doc) = ShellerConfig::load(path, overrides)?;
    let prep = c.prepare(&doc, overrides, out)?;
    let invocation = ShellerInvocation::of(path, overrides);
    let ipath = out.join(INVOCATION);
    let text = ron::ser::to_string_pretty(&invocation, Default::default()).expect("serialisable");
    std::fs::write(&ipath, text).map_err(|e| Error::io(&ipath, e))?;
    let mov: Vec<Override> = prep
        .machine_overrides
        .iter()
        .map(|o| Override {
            path: format!("machine.{}", o.path),
            value: o.value.clone(),
        })
        .collect();
    let (scenario, sdoc) = Scenario::load(&prep.scenario, &mov)?;
    let ready = scenario.prepare(&sdoc)?;
    let mut runner = Runner::new(ready, out)?;
    runner.state.label = "sheller".into();
    runner.state.feeder = Some(prep.factory.clone());
    let report = drive(&prep, runner, out, mode, stop)?;
    Ok((prep, report))
}

/// Continues a stopped sheller run in `out` from its latest checkpoint and writes the
/// end-of-run report (the sheller file is prepared again from `sheller_run.ron`, which gives
/// the same pods and machine; the simulation state comes from the checkpoint).
pub fn resume_sheller(
    out: &Path,
    mode: ProgressMode,
    stop: Option<Arc<AtomicBool>>,
) -> Result<(PreparedSheller, ShellerReport)> {
    let inv = ShellerInvocation::read(out)?;
    let ipath = out.join(INVOCATION);
    let overrides = inv
        .set
        .iter()
        .map(|s| {
            Override::parse(s).map_err(|m| Error::Input(crate::error::InputError::file(&ipath, m)))
        })
        .collect::<Result<Vec<_>>>()?;
    let (c, doc) = ShellerConfig::load(&inv.config, &overrides)?;
    let prep = c.prepare(&doc, &overrides, out)?;
    let runner = Runner::resume(out)?;
    let report = drive(&prep, runner, out, mode, stop)?;
    Ok((prep, report))
}

/// Runs (or continues) `runner` to the end with the section views at their times, then writes
/// the report.
fn drive(
    prep: &PreparedSheller,
    mut runner: Runner,
    out: &Path,
    mode: ProgressMode,
    stop: Option<Arc<AtomicBool>>,
) -> Result<ShellerReport> {
    if let Some(f) = stop {
        runner.stop_on(f);
    }
    let config = prep.config.clone();
    let mut times = config.output.section_times.clone();
    times.sort_by(|a, b| a.total_cmp(b));
    let section = |t: f64| out.join(format!("section_{:03}ms.png", (t * 1e3).round() as i64));
    // Sections already drawn before a resume are kept, not drawn again from a later state.
    let (t0, dt0) = (runner.sim().time, runner.sim().dt);
    let mut next = times.iter().filter(|&&t| t0 + 0.5 * dt0 > t).count();
    let mut files: Vec<PathBuf> = times[..next]
        .iter()
        .map(|&t| section(t))
        .filter(|p| p.is_file())
        .collect();
    let every = config.output.outcome_every;
    let mut timeline = (every > 0.0)
        .then(|| Timeline::open(out, t0 + 0.5 * dt0, every, region_names(&config.zones)))
        .transpose()?;
    let rule = config.end.clone();
    let watch = rule.clone().unwrap_or_default();
    let mut ended_by: Option<String> = None;
    let mut hook = |sim: &mut Simulation| -> Result<Flow> {
        while next < times.len() && sim.time + 0.5 * sim.dt >= times[next] {
            sim.complete_kick();
            let png = section(times[next]);
            write_section(&config, sim, &png)?;
            files.push(png);
            next += 1;
        }
        if let Some(t) = &mut timeline {
            if t.due(sim) {
                let now = t.record(&config, sim, &watch)?;
                if let Some(why) = rule.as_ref().and_then(|r| r.ended(t.history(), &now)) {
                    ended_by = Some(why);
                    return Ok(Flow::End);
                }
            }
        }
        Ok(Flow::Continue)
    };
    let run = runner.run_with(mode, &mut hook)?;
    if let Some(t) = &mut timeline {
        // The last row is the end state, whatever the interval.
        let sim = runner.sim();
        if t.last() < sim.time - 0.5 * sim.dt {
            t.record(&config, sim, &watch)?;
        }
        files.extend(t.plot()?);
    }
    let ended = match ended_by {
        Some(why) => why,
        None if rule.is_some() => format!(
            "maximum machine time {:.3} s reached before the end rule held",
            runner.sim().time
        ),
        None => format!("fixed duration {:.3} s", runner.sim().time),
    };
    finish(prep, &runner, run, ended, out, files)
}

/// Outcomes, tables and plots after the run.
fn finish(
    prep: &PreparedSheller,
    runner: &Runner,
    run: RunSummary,
    ended: String,
    out: &Path,
    mut files: Vec<PathBuf>,
) -> Result<ShellerReport> {
    let sim = runner.sim();
    let c = &prep.config;
    let fed = runner.state.feeder.as_ref().map_or(0, |f| f.fed.len());
    let pods: Vec<PodResult> = (0..fed as u32)
        .map(|id| pod_result(sim, id, |i| region(c, &sim.particles.position[i])))
        .collect();
    let (shelling_rate, breakage_rate) = rates(&pods);
    let (torque, power, speed) = drum_means(sim, c.drum_part);
    let feed_time = (c.feed.interval * (c.feed.count as f64 / c.feed.per_insertion.max(1) as f64))
        .max(c.feed.interval);
    let report = ShellerReport {
        fed,
        shelling_rate,
        breakage_rate,
        drum_torque: torque,
        drum_power: power,
        drum_rpm: speed,
        throughput_kg_h: fed_mass(runner) / feed_time * 3600.0,
        pods,
        run,
        ended,
        machine_time: sim.time,
        shortened: sim.shortened,
        files: Vec::new(),
    };
    let pods_csv = out.join("pods.csv");
    std::fs::write(&pods_csv, pods_table(&report.pods)).map_err(|e| Error::io(&pods_csv, e))?;
    files.push(pods_csv);
    let summary = out.join("summary.txt");
    std::fs::write(&summary, summary_text(prep, &report)).map_err(|e| Error::io(&summary, e))?;
    files.push(summary);
    files.extend(drum_chart(sim, c.drum_part, out)?);
    Ok(ShellerReport { files, ..report })
}

/// The drum's torque (N·m), power to the pods (W) and speed (rpm), means over the meter's
/// window; zeros without a machine or meter.
fn drum_means(sim: &Simulation, drum_part: usize) -> (f64, f64, f64) {
    let Some(m) = &sim.machine else {
        return (0.0, 0.0, 0.0);
    };
    let meters = m.meters();
    let Some((_, meter)) = meters.get(drum_part) else {
        return (0.0, 0.0, 0.0);
    };
    let mean = meter.window.mean();
    (mean[6], -mean[8], mean[7] * 60.0 / std::f64::consts::TAU)
}

/// Mass of the pods fed, kg, at the run's end.
fn fed_mass(runner: &Runner) -> f64 {
    let sim = runner.sim();
    runner.state.feeder.as_ref().map_or(0.0, |f| {
        f.fed
            .iter()
            .map(|fp| {
                (fp.first..fp.first + fp.count)
                    .map(|i| sim.particles.mass[i])
                    .sum::<f64>()
            })
            .sum()
    })
}

/// `pods.csv`: one row per pod, its outcome, counts and regions.
fn pods_table(pods: &[PodResult]) -> String {
    let mut csv = String::from("pod,outcome,kernels,kernels_released,kernels_broken,shell_bonds_broken,kernel_bonds_broken,kernel_regions,shell_regions\n");
    let regions = |v: &Vec<(String, usize)>| {
        v.iter()
            .map(|(k, n)| format!("{k}:{n}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for r in pods {
        let _ = writeln!(
            csv,
            "{},{:?},{},{},{},{},{},{},{}",
            r.pod,
            r.outcome,
            r.kernels,
            r.kernels_released,
            r.kernels_broken,
            r.shell_bonds_broken,
            r.kernel_bonds_broken,
            regions(&r.kernel_regions),
            regions(&r.shell_regions)
        );
    }
    csv
}

/// `drum_torque_power.png`: the drum's torque, power and speed over time, from `parts.csv`;
/// its path, or `None` without that file or the drum's columns.
fn drum_chart(sim: &Simulation, drum_part: usize, out: &Path) -> Result<Option<PathBuf>> {
    let Ok(text) = std::fs::read_to_string(out.join("parts.csv")) else {
        return Ok(None);
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let name = sim
        .machine
        .as_ref()
        .and_then(|m| m.part_names().get(drum_part).map(|s| s.to_string()))
        .unwrap_or_else(|| "drum".into());
    let col = |q: &str| header.iter().position(|h| *h == format!("{name}_{q}"));
    let (Some(ct), Some(cp), Some(cs)) = (col("torque"), col("power"), col("speed")) else {
        return Ok(None);
    };
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let pick = |k: usize, f: f64| rows.iter().map(|r| (r[0], r[k] * f)).collect::<Vec<_>>();
    let png = out.join("drum_torque_power.png");
    line_chart(
        &png,
        "Drum: torque of the pods about the axis, power to the pods, speed",
        "time (s)",
        "N·m, kW×10, rpm/100",
        &[
            Series::new("torque (N·m)", pick(ct, -1.0)),
            Series::new("power (kW × 10)", pick(cp, -1e-2)),
            Series::new(
                "speed (rpm / 100)",
                pick(cs, 60.0 / std::f64::consts::TAU / 100.0),
            ),
        ],
    )?;
    Ok(Some(png))
}

/// The summary table printed and written to `summary.txt`.
pub fn summary_text(prep: &PreparedSheller, r: &ShellerReport) -> String {
    let c = &prep.config;
    let mut s = String::new();
    let n = |o: PodOutcome| r.pods.iter().filter(|p| p.outcome == o).count();
    let _ = writeln!(
        s,
        "AT60 sheller: {} pods fed, {:.3} s of machine time simulated; ended by {}",
        r.fed, r.machine_time, r.ended
    );
    let _ = writeln!(
        s,
        "pods: shell spheres {:.2} mm, kernel spheres {:.2} mm; {} particles; step {:.3e} s; {} steps in {:.0} s ({:.2} M particle-steps/s)",
        c.pod.shell.sphere_radius * 1e3,
        c.pod.kernels.sphere_radius * 1e3,
        r.run.particles,
        prep.dt,
        r.run.steps,
        r.run.wall_seconds,
        r.run.particle_steps_per_second / 1e6
    );
    let _ = writeln!(
        s,
        "step check: the tightest pod at rest has a critical step of {:.3e} s (the step is {:.2} of it; docs/physics.md)",
        prep.rest_critical,
        prep.dt / prep.rest_critical
    );
    let sh = &r.shortened;
    if sh.steps > 0 {
        let _ = writeln!(
            s,
            "step control: {} of {} steps split ({} sub-steps, at most {} in one step); smallest critical step {:.3e} s",
            sh.steps, r.run.steps, sh.substeps, sh.most, sh.smallest_critical
        );
    }
    let _ = writeln!(s, "| quantity | Arachis | paper |");
    let _ = writeln!(s, "|---|---|---|");
    let _ = writeln!(
        s,
        "| shelling rate (shelled / fed) | {:.1} % | 87.3 % physical, 88 % simulated |",
        100.0 * r.shelling_rate
    );
    let _ = writeln!(
        s,
        "| kernel breakage rate | {:.1} % | — |",
        100.0 * r.breakage_rate
    );
    let _ = writeln!(
        s,
        "| shelled / partly / unshelled | {} / {} / {} | — |",
        n(PodOutcome::Shelled),
        n(PodOutcome::PartlyShelled),
        n(PodOutcome::Unshelled)
    );
    let _ = writeln!(s, "| mean drum speed | {:.0} rpm | — |", r.drum_rpm);
    let _ = writeln!(
        s,
        "| mean drum torque from the pods | {:.3} N·m | — |",
        -r.drum_torque
    );
    let _ = writeln!(
        s,
        "| mean drum power to the pods | {:.1} W | 3 kW motor |",
        r.drum_power
    );
    let _ = writeln!(s, "| feed | {:.0} kg/h | — |", r.throughput_kg_h);
    let mut kernels: std::collections::BTreeMap<String, usize> = Default::default();
    let mut shells: std::collections::BTreeMap<String, usize> = Default::default();
    for p in &r.pods {
        for (k, v) in &p.kernel_regions {
            *kernels.entry(k.clone()).or_default() += v;
        }
        for (k, v) in &p.shell_regions {
            *shells.entry(k.clone()).or_default() += v;
        }
    }
    let _ = writeln!(s, "kernel spheres by region: {kernels:?}");
    let _ = writeln!(s, "shell spheres by region: {shells:?}");
    s
}

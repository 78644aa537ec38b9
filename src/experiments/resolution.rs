//! Resolution study: a pod's critical load at several shell sphere radii, each measured over
//! several orientations of the shell's lattice against the pod.
//!
//! A coarse shell is a few lattice planes deep, and what a plate presses first is a
//! handful of spheres whose number depends on where the lattice planes fall against the
//! surface. Turning the lattice changes that (with the paper's bonds, sixteen orientations
//! gave 0.19 to 0.37 N at 0.2 mm spheres). A machine meets its pods in every orientation, so
//! the load a coarse-graining rule must keep is the mean over lattice orientations; the
//! study measures it with the same uniformly random orientations at every radius (paired),
//! and reports each radius's mean, spread and ratio to the reference radius's mean.
//!
//! The points run as a designed-experiment study (factors: the radius and the three
//! components of [`ShellParams::lattice_rotation`](crate::pod::ShellParams)), so a stopped
//! study continues where it stopped.

use super::study::{run_study, PointResult, Study, StudyDesign, StudyFactor};
use crate::error::{Error, Result};
use crate::io::document::Override;
use crate::plot::{chart, Series};
use nalgebra::{Quaternion, UnitQuaternion};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use std::path::{Path, PathBuf};

/// What to measure.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolutionSpec {
    /// The compression test file.
    pub experiment: PathBuf,
    /// Overrides applied to every point (`path=value`).
    pub set: Vec<String>,
    /// Shell sphere radii, m; the first is the reference.
    pub radii: Vec<f64>,
    /// Lattice orientations per radius.
    pub orientations: usize,
    /// Points simulated at once.
    pub concurrent: usize,
}

/// One radius's loads.
#[derive(Clone, Debug, PartialEq)]
pub struct RadiusSummary {
    /// Shell sphere radius, m.
    pub radius: f64,
    /// Critical loads of the orientations whose pod failed with a sharp drop, N.
    pub loads: Vec<f64>,
    /// Peak force of every orientation run, N: the critical load, or the highest force of a
    /// pod that yielded without a sharp drop.
    pub peaks: Vec<f64>,
    /// Orientations run.
    pub runs: usize,
    /// Mean critical load, N (NaN without loads).
    pub mean: f64,
    /// Sample standard deviation, N (NaN with fewer than two loads).
    pub sd: f64,
    /// Mean over the reference radius's mean, − 1.
    pub deviation: f64,
    /// Mean peak force, N.
    pub mean_peak: f64,
    /// Mean peak force over the reference radius's, − 1.
    pub peak_deviation: f64,
}

/// Mean and sample standard deviation (NaN where undefined).
fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    (mean, if n >= 2.0 { sd } else { f64::NAN })
}

/// Uniformly random lattice orientation `k` (deterministic in `k`), as a rotation vector in
/// degrees (the form of `pod.shell.lattice_rotation`).
pub fn lattice_rotation(k: usize) -> [f64; 3] {
    let mut rng = ChaCha8Rng::seed_from_u64(0x1A77_1CE0 + k as u64);
    let mut g = || -> f64 { StandardNormal.sample(&mut rng) };
    let q = UnitQuaternion::from_quaternion(Quaternion::new(g(), g(), g(), g()));
    let v = q.scaled_axis() * (180.0 / std::f64::consts::PI);
    [v.x, v.y, v.z]
}

/// Half-range of the rotation factors, degrees (a rotation vector's components lie within).
const ROTATION_RANGE: f64 = 180.0;

impl ResolutionSpec {
    /// The points of radius `i`, in orientation order, with their orientation.
    fn of_radius<'a>(
        &self,
        points: &'a [Option<PointResult>],
        i: usize,
    ) -> impl Iterator<Item = (usize, &'a PointResult)> + 'a {
        let radii = self.radii.len();
        (0..self.orientations).filter_map(move |k| points[k * radii + i].as_ref().map(|p| (k, p)))
    }

    /// The study of every (radius, orientation) point: orientation-major (point k·radii + i
    /// is orientation k at radius i), so that a study extended by more orientations keeps the
    /// points it has.
    pub fn study(&self) -> Result<Study> {
        let path = self
            .experiment
            .canonicalize()
            .map_err(|e| Error::io(&self.experiment, e))?;
        let (lo, hi) = self
            .radii
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
                (a.min(r), b.max(r))
            });
        if self.radii.is_empty() || !(lo > 0.0) || self.orientations == 0 {
            return Err(Error::Run(
                "a resolution study needs at least one positive radius and one orientation".into(),
            ));
        }
        let hi = if hi > lo { hi } else { 2.0 * lo };
        let coded = |v: f64, a: f64, b: f64| 2.0 * (v - a) / (b - a) - 1.0;
        let mut points = Vec::new();
        for k in 0..self.orientations {
            for &r in &self.radii {
                let mut p = vec![coded(r, lo, hi)];
                p.extend(lattice_rotation(k).map(|a| a / ROTATION_RANGE));
                points.push(p);
            }
        }
        let rotation = |c: usize| StudyFactor {
            name: format!("rot{}", ["x", "y", "z"][c]),
            path: format!("pod.shell.lattice_rotation.{c}"),
            low: -ROTATION_RANGE,
            high: ROTATION_RANGE,
            log: false,
        };
        let mut set = vec![
            "snapshots=0".to_string(),
            "pod.shell.lattice_rotation=(0.0, 0.0, 0.0)".to_string(),
        ];
        set.extend(self.set.iter().cloned());
        Ok(Study {
            experiment: path.to_string_lossy().into_owned(),
            set,
            factors: vec![
                StudyFactor {
                    name: "r".into(),
                    path: "pod.shell.sphere_radius".into(),
                    low: lo,
                    high: hi,
                    log: false,
                },
                rotation(0),
                rotation(1),
                rotation(2),
            ],
            design: StudyDesign::Points(points),
            model: "none".into(),
            model_factors: vec![],
            target: None,
            concurrent: self.concurrent,
            vary_seed: None,
            orientations: 1,
        })
    }

    /// Runs (or continues) the study in `out`, then writes `resolution.csv`,
    /// `resolution_loads.csv` and `resolution.png` there.
    pub fn run(&self, out: &Path, quiet: bool) -> Result<(Vec<RadiusSummary>, Vec<PathBuf>)> {
        let study = self.study()?;
        let path = out.join("study.ron");
        study.write(&path)?;
        let outcome = run_study(&path, &[] as &[Override], out, quiet)?;
        let summaries = self.summarise(&outcome.points);
        let mut files = outcome.files;
        files.extend(self.write(out, &summaries, &outcome.points)?);
        for (k, msg) in &outcome.failures {
            eprintln!("point {k} failed: {msg}");
        }
        Ok((summaries, files))
    }

    /// Groups the points (ordered as [`ResolutionSpec::study`] orders them) by radius.
    pub fn summarise(&self, points: &[Option<PointResult>]) -> Vec<RadiusSummary> {
        let mut out: Vec<RadiusSummary> = self
            .radii
            .iter()
            .enumerate()
            .map(|(i, &radius)| {
                let run: Vec<&PointResult> = self.of_radius(points, i).map(|(_, p)| p).collect();
                let loads: Vec<f64> = run
                    .iter()
                    .filter(|p| p.sharp_drop)
                    .map(|p| p.response)
                    .collect();
                let peaks: Vec<f64> = run.iter().map(|p| p.response).collect();
                let (mean, sd) = mean_sd(&loads);
                RadiusSummary {
                    radius,
                    runs: run.len(),
                    mean,
                    sd,
                    deviation: f64::NAN,
                    mean_peak: mean_sd(&peaks).0,
                    peak_deviation: f64::NAN,
                    loads,
                    peaks,
                }
            })
            .collect();
        let reference = out
            .first()
            .map_or((f64::NAN, f64::NAN), |s| (s.mean, s.mean_peak));
        for s in &mut out {
            s.deviation = s.mean / reference.0 - 1.0;
            s.peak_deviation = s.mean_peak / reference.1 - 1.0;
        }
        out
    }

    /// Writes `resolution.csv` (per radius), `resolution_loads.csv` (per point) and
    /// `resolution.png`; returns the files.
    fn write(
        &self,
        out: &Path,
        summaries: &[RadiusSummary],
        points: &[Option<PointResult>],
    ) -> Result<Vec<PathBuf>> {
        let mut files = Vec::new();
        for (name, text) in [
            ("resolution.csv", summary_table(summaries)),
            ("resolution_loads.csv", self.loads_table(points)),
        ] {
            let p = out.join(name);
            std::fs::write(&p, text).map_err(|e| Error::io(&p, e))?;
            files.push(p);
        }
        files.push(self.write_chart(out, summaries, points)?);
        Ok(files)
    }

    /// `resolution_loads.csv`: each point's lattice rotation, load and whether it dropped.
    fn loads_table(&self, points: &[Option<PointResult>]) -> String {
        let mut loads = String::from(
            "shell_radius_mm,orientation,rotation_x_deg,rotation_y_deg,rotation_z_deg,\
             critical_load_N,sharp_drop\n",
        );
        for (i, &r) in self.radii.iter().enumerate() {
            for (k, p) in self.of_radius(points, i) {
                let [x, y, z] = lattice_rotation(k);
                loads.push_str(&format!(
                    "{},{k},{x:.3},{y:.3},{z:.3},{:.6},{}\n",
                    r * 1e3,
                    p.response,
                    p.sharp_drop
                ));
            }
        }
        loads
    }

    /// `resolution.png`: critical loads and peak forces against the sphere radius, their
    /// means and the ±10 % band about the reference; returns its path.
    fn write_chart(
        &self,
        out: &Path,
        summaries: &[RadiusSummary],
        points: &[Option<PointResult>],
    ) -> Result<PathBuf> {
        let mm = |s: &RadiusSummary| s.radius * 1e3;
        let each = Series::new(
            "critical load (sharp drop), one lattice orientation",
            summaries
                .iter()
                .flat_map(|s| s.loads.iter().map(move |&l| (mm(s), l)))
                .collect(),
        );
        let yielded = Series::new(
            "peak force (no sharp drop), one lattice orientation",
            (0..self.radii.len())
                .flat_map(|i| {
                    let r = self.radii[i] * 1e3;
                    self.of_radius(points, i)
                        .filter(|(_, p)| !p.sharp_drop)
                        .map(move |(_, p)| (r, p.response))
                })
                .collect(),
        );
        let mean = Series::new(
            "mean critical load",
            summaries.iter().map(|s| (mm(s), s.mean)).collect(),
        );
        let mean_peak = Series::new(
            "mean peak force",
            summaries.iter().map(|s| (mm(s), s.mean_peak)).collect(),
        );
        let band = |f: f64, name: &str| {
            let reference = summaries.first().map_or(f64::NAN, |s| s.mean);
            Series::new(
                name,
                summaries.iter().map(|s| (mm(s), f * reference)).collect(),
            )
        };
        let png = out.join("resolution.png");
        chart(
            &png,
            "critical load and peak force against shell sphere radius",
            "shell sphere radius, mm",
            "force, N",
            &[each, yielded],
            &[
                mean,
                mean_peak,
                band(1.1, "reference +10 %"),
                band(0.9, "reference −10 %"),
            ],
        )?;
        Ok(png)
    }
}

/// `resolution.csv`: per radius, the runs, sharp drops, mean and spread of the critical load
/// and the deviations from the reference.
fn summary_table(summaries: &[RadiusSummary]) -> String {
    let mut table = String::from(
        "shell_radius_mm,orientations_run,sharp_drops,mean_critical_load_N,sd_N,\
         deviation_from_reference,mean_peak_force_N,peak_deviation_from_reference\n",
    );
    for s in summaries {
        table.push_str(&format!(
            "{},{},{},{:.6},{:.6},{:.4},{:.6},{:.4}\n",
            s.radius * 1e3,
            s.runs,
            s.loads.len(),
            s.mean,
            s.sd,
            s.deviation,
            s.mean_peak,
            s.peak_deviation
        ));
    }
    table
}

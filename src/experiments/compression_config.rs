//! The compression test as a file and a command (`arachis compress CONFIG.ron --out DIR`):
//! the pod, its material file, the test settings and the outputs — the force–displacement
//! curve (CSV, PNG), VTK snapshots of the pod with its bonds, and a summary.

use super::compression::{
    critical_point, run, CompressionResult, CompressionSpec, CurvePoint, PodInstance,
};
use crate::error::{Error, Result};
use crate::field_check::{FieldError, Nested};
use crate::io::document::{self, Document, Override};
use crate::io::vtk::PvdIndex;
use crate::plot::{line_chart, Series};
use crate::pod::{CoarseGraining, PodParams, PodTemplate, ScaleFactors};
use crate::run::particle_snapshot;
use crate::scenario::MaterialSet;
use crate::Vec3;
use nalgebra::UnitQuaternion;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Which pod axis the plates compress.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum LoadAxis {
    /// Across the thickness (the pod's z; the plates press on the suture ridges).
    #[default]
    Thickness,
    /// Across the width (y; the plates press on the two valves).
    Width,
    /// Along the length (x; end to end).
    Length,
}

/// A compression test file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Compression")]
pub struct CompressionConfig {
    /// Material file (relative to this file).
    pub materials: String,
    /// The pod.
    #[serde(default)]
    pub pod: PodParams,
    /// The test.
    #[serde(default)]
    pub test: CompressionSpec,
    /// Which pod axis is compressed.
    #[serde(default)]
    pub axis: LoadAxis,
    /// Seed of the pod's kernel packing.
    #[serde(default = "one")]
    pub seed: u64,
    /// The coarse-graining rule.
    #[serde(default)]
    pub coarse_graining: CoarseGraining,
    /// VTK snapshots over the test (0: none).
    #[serde(default = "five")]
    pub snapshots: usize,
}

fn one() -> u64 {
    1
}

fn five() -> usize {
    5
}

/// A loaded test: config, materials after coarse-graining, the pod and its factors.
pub struct PreparedCompression {
    /// The config.
    pub config: CompressionConfig,
    /// Materials as used (coarse-graining applied).
    pub materials: MaterialSet,
    /// The template.
    pub template: PodTemplate,
    /// The pod, rotated so the loaded axis is vertical.
    pub pod: PodInstance,
    /// Coarse-graining factors applied.
    pub factors: ScaleFactors,
}

impl CompressionConfig {
    /// Loads a test file with overrides (`materials.…` overrides reach the material file).
    pub fn load(path: &Path, overrides: &[Override]) -> Result<(Self, Document)> {
        let (c, doc): (CompressionConfig, Document) =
            document::load(path, overrides, &["materials"])?;
        c.validate(&doc)?;
        Ok((c, doc))
    }

    /// Checks the test and the pod; paths are from the file's root.
    fn validate(&self, doc: &Document) -> Result<()> {
        doc.check(self.test.validate().under("test"))?;
        doc.check(self.pod.validate().map_err(FieldError::from).under("pod"))?;
        Ok(())
    }

    /// Builds the pod and the materials.
    pub fn prepare(self, doc: &Document, overrides: &[Override]) -> Result<PreparedCompression> {
        let mpath = doc.dir().join(&self.materials);
        let (mut materials, mdoc) =
            MaterialSet::load(&mpath, &Override::under(overrides, "materials"))?;
        let ids = materials.require(&mdoc, &["shell", "kernel", "steel"], "a pod test")?;
        crate::sizing::check(
            self.pod.sphere_estimate(&self.pod.shape.dims()),
            "use larger spheres",
        )
        .map_err(|m| Error::Input(doc.error("pod", m)))?;
        let template = doc.check(
            PodTemplate::build(&self.pod, self.seed)
                .map_err(FieldError::from)
                .under("pod"),
        )?;
        let factors = self
            .coarse_graining
            .factors(&self.pod, &template, self.seed)
            .map_err(|e| Error::Input(doc.error("coarse_graining", e.to_string())))?;
        factors.apply(&mut materials, "shell", "kernel");
        let rotation = match self.axis {
            LoadAxis::Thickness => UnitQuaternion::identity(),
            LoadAxis::Width => {
                UnitQuaternion::from_axis_angle(&Vec3::x_axis(), std::f64::consts::FRAC_PI_2)
            }
            LoadAxis::Length => {
                UnitQuaternion::from_axis_angle(&Vec3::y_axis(), std::f64::consts::FRAC_PI_2)
            }
        };
        let spheres = template.instance(rotation, Vec3::zeros(), Vec3::repeat(1.0));
        let pod = PodInstance::from_template(&spheres, &template.bonds, ids[0], ids[1], 0);
        Ok(PreparedCompression {
            config: self,
            materials,
            template,
            pod,
            factors,
        })
    }
}

/// Smoothed force: a centred moving average over ±`half` records.
pub fn smoothed(forces: &[f64], half: usize) -> Vec<f64> {
    (0..forces.len())
        .map(|k| {
            let (a, b) = (k.saturating_sub(half), (k + half + 1).min(forces.len()));
            forces[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// What `arachis compress` reports.
pub struct CompressionReport {
    /// The raw result.
    pub result: CompressionResult,
    /// Critical load from the smoothed curve, N.
    pub critical_load: Option<f64>,
    /// Displacement at the critical load, m.
    pub failure_displacement: Option<f64>,
    /// Wall time, s.
    pub wall_seconds: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// Writes `compression.csv`: the curve, raw and smoothed, with the broken bonds.
fn write_curve(out: &Path, curve: &[CurvePoint], smooth: &[f64]) -> Result<PathBuf> {
    let mut csv = String::from(
        "displacement_mm,force_N,force_smoothed_N,broken_shell_bonds,broken_kernel_bonds\n",
    );
    for (p, f) in curve.iter().zip(smooth) {
        let _ = writeln!(
            csv,
            "{},{},{},{},{}",
            p.displacement * 1e3,
            p.force,
            f,
            p.broken_shell,
            p.broken_kernel
        );
    }
    let path = out.join("compression.csv");
    std::fs::write(&path, csv).map_err(|e| Error::io(&path, e))?;
    Ok(path)
}

/// Writes `compression.png`: force against displacement, raw and smoothed, with the critical
/// point `crit` (an index into `smooth`) when there is one.
fn write_chart(
    out: &Path,
    curve: &[CurvePoint],
    smooth: &[CurvePoint],
    crit: Option<usize>,
) -> Result<PathBuf> {
    let png = out.join("compression.png");
    let mm = |c: &[CurvePoint]| -> Vec<(f64, f64)> {
        c.iter().map(|p| (p.displacement * 1e3, p.force)).collect()
    };
    let mut series = vec![
        Series::new("force", mm(curve)),
        Series::new(format!("smoothed (±{SMOOTH_MM} mm)"), mm(smooth)),
    ];
    if let Some(k) = crit {
        let (d, f) = (smooth[k].displacement * 1e3, smooth[k].force);
        series.push(Series::new(
            format!("critical load {f:.3} N at {d:.3} mm"),
            vec![(d, 0.0), (d, f)],
        ));
    }
    line_chart(
        &png,
        "Pod compression between steel plates",
        "displacement (mm)",
        "force (N)",
        &series,
    )
    .map_err(|e| Error::Run(e.to_string()))?;
    Ok(png)
}

/// Half-width of the smoothing window, mm of displacement.
const SMOOTH_MM: f64 = 0.01;

impl PreparedCompression {
    /// Runs the test and writes the outputs into `out`.
    pub fn run(&self, out: &Path) -> Result<CompressionReport> {
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        let spec = &self.config.test;
        let start = std::time::Instant::now();
        let mut pvd = PvdIndex::new(&out.join("pod.pvd"));
        let snaps = self.config.snapshots;
        let mut next_snap = 0usize;
        let mut snap_err = None;
        let result = run(&self.pod, &self.materials, spec, |sim, pt| {
            if snaps > 0
                && pt.displacement >= spec.max_displacement * next_snap as f64 / snaps as f64
            {
                let name = format!("pod_{next_snap:04}.vtu");
                let w = particle_snapshot(sim)
                    .write(&out.join(&name))
                    .and_then(|_| pvd.push(pt.displacement, &name));
                if let Err(e) = w {
                    snap_err = Some(e);
                }
                next_snap += 1;
            }
        })?;
        if let Some(e) = snap_err {
            return Err(e);
        }
        let forces: Vec<f64> = result.curve.iter().map(|p| p.force).collect();
        let half = (SMOOTH_MM * spec.records_per_mm).round() as usize;
        let smooth = smoothed(&forces, half);
        let smooth_curve: Vec<_> = result
            .curve
            .iter()
            .zip(&smooth)
            .map(|(p, f)| CurvePoint { force: *f, ..*p })
            .collect();
        let crit = critical_point(&smooth_curve, spec.drop_fraction);
        let files = vec![
            write_curve(out, &result.curve, &smooth)?,
            write_chart(out, &result.curve, &smooth_curve, crit)?,
        ];
        let report = CompressionReport {
            critical_load: crit.map(|k| smooth_curve[k].force),
            failure_displacement: crit.map(|k| smooth_curve[k].displacement),
            result,
            wall_seconds: start.elapsed().as_secs_f64(),
            files,
        };
        let summary = out.join("summary.txt");
        std::fs::write(&summary, self.summary(&report)).map_err(|e| Error::io(&summary, e))?;
        let mut report = report;
        report.files.push(summary);
        if snaps > 0 {
            report.files.push(out.join("pod.pvd"));
        }
        Ok(report)
    }

    /// The summary text.
    pub fn summary(&self, r: &CompressionReport) -> String {
        let mut s = String::new();
        let c = &self.config;
        let _ = writeln!(
            s,
            "pod compression between steel plates ({:?} axis)",
            c.axis
        );
        let _ = writeln!(
            s,
            "pod: {:.2} × {:.2} × {:.2} mm, shell spheres {:.3} mm (model shell {:.2} mm), kernel spheres {:.3} mm",
            c.pod.shape.length * 1e3,
            c.pod.shape.width * 1e3,
            c.pod.shape.thickness * 1e3,
            c.pod.shell.sphere_radius * 1e3,
            self.template.shell.model_thickness * 1e3,
            c.pod.kernels.sphere_radius * 1e3
        );
        let _ = writeln!(s, "coarse-graining factors: {:?}", self.factors);
        let _ = writeln!(
            s,
            "particles {}, bonds {}, steps {} of {:.3e} s, plate {} m/s, wall time {:.1} s",
            r.result.particles,
            r.result.bonds,
            r.result.steps,
            r.result.dt,
            c.test.plate_speed,
            r.wall_seconds
        );
        match (r.critical_load, r.failure_displacement) {
            (Some(f), Some(d)) => {
                let _ = writeln!(
                    s,
                    "critical load {f:.4} N at {:.4} mm (paper: 41.85 N at about 1.2 mm)",
                    d * 1e3
                );
            }
            _ => {
                let _ = writeln!(
                    s,
                    "no failure within {:.3} mm",
                    c.test.max_displacement * 1e3
                );
            }
        }
        for k in &r.result.kernels {
            let _ = writeln!(
                s,
                "kernel {}: {} (largest shell-fragment coverage {:.2})",
                k.kernel,
                if k.released { "released" } else { "held" },
                k.coverage
            );
        }
        s
    }
}

/// Loads, prepares and runs a test file.
pub fn compress(
    path: &Path,
    overrides: &[Override],
    out: &Path,
) -> Result<(PreparedCompression, CompressionReport)> {
    let (c, doc) = CompressionConfig::load(path, overrides)?;
    let prep = c.prepare(&doc, overrides)?;
    let report = prep.run(out)?;
    Ok((prep, report))
}

impl From<crate::plot::PlotError> for Error {
    fn from(e: crate::plot::PlotError) -> Self {
        Error::Run(e.to_string())
    }
}

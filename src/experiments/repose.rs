//! The cylinder-lifting test of the angle of repose (paper section 3.1): pods poured into an
//! open steel tube standing on a steel plate, the tube lifted at a steady speed, the pods
//! spreading into a pile whose slope is measured.
//!
//! Frame: the tube's axis is the y axis, the plate is y = 0 and gravity is −y (so the tube can
//! be built by the same mesh code as the sheller's drum).
//!
//! # Measuring the angle
//! The pile surface is read from the particles at the end: around the tube's axis, in four
//! quadrants (the four sides a camera would see), the highest sphere top in each 5 mm ring of
//! radial distance gives the surface profile h(r). A straight line is fitted by least squares to
//! the rings whose height lies between 20 % and 80 % of the peak height (leaving out the rounded
//! crest and the toe); the quadrant's angle is atan(−slope), and the pile's angle the mean over
//! the quadrants with at least three such rings.

use crate::error::{Error, Result};
use crate::field_check::{at_least_one, positive, zero_or_positive, Checked, FieldError, Nested};
use crate::geometry::mesh_builder::MeshBuilder;
use crate::io::document::{self, Document, Override};
use crate::io::progress::ProgressMode;
use crate::model::RollingModel;
use crate::pod::{
    pod_step, CoarseGraining, FeedSpec, PodFactory, PodParams, PodTemplate, SizeDistribution,
};
use crate::run::Runner;
use crate::scenario::{MaterialSet, Scenario};
use crate::Vec3;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Ring width of the surface profile, m.
const RING: f64 = 5e-3;

/// A repose test file (`examples/repose.ron`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Repose")]
pub struct ReposeConfig {
    /// Material file, relative to this file (needs `shell`, `kernel`, `steel`).
    pub materials: String,
    /// The pods.
    #[serde(default)]
    pub pod: PodParams,
    /// The coarse-graining rule.
    #[serde(default)]
    pub coarse_graining: CoarseGraining,
    /// Pod sizes.
    #[serde(default)]
    pub sizes: SizeDistribution,
    /// Inner diameter of the tube, m (paper: 0.07).
    pub inner_diameter: f64,
    /// Tube height, m (paper: 0.4).
    pub tube_height: f64,
    /// Sample mass, kg (paper: 0.3966); the pod count follows from the mean pod's mass.
    pub sample_mass: f64,
    /// Pods actually simulated (None: the count from the sample mass).
    #[serde(default)]
    pub pods: Option<usize>,
    /// Top of the region the pods are poured from, m above the plate (None: the tube's top).
    #[serde(default)]
    pub pour_height: Option<f64>,
    /// Time for the poured pods to come to rest before the lift, s.
    pub fill_time: f64,
    /// Lifting speed, m/s.
    pub lift_speed: f64,
    /// Lift height, m.
    pub lift_height: f64,
    /// Time for the pile to come to rest after the lift, s.
    pub settle_time: f64,
    /// Rolling damping ratio of the type C rolling model used for the pile.
    #[serde(default = "rolling_damping")]
    pub rolling_damping: f64,
    /// Fraction of the bond limit used as the step.
    #[serde(default = "bond_fraction")]
    pub bond_step_fraction: f64,
    /// Seed of sizes, places and orientations.
    #[serde(default)]
    pub seed: u64,
    /// Interval of VTK snapshots, s (0: none).
    #[serde(default)]
    pub snapshot_every: f64,
}

fn rolling_damping() -> f64 {
    0.3
}

fn bond_fraction() -> f64 {
    crate::bonds::limits::DEFAULT_BOND_FRACTION
}

/// What a repose run measured.
#[derive(Clone, Debug)]
pub struct ReposeReport {
    /// Pods simulated.
    pub pods: usize,
    /// Pods the sample mass corresponds to.
    pub sample_pods: usize,
    /// Mass of the pods simulated, kg.
    pub mass: f64,
    /// Angle of repose, degrees (mean over the quadrants).
    pub angle: f64,
    /// Angle in each quadrant (+x, +z, −x, −z), degrees (NaN: too few rings).
    pub quadrants: [f64; 4],
    /// Peak height of the pile, m.
    pub peak: f64,
    /// Wall time, s.
    pub wall_seconds: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl ReposeConfig {
    /// Checks the tube, the lift, the times and the pods; paths are from the file's root.
    fn check(&self) -> Checked {
        positive("inner_diameter", self.inner_diameter)?;
        positive("tube_height", self.tube_height)?;
        positive("sample_mass", self.sample_mass)?;
        positive("lift_speed", self.lift_speed)?;
        positive("lift_height", self.lift_height)?;
        zero_or_positive("fill_time", self.fill_time)?;
        zero_or_positive("settle_time", self.settle_time)?;
        if let Some(n) = self.pods {
            at_least_one("pods", n as u64)?;
        }
        self.pod.validate().map_err(FieldError::from).under("pod")
    }

    /// Loads and checks a repose file.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<(Self, Document)> {
        let (c, doc): (ReposeConfig, Document) = document::load(path, overrides, &["materials"])?;
        doc.check(c.check())?;
        Ok((c, doc))
    }
}

/// Runs a repose test; outputs in `out`.
pub fn run_repose(
    path: &Path,
    overrides: &[Override],
    out: &Path,
    mode: ProgressMode,
) -> Result<ReposeReport> {
    let (c, doc) = ReposeConfig::load(path, overrides)?;
    let mpath = doc.dir().join(&c.materials);
    let (mut materials, mdoc) =
        MaterialSet::load(&mpath, &Override::under(overrides, "materials"))?;
    let ids = materials.require(&mdoc, &["shell", "kernel", "steel"], "the repose test")?;
    let (shell, kernel) = (ids[0], ids[1]);
    let (pods, sample_pods) = pod_count(&c, &doc)?;
    let factory = PodFactory::new(pour(&c, pods), &c.pod, shell, kernel)
        .map_err(|e| Error::Input(doc.error(&format!("pod.{}", e.field()), e.to_string())))?;
    let t0 = &factory.templates()[0];
    let factors = c
        .coarse_graining
        .factors(&c.pod, t0, c.seed)
        .map_err(|e| Error::Input(doc.error("coarse_graining", e.to_string())))?;
    factors.apply(&mut materials, "shell", "kernel");
    for it in &mut materials.interactions {
        it.rolling = RollingModel::ElasticPlastic {
            damping: c.rolling_damping,
        };
    }
    let dt = pod_step(t0, &materials, shell, kernel, c.bond_step_fraction);
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let lift_end = write_tube(&c, &doc, out)?;
    let scenario = write_scenario(&c, &doc, &materials, dt, lift_end + c.settle_time, out)?;
    let (s, sdoc) = Scenario::load(&scenario, &[])?;
    let mut runner = Runner::new(s.prepare(&sdoc)?, out)?;
    runner.state.label = "repose".into();
    runner.state.feeder = Some(factory);
    let run = runner.run_with(mode, &mut |_| Ok(crate::run::Flow::Continue))?;
    let sim = runner.sim();
    let mass: f64 = sim.particles.mass.iter().sum();
    let (angle, quadrants, peak, profile) =
        pile_angle(&sim.particles.position, &sim.particles.radius);
    let prof = out.join("profile.csv");
    std::fs::write(&prof, profile).map_err(|e| Error::io(&prof, e))?;
    let mut report = ReposeReport {
        pods,
        sample_pods,
        mass,
        angle,
        quadrants,
        peak,
        wall_seconds: run.wall_seconds,
        files: vec![prof],
    };
    let summary = out.join("summary.txt");
    std::fs::write(&summary, summary_text(&c, &report, dt)).map_err(|e| Error::io(&summary, e))?;
    report.files.push(summary);
    Ok(report)
}

/// The pods to pour (`pods` if given) and the pods in the sample mass (the mean pod at the
/// reference resolution), each checked against this machine's size limit.
fn pod_count(c: &ReposeConfig, doc: &Document) -> Result<(usize, usize)> {
    let mut reference = c.pod;
    reference.shell.sphere_radius = c.coarse_graining.reference_shell_radius;
    reference.kernels.sphere_radius = c.coarse_graining.reference_kernel_radius;
    let fits = |spheres: f64, field: &str| {
        crate::sizing::check(spheres, "use fewer pods or larger spheres")
            .map_err(|m| Error::Input(doc.error(field, m)))
    };
    let mean_dims = c.sizes.means();
    fits(reference.sphere_estimate(&mean_dims), "coarse_graining")?;
    let mean_mass = PodTemplate::build(&reference, c.seed)
        .map_err(|e| Error::Input(doc.error("pod", e.to_string())))?
        .summary()
        .mass;
    let sample_pods = (c.sample_mass / mean_mass).round().max(1.0) as usize;
    let pods = c.pods.unwrap_or(sample_pods);
    fits(
        pods as f64 * c.pod.sphere_estimate(&mean_dims),
        "sample_mass",
    )?;
    Ok((pods, sample_pods))
}

/// The pour: `pods` pods at once into a box inscribed in the tube, from 5 mm above the plate
/// up to the pour height.
fn pour(c: &ReposeConfig, pods: usize) -> FeedSpec {
    let half = 0.5 * c.inner_diameter / std::f64::consts::SQRT_2 - 1e-3;
    FeedSpec {
        count: pods,
        min: Vec3::new(-half, 5e-3, -half),
        max: Vec3::new(
            half,
            c.pour_height.unwrap_or(c.tube_height).min(c.tube_height) - 5e-3,
            half,
        ),
        start: 0.0,
        interval: 1.0,
        per_insertion: pods,
        velocity: Vec3::zeros(),
        sizes: c.sizes,
        seed: c.seed,
    }
}

/// Writes the tube (`tube.stl`) and the machine that lifts it (`machine.ron`, a position
/// profile); returns the time the lift ends, s.
fn write_tube(c: &ReposeConfig, doc: &Document, out: &Path) -> Result<f64> {
    let tube = out.join("tube.stl");
    MeshBuilder::cylinder_y(
        (0.0, 0.0),
        0.5 * c.inner_diameter,
        (0.5e-3, c.tube_height),
        (0.0, std::f64::consts::TAU),
        96,
    )
    .write_stl(&tube)?;
    let lift_end = c.fill_time + c.lift_height / c.lift_speed;
    let machine = out.join("machine.ron");
    let mtext = format!(
        "// Written by the repose test from {}.\nMachine(parts: [(name: \"tube\", mesh: \"tube.stl\", \
         material: \"steel\", drive: Profile(points: [(0.0, (0, 0, 0)), ({:e}, (0, 0, 0)), \
         ({lift_end:e}, (0, {:e}, 0))]))])\n",
        doc.path.display(),
        c.fill_time,
        c.lift_height
    );
    std::fs::write(&machine, mtext).map_err(|e| Error::io(&machine, e))?;
    Ok(lift_end)
}

/// Writes the scenario (`scenario.ron`): the materials, the machine, the plate, step `dt` and
/// `duration` (s); returns its path.
fn write_scenario(
    c: &ReposeConfig,
    doc: &Document,
    materials: &MaterialSet,
    dt: f64,
    duration: f64,
    out: &Path,
) -> Result<PathBuf> {
    let scenario = out.join("scenario.ron");
    let stext = format!(
        "// Written by the repose test from {}; the pods enter through the pod factory.\n\
         Scenario(\n    materials: {},\n    interactions: {},\n    machine: \"machine.ron\",\n    \
         walls: [Plane(name: \"plate\", point: (0, 0, 0), normal: (0, 1, 0), material: \"steel\")],\n    \
         gravity: (0, -9.81, 0),\n    step: {dt:e},\n    duration: {duration:e},\n    skin: {:e},\n    \
         output: (series_every: 5e-3, snapshot_every: {:e}),\n    checkpoint: (every_minutes: None),\n)\n",
        doc.path.display(),
        ron::to_string(&materials.materials).expect("serialisable"),
        ron::to_string(&materials.interactions).expect("serialisable"),
        0.4 * c.pod.shell.sphere_radius.min(c.pod.kernels.sphere_radius),
        c.snapshot_every,
    );
    std::fs::write(&scenario, stext).map_err(|e| Error::io(&scenario, e))?;
    Ok(scenario)
}

/// The summary of one run.
pub fn summary_text(c: &ReposeConfig, r: &ReposeReport, dt: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "cylinder-lifting repose test: {} pods ({:.1} g; the {:.1} g sample is {} pods), tube {:.0} mm × {:.0} mm lifted {:.0} mm at {} m/s, seed {}",
        r.pods,
        r.mass * 1e3,
        c.sample_mass * 1e3,
        r.sample_pods,
        c.inner_diameter * 1e3,
        c.tube_height * 1e3,
        c.lift_height * 1e3,
        c.lift_speed,
        c.seed
    );
    let _ = writeln!(
        s,
        "shell spheres {:.2} mm, step {dt:.3e} s, wall time {:.0} s",
        c.pod.shell.sphere_radius * 1e3,
        r.wall_seconds
    );
    let _ = writeln!(
        s,
        "angle of repose {:.2}° (quadrants {:.2}°, {:.2}°, {:.2}°, {:.2}°), pile peak {:.1} mm; physical 25.47°",
        r.angle, r.quadrants[0], r.quadrants[1], r.quadrants[2], r.quadrants[3], r.peak * 1e3
    );
    s
}

/// The pile's angle (degrees, mean over quadrants), each quadrant's angle, the peak height and
/// the surface profile as CSV, from sphere centres and radii (method: module docs).
pub fn pile_angle(position: &[Vec3], radius: &[f64]) -> (f64, [f64; 4], f64, String) {
    let r_max = position
        .iter()
        .map(|x| (x.x * x.x + x.z * x.z).sqrt())
        .fold(0.0, f64::max);
    let rings = (r_max / RING).ceil() as usize + 1;
    let mut top = vec![[0.0f64; 4]; rings];
    for (x, r) in position.iter().zip(radius) {
        let d = (x.x * x.x + x.z * x.z).sqrt();
        let azimuth = x.z.atan2(x.x).rem_euclid(std::f64::consts::TAU);
        let q =
            ((azimuth + std::f64::consts::FRAC_PI_4) / std::f64::consts::FRAC_PI_2) as usize % 4;
        let k = (d / RING) as usize;
        top[k][q] = top[k][q].max(x.y + r);
    }
    let peak = top.iter().flatten().cloned().fold(0.0, f64::max);
    let mut csv = String::from("ring_centre_m,height_px_m,height_pz_m,height_mx_m,height_mz_m\n");
    for (k, t) in top.iter().enumerate() {
        let _ = writeln!(
            csv,
            "{},{},{},{},{}",
            (k as f64 + 0.5) * RING,
            t[0],
            t[1],
            t[2],
            t[3]
        );
    }
    let mut quadrants = [f64::NAN; 4];
    for (q, angle) in quadrants.iter_mut().enumerate() {
        let pts: Vec<(f64, f64)> = top
            .iter()
            .enumerate()
            .map(|(k, t)| ((k as f64 + 0.5) * RING, t[q]))
            .filter(|&(_, h)| h >= 0.2 * peak && h <= 0.8 * peak)
            .collect();
        if pts.len() >= 3 {
            let n = pts.len() as f64;
            let (mx, my) = (
                pts.iter().map(|p| p.0).sum::<f64>() / n,
                pts.iter().map(|p| p.1).sum::<f64>() / n,
            );
            let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
            let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
            *angle = (-sxy / sxx).atan().to_degrees();
        }
    }
    let valid: Vec<f64> = quadrants
        .iter()
        .cloned()
        .filter(|a| a.is_finite())
        .collect();
    let angle = if valid.is_empty() {
        f64::NAN
    } else {
        valid.iter().sum::<f64>() / valid.len() as f64
    };
    (angle, quadrants, peak, csv)
}

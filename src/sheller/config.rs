//! The shelling experiment as a file (`examples/sheller.ron`): the machine, the material file,
//! the pods and their feed, the drum speed, the duration and the outputs.

use super::at60::At60Dimensions;
use super::end_rule::EndRule;
use crate::checkpoint::CheckpointSpec;
use crate::error::{Error, Result};
use crate::field_check::{at_least_one, positive, zero_or_positive, Checked, FieldError, Nested};
use crate::guards::GuardSpec;
use crate::io::document::{self, Document, Override};
use crate::machine::drive::Drive;
use crate::machine::spec::{MachineSpec, Zone};
use crate::pod::{
    pod_critical_step, pod_step, CoarseGraining, FeedSpec, PodDims, PodFactory, PodParams,
    ScaleFactors,
};
use crate::scenario::MaterialSet;
use crate::solver::simulation::StepControl;
use crate::Vec3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The drum's motor seen through the belt (defaults: the paper's Y100L2-4, 3 kW at 1440 rpm).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotorSpec {
    /// Rated power, W.
    pub rated_power: f64,
    /// Rated speed, rpm.
    pub rated_rpm: f64,
    /// Synchronous (no-load) speed, rpm.
    pub synchronous_rpm: f64,
    /// Speed of the breakdown torque, rpm.
    pub breakdown_rpm: f64,
    /// Starting torque / rated torque.
    pub start_factor: f64,
    /// Breakdown torque / rated torque.
    pub breakdown_factor: f64,
    /// Drum (rotor) inertia about its axis, kg·m².
    pub inertia: f64,
    /// Drum mass, kg.
    pub mass: f64,
}

impl Default for MotorSpec {
    fn default() -> Self {
        MotorSpec {
            rated_power: 3000.0,
            rated_rpm: 1440.0,
            synchronous_rpm: 1500.0,
            breakdown_rpm: 1300.0,
            start_factor: 2.0,
            breakdown_factor: 2.2,
            inertia: 0.08,
            mass: 5.0,
        }
    }
}

/// The default motor: the paper's (see [`MotorSpec::default`]).
fn motor() -> Option<MotorSpec> {
    Some(MotorSpec::default())
}

impl MotorSpec {
    /// The drum's `Motor` drive (RON text) for a rated drum speed `drum_rpm` about `axis`
    /// through `centre` (the machine's own drum axis): the belt ratio is rated_rpm / drum_rpm;
    /// speeds divide by it and torques multiply by it.
    pub fn drum_drive(&self, drum_rpm: f64, axis: &Vec3, centre: &Vec3) -> String {
        let ratio = self.rated_rpm / drum_rpm;
        let rated_torque = self.rated_power / (self.rated_rpm * std::f64::consts::TAU / 60.0);
        let at = |rpm: f64, factor: f64| {
            format!("({:e}, {:e})", rpm / ratio, factor * rated_torque * ratio)
        };
        format!(
            "Motor(rpm: {:e}, axis: ({:e}, {:e}, {:e}), centre: ({:e}, {:e}, {:e}), inertia: {:e}, \
             mass: {:e}, curve: [{}, {}, {}, {}], initial_rpm: {:e})",
            self.synchronous_rpm / ratio,
            axis.x,
            axis.y,
            axis.z,
            centre.x,
            centre.y,
            centre.z,
            self.inertia,
            self.mass,
            at(0.0, self.start_factor),
            at(self.breakdown_rpm, self.breakdown_factor),
            at(self.rated_rpm, 1.0),
            at(self.synchronous_rpm, 0.0),
            drum_rpm
        )
    }
}

/// Outputs of a sheller run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShellerOutput {
    /// Interval of the series (energies, contacts, part loads), s.
    pub series_every: f64,
    /// Interval of VTK snapshots, s (0: none).
    pub snapshot_every: f64,
    /// Times of the PNG section views, s.
    pub section_times: Vec<f64>,
    /// Interval of the outcome over time (`outcome.csv`), s (0: none).
    pub outcome_every: f64,
}

impl Default for ShellerOutput {
    fn default() -> Self {
        ShellerOutput {
            series_every: 2e-3,
            snapshot_every: 0.05,
            section_times: vec![0.15, 0.3, 0.6],
            outcome_every: 0.01,
        }
    }
}

/// A sheller file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Sheller")]
pub struct ShellerConfig {
    /// Machine file, relative to this file.
    pub machine: String,
    /// Index of the drum among the machine's parts.
    #[serde(default)]
    pub drum_part: usize,
    /// The dimensions the machine's meshes were made from (for regions and section views).
    #[serde(default)]
    pub dimensions: At60Dimensions,
    /// Material file, relative to this file.
    pub materials: String,
    /// The pods.
    #[serde(default)]
    pub pod: PodParams,
    /// The coarse-graining rule.
    #[serde(default)]
    pub coarse_graining: CoarseGraining,
    /// The feed (positions in mm in the machine frame: see `dimensions`).
    pub feed: FeedSpec,
    /// Rated drum speed, rpm (the belt ratio follows; None: the machine file's drive).
    #[serde(default)]
    pub drum_rpm: Option<f64>,
    /// The motor that `drum_rpm` drives the drum with, through a belt; None: the drum's own
    /// drive in the machine file, set to `drum_rpm` ([`Drive::scaled_to`]).
    #[serde(default = "motor")]
    pub motor: Option<MotorSpec>,
    /// Simulated time, s; with an end rule, the longest the run may last (the backstop).
    pub duration: f64,
    /// When the shelling process is over (judged at every `output.outcome_every`); absent,
    /// the run lasts `duration`.
    #[serde(default)]
    pub end: Option<EndRule>,
    /// Fraction of the bond limit used as the step.
    #[serde(default = "bond_fraction")]
    pub bond_step_fraction: f64,
    /// The step control (sub-steps while deep overlaps or many contacts put the critical step
    /// below the step; docs/physics.md, "The step check"). Default: sub-steps of at most the
    /// critical step (a conservative bound), checked every 10 steps.
    #[serde(default = "step_control")]
    pub step_control: Option<StepControl>,
    /// Verlet skin as a fraction of the smaller of the pods' two sphere radii (default 0.4, the
    /// library's). The pods' fast particles rebuild the neighbour list every few steps; a
    /// wider skin rebuilds less often for a few more pairs to check (docs/validation.md
    /// measures the trade and says why 1.0 is not the default).
    #[serde(default = "skin_fraction")]
    pub skin_fraction: f64,
    /// Outputs.
    #[serde(default)]
    pub output: ShellerOutput,
    /// Checkpoints.
    #[serde(default)]
    pub checkpoint: CheckpointSpec,
    /// Guards.
    #[serde(default)]
    pub guards: GuardSpec,
    /// The machine file's zones (read at `prepare`): where they are declared, the outcome
    /// regions and section views come from them and the machine's parts, not `dimensions`.
    #[serde(skip)]
    pub zones: Vec<Zone>,
}

fn bond_fraction() -> f64 {
    crate::bonds::limits::DEFAULT_BOND_FRACTION
}

fn step_control() -> Option<StepControl> {
    Some(StepControl {
        fraction: 1.0,
        every: 10,
    })
}

fn skin_fraction() -> f64 {
    crate::solver::simulation::DEFAULT_SKIN_FRACTION
}

/// Machine time of a preview run, s: the pods are fed, swept into the drum and the first are
/// shelled.
pub const PREVIEW_SECONDS: f64 = 0.2;

/// The overrides of `--preview`: no end rule, [`PREVIEW_SECONDS`] of machine time.
pub fn preview_overrides() -> Vec<Override> {
    vec![
        Override {
            path: "end".into(),
            value: "None".into(),
        },
        Override {
            path: "duration".into(),
            value: format!("{PREVIEW_SECONDS:e}"),
        },
    ]
}

/// A sheller ready to run.
pub struct PreparedSheller {
    /// The config.
    pub config: ShellerConfig,
    /// The scenario file written for the run (materials, machine, step, outputs).
    pub scenario: PathBuf,
    /// The pod factory.
    pub factory: PodFactory,
    /// Coarse-graining factors.
    pub factors: ScaleFactors,
    /// Time step, s.
    pub dt: f64,
    /// Critical step of the tightest pod at rest, alone, over every stiff mode, s.
    pub rest_critical: f64,
    /// Overrides for the machine file.
    pub machine_overrides: Vec<Override>,
}

impl ShellerConfig {
    /// Loads a sheller file (`materials.…` and `machine.…` overrides reach those files).
    pub fn load(path: &Path, overrides: &[Override]) -> Result<(Self, Document)> {
        let (c, doc): (ShellerConfig, Document) =
            document::load(path, overrides, &["materials", "machine"])?;
        doc.check(c.check())?;
        Ok((c, doc))
    }

    /// Checks the values of the file; paths are from its root.
    fn check(&self) -> Checked {
        positive("duration", self.duration)?;
        if let Some(r) = self.drum_rpm {
            positive("drum_rpm", r)?;
        }
        if let Some(e) = &self.end {
            e.validate().under("end")?;
            positive("output.outcome_every", self.output.outcome_every)
                .map_err(|e| e.context("an end rule is judged at the outcome rows"))?;
        }
        if let Some(sc) = &self.step_control {
            sc.validate().under("step_control")?;
        }
        positive("skin_fraction", self.skin_fraction)?;
        zero_or_positive("output.outcome_every", self.output.outcome_every)?;
        at_least_one("feed.count", self.feed.count as u64)?;
        positive("feed.interval", self.feed.interval)?;
        self.pod.validate().map_err(FieldError::from).under("pod")
    }

    /// Refuses pods that cannot pass the inlet, or that do not fit the insertion box in every
    /// orientation, from their drawn sizes (before any template is built).
    fn check_pods_fit(&self, doc: &Document, sizes: &[PodDims]) -> Result<()> {
        let inlet = self.dimensions.inlet_width * 1e-3;
        let box_span = (self.feed.max - self.feed.min) * 1e-3;
        for (k, d) in sizes.iter().enumerate() {
            let smallest = d.length.min(d.width).min(d.thickness);
            let largest = d.length.max(d.width).max(d.thickness);
            if smallest >= inlet {
                return Err(doc
                    .error(
                        "pod",
                        format!(
                            "pod {k} ({:.1} mm across at its narrowest) does not fit the {:.1} mm inlet",
                            smallest * 1e3,
                            inlet * 1e3
                        ),
                    )
                    .into());
            }
            if (0..3).any(|a| box_span[a] < largest) {
                return Err(doc
                    .error(
                        "feed",
                        format!(
                            "pod {k} ({:.1} mm long) does not fit the insertion box in every orientation",
                            largest * 1e3
                        ),
                    )
                    .into());
            }
        }
        Ok(())
    }

    /// The drum's own drive in the machine file set to `rpm` ([`Drive::scaled_to`]): a turning
    /// `Rotation` or `Motor`, whose axis and centre any drive built for `drum_rpm` keeps.
    fn drum_drive(
        &self,
        doc: &Document,
        machine: &Path,
        (spec, mdoc): &(MachineSpec, Document),
        rpm: f64,
    ) -> Result<Drive> {
        let Some(part) = spec.parts.get(self.drum_part) else {
            return Err(doc
                .error(
                    "drum_part",
                    format!(
                        "the machine {} has {} parts (0 to {})",
                        machine.display(),
                        spec.parts.len(),
                        spec.parts.len().saturating_sub(1)
                    ),
                )
                .into());
        };
        if let Some(d) = part.drive.scaled_to(rpm) {
            return Ok(d);
        }
        Err(mdoc
            .error(
                &format!("parts.{}.drive", self.drum_part),
                format!(
                    "part '{}' is the sheller's drum (drum_part) and `drum_rpm` is set, so it \
                     needs a Rotation or Motor drive with a speed to take its axis from, not {}",
                    part.name,
                    part.drive.kind()
                ),
            )
            .into())
    }

    /// Refuses an end rule that names a region the machine does not have.
    fn check_end_regions(&self, doc: &Document, zones: &[Zone]) -> Result<()> {
        let Some(e) = &self.end else {
            return Ok(());
        };
        let known = super::run::region_names(zones);
        for (field, names) in [("end.chamber", &e.chamber), ("end.inlet", &e.inlet)] {
            if let Some(bad) = names.iter().find(|n| !known.contains(n)) {
                return Err(Error::Input(doc.error(
                    field,
                    format!(
                        "no region '{bad}' in this machine; its regions: {}",
                        known.join(", ")
                    ),
                )));
            }
        }
        Ok(())
    }

    /// The run's scenario file: the (coarse-grained) materials, the machine file, step `dt`
    /// (s), skin and outputs; the pods enter through the factory, not the file.
    fn scenario_text(
        &self,
        doc: &Document,
        materials: &MaterialSet,
        machine: &Path,
        dt: f64,
    ) -> String {
        format!(
            "// Written by the sheller from {}; the pods enter through the pod factory.\n\
             Scenario(\n    materials: {},\n    interactions: {},\n    machine: \"{}\",\n    \
             step: {dt:e},\n    duration: {:e},\n    skin: {:e},\n    \
             output: (series_every: {:e}, snapshot_every: {:e}),\n    checkpoint: {},\n    guards: {},\n    \
             step_control: {},\n)\n",
            doc.path.display(),
            ron::to_string(&materials.materials).expect("serialisable"),
            ron::to_string(&materials.interactions).expect("serialisable"),
            machine.display(),
            self.duration,
            self.skin_fraction * self.pod.shell.sphere_radius.min(self.pod.kernels.sphere_radius),
            self.output.series_every,
            self.output.snapshot_every,
            ron::to_string(&self.checkpoint).expect("serialisable"),
            ron::to_string(&self.guards).expect("serialisable"),
            ron::to_string(&self.step_control).expect("serialisable"),
        )
    }

    /// Builds the pods, applies coarse-graining, picks the step and writes the scenario.
    pub fn prepare(
        self,
        doc: &Document,
        overrides: &[Override],
        out: &Path,
    ) -> Result<PreparedSheller> {
        let mpath = doc.dir().join(&self.materials);
        let (mut materials, mdoc) =
            MaterialSet::load(&mpath, &Override::under(overrides, "materials"))?;
        let ids = materials.require(&mdoc, &["shell", "kernel", "steel"], "a sheller")?;
        let (shell, kernel) = (ids[0], ids[1]);
        // Feed positions are written in mm, like the machine's meshes.
        let mut feed = self.feed.clone();
        feed.min *= 1e-3;
        feed.max *= 1e-3;
        // Checks that need no template come first: building the templates takes minutes at
        // fine resolutions. The sizes are the ones the factory draws (same seed).
        let sizes = feed
            .sizes
            .sample_n(feed.seed, feed.count)
            .map_err(|e| Error::Input(doc.error("feed.sizes", e.to_string())))?;
        self.check_pods_fit(doc, &sizes)?;
        let spheres: f64 = sizes.iter().map(|d| self.pod.sphere_estimate(d)).sum();
        crate::sizing::check(spheres, "feed fewer pods or use larger spheres")
            .map_err(|m| Error::Input(doc.error("feed.count", m)))?;
        // The machine file (its meshes are read when the run starts): its zones, and the
        // drum's own axis for the motor built for `drum_rpm`.
        let machine = doc.dir().join(&self.machine);
        let machine = machine.canonicalize().unwrap_or(machine);
        let mut machine_overrides = Override::under(overrides, "machine");
        let loaded = MachineSpec::load(&machine, &machine_overrides)?;
        loaded.0.validate(&loaded.1)?;
        self.check_end_regions(doc, &loaded.0.zones)?;
        if let Some(rpm) = self.drum_rpm {
            let own = self.drum_drive(doc, &machine, &loaded, rpm)?;
            let value = match (&self.motor, own.turning_axis()) {
                (Some(m), Some((axis, centre))) => m.drum_drive(rpm, &axis, &centre),
                _ => ron::to_string(&own).expect("serialisable"),
            };
            machine_overrides.push(Override {
                path: format!("parts.{}.drive", self.drum_part),
                value,
            });
        }
        let factory = PodFactory::new(feed, &self.pod, shell, kernel)
            .map_err(|e| Error::Input(doc.error(&format!("pod.{}", e.field()), e.to_string())))?;
        let t0 = &factory.templates()[0];
        let factors = self
            .coarse_graining
            .factors(&self.pod, t0, self.feed.seed)
            .map_err(|e| Error::Input(doc.error("coarse_graining", e.to_string())))?;
        factors.apply(&mut materials, "shell", "kernel");
        // The step: Rayleigh limit and bond limit of one pod.
        let dt = pod_step(t0, &materials, shell, kernel, self.bond_step_fraction);
        // What the step control starts from: the tightest pod at rest.
        let rest_critical = factory
            .templates()
            .iter()
            .filter_map(|t| pod_critical_step(t, &materials, shell, kernel))
            .fold(f64::INFINITY, f64::min);
        // The scenario: materials (coarse-grained), the machine, step and outputs.
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        let scenario = self.scenario_text(doc, &materials, &machine, dt);
        let spath = out.join("scenario.ron");
        std::fs::write(&spath, scenario).map_err(|e| Error::io(&spath, e))?;
        let mut config = self;
        config.zones = loaded.0.zones;
        Ok(PreparedSheller {
            config,
            scenario: spath,
            factory,
            factors,
            dt,
            rest_critical,
            machine_overrides,
        })
    }
}

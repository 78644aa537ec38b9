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
//! radial distance gives the surface profile h(r). The pile ends at its toe, the first ring of the
//! quadrant with no sphere (pods that rolled away beyond it are not part of the slope). A
//! straight line is fitted by least squares to the rings before the toe whose height lies
//! between 20 % and 80 % of the peak height (leaving out the rounded crest and the foot); the
//! quadrant's angle is atan(−slope), and the pile's angle the mean over the quadrants with at
//! least three such rings.

use super::repose_resume::{self, Found, ReposeInvocation, RunProgress};
use crate::checkpoint::CheckpointSpec;
use crate::error::{Error, Result};
use crate::field_check::{
    at_least_one, positive, within, zero_or_positive, Checked, FieldError, Interval, Nested,
};
use crate::geometry::mesh_builder::MeshBuilder;
use crate::guards::GuardSpec;
use crate::io::document::{self, Document, Override};
use crate::io::progress::ProgressMode;
use crate::model::interaction::check_contact_values;
use crate::model::RollingModel;
use crate::particles::Layer;
use crate::plot::{chart, Series};
use crate::pod::{
    pod_step, CoarseGraining, FeedSpec, PodFactory, PodParams, PodTemplate, SizeDistribution,
};
use crate::rigid::{rigid_overlap, rigid_step};
use crate::run::Runner;
use crate::scenario::{MaterialSet, Scenario};
use crate::Vec3;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Ring width of the surface profile, m.
const RING: f64 = 5e-3;

/// Height of the tube's lower rim above the plate before the lift, m.
pub const TUBE_RIM: f64 = 0.5e-3;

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
    /// Top of the region the pods are poured from, m above the plate (None: the tube's top;
    /// above it, the pods fall into the tube through its open top).
    #[serde(default)]
    pub pour_height: Option<f64>,
    /// Bottom of the region the pods are poured from, m above the plate (None: 5 mm).
    #[serde(default)]
    pub pour_bottom: Option<f64>,
    /// Pods poured at a time (None: all at once); a batch that does not fit waits for the next.
    #[serde(default)]
    pub pour_batch: Option<usize>,
    /// Interval between batches, s.
    #[serde(default = "pour_interval")]
    pub pour_interval: f64,
    /// Downward speed the pods are poured at, m/s (0: dropped from rest).
    #[serde(default)]
    pub pour_speed: f64,
    /// Time for the poured pods to come to rest before the lift, s.
    pub fill_time: f64,
    /// Lifting speed, m/s.
    pub lift_speed: f64,
    /// Lift height, m.
    pub lift_height: f64,
    /// Least time the pile is given after the tube has cleared it (its rim above every sphere
    /// top) before the run ends with the pods at rest ([`LiftEnd`]); also the time after the
    /// whole lift at which the run ends in any case, s.
    pub settle_time: f64,
    /// Rolling damping ratio of the type C rolling model used for the pile.
    #[serde(default = "rolling_damping")]
    pub rolling_damping: f64,
    /// Fraction of the bond limit used as the step.
    #[serde(default = "bond_fraction")]
    pub bond_step_fraction: f64,
    /// How the pods are modelled (default: bonded).
    #[serde(default)]
    pub pod_model: PodModel,
    /// Contact values between shell spheres of two pods (None: the material file's
    /// shell–shell values). Table 2 of the paper measured pod on pod (μs 0.64, μr 0.62) and
    /// shell on shell separately; docs/validation.md measures the angle with both.
    #[serde(default)]
    pub pod_pod: Option<PodPodContact>,
    /// Contact values between shell spheres and steel (None: the material file's
    /// shell–steel values). Table 2 measured intact pods on steel (e 0.41, μs 0.38, μr 0.22)
    /// apart from shell pieces on steel.
    #[serde(default)]
    pub pod_steel: Option<PodPodContact>,
    /// Seed of sizes, places and orientations.
    #[serde(default)]
    pub seed: u64,
    /// Interval of VTK snapshots, s (0: none).
    #[serde(default)]
    pub snapshot_every: f64,
    /// When the run writes checkpoints (default: every 10 minutes of wall time); a run
    /// stopped part way continues from its last one when it is run again.
    #[serde(default)]
    pub checkpoint: CheckpointSpec,
    /// Verlet skin of the neighbour lists, m (None: 0.4 × the smaller of the shell and kernel
    /// sphere radii). A numerical choice: it sets how often the lists are rebuilt, not which
    /// spheres touch, though a run's last bits follow it.
    #[serde(default)]
    pub skin: Option<f64>,
}

/// How the repose test models a pod.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum PodModel {
    /// The layered bonded pod: bonds that can break, and the bond step limit.
    #[default]
    Bonded,
    /// The same template's outer shell spheres as one rigid body ([`crate::rigid`]): nothing
    /// breaks; the step is a tenth of the pods' Hertz impact time ([`rigid_step`]).
    Rigid,
}

/// Contact values of a pair of materials: two shell spheres (of two pods, or of one pod after a
/// bond broke), or a shell sphere and steel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PodPodContact {
    /// Coefficient of restitution.
    pub restitution: f64,
    /// Coefficient of static friction.
    pub friction: f64,
    /// Coefficient of rolling friction.
    pub rolling_friction: f64,
}

impl PodPodContact {
    /// Checks the restitution (0, 1] and the frictions (≥ 0).
    fn check(&self) -> Checked {
        check_contact_values(self.restitution, self.friction, self.rolling_friction)
    }
}

fn pour_interval() -> f64 {
    0.1
}

fn rolling_damping() -> f64 {
    0.3
}

fn bond_fraction() -> f64 {
    crate::bonds::limits::DEFAULT_BOND_FRACTION
}

/// What a repose run measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReposeReport {
    /// Pods placed in the tube.
    pub pods: usize,
    /// Pods to pour (fewer are placed when the tube is full).
    pub poured: usize,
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
    /// Shell bonds at the start and broken by the end (bonded pods; 0 for rigid ones).
    pub shell_bonds: (usize, usize),
    /// Height the tube had been lifted when its rim passed above every sphere top, m (None:
    /// not within the lift, or a pour).
    pub cleared_at: Option<f64>,
    /// Time from that clearance to the end of the run, the pods at rest, s (None: the run
    /// ended on its duration).
    pub at_rest: Option<f64>,
    /// Height the tube had been lifted when its held column was found jammed, the run ended
    /// there, m (None: no jam).
    pub jammed_at: Option<f64>,
    /// Spheres still inside the tube above its rim at the end of a lift: a column jammed in
    /// the tube and carried up with it (0 for a pour). With any, the angle is not the pile's.
    pub held: usize,
    /// Wall time of this process's part of the run, s.
    pub wall_seconds: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl ReposeConfig {
    /// Height of the tube's lower rim above the plate at `time` (s), m: it rises at the lift
    /// speed from the end of the fill until the lift height is reached.
    pub fn rim_height(&self, time: f64) -> f64 {
        TUBE_RIM + ((time - self.fill_time) * self.lift_speed).clamp(0.0, self.lift_height)
    }

    /// Height at `time` (s) above which a sphere's centre is taken as riding on the tube's
    /// upper end, m: two pod lengths below that end. A pod that landed on the top rim in the
    /// pour rises with the tube without being part of the pile or of a jammed column, so the
    /// lift-end rule and the held count leave it out.
    pub fn riding_height(&self, time: f64) -> f64 {
        self.rim_height(time) - TUBE_RIM + self.tube_height - 2.0 * self.pod.shape.length
    }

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
        if let Some(n) = self.pour_batch {
            at_least_one("pour_batch", n as u64)?;
        }
        positive("pour_interval", self.pour_interval)?;
        let top = self.pour_height.unwrap_or(self.tube_height);
        positive("pour_height", top)?;
        if let Some(b) = self.pour_bottom {
            within("pour_bottom", b, Interval::Open(0.0, top))?;
        }
        zero_or_positive("pour_speed", self.pour_speed)?;
        for (name, values) in [("pod_pod", &self.pod_pod), ("pod_steel", &self.pod_steel)] {
            if let Some(v) = values {
                v.check().map_err(|e| e.under(name))?;
            }
        }
        self.checkpoint.validate().under("checkpoint")?;
        if let Some(skin) = self.skin {
            positive("skin", skin)?;
        }
        self.pod.validate().map_err(FieldError::from).under("pod")
    }

    /// The pod at the reference resolution (the paper's lattice shell of 0.2 mm spheres).
    fn reference_pod(&self) -> PodParams {
        let mut reference = self.pod;
        reference.shell.form = crate::pod::ShellForm::Lattice;
        reference.shell.sphere_radius = self.coarse_graining.reference_shell_radius;
        reference.kernels.sphere_radius = self.coarse_graining.reference_kernel_radius;
        reference
    }

    /// The pods the sample mass makes, counted from the mean pod's mass at the reference
    /// resolution, and that mass (kg).
    pub fn sample_pods(&self) -> std::result::Result<(usize, f64), crate::pod::PodError> {
        let mean_mass = PodTemplate::build(&self.reference_pod(), self.seed)?
            .summary()
            .mass;
        Ok((
            (self.sample_mass / mean_mass).round().max(1.0) as usize,
            mean_mass,
        ))
    }

    /// Loads and checks a repose file.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<(Self, Document)> {
        let (c, doc): (ReposeConfig, Document) = document::load(path, overrides, &["materials"])?;
        doc.check(c.check())?;
        Ok((c, doc))
    }
}

/// Which part of the test a run does.
#[derive(Clone, Copy, Debug)]
pub enum Stage<'a> {
    /// The whole test: the pour, the lift and the settling.
    Whole,
    /// The pour only, to the end of `fill_time`; the pile is saved in the output directory
    /// for lifts at several speeds from the same pile.
    Pour,
    /// The lift and the settling of the pile a [`Stage::Pour`] run saved in this directory.
    /// The pile keeps its pods and materials; the lift comes from this run's file and starts
    /// at the time the pour ended.
    Lift(&'a Path),
}

/// A poured pile, saved for lifts.
#[derive(Serialize, Deserialize)]
struct SavedPile {
    sim: crate::solver::Simulation,
    materials: MaterialSet,
    placed: usize,
    poured: usize,
    sample_pods: usize,
}

/// Sub-directory of a pour's output holding its pile.
pub(super) const PILE: &str = "pile";

/// Runs one stage of a repose test (see [`Stage`]); outputs in `out`. The report of a pour
/// describes the filled tube (its peak is the fill height). A run of the same test already in
/// `out` is not started again: a finished one returns its stored report, a stopped one
/// continues from its last checkpoint (module [`super::repose_resume`]). When `stop` is
/// raised the run stops with a checkpoint to continue from.
pub fn run_stage(
    path: &Path,
    overrides: &[Override],
    out: &Path,
    mode: ProgressMode,
    stage: Stage,
    stop: Option<Arc<AtomicBool>>,
) -> Result<ReposeReport> {
    run_or_continue(path, overrides, out, (mode, stage, stop), Start::Fresh)
}

/// Whether [`run_or_continue`] may start a run afresh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// When there is nothing of this test to continue.
    Fresh,
    /// Never: only a stored report or a stopped run (`arachis resume`).
    Never,
}

/// [`run_stage`], or with [`Start::Never`] only its stored report or its continuation.
pub fn run_or_continue(
    path: &Path,
    overrides: &[Override],
    out: &Path,
    (mode, stage, stop): (ProgressMode, Stage, Option<Arc<AtomicBool>>),
    start_rule: Start,
) -> Result<ReposeReport> {
    let (c, doc) = ReposeConfig::load(path, overrides)?;
    let invocation = ReposeInvocation::of(&c, path, overrides, &stage)?;
    if let Some(r) = repose_resume::stored_report(out, &invocation) {
        return Ok(r);
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let (mut runner, progress) = match repose_resume::reopen(out, &invocation)? {
        Found::Stopped(reopened) => *reopened,
        Found::Nothing(replaced) => {
            if start_rule == Start::Never {
                let why = replaced.unwrap_or_else(|| "no checkpoint to resume from".into());
                return Err(Error::Input(crate::error::InputError::file(out, why)));
            }
            if let Some(why) = replaced {
                eprintln!("{why}: starting afresh, its checkpoints replaced");
            }
            repose_resume::clear_outputs(out)?;
            invocation.write(out)?;
            start((c, doc), overrides, out, stage)?
        }
    };
    if let Some(f) = stop {
        runner.stop_on(f);
    }
    let report = finish(runner, progress, out, mode, stage)?;
    repose_resume::store_report(out, &invocation, &report)?;
    Ok(report)
}

/// A new run of a stage in `out`, ready to step: its runner and its progress.
fn start(
    (mut c, doc): (ReposeConfig, Document),
    overrides: &[Override],
    out: &Path,
    stage: Stage,
) -> Result<(Runner, RunProgress)> {
    let pile = match stage {
        Stage::Lift(dir) => {
            let (pile, _): (SavedPile, PathBuf) = crate::checkpoint::latest(&dir.join(PILE))?;
            // The lift starts where the pour ended, whatever this file's fill time says.
            c.fill_time = pile.sim.time;
            Some(pile)
        }
        _ => None,
    };
    let lift_end = write_tube(&c, &doc, out)?;
    let end = match stage {
        Stage::Pour => c.fill_time,
        _ => lift_end + c.settle_time,
    };
    let (mut runner, materials, counts) = match pile {
        Some(pile) => {
            // A lift is slow: the pour's impact overlaps do not recur, the default guard holds.
            let guard = GuardSpec::default().max_overlap;
            let scenario =
                write_scenario(&c, &doc, &pile.materials, (pile.sim.dt, guard), end, out)?;
            let (s, sdoc) = Scenario::load(&scenario, &[])?;
            let mut prep = s.prepare(&sdoc)?;
            let mut sim = pile.sim;
            sim.bodies = std::mem::take(&mut prep.sim.bodies);
            sim.machine = prep.sim.machine.take();
            sim.step_control = prep.sim.step_control;
            sim.restore_schedules();
            sim.invalidate();
            prep.sim = sim;
            let runner = Runner::new(prep, out)?;
            let counts = (pile.placed, pile.poured, pile.sample_pods);
            (runner, pile.materials, counts)
        }
        None => {
            let Pour {
                materials,
                ids,
                factory,
                pods,
                sample_pods,
            } = prepare_pour(&c, &doc, overrides)?;
            let (dt, overlap) = match factory.is_rigid() {
                true => rigid_pod_step(&c, &materials, ids, &factory, pods),
                false => (
                    pod_step(
                        &factory.templates()[0],
                        &materials,
                        ids[0],
                        ids[1],
                        c.bond_step_fraction,
                    ),
                    GuardSpec::default().max_overlap,
                ),
            };
            let scenario = write_scenario(&c, &doc, &materials, (dt, overlap), end, out)?;
            let (s, sdoc) = Scenario::load(&scenario, &[])?;
            let mut runner = Runner::new(s.prepare(&sdoc)?, out)?;
            runner.state.feeder = Some(factory);
            (runner, materials, (0, pods, sample_pods))
        }
    };
    let progress = RunProgress {
        lift: LiftEnd::new(&c),
        counts,
        materials,
    };
    runner.state.hook_state = Some(progress.text());
    Ok((runner, progress))
}

/// Runs a stage's `runner` to its end from where it is, then measures the pile and writes the
/// profile, the summary and (for a pour) the saved pile in `out`.
fn finish(
    mut runner: Runner,
    progress: RunProgress,
    out: &Path,
    mode: ProgressMode,
    stage: Stage,
) -> Result<ReposeReport> {
    let RunProgress {
        mut lift,
        counts,
        materials,
    } = progress;
    let c = lift.config.clone();
    runner.state.label = match out.file_name() {
        Some(n) => format!("repose {}", n.to_string_lossy()),
        None => "repose".into(),
    };
    let run = runner.run_with_state(mode, &mut |sim, state| {
        if sim.steps.is_multiple_of(LiftEnd::EVERY) {
            // The look reads velocities: the closing half kick first.
            sim.complete_kick();
        }
        let p = &sim.particles;
        let motion = || pile_motion(sim, c.riding_height(sim.time));
        let spheres = (&p.position[..], &p.radius[..], &p.velocity[..]);
        let before = lift.events();
        let flow = lift.after_step(sim.time, sim.steps, spheres, motion);
        if lift.events() != before {
            let now = RunProgress {
                lift: lift.clone(),
                counts,
                materials: materials.clone(),
            };
            *state = Some(now.text());
        }
        Ok(flow)
    })?;
    let placed = match &runner.state.feeder {
        Some(f) => f.fed.len(),
        None => counts.0,
    };
    let sim = runner.sim();
    let (_, mass) = pile_motion(sim, f64::INFINITY);
    let (all, intact) = shell_bond_count(sim);
    let (p, r) = (&sim.particles.position, &sim.particles.radius);
    let (held, pile) = match stage {
        // The pour's report describes the filled tube.
        Stage::Pour => (0, pile_profile(p, r)),
        _ => {
            let (position, radius) = below_rim(c.rim_height(sim.time), p, r);
            (
                held_in_tube(&c, sim.time, p, r),
                pile_profile(&position, &radius),
            )
        }
    };
    let prof = out.join("profile.csv");
    std::fs::write(&prof, pile.csv()).map_err(|e| Error::io(&prof, e))?;
    let png = out.join("profile.png");
    pile.plot(&png)?;
    let mut report = ReposeReport {
        pods: placed,
        poured: counts.1,
        sample_pods: counts.2,
        mass,
        angle: pile.angle,
        quadrants: pile.quadrants,
        peak: pile.peak,
        shell_bonds: (all, all - intact),
        cleared_at: lift.cleared.map(|t| (t - c.fill_time) * c.lift_speed),
        at_rest: lift.rest.zip(lift.cleared).map(|(r, t)| r - t),
        jammed_at: lift.jammed.map(|t| (t - c.fill_time) * c.lift_speed),
        held,
        wall_seconds: run.wall_seconds,
        files: vec![prof, png],
    };
    if matches!(stage, Stage::Pour) {
        let saved = SavedPileRef {
            sim,
            materials: &materials,
            placed,
            poured: counts.1,
            sample_pods: counts.2,
        };
        report.files.push(crate::checkpoint::write(
            &out.join(PILE),
            sim.steps,
            &saved,
            1,
        )?);
    }
    let summary = out.join("summary.txt");
    let text = summary_text(&c, &report, sim.dt);
    std::fs::write(&summary, text).map_err(|e| Error::io(&summary, e))?;
    report.files.push(summary);
    Ok(report)
}

/// The end of a lift. Once the tube's rim is above every sphere top the tube touches nothing
/// again, so the run does not lift the empty tube to its full height (spheres riding on the
/// tube's upper end, [`ReposeConfig::riding_height`], are not counted): it ends when, at least
/// `settle_time` after the clearance, the pods are at rest (their root-mean-square speed,
/// translation and rotation counted, below [`LiftEnd::REST_SPEED`]; a pod riding on the
/// tube's upper end is not counted). A column jammed in the
/// tube ends the run too: the spheres held in the bore above the rim rising with the tube (their
/// mean upward speed over half the lift speed) at every look while the tube rose
/// [`LiftEnd::JAM_LENGTHS`] pod lengths. The scenario's duration, the whole lift and
/// `settle_time`, stays the backstop. Its events are kept by the checkpoints, so a continued
/// run ends where the uninterrupted one would.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LiftEnd {
    /// The test's lift.
    config: ReposeConfig,
    /// When the rim passed above every sphere, s.
    pub cleared: Option<f64>,
    /// When the pods were found at rest after that, s.
    pub rest: Option<f64>,
    /// When the held column had risen with the tube long enough to call it jammed, s.
    pub jammed: Option<f64>,
    /// Since when the held spheres have been rising with the tube, s.
    rising_since: Option<f64>,
}

impl LiftEnd {
    /// Steps between two looks at the pile.
    pub const EVERY: u64 = 50;
    /// Root-mean-square speed below which the pile is at rest, m/s.
    pub const REST_SPEED: f64 = 1e-3;
    /// Lift, in pod lengths, over which a column held in the tube rising with it is jammed.
    pub const JAM_LENGTHS: f64 = 2.0;

    /// The end rule of a test file's lift.
    pub fn new(c: &ReposeConfig) -> Self {
        Self {
            config: c.clone(),
            cleared: None,
            rest: None,
            jammed: None,
            rising_since: None,
        }
    }

    /// The times found so far: clearance, rest, jam, and the start of the rise with the tube.
    fn events(&self) -> [Option<f64>; 4] {
        [self.cleared, self.rest, self.jammed, self.rising_since]
    }

    /// Looks at the pile after the `steps`-th step, ending at `time` (s), with spheres at
    /// `position` of `radius` (m) moving at `velocity` (m/s); `motion` gives the pods' kinetic
    /// energy (J) and their mass (kg), asked for only after the clearance.
    pub fn after_step(
        &mut self,
        time: f64,
        steps: u64,
        (position, radius, velocity): (&[Vec3], &[f64], &[Vec3]),
        motion: impl FnOnce() -> (f64, f64),
    ) -> crate::run::Flow {
        use crate::run::Flow;
        if !steps.is_multiple_of(Self::EVERY) {
            return Flow::Continue;
        }
        match self.cleared {
            Some(t) => {
                if time < t + self.config.settle_time {
                    return Flow::Continue;
                }
                let (energy, mass) = motion();
                if energy < 0.5 * mass * Self::REST_SPEED.powi(2) {
                    self.rest = Some(time);
                    return Flow::End;
                }
            }
            None => {
                if time <= self.config.fill_time {
                    return Flow::Continue;
                }
                let riding = self.config.riding_height(time);
                let top = position
                    .iter()
                    .zip(radius)
                    .filter(|(p, _)| p.y < riding)
                    .map(|(p, r)| p.y + r)
                    .fold(f64::NEG_INFINITY, f64::max);
                if self.config.rim_height(time) > top {
                    self.cleared = Some(time);
                    return Flow::Continue;
                }
                let c = &self.config;
                let (n, up) = held(c, time, position, radius)
                    .fold((0usize, 0.0), |(n, up), i| (n + 1, up + velocity[i].y));
                if n == 0 || up < 0.5 * c.lift_speed * n as f64 {
                    self.rising_since = None;
                    return Flow::Continue;
                }
                let since = *self.rising_since.get_or_insert(time);
                if (time - since) * c.lift_speed >= Self::JAM_LENGTHS * c.pod.shape.length {
                    self.jammed = Some(time);
                    return Flow::End;
                }
            }
        }
        Flow::Continue
    }
}

/// Indices of the spheres at `position` of `radius` (m) inside the tube's bore and wholly
/// above its rim at `time` (s) of a lift, not counting those riding on its upper end.
fn held<'a>(
    c: &'a ReposeConfig,
    time: f64,
    position: &'a [Vec3],
    radius: &'a [f64],
) -> impl Iterator<Item = usize> + 'a {
    let rim = c.rim_height(time);
    let riding = c.riding_height(time);
    (0..position.len()).filter(move |&i| {
        let x = position[i];
        x.y - radius[i] > rim && x.y < riding && x.x.hypot(x.z) < 0.5 * c.inner_diameter
    })
}

/// Spheres at `position` of `radius` (m) inside the tube's bore and wholly above its rim at
/// `time` (s) of a lift, not counting those riding on its upper end.
pub fn held_in_tube(c: &ReposeConfig, time: f64, position: &[Vec3], radius: &[f64]) -> usize {
    held(c, time, position, radius).count()
}

/// Kinetic energy, translation and rotation (J), and mass (kg) of the pods whose centres are
/// below `riding` (m): the pile and the tube's contents, not a pod riding on the tube's upper
/// end, which moves with the tube whatever the pile does (with `f64::INFINITY`: every pod,
/// free spheres and rigid pods, not the members of rigid pods twice).
pub fn pile_motion(sim: &crate::solver::Simulation, riding: f64) -> (f64, f64) {
    let p = &sim.particles;
    let free = (0..p.len())
        .filter(|&i| !p.fixity[i].rigid && p.position[i].y < riding)
        .map(|i| {
            let e =
                p.mass[i] * p.velocity[i].norm_squared() + p.inertia[i] * p.omega[i].norm_squared();
            (0.5 * e, p.mass[i])
        });
    let pods = sim
        .rigid
        .pods
        .iter()
        .filter(|b| b.position.y < riding)
        .map(|b| (b.kinetic_energy(), b.mass));
    free.chain(pods)
        .fold((0.0, 0.0), |(e, m), (de, dm)| (e + de, m + dm))
}

/// The spheres at `position` of `radius` (m) whose tops are below the tube's lower rim at
/// height `rim` (m): the pile a lift leaves, without a pod riding on the tube or a column held
/// in it (the lift ends once the rim has passed above every sphere of the pile).
pub fn below_rim(rim: f64, position: &[Vec3], radius: &[f64]) -> (Vec<Vec3>, Vec<f64>) {
    position
        .iter()
        .zip(radius)
        .filter(|(x, r)| x.y + *r < rim)
        .map(|(x, r)| (*x, *r))
        .unzip()
}

/// [`SavedPile`] by reference, for writing.
#[derive(Serialize)]
struct SavedPileRef<'a> {
    sim: &'a crate::solver::Simulation,
    materials: &'a MaterialSet,
    placed: usize,
    poured: usize,
    sample_pods: usize,
}

/// What a pour starts from.
struct Pour {
    /// The materials (coarse-grained, the repose's rolling model and pod–pod values).
    materials: MaterialSet,
    /// The shell, kernel and steel material indices.
    ids: [u16; 3],
    /// The pod factory (rigid pods when asked).
    factory: PodFactory,
    /// Pods to pour.
    pods: usize,
    /// Pods in the sample.
    sample_pods: usize,
}

/// The materials, the pod factory and the pod counts of a pour.
fn prepare_pour(c: &ReposeConfig, doc: &Document, overrides: &[Override]) -> Result<Pour> {
    let mpath = doc.dir().join(&c.materials);
    let (mut materials, mdoc) =
        MaterialSet::load(&mpath, &Override::under(overrides, "materials"))?;
    let ids = materials.require(&mdoc, &["shell", "kernel", "steel"], "the repose test")?;
    let ids = [ids[0], ids[1], ids[2]];
    let [shell, kernel, _] = ids;
    let (pods, sample_pods) = pod_count(c, doc)?;
    // Table 2's intact-pod values where asked, before the coarse-graining rule scales them.
    for it in &mut materials.interactions {
        let pair = (it.materials.0.as_str(), it.materials.1.as_str());
        let values = match pair {
            ("shell", "shell") => c.pod_pod,
            ("shell", "steel") | ("steel", "shell") => c.pod_steel,
            _ => None,
        };
        if let Some(v) = values {
            it.restitution = v.restitution;
            it.friction = v.friction;
            it.rolling_friction = v.rolling_friction;
        }
    }
    let pod_error = |e: crate::pod::PodError| {
        Error::Input(doc.error(&format!("pod.{}", e.field()), e.to_string()))
    };
    // The sample is counted from the drawn pods' own masses: draw a tenth more than the mean
    // pod's count (more if these pods are lighter), then keep the pods whose masses add up to
    // the sample's.
    let mut draw = match c.pods {
        Some(_) => pods,
        None => pods + pods.div_ceil(10),
    };
    let mut factory = loop {
        let mut factory =
            PodFactory::new(pour(c, draw), &c.pod, shell, kernel).map_err(pod_error)?;
        let factors = c
            .coarse_graining
            .factors(&c.pod, &factory.templates()[0], c.seed)
            .map_err(|e| Error::Input(doc.error("coarse_graining", e.to_string())))?;
        let mut coarse = materials.clone();
        factors.apply(&mut coarse, "shell", "kernel");
        let density = |m: u16| coarse.materials[m as usize].density;
        let masses: Vec<f64> = factory
            .templates()
            .iter()
            .map(|t| t.mass_at(density(shell), density(kernel)))
            .collect();
        let total: f64 = masses.iter().sum();
        if c.pods.is_some() || total >= c.sample_mass || draw > 2 * pods + 10 {
            if c.pods.is_none() {
                factory.truncate(sample_count(&masses, c.sample_mass));
            }
            materials = coarse;
            break factory;
        }
        draw = (c.sample_mass / (total / draw as f64) * 1.1).ceil() as usize;
    };
    let (pods, sample_pods) = match c.pods {
        Some(_) => (pods, sample_pods),
        None => (factory.templates().len(), factory.templates().len()),
    };
    for it in &mut materials.interactions {
        it.rolling = RollingModel::ElasticPlastic {
            damping: c.rolling_damping,
        };
    }
    if c.pod_model == PodModel::Rigid {
        factory = factory.rigid(&c.pod).map_err(pod_error)?;
    }
    Ok(Pour {
        materials,
        ids,
        factory,
        pods,
        sample_pods,
    })
}

/// How many of the pods of `masses` (kg, in feeding order) make the sample `sample` (kg):
/// the count whose total is nearest the sample's.
pub fn sample_count(masses: &[f64], sample: f64) -> usize {
    let mut total = 0.0;
    for (k, m) in masses.iter().enumerate() {
        if total + 0.5 * m > sample {
            return k.max(1);
        }
        total += m;
    }
    masses.len()
}

/// The step of rigid pods (materials `shell`, `kernel`, `steel`) and the overlap guard of
/// their pour (fraction of a radius), for the fastest impact, a pod dropped from the top of the
/// pour onto the plate: the shortest [`rigid_step`] over the pods, and the deepest
/// [`rigid_overlap`] with [`OVERLAP_MARGIN`], never below the default guard.
fn rigid_pod_step(
    c: &ReposeConfig,
    materials: &MaterialSet,
    [shell, kernel, steel]: [u16; 3],
    factory: &PodFactory,
    pods: usize,
) -> (f64, f64) {
    let density = |m: u16| materials.materials[m as usize].density;
    let speed = (c.pour_speed.powi(2) + 2.0 * 9.81 * pour(c, pods).max.y).sqrt();
    let table = materials.table();
    let shapes = factory
        .rigid_shapes(density(shell), density(kernel))
        .unwrap_or_default();
    let pair = (shell, steel);
    let dt = shapes
        .iter()
        .map(|s| rigid_step(s, &table, pair, speed))
        .fold(f64::INFINITY, f64::min);
    let deepest = shapes
        .iter()
        .map(|s| rigid_overlap(s, &table, pair, speed))
        .fold(0.0, f64::max);
    (
        dt,
        (OVERLAP_MARGIN * deepest).max(GuardSpec::default().max_overlap),
    )
}

/// How far the overlap guard of a rigid pour stands above the deepest head-on Hertz overlap
/// its impacts can reach: a pod struck while pressed by others goes somewhat deeper than a
/// binary impact, a runaway far deeper.
const OVERLAP_MARGIN: f64 = 1.5;

/// The pods to pour (`pods` if given) and the pods in the sample mass (counted in mean pods at
/// the reference resolution; the pour recounts them from the drawn pods' masses), each checked
/// against this machine's size limit.
fn pod_count(c: &ReposeConfig, doc: &Document) -> Result<(usize, usize)> {
    let reference = c.reference_pod();
    let fits = |spheres: f64, field: &str| {
        crate::sizing::check(spheres, "use fewer pods or larger spheres")
            .map_err(|m| Error::Input(doc.error(field, m)))
    };
    let mean_dims = c.sizes.means();
    fits(reference.sphere_estimate(&mean_dims), "coarse_graining")?;
    let (sample_pods, _) = c
        .sample_pods()
        .map_err(|e| Error::Input(doc.error("pod", e.to_string())))?;
    let pods = c.pods.unwrap_or(sample_pods);
    fits(
        pods as f64 * c.pod.sphere_estimate(&mean_dims),
        "sample_mass",
    )?;
    Ok((pods, sample_pods))
}

/// The pour: `pods` pods into a box inscribed in the tube, from the pour's bottom (5 mm above
/// the plate unless given) up to the pour height, all at once or in batches.
fn pour(c: &ReposeConfig, pods: usize) -> FeedSpec {
    let half = 0.5 * c.inner_diameter / std::f64::consts::SQRT_2 - 1e-3;
    FeedSpec {
        count: pods,
        min: Vec3::new(-half, c.pour_bottom.unwrap_or(5e-3), -half),
        max: Vec3::new(half, c.pour_height.unwrap_or(c.tube_height) - 5e-3, half),
        start: 0.0,
        interval: c.pour_interval,
        per_insertion: c.pour_batch.unwrap_or(pods),
        velocity: Vec3::new(0.0, -c.pour_speed, 0.0),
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
        (TUBE_RIM, c.tube_height),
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
/// `duration` (s), the overlap guard (fraction of a radius) and the checkpoints (a run stopped
/// part way continues when it is run again, or with `arachis resume DIR`, and `--measure DIR`
/// of the repose example measures its pile); returns its path.
fn write_scenario(
    c: &ReposeConfig,
    doc: &Document,
    materials: &MaterialSet,
    (dt, max_overlap): (f64, f64),
    duration: f64,
    out: &Path,
) -> Result<PathBuf> {
    let scenario = out.join("scenario.ron");
    let stext = format!(
        "// Written by the repose test from {}; the pods enter through the pod factory.\n\
         Scenario(\n    materials: {},\n    interactions: {},\n    machine: \"machine.ron\",\n    \
         walls: [Plane(name: \"plate\", point: (0, 0, 0), normal: (0, 1, 0), material: \"steel\")],\n    \
         gravity: (0, -9.81, 0),\n    step: {dt:e},\n    duration: {duration:e},\n    skin: {:e},\n    \
         output: (series_every: 5e-3, snapshot_every: {:e}),\n    checkpoint: {},\n    \
         guards: (max_overlap: {max_overlap:e}),\n{})\n",
        doc.path.display(),
        ron::to_string(&materials.materials).expect("serialisable"),
        ron::to_string(&materials.interactions).expect("serialisable"),
        c.skin.unwrap_or(
            crate::solver::simulation::DEFAULT_SKIN_FRACTION
                * c.pod.shell.sphere_radius.min(c.pod.kernels.sphere_radius)
        ),
        c.snapshot_every,
        ron::to_string(&c.checkpoint).expect("serialisable"),
        // Rigid pods step at a fraction of their contact time; the step check shortens the
        // steps in which a contact grows stiffer than that.
        match c.pod_model {
            PodModel::Bonded => "",
            PodModel::Rigid => "    step_control: Some((fraction: 1.0, every: 10)),\n",
        },
    );
    std::fs::write(&scenario, stext).map_err(|e| Error::io(&scenario, e))?;
    Ok(scenario)
}

/// The summary of one run.
pub fn summary_text(c: &ReposeConfig, r: &ReposeReport, dt: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "cylinder-lifting repose test: {} of {} pods placed ({:.1} g; the {:.1} g sample is {} pods), tube {:.0} mm × {:.0} mm lifted {:.0} mm at {} m/s, seed {}",
        r.pods,
        r.poured,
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
        "{} pods, shell spheres {:.2} mm, step {dt:.3e} s, wall time {:.0} s (this process's part of the run)",
        match c.pod_model {
            PodModel::Bonded => "bonded",
            PodModel::Rigid => "rigid",
        },
        c.pod.shell.sphere_radius * 1e3,
        r.wall_seconds
    );
    let _ = writeln!(
        s,
        "shell bonds broken: {} of {}",
        r.shell_bonds.1, r.shell_bonds.0
    );
    if let Some(h) = r.cleared_at {
        let end = match r.at_rest {
            Some(t) => format!("the run ended {t:.2} s later, the pods at rest"),
            None => "the pods were still moving at the end of the run".into(),
        };
        let _ = writeln!(
            s,
            "the tube cleared the pile {:.0} mm up ({:.2} s into the lift); {end}",
            h * 1e3,
            h / c.lift_speed,
        );
    }
    let g = &c.coarse_graining;
    if g.enabled && g.keep_rolling_torque {
        let _ = writeln!(
            s,
            "rolling friction coefficients of shell contacts × {:.3} (r₀/r: the {} mm reference sphere's rolling torque)",
            g.reference_shell_radius / c.pod.shell.sphere_radius,
            g.reference_shell_radius * 1e3
        );
    }
    for (pair, values) in [("shell–shell", &c.pod_pod), ("shell–steel", &c.pod_steel)] {
        if let Some(v) = values {
            let _ = writeln!(
                s,
                "{pair} contacts with intact-pod values: e {}, μs {}, μr {}",
                v.restitution, v.friction, v.rolling_friction
            );
        }
    }
    if let Some(h) = r.jammed_at {
        let _ = writeln!(
            s,
            "the column held in the tube rose with it for {} pod lengths: jammed, the run ended {:.0} mm into the lift",
            LiftEnd::JAM_LENGTHS,
            h * 1e3
        );
    }
    if r.held > 0 {
        let _ = writeln!(
            s,
            "{} spheres were still held in the tube above its rim: the column jammed and rose with the tube, so the angle below is not the pile's",
            r.held
        );
    }
    let _ = writeln!(
        s,
        "angle of repose {:.2}° (quadrants {:.2}°, {:.2}°, {:.2}°, {:.2}°), pile peak {:.1} mm; physical 25.47°",
        r.angle, r.quadrants[0], r.quadrants[1], r.quadrants[2], r.quadrants[3], r.peak * 1e3
    );
    s
}

/// The shell bonds of a run: all of them, and the intact ones.
fn shell_bond_count(sim: &crate::solver::Simulation) -> (usize, usize) {
    let shell = |b: &crate::bonds::Bond| sim.particles.layer[b.i as usize] == Layer::Shell;
    let list = &sim.bonds.list;
    (
        list.iter().filter(|b| shell(b)).count(),
        list.iter().filter(|b| shell(b) && b.is_intact()).count(),
    )
}

/// The pile's surface as the angle measurement reads it (method: module docs).
#[derive(Clone, Debug)]
pub struct PileProfile {
    /// Highest sphere top in each ring and quadrant (+x, +z, −x, −z), m (0: an empty ring);
    /// ring k spans [k, k + 1)·5 mm of radial distance.
    pub tops: Vec<[f64; 4]>,
    /// Each quadrant's fitted line over its rings between 20 % and 80 % of the peak: slope,
    /// intercept (m) and the radial range fitted (m); None with fewer than three rings.
    pub fits: [Option<(f64, f64, f64, f64)>; 4],
    /// Angle in each quadrant, degrees (NaN: too few rings).
    pub quadrants: [f64; 4],
    /// Mean over the quadrants with a fit, degrees.
    pub angle: f64,
    /// Peak height, m.
    pub peak: f64,
}

impl PileProfile {
    /// Radial distance of ring `k`'s centre, m.
    fn ring_centre(k: usize) -> f64 {
        (k as f64 + 0.5) * RING
    }

    /// The profile as CSV: ring centre and the four quadrants' heights, m.
    pub fn csv(&self) -> String {
        let mut csv =
            String::from("ring_centre_m,height_px_m,height_pz_m,height_mx_m,height_mz_m\n");
        for (k, t) in self.tops.iter().enumerate() {
            let _ = writeln!(
                csv,
                "{},{},{},{},{}",
                Self::ring_centre(k),
                t[0],
                t[1],
                t[2],
                t[3]
            );
        }
        csv
    }

    /// The profile as a PNG up to the farthest toe: each quadrant's ring tops and its fitted line,
    /// in mm.
    pub fn plot(&self, path: &Path) -> Result<()> {
        const NAMES: [&str; 4] = ["+x", "+z", "−x", "−z"];
        // The pile up to its farthest toe and two rings on; pods rolled far away would
        // squeeze it into the axis.
        let toe = (0..4)
            .map(|q| {
                self.tops
                    .iter()
                    .position(|t| t[q] == 0.0)
                    .unwrap_or(self.tops.len())
            })
            .max()
            .unwrap_or(0);
        let shown = &self.tops[..(toe + 2).min(self.tops.len())];
        let tops: Vec<Series> = (0..4)
            .map(|q| {
                let points = shown
                    .iter()
                    .enumerate()
                    .map(|(k, t)| (Self::ring_centre(k) * 1e3, t[q] * 1e3))
                    .collect();
                Series::new(format!("{} ring tops", NAMES[q]), points)
            })
            .collect();
        let lines: Vec<Series> = (0..4)
            .filter_map(|q| {
                let (slope, icpt, lo, hi) = self.fits[q]?;
                let at = |r: f64| (r * 1e3, (icpt + slope * r) * 1e3);
                Some(Series::new(
                    format!("{} fit, {:.1}°", NAMES[q], self.quadrants[q]),
                    vec![at(lo), at(hi)],
                ))
            })
            .collect();
        chart(
            path,
            &format!("pile profile, angle of repose {:.2}°", self.angle),
            "distance from the tube axis, mm",
            "height of the pile surface, mm",
            &tops,
            &lines,
        )?;
        Ok(())
    }
}

/// The pile's angle (degrees, mean over quadrants), each quadrant's angle, the peak height and
/// the surface profile as CSV, from sphere centres and radii (method: module docs).
pub fn pile_angle(position: &[Vec3], radius: &[f64]) -> (f64, [f64; 4], f64, String) {
    let p = pile_profile(position, radius);
    (p.angle, p.quadrants, p.peak, p.csv())
}

/// The pile's surface profile, fits and angle from sphere centres and radii (method: module
/// docs).
pub fn pile_profile(position: &[Vec3], radius: &[f64]) -> PileProfile {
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
    let mut quadrants = [f64::NAN; 4];
    let mut fits = [None; 4];
    for q in 0..4 {
        // The pile ends at its toe, the first empty ring: pods that rolled away beyond it
        // are not part of its slope.
        let toe = top.iter().position(|t| t[q] == 0.0).unwrap_or(top.len());
        let pts: Vec<(f64, f64)> = top[..toe]
            .iter()
            .enumerate()
            .map(|(k, t)| (PileProfile::ring_centre(k), t[q]))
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
            let slope = sxy / sxx;
            let (lo, hi) = pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
                (a.min(p.0), b.max(p.0))
            });
            fits[q] = Some((slope, my - slope * mx, lo, hi));
            quadrants[q] = (-slope).atan().to_degrees();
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
    PileProfile {
        tops: top,
        fits,
        quadrants,
        angle,
        peak,
    }
}

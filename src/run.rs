//! Running a prepared scenario to its end, writing the time series and snapshots.

use crate::bonds::BondTally;
use crate::boundary::Surface;
use crate::checkpoint::{self, CheckpointSpec};
use crate::error::{Error, Result};
use crate::guards::{self, GuardSpec};
use crate::io::progress::{Progress, ProgressMode};
use crate::io::series::SeriesWriter;
use crate::io::vtk::{Array, PvdIndex, Snapshot, TriangleSnapshot};
use crate::machine::report::{write_summary, PartsWriter};
use crate::particles::NO_CLUSTER;
use crate::pod::PodFactory;
use crate::scenario::Prepared;
use crate::solver::Simulation;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// Records of the default time series over a run.
const DEFAULT_SERIES_RECORDS: f64 = 1000.0;
/// Snapshots over a run by default.
const DEFAULT_SNAPSHOTS: f64 = 20.0;

/// What a step's extra outputs tell the run loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Go on.
    Continue,
    /// The process is over: write the end records now and stop.
    End,
}

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Steps taken in this invocation.
    pub steps: u64,
    /// Particles at the end.
    pub particles: usize,
    /// Time step, s.
    pub dt: f64,
    /// Wall time, s.
    pub wall_seconds: f64,
    /// Particle-steps per second.
    pub particle_steps_per_second: f64,
    /// Whether the run ended before its last step (its end rule was met).
    pub ended_early: bool,
}

/// Everything a run is, apart from its open files: what a checkpoint holds.
#[derive(Serialize, Deserialize)]
pub struct RunState {
    /// The simulation.
    pub sim: Simulation,
    /// Label of the run (for progress).
    pub label: String,
    /// Steps of the whole run.
    pub total_steps: u64,
    /// Steps between series records.
    pub series_every: u64,
    /// Steps between snapshots (0: none).
    pub snapshot_every: u64,
    /// Checkpoint settings.
    pub checkpoint: CheckpointSpec,
    /// Guard settings.
    pub guards: GuardSpec,
    /// Header of series.csv.
    pub series_header: Vec<String>,
    /// Rows of series.csv written so far.
    pub series_rows: u64,
    /// Snapshots written so far: (time, file).
    pub snapshots: Vec<(f64, String)>,
    /// Rows of parts.csv written so far (runs with a machine).
    #[serde(default)]
    pub parts_rows: u64,
    /// Pods still to be fed, when the run has a pod factory.
    #[serde(default)]
    pub feeder: Option<PodFactory>,
    /// State of the end rule of [`Runner::run_with_state`] (RON text), kept by every
    /// checkpoint so that a resumed run ends where the uninterrupted one would.
    #[serde(default)]
    pub hook_state: Option<String>,
}

/// A run in progress: its state and its writers.
pub struct Runner {
    /// The state (simulation and output bookkeeping).
    pub state: RunState,
    out: PathBuf,
    series: SeriesWriter,
    pvd: PvdIndex,
    parts: Option<PartsWriter>,
    /// Index of the machine's mesh snapshots (`parts.pvd`), beside the particles'.
    parts_pvd: Option<PvdIndex>,
    last_checkpoint: Option<PathBuf>,
    last_checkpoint_at: Instant,
    stop: Option<Arc<AtomicBool>>,
}

/// Steps between records for an interval `every` (s), at least 1; 0 disables.
fn steps_between(every: f64, dt: f64) -> u64 {
    if every <= 0.0 {
        0
    } else {
        ((every / dt).round() as u64).max(1)
    }
}

impl Runner {
    /// Prepares the output directory and the writers of a new run.
    pub fn new(prep: Prepared, out: &Path) -> Result<Self> {
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        let dt = prep.sim.dt;
        let total_steps = (prep.duration / dt).round().max(1.0) as u64;
        let series_every = steps_between(
            prep.output
                .series_every
                .unwrap_or(prep.duration / DEFAULT_SERIES_RECORDS),
            dt,
        )
        .max(1);
        let snapshot_every = steps_between(
            prep.output
                .snapshot_every
                .unwrap_or(prep.duration / DEFAULT_SNAPSHOTS),
            dt,
        );
        let mut header: Vec<String> = [
            "time",
            "kinetic_energy",
            "rotational_energy",
            "pair_contacts",
            "boundary_contacts",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for b in &prep.sim.bodies {
            for c in ["fx", "fy", "fz"] {
                header.push(format!("{}_{c}", b.name));
            }
        }
        header.push("bonds_intact".into());
        header.push("bonds_broken".into());
        let series = SeriesWriter::create(&out.join("series.csv"), &header)?;
        let pvd = PvdIndex::new(&out.join("particles.pvd"));
        let parts = match &prep.sim.machine {
            Some(m) => Some(PartsWriter::create(out, m)?),
            None => None,
        };
        let parts_pvd = prep
            .sim
            .machine
            .as_ref()
            .map(|_| PvdIndex::new(&out.join("parts.pvd")));
        // A fresh run replaces the checkpoints of an earlier one in the same directory.
        for old in checkpoint::list(out)? {
            let _ = std::fs::remove_file(old);
        }
        Ok(Runner {
            state: RunState {
                sim: prep.sim,
                label: prep.label,
                total_steps,
                series_every,
                snapshot_every,
                checkpoint: prep.checkpoint,
                guards: prep.guards,
                series_header: header,
                series_rows: 0,
                snapshots: Vec::new(),
                parts_rows: 0,
                feeder: None,
                hook_state: None,
            },
            out: out.to_path_buf(),
            series,
            pvd,
            parts,
            parts_pvd,
            last_checkpoint: None,
            last_checkpoint_at: Instant::now(),
            stop: None,
        })
    }

    /// Reopens the run in `out` at its newest checkpoint: the series and snapshot index are cut
    /// back to what the checkpoint had written, so nothing is duplicated or missing.
    pub fn resume(out: &Path) -> Result<Self> {
        let (mut state, path): (RunState, PathBuf) = checkpoint::latest(out)?;
        state.sim.restore_schedules();
        let series = SeriesWriter::reopen(
            &out.join("series.csv"),
            &state.series_header,
            state.series_rows,
        )?;
        let pvd = PvdIndex::from_entries(&out.join("particles.pvd"), state.snapshots.clone())?;
        let parts = match &state.sim.machine {
            Some(m) => Some(PartsWriter::reopen(out, m, state.parts_rows)?),
            None => None,
        };
        let parts_pvd = match &state.sim.machine {
            Some(_) => Some(PvdIndex::from_entries(
                &out.join("parts.pvd"),
                state
                    .snapshots
                    .iter()
                    .map(|(t, f)| (*t, f.replacen("particles_", "parts_", 1)))
                    .collect(),
            )?),
            None => None,
        };
        Ok(Runner {
            state,
            out: out.to_path_buf(),
            series,
            pvd,
            parts,
            parts_pvd,
            last_checkpoint: Some(path),
            last_checkpoint_at: Instant::now(),
            stop: None,
        })
    }

    /// Stops the run gracefully (final checkpoint) when `flag` becomes true (SIGINT, SIGTERM).
    pub fn stop_on(&mut self, flag: Arc<AtomicBool>) {
        self.stop = Some(flag);
    }

    /// The simulation.
    pub fn sim(&self) -> &Simulation {
        &self.state.sim
    }

    fn record(&mut self) -> Result<()> {
        // The series file stays open, so a removed output directory would otherwise go
        // unnoticed until the next new file.
        if !self.out.is_dir() {
            return Err(Error::io(
                &self.out,
                std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "the output directory was removed",
                ),
            ));
        }
        self.state.sim.complete_kick();
        let s = &self.state.sim;
        let mut row = vec![
            s.time,
            s.kinetic_energy(),
            s.rotational_energy(),
            s.pair_contacts() as f64,
            s.boundary_contacts() as f64,
        ];
        for l in s.body_loads() {
            row.extend_from_slice(l.force.as_slice());
        }
        row.push(s.bonds.intact() as f64);
        row.push(s.bonds.broken.len() as f64);
        self.series.row(&row)?;
        self.state.series_rows += 1;
        if let (Some(w), Some(m)) = (&mut self.parts, &s.machine) {
            w.row(s.time, m, &s.bodies, s.body_loads())?;
            self.state.parts_rows += 1;
        }
        Ok(())
    }

    fn snapshot(&mut self) -> Result<()> {
        self.state.sim.complete_kick();
        let k = self.state.snapshots.len();
        let name = format!("particles_{k:06}.vtu");
        particle_snapshot(&self.state.sim).write(&self.out.join(&name))?;
        if let Some(pvd) = &mut self.parts_pvd {
            let parts = format!("parts_{k:06}.vtu");
            parts_snapshot(&self.state.sim).write(&self.out.join(&parts))?;
            pvd.push(self.state.sim.time, &parts)?;
        }
        self.state
            .snapshots
            .push((self.state.sim.time, name.clone()));
        self.pvd.push(self.state.sim.time, &name)
    }

    /// Writes a checkpoint now.
    pub fn checkpoint(&mut self) -> Result<PathBuf> {
        self.state.sim.complete_kick();
        self.series.flush()?;
        if let Some(w) = &mut self.parts {
            w.flush()?;
        }
        let path = checkpoint::write(
            &self.out,
            self.state.sim.steps,
            &self.state,
            self.state.checkpoint.keep,
        )?;
        self.last_checkpoint = Some(path.clone());
        self.last_checkpoint_at = Instant::now();
        Ok(path)
    }

    fn checkpoint_due(&self) -> bool {
        let c = &self.state.checkpoint;
        let k = self.state.sim.steps;
        c.every_steps.is_some_and(|n| n > 0 && k.is_multiple_of(n))
            || c.every_minutes
                .is_some_and(|m| self.last_checkpoint_at.elapsed().as_secs_f64() >= 60.0 * m)
    }

    /// Runs to the end (or until a guard trips or a stop is requested).
    pub fn run(&mut self, mode: ProgressMode) -> Result<RunSummary> {
        self.run_with(mode, &mut |_| Ok(Flow::Continue))
    }

    /// Runs like [`Runner::run`], calling `after_step` after every step (extra outputs); a
    /// [`Flow::End`] from it makes that step the last.
    ///
    /// Steps between outputs leave their closing half kick to the next step
    /// ([`Simulation::step_deferred`]); `after_step` sees the positions and loads of the step,
    /// and must call [`Simulation::complete_kick`] before it reads velocities.
    ///
    /// An output or checkpoint that cannot be written (a full disk, a removed directory) stops
    /// the run with an error naming the file, the step and the last good checkpoint, from
    /// which `arachis resume` continues once the cause is fixed.
    pub fn run_with(
        &mut self,
        mode: ProgressMode,
        after_step: &mut dyn FnMut(&mut Simulation) -> Result<Flow>,
    ) -> Result<RunSummary> {
        self.run_with_state(mode, &mut |sim, _| after_step(sim))
    }

    /// Runs like [`Runner::run_with`] for an `after_step` that keeps state of its own in
    /// [`RunState::hook_state`]: every checkpoint saves it and [`Runner::resume`] restores it.
    pub fn run_with_state(
        &mut self,
        mode: ProgressMode,
        after_step: &mut dyn FnMut(&mut Simulation, &mut Option<String>) -> Result<Flow>,
    ) -> Result<RunSummary> {
        match self.run_steps(mode, after_step) {
            Err(Error::Io { path, source }) => Err(self.write_failure(&path, &source)),
            other => other,
        }
    }

    /// The error of a failed write: what failed, where the run stopped, how to continue.
    fn write_failure(&self, path: &Path, source: &std::io::Error) -> Error {
        let s = &self.state.sim;
        let resume = match &self.last_checkpoint {
            Some(c) => format!(
                "the last good checkpoint is {}; continue with `arachis resume {}` once the \
                 output can be written",
                c.display(),
                self.out.display()
            ),
            None => "no checkpoint had been written yet".into(),
        };
        Error::Run(format!(
            "cannot write {}: {source}; the run stopped at step {} (t = {:.6e} s); {resume}",
            path.display(),
            s.steps,
            s.time
        ))
    }

    /// The step loop of [`Runner::run_with`]: steps to the end, writing the outputs when due,
    /// until a guard trips, a stop is requested or `after_step` ends the run.
    fn run_steps(
        &mut self,
        mode: ProgressMode,
        after_step: &mut dyn FnMut(&mut Simulation, &mut Option<String>) -> Result<Flow>,
    ) -> Result<RunSummary> {
        let mut progress = Progress::new(
            mode,
            &self.state.label,
            self.state.total_steps,
            self.state.sim.steps,
        );
        if self.state.sim.steps == 0 {
            self.write_start()?;
        }
        let start_step = self.state.sim.steps;
        let mut ended_early = false;
        while self.state.sim.steps < self.state.total_steps {
            if let Some(trip) = self.advance() {
                let error = self.guard_failure(&trip)?;
                progress.finish();
                return Err(error);
            }
            let flow = after_step(&mut self.state.sim, &mut self.state.hook_state)?;
            let k = self.state.sim.steps;
            ended_early = flow == Flow::End && k < self.state.total_steps;
            let last = k == self.state.total_steps || ended_early;
            self.write_step_outputs(k, last)?;
            if !last && self.stop_requested() {
                let error = self.interruption(k)?;
                progress.finish();
                return Err(error);
            }
            if k.is_multiple_of(64) || last {
                progress.update(k, self.state.sim.particles.len());
            }
            if ended_early {
                break;
            }
        }
        self.write_end()?;
        progress.finish();
        let wall = progress.elapsed();
        let steps = self.state.sim.steps - start_step;
        Ok(RunSummary {
            steps,
            particles: self.state.sim.particles.len(),
            dt: self.state.sim.dt,
            wall_seconds: wall,
            particle_steps_per_second: steps as f64 * self.state.sim.particles.len() as f64
                / wall.max(1e-9),
            ended_early,
        })
    }

    /// The records of step 0: forces of the initial state, the first series record and
    /// snapshot.
    fn write_start(&mut self) -> Result<()> {
        self.state.sim.step_forces_only();
        self.record()?;
        if self.state.snapshot_every > 0 {
            self.snapshot()?;
        }
        Ok(())
    }

    /// Feeds due pods and takes one step; the guard trip at the step's end, if any.
    fn advance(&mut self) -> Option<guards::Trip> {
        if let Some(f) = &mut self.state.feeder {
            f.feed(&mut self.state.sim);
        }
        self.state.sim.step_deferred();
        let trip = guards::check(&self.state.sim, &self.state.guards);
        if trip.is_some() && self.state.sim.kick_pending() {
            // With the kick deferred, the health is that of the step before: judge the
            // step's own end.
            self.state.sim.complete_kick();
            return guards::check(&self.state.sim, &self.state.guards);
        }
        trip
    }

    /// Flushes the series and writes the diagnostic of `trip`; the error that ends the run.
    fn guard_failure(&mut self, trip: &guards::Trip) -> Result<Error> {
        self.series.flush()?;
        let report = guards::write_diagnostic(
            &self.state.sim,
            trip,
            &self.out,
            self.last_checkpoint.as_deref(),
        )?;
        Ok(Error::Run(format!(
            "{} at step {} (t = {:.6e} s); diagnostic in {}",
            trip.reason,
            self.state.sim.steps,
            self.state.sim.time,
            report.display()
        )))
    }

    /// The series record, snapshot and checkpoint due after step `k`; `last` for the run's
    /// last step (always recorded, never checkpointed: the end records follow).
    fn write_step_outputs(&mut self, k: u64, last: bool) -> Result<()> {
        if k.is_multiple_of(self.state.series_every) || last {
            self.record()?;
        }
        if self.state.snapshot_every > 0 && (k.is_multiple_of(self.state.snapshot_every) || last) {
            self.snapshot()?;
        }
        if !last && self.checkpoint_due() {
            self.checkpoint()?;
        }
        Ok(())
    }

    /// Whether a stop was requested ([`Runner::stop_on`]).
    fn stop_requested(&self) -> bool {
        self.stop
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// Checkpoints after step `k` on a stop request; the error that ends the run, saying how
    /// to continue.
    fn interruption(&mut self, k: u64) -> Result<Error> {
        let path = self.checkpoint()?;
        Ok(Error::Interrupted(format!(
            "stopped at step {k} (t = {:.6e} s); checkpoint {}; continue with `arachis resume {}`",
            self.state.sim.time,
            path.display(),
            self.out.display()
        )))
    }

    /// The end records: the series flushed, the bond records and the machine's parts summary.
    fn write_end(&mut self) -> Result<()> {
        self.series.flush()?;
        write_bond_records(&self.state.sim, &self.out)?;
        if let (Some(w), Some(m)) = (&mut self.parts, &self.state.sim.machine) {
            w.flush()?;
            write_summary(&self.out, m, self.state.sim.time)?;
        }
        Ok(())
    }
}

/// Writes `broken_bonds.csv` (every broken bond) and `bonds_by_pair.csv`,
/// `bonds_by_cluster.csv` (formed and broken counts), when the run has bonds.
pub fn write_bond_records(s: &Simulation, out: &Path) -> Result<()> {
    if s.bonds.is_empty() {
        return Ok(());
    }
    let p = &s.particles;
    let name = |m: u16| s.materials[m as usize].name.clone();
    let mut csv = String::from("time,id_i,id_j,x,y,z,mode,material_i,material_j,cluster\n");
    for b in &s.bonds.broken {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{:?},{},{},{}\n",
            b.time,
            b.id_i,
            b.id_j,
            b.position.x,
            b.position.y,
            b.position.z,
            b.mode,
            name(b.materials.0),
            name(b.materials.1),
            cluster_label(b.cluster)
        ));
    }
    let path = out.join("broken_bonds.csv");
    std::fs::write(&path, csv).map_err(|e| Error::io(&path, e))?;

    let pair_of = |i: u32, j: u32| {
        let (a, b) = (p.material[i as usize], p.material[j as usize]);
        (a.min(b), a.max(b))
    };
    let by_pair = BondTally::new(
        s.bonds.list.iter().map(|b| pair_of(b.i, b.j)),
        s.bonds.broken.iter().map(|r| (r.materials, r.mode)),
    );
    let mut csv =
        String::from("material_i,material_j,formed,broken_tension,broken_shear,broken_fraction\n");
    for (k, (f, t, sh)) in &by_pair.counts {
        csv.push_str(&format!(
            "{},{},{f},{t},{sh},{}\n",
            name(k.0),
            name(k.1),
            by_pair.broken_fraction(k)
        ));
    }
    let path = out.join("bonds_by_pair.csv");
    std::fs::write(&path, csv).map_err(|e| Error::io(&path, e))?;

    let by_cluster = BondTally::new(
        s.bonds.list.iter().map(|b| p.cluster[b.i as usize]),
        s.bonds.broken.iter().map(|r| (r.cluster, r.mode)),
    );
    let mut csv = String::from("cluster,formed,broken_tension,broken_shear,broken_fraction\n");
    for (k, (f, t, sh)) in &by_cluster.counts {
        csv.push_str(&format!(
            "{},{f},{t},{sh},{}\n",
            cluster_label(*k),
            by_cluster.broken_fraction(k)
        ));
    }
    let path = out.join("bonds_by_cluster.csv");
    std::fs::write(&path, csv).map_err(|e| Error::io(&path, e))
}

fn cluster_label(c: u32) -> String {
    if c == NO_CLUSTER {
        "none".into()
    } else {
        c.to_string()
    }
}

/// The machine's mesh parts at their current poses as one VTK file (cell data: part index).
pub fn parts_snapshot(sim: &Simulation) -> TriangleSnapshot {
    let mut snap = TriangleSnapshot {
        points: Vec::new(),
        triangles: Vec::new(),
        part: Vec::new(),
    };
    let Some(m) = &sim.machine else {
        return snap;
    };
    for (k, body) in sim.bodies[m.first_body()..m.first_body() + m.len()]
        .iter()
        .enumerate()
    {
        if let Surface::Mesh(mesh) = &body.surface {
            let base = snap.points.len() as u32;
            snap.points
                .extend(mesh.world_vertices().iter().map(|v| [v.x, v.y, v.z]));
            for t in mesh.triangles() {
                snap.triangles.push(t.map(|v| v + base));
                snap.part.push(k as i32);
            }
        }
    }
    snap
}

/// The particles as a VTK snapshot (id, radius, material, cluster, layer, velocity, angular
/// velocity), with the intact bonds as line cells carrying their normal force (N, negative in
/// tension), shear force magnitude (N) and tensile and shear stresses σ, τ (Pa).
pub fn particle_snapshot(s: &Simulation) -> Snapshot<'static> {
    let p = &s.particles;
    let mut intact = s.bonds.by_id();
    intact.retain(|b| b.is_intact());
    let stresses: Vec<(f64, f64)> = intact
        .iter()
        .map(|b| b.load.stresses(s.bonds.section(b)))
        .collect();
    Snapshot {
        points: p.position.iter().map(|x| [x.x, x.y, x.z]).collect(),
        lines: intact.iter().map(|b| [b.i, b.j]).collect(),
        point_data: vec![
            Array::Int("id", p.id.iter().map(|&i| i as i32).collect()),
            Array::Scalar("radius", p.radius.clone()),
            Array::Int("material", p.material.iter().map(|&m| m as i32).collect()),
            Array::Int(
                "cluster",
                p.cluster
                    .iter()
                    .map(|&c| if c == NO_CLUSTER { -1 } else { c as i32 })
                    .collect(),
            ),
            Array::Int("layer", p.layer.iter().map(|&l| l as i32).collect()),
            Array::Vector(
                "velocity",
                p.velocity.iter().map(|v| [v.x, v.y, v.z]).collect(),
            ),
            Array::Vector(
                "angular_velocity",
                p.omega.iter().map(|v| [v.x, v.y, v.z]).collect(),
            ),
        ],
        line_data: vec![
            Array::Scalar(
                "bond_normal_force",
                intact.iter().map(|b| b.load.normal_force).collect(),
            ),
            Array::Scalar(
                "bond_shear_force",
                intact.iter().map(|b| b.load.shear_force.norm()).collect(),
            ),
            Array::Scalar("bond_sigma", stresses.iter().map(|s| s.0).collect()),
            Array::Scalar("bond_tau", stresses.iter().map(|s| s.1).collect()),
        ],
    }
}

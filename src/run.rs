//! Running a prepared scenario to its end, writing the time series and snapshots.

use crate::error::{Error, Result};
use crate::io::progress::{Progress, ProgressMode};
use crate::io::series::SeriesWriter;
use crate::io::vtk::{Array, PvdIndex, Snapshot};
use crate::machine::report::{write_summary, PartsWriter};
use crate::scenario::Prepared;
use crate::solver::Simulation;
use std::path::{Path, PathBuf};

/// Records of the default time series over a run.
const DEFAULT_SERIES_RECORDS: f64 = 1000.0;
/// Snapshots over a run by default.
const DEFAULT_SNAPSHOTS: f64 = 20.0;

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Steps taken.
    pub steps: u64,
    /// Particles at the end.
    pub particles: usize,
    /// Time step, s.
    pub dt: f64,
    /// Wall time, s.
    pub wall_seconds: f64,
    /// Particle-steps per second.
    pub particle_steps_per_second: f64,
}

/// A run in progress: the simulation and its writers.
pub struct Runner {
    /// The simulation.
    pub sim: Simulation,
    out: PathBuf,
    total_steps: u64,
    series_every: u64,
    snapshot_every: u64,
    series: SeriesWriter,
    pvd: PvdIndex,
    parts: Option<PartsWriter>,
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
    /// Prepares the output directory and the writers.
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
        let series = SeriesWriter::create(&out.join("series.csv"), &header)?;
        let pvd = PvdIndex::new(&out.join("particles.pvd"));
        let parts = match &prep.sim.machine {
            Some(m) => Some(PartsWriter::create(out, m)?),
            None => None,
        };
        Ok(Runner {
            sim: prep.sim,
            out: out.to_path_buf(),
            total_steps,
            series_every,
            snapshot_every,
            series,
            pvd,
            parts,
        })
    }

    fn record(&mut self) -> Result<()> {
        let s = &self.sim;
        let mut row = vec![
            s.time,
            s.particles.kinetic_energy(),
            s.particles.rotational_energy(),
            s.pair_contacts() as f64,
            s.boundary_contacts() as f64,
        ];
        for l in s.body_loads() {
            row.extend_from_slice(l.force.as_slice());
        }
        if let (Some(w), Some(m)) = (&mut self.parts, &s.machine) {
            w.row(s.time, m, &s.bodies, s.body_loads())?;
        }
        self.series.row(&row)
    }

    fn snapshot(&mut self) -> Result<()> {
        let name = format!("particles_{:06}.vtu", self.pvd.len());
        particle_snapshot(&self.sim).write(&self.out.join(&name))?;
        self.pvd.push(self.sim.time, &name)
    }

    /// Runs to the end.
    pub fn run(&mut self, mode: ProgressMode, label: &str) -> Result<RunSummary> {
        let mut progress = Progress::new(mode, label, self.total_steps, self.sim.steps);
        if self.sim.steps == 0 {
            self.sim.step_forces_only();
            self.record()?;
            if self.snapshot_every > 0 {
                self.snapshot()?;
            }
        }
        let start_step = self.sim.steps;
        while self.sim.steps < self.total_steps {
            self.sim.step();
            let k = self.sim.steps;
            if k % self.series_every == 0 || k == self.total_steps {
                self.record()?;
            }
            if self.snapshot_every > 0 && (k % self.snapshot_every == 0 || k == self.total_steps) {
                self.snapshot()?;
            }
            if k % 64 == 0 || k == self.total_steps {
                progress.update(k, self.sim.particles.len());
            }
        }
        self.series.flush()?;
        if let (Some(w), Some(m)) = (&mut self.parts, &self.sim.machine) {
            w.flush()?;
            write_summary(&self.out, m, self.sim.time)?;
        }
        progress.finish();
        let wall = progress.elapsed();
        let steps = self.sim.steps - start_step;
        Ok(RunSummary {
            steps,
            particles: self.sim.particles.len(),
            dt: self.sim.dt,
            wall_seconds: wall,
            particle_steps_per_second: steps as f64 * self.sim.particles.len() as f64
                / wall.max(1e-9),
        })
    }
}

/// The particles as a VTK snapshot (id, radius, material, velocity, angular velocity).
pub fn particle_snapshot(s: &Simulation) -> Snapshot<'static> {
    let p = &s.particles;
    Snapshot {
        points: p.position.iter().map(|x| [x.x, x.y, x.z]).collect(),
        lines: Vec::new(),
        point_data: vec![
            Array::Int("id", p.id.iter().map(|&i| i as i32).collect()),
            Array::Scalar("radius", p.radius.clone()),
            Array::Int("material", p.material.iter().map(|&m| m as i32).collect()),
            Array::Vector(
                "velocity",
                p.velocity.iter().map(|v| [v.x, v.y, v.z]).collect(),
            ),
            Array::Vector(
                "angular_velocity",
                p.omega.iter().map(|v| [v.x, v.y, v.z]).collect(),
            ),
        ],
        line_data: Vec::new(),
    }
}

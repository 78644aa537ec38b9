//! Running a prepared scenario to its end, writing the time series and snapshots.

use crate::bonds::BondTally;
use crate::error::{Error, Result};
use crate::io::progress::{Progress, ProgressMode};
use crate::io::series::SeriesWriter;
use crate::io::vtk::{Array, PvdIndex, Snapshot};
use crate::particles::NO_CLUSTER;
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
        header.push("bonds_intact".into());
        header.push("bonds_broken".into());
        let series = SeriesWriter::create(&out.join("series.csv"), &header)?;
        let pvd = PvdIndex::new(&out.join("particles.pvd"));
        Ok(Runner {
            sim: prep.sim,
            out: out.to_path_buf(),
            total_steps,
            series_every,
            snapshot_every,
            series,
            pvd,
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
        row.push(s.bonds.intact() as f64);
        row.push(s.bonds.broken.len() as f64);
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
        write_bond_records(&self.sim, &self.out)?;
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

/// The particles as a VTK snapshot (id, radius, material, cluster, layer, velocity, angular
/// velocity), with the intact bonds as line cells carrying their normal force (N, negative in
/// tension), shear force magnitude (N) and tensile and shear stresses σ, τ (Pa).
pub fn particle_snapshot(s: &Simulation) -> Snapshot<'static> {
    let p = &s.particles;
    let intact: Vec<&crate::bonds::Bond> = s.bonds.list.iter().filter(|b| b.is_intact()).collect();
    let stresses: Vec<(f64, f64)> = intact.iter().map(|b| b.load.stresses(&b.section)).collect();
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

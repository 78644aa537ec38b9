//! Runaway guards: after every step, non-finite values, speeds and overlaps beyond their
//! limits stop the run with a diagnostic beside the last good checkpoint.

use crate::error::{Error, Result};
use crate::field_check::{limit, Checked};
use crate::solver::Simulation;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Limits that stop a run that has gone wrong, checked after every step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuardSpec {
    /// Largest particle speed, m/s.
    #[serde(default = "default_max_speed")]
    pub max_speed: f64,
    /// Largest pair overlap, as a fraction of the smaller radius.
    #[serde(default = "default_max_overlap")]
    pub max_overlap: f64,
}

fn default_max_speed() -> f64 {
    100.0
}

fn default_max_overlap() -> f64 {
    0.5
}

impl GuardSpec {
    /// Checks the limits (positive; `inf` turns a guard off).
    pub fn validate(&self) -> Checked {
        limit("max_speed", self.max_speed)?;
        limit("max_overlap", self.max_overlap)
    }
}

impl Default for GuardSpec {
    fn default() -> Self {
        GuardSpec {
            max_speed: default_max_speed(),
            max_overlap: default_max_overlap(),
        }
    }
}

/// Particles named in a diagnostic at most.
const NAMED: usize = 10;

/// Why a guard tripped, and the particles involved.
#[derive(Clone, Debug, PartialEq)]
pub struct Trip {
    /// One-line reason.
    pub reason: String,
    /// Indices of the offending particles, worst first.
    pub particles: Vec<usize>,
}

/// Checks the last step against the guards.
pub fn check(sim: &Simulation, g: &GuardSpec) -> Option<Trip> {
    let h = sim.health();
    let p = &sim.particles;
    if h.max_speed2.is_nan() {
        let bad: Vec<usize> = (0..p.len())
            .filter(|&i| {
                !(p.position[i]
                    .iter()
                    .chain(p.velocity[i].iter())
                    .chain(p.omega[i].iter()))
                .all(|c| c.is_finite())
            })
            .take(NAMED)
            .collect();
        return Some(Trip {
            reason: "non-finite position or velocity".into(),
            particles: bad,
        });
    }
    if h.max_speed2 > g.max_speed * g.max_speed {
        let mut fast: Vec<usize> = (0..p.len())
            .filter(|&i| p.velocity[i].norm() > g.max_speed)
            .collect();
        fast.sort_by(|&a, &b| p.velocity[b].norm().total_cmp(&p.velocity[a].norm()));
        fast.truncate(NAMED);
        return Some(Trip {
            reason: format!(
                "particle speed {:.3} m/s above the guard's {} m/s",
                h.max_speed2.sqrt(),
                g.max_speed
            ),
            particles: fast,
        });
    }
    if h.max_overlap > g.max_overlap {
        let worst: Vec<usize> = (0..p.len())
            .filter(|&i| {
                sim.contacts_of(i)
                    .iter()
                    .any(|&(j, d)| d > g.max_overlap * p.radius[i].min(p.radius[j]))
            })
            .take(NAMED)
            .collect();
        return Some(Trip {
            reason: format!(
                "overlap of {:.1} % of a radius above the guard's {:.1} %",
                100.0 * h.max_overlap,
                100.0 * g.max_overlap
            ),
            particles: worst,
        });
    }
    None
}

/// Writes `diagnostic.txt` in `out/checkpoints` (beside the last good checkpoint): the step,
/// the reason, each particle named with its state, its contacts and bonds, and a suggested step.
pub fn write_diagnostic(
    sim: &Simulation,
    trip: &Trip,
    out: &Path,
    last_checkpoint: Option<&Path>,
) -> Result<PathBuf> {
    let dir = out.join(crate::checkpoint::DIR);
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let p = &sim.particles;
    let mut t = String::new();
    let _ = writeln!(t, "Arachis run stopped by a guard");
    let _ = writeln!(t, "reason: {}", trip.reason);
    let _ = writeln!(
        t,
        "step: {}  time: {:.9e} s  dt: {:.4e} s",
        sim.steps, sim.time, sim.dt
    );
    let _ = writeln!(
        t,
        "last good checkpoint: {}",
        last_checkpoint.map_or("none (resume impossible; rerun)".into(), |c| c
            .display()
            .to_string())
    );
    let _ = writeln!(
        t,
        "suggested step: {:.4e} s (half the current one); or check the materials, bonds and \
         drives of the particles below",
        0.5 * sim.dt
    );
    for &i in &trip.particles {
        let _ = writeln!(
            t,
            "\nparticle id {} (index {i}): material {}, radius {:.4e} m, cluster {}, position {:?}, velocity {:?}, angular velocity {:?}",
            p.id[i],
            sim.materials[p.material[i] as usize].name,
            p.radius[i],
            p.cluster[i] as i64,
            p.position[i].as_slice(),
            p.velocity[i].as_slice(),
            p.omega[i].as_slice()
        );
        for (j, d) in sim.contacts_of(i) {
            let _ = writeln!(
                t,
                "  contact with id {}: overlap {:.4e} m ({:.1} % of the smaller radius)",
                p.id[j],
                d,
                100.0 * d / p.radius[i].min(p.radius[j])
            );
        }
        for b in sim
            .bonds
            .by_id()
            .into_iter()
            .filter(|b| b.i as usize == i || b.j as usize == i)
        {
            let other = if b.i as usize == i { b.j } else { b.i } as usize;
            let (sigma, tau) = b.load.stresses(sim.bonds.section(b));
            let _ = writeln!(
                t,
                "  bond with id {} ({:?}): σ {:.4e} Pa, τ {:.4e} Pa",
                p.id[other], b.state, sigma, tau
            );
        }
    }
    let path = dir.join("diagnostic.txt");
    std::fs::write(&path, t).map_err(|e| Error::io(&path, e))?;
    Ok(path)
}

//! The outcome over time: how many pods are shelled, partly shelled and unshelled, how many
//! kernels are broken and where the spheres are, every `output.outcome_every` seconds of a
//! sheller run (`outcome.csv`, drawn as `outcome_over_time.png`). It tells a designer how much
//! machine time the pods need, and whether a short run had reached its end state.
//!
//! Rates are over the pods the run feeds (`feed.count`), so the last row's shelling rate is the
//! run's.

use super::config::ShellerConfig;
use super::end_rule::{EndRule, ProcessState};
use super::outcome::{pod_result, pods_present};
use super::run::region;
use crate::error::{Error, Result};
use crate::experiments::release::PodOutcome;
use crate::plot::{line_chart, Series};
use crate::solver::Simulation;
use std::collections::HashMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The file's first columns; one `spheres_<region>` column per region of the machine follows.
const HEADER: &str = "time,pods_in_machine,shelled,partly_shelled,unshelled,shelling_rate,kernels_broken,breakage_rate,shell_bonds_broken,kernel_bonds_broken";

/// Columns before the regions'.
const FIRST_REGION_COLUMN: usize = 10;

/// `outcome.csv` of a run, open for appending.
pub struct Timeline {
    path: PathBuf,
    file: std::fs::File,
    /// Time of the last row, s (−∞ before the first).
    last: f64,
    /// Interval of the rows, s; they fall at whole multiples of it.
    every: f64,
    /// The multiple of `every` the next row is due at.
    next: f64,
    /// (time, shelling rate) of every row so far, s and fraction.
    history: Vec<(f64, f64)>,
    /// The regions counted, in column order.
    regions: Vec<String>,
}

impl Timeline {
    /// Opens `out/outcome.csv` for rows every `every` s (> 0) counting the spheres in each of
    /// `regions`, keeping the rows up to time `t0` (s) of a run being continued from a
    /// checkpoint and dropping later ones (they are recomputed).
    pub fn open(out: &Path, t0: f64, every: f64, regions: Vec<String>) -> Result<Self> {
        let path = out.join("outcome.csv");
        let mut text = String::from(HEADER);
        for r in &regions {
            text.push_str(&format!(",spheres_{r}"));
        }
        text.push('\n');
        let mut last = f64::NEG_INFINITY;
        let mut history = Vec::new();
        if let Ok(old) = std::fs::read_to_string(&path) {
            for line in old.lines().skip(1) {
                let cols: Vec<f64> = line
                    .split(',')
                    .map(|v| v.parse().unwrap_or(f64::NAN))
                    .collect();
                let t = cols.first().copied().unwrap_or(f64::NAN);
                if t <= t0 {
                    text.push_str(line);
                    text.push('\n');
                    last = t;
                    history.push((t, cols.get(5).copied().unwrap_or(f64::NAN)));
                }
            }
        }
        std::fs::write(&path, &text).map_err(|e| Error::io(&path, e))?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| Error::io(&path, e))?;
        Ok(Timeline {
            path,
            file,
            last,
            every,
            next: (t0 / every).floor() + 1.0,
            history,
            regions,
        })
    }

    /// Time of the last row, s (−∞ before the first).
    pub fn last(&self) -> f64 {
        self.last
    }

    /// Whether the step `sim` has just taken reached the next row's time.
    pub fn due(&self, sim: &Simulation) -> bool {
        sim.time + 0.5 * sim.dt >= self.next * self.every
    }

    /// (time, shelling rate) of the rows so far.
    pub fn history(&self) -> &[(f64, f64)] {
        &self.history
    }

    /// Appends the outcome of the pods in the machine now and returns it as the end rule reads
    /// it (`rule` names the chamber and inlet regions); the next row falls due at the
    /// following multiple of the interval.
    pub fn record(
        &mut self,
        c: &ShellerConfig,
        sim: &Simulation,
        rule: &EndRule,
    ) -> Result<ProcessState> {
        self.last = sim.time;
        self.next = ((sim.time + 0.5 * sim.dt) / self.every).floor() + 1.0;
        let p = &sim.particles;
        let results: Vec<_> = pods_present(sim)
            .into_iter()
            .map(|pod| pod_result(sim, pod, |_| String::new()))
            .collect();
        let count = |o: PodOutcome| results.iter().filter(|r| r.outcome == o).count();
        let fed = c.feed.count.max(results.len());
        let shelled = count(PodOutcome::Shelled);
        let broken: usize = results.iter().map(|r| r.kernels_broken).sum();
        // Kernels of the pods still to come are counted at the mean of those fed so far.
        let kernels: usize = results.iter().map(|r| r.kernels).sum();
        let kernels_fed = kernels as f64 * fed as f64 / results.len().max(1) as f64;
        let mut by_region: HashMap<String, usize> = HashMap::new();
        for x in &p.position {
            *by_region.entry(region(c, x)).or_default() += 1;
        }
        let of = |names: &[String]| -> usize {
            names
                .iter()
                .map(|n| by_region.get(n).copied().unwrap_or(0))
                .sum()
        };
        let mut row = format!(
            "{},{},{},{},{},{},{},{},{},{}",
            sim.time,
            results.len(),
            shelled,
            count(PodOutcome::PartlyShelled),
            count(PodOutcome::Unshelled),
            shelled as f64 / fed as f64,
            broken,
            broken as f64 / kernels_fed.max(1.0),
            results.iter().map(|r| r.shell_bonds_broken).sum::<usize>(),
            results.iter().map(|r| r.kernel_bonds_broken).sum::<usize>(),
        );
        for r in &self.regions {
            row.push_str(&format!(",{}", of(std::slice::from_ref(r))));
        }
        row.push('\n');
        self.file
            .write_all(row.as_bytes())
            .map_err(|e| Error::io(&self.path, e))?;
        let rate = shelled as f64 / fed as f64;
        let spheres = p.len().max(1) as f64;
        let state = ProcessState {
            time: sim.time,
            shelling_rate: rate,
            all_fed: results.len() >= c.feed.count,
            in_chamber: of(&rule.chamber) as f64 / spheres,
            in_inlet: of(&rule.inlet) as f64 / spheres,
        };
        self.history.push((sim.time, rate));
        Ok(state)
    }

    /// Draws `outcome_over_time.png` beside the CSV: shelling and breakage rates and the
    /// share of spheres in the drum chamber, the hopper and below the concave, in %. Nothing
    /// (None) for a file of fewer than two rows.
    pub fn plot(&self) -> Result<Option<PathBuf>> {
        let text = std::fs::read_to_string(&self.path).map_err(|e| Error::io(&self.path, e))?;
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|v| v.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        let pick =
            |k: usize| -> Vec<(f64, f64)> { rows.iter().map(|r| (r[0], 100.0 * r[k])).collect() };
        let k0 = FIRST_REGION_COLUMN;
        let share = |k: usize| -> Vec<(f64, f64)> {
            rows.iter()
                .map(|r| {
                    let all: f64 = r[k0..].iter().sum();
                    (r[0], 100.0 * r[k] / all.max(1.0))
                })
                .collect()
        };
        let png = self.path.with_file_name("outcome_over_time.png");
        let mut series = vec![
            Series::new("shelling rate (of pods fed)", pick(5)),
            Series::new("kernel breakage rate", pick(7)),
        ];
        for (k, r) in self.regions.iter().enumerate() {
            series.push(Series::new(format!("spheres in {r}"), share(k0 + k)));
        }
        line_chart(
            &png,
            "Pods over time: shelling and breakage rates, where the spheres are",
            "time (s)",
            "%",
            &series,
        )?;
        Ok(Some(png))
    }
}

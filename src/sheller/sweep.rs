//! Rotor-speed sweeps: every (drum speed, seed) pair is a full sheller run in its own
//! directory; points run several at once, a finished point is kept on disk and never run
//! again (unless what it would compute changed), any one point can run alone as its own
//! process (`--point K`, for a cluster scheduler), and a collect step merges whatever points
//! exist into a table (mean ± sample standard deviation over seeds) and PNG plots.

use super::run::{can_resume, resume_sheller, run_sheller};
use super::speed_trend::{SpeedTrend, TrendVerdict};
use crate::error::{Error, InputError, Result};
use crate::experiments::study::point_signature;
use crate::field_check::{at_least_one, not_empty, positive, FieldError, Nested};
use crate::io::document::{self, Document, Override};
use crate::io::point_store::{self, PointLock, StoredPoint};
use crate::io::progress::ProgressMode;
use crate::plot::{chart, Series};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Drum speeds from `from` to `to` (inclusive) in steps of `step`, rpm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RpmRange {
    /// First speed, rpm.
    pub from: f64,
    /// Last speed, rpm (included when the steps land on it).
    pub to: f64,
    /// Step, rpm.
    pub step: f64,
}

/// A sweep file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Sweep")]
pub struct SweepSpec {
    /// The sheller file each point runs, relative to this file.
    pub sheller: String,
    /// Drum speeds, rpm (or `range`).
    #[serde(default)]
    pub rpm: Vec<f64>,
    /// Drum speeds as a range (added to `rpm`).
    #[serde(default)]
    pub range: Option<RpmRange>,
    /// Feed seeds; each speed runs once per seed (at least 3 for a mean ± std).
    #[serde(default = "three_seeds")]
    pub seeds: Vec<u64>,
    /// Extra overrides of the sheller file for every point (`"duration=0.4"`).
    #[serde(default)]
    pub set: Vec<String>,
    /// Points run at once.
    #[serde(default = "two")]
    pub concurrent: usize,
}

fn three_seeds() -> Vec<u64> {
    vec![1, 2, 3]
}

fn two() -> usize {
    2
}

/// One point of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// Index.
    pub index: usize,
    /// Rated drum speed, rpm.
    pub rpm: f64,
    /// Feed seed.
    pub seed: u64,
}

/// The outcome of one point, as stored in its `result.ron`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    /// Rated drum speed, rpm.
    pub rpm: f64,
    /// Feed seed.
    pub seed: u64,
    /// Pods fed.
    pub fed: usize,
    /// Shelled / fed.
    pub shelling_rate: f64,
    /// Broken kernels / kernels fed.
    pub breakage_rate: f64,
    /// Broken shell–shell bonds per pod fed (damage short of shelling); results written
    /// before this field existed are read back from the point's `pods.csv`.
    #[serde(default)]
    pub shell_bonds_broken_per_pod: Option<f64>,
    /// Mean drum power to the pods, W.
    pub drum_power: f64,
    /// Mean drum speed, rpm.
    pub drum_rpm_mean: f64,
    /// Wall time, s (of the last stretch when the point was resumed from a checkpoint).
    pub wall_seconds: f64,
    /// Fingerprint of the inputs (a result with another fingerprint is stale).
    pub signature: String,
}

impl RpmRange {
    /// The speeds from `from` to `to` in steps of `step`, rpm; paths are relative to the range.
    pub fn speeds(&self) -> std::result::Result<Vec<f64>, FieldError> {
        positive("step", self.step)?;
        if !(self.from.is_finite() && self.to.is_finite()) || self.to < self.from {
            // About the range as a whole: the caller's prefix is the field.
            return Err(FieldError::new(
                "",
                format!(
                    "empty sweep range: from {} to {} rpm holds no speed",
                    self.from, self.to
                ),
            ));
        }
        let n = ((self.to - self.from) / self.step + 1e-9).floor() as usize;
        Ok((0..=n).map(|k| self.from + k as f64 * self.step).collect())
    }
}

impl SweepSpec {
    /// The drum speeds of the sweep (`rpm`, then the `range`), checked with the seeds and the
    /// concurrency; paths are from the file's root.
    pub fn speeds(&self) -> std::result::Result<Vec<f64>, FieldError> {
        let mut rpm = self.rpm.clone();
        if let Some(r) = &self.range {
            rpm.extend(r.speeds().under("range")?);
        }
        if rpm.is_empty() {
            return Err(FieldError::new(
                "rpm",
                "empty sweep: give drum speeds in `rpm` or a `range`",
            ));
        }
        for r in &rpm {
            positive("rpm", *r).map_err(|e| e.context("drum speeds"))?;
        }
        not_empty("seeds", &self.seeds, "seed")?;
        at_least_one("concurrent", self.concurrent as u64)?;
        Ok(rpm)
    }
}

impl StoredPoint for SweepResult {
    fn signature(&self) -> &str {
        &self.signature
    }
}

/// A loaded sweep: its spec, points and the place of its files.
pub struct Sweep {
    /// The spec.
    pub spec: SweepSpec,
    /// The sheller file.
    pub sheller: PathBuf,
    /// Overrides shared by every point.
    pub shared: Vec<Override>,
    /// The points, speed-major.
    pub points: Vec<SweepPoint>,
    fingerprint_text: String,
}

impl Sweep {
    /// Loads and checks a sweep file.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<Self> {
        let (spec, doc): (SweepSpec, Document) = document::load(path, overrides, &[])?;
        let rpm = doc.check(spec.speeds())?;
        let sheller = doc.dir().join(&spec.sheller);
        if !sheller.exists() {
            return Err(InputError::field(
                &doc.path,
                doc.index.line("sheller"),
                "sheller",
                format!("no such file {}", sheller.display()),
            )
            .into());
        }
        let shared = spec
            .set
            .iter()
            .map(|s| {
                Override::parse(s).map_err(|m| Error::Input(doc.error("set", format!("{s}: {m}"))))
            })
            .collect::<Result<Vec<_>>>()?;
        let points = rpm
            .iter()
            .flat_map(|&r| spec.seeds.iter().map(move |&s| (r, s)))
            .enumerate()
            .map(|(index, (rpm, seed))| SweepPoint { index, rpm, seed })
            .collect();
        let fingerprint_text = fingerprint_inputs(&sheller)?;
        Ok(Sweep {
            spec,
            sheller,
            shared,
            points,
            fingerprint_text,
        })
    }

    /// The overrides of point `k`.
    pub fn point_overrides(&self, k: usize) -> Vec<Override> {
        let p = &self.points[k];
        let mut ov = self.shared.clone();
        ov.push(Override {
            path: "drum_rpm".into(),
            value: format!("Some({:e})", p.rpm),
        });
        ov.push(Override {
            path: "feed.seed".into(),
            value: p.seed.to_string(),
        });
        ov
    }

    fn signature(&self, k: usize) -> String {
        point_signature(&self.fingerprint_text, &self.point_overrides(k))
    }

    /// Directory of point `k`.
    pub fn point_dir(&self, out: &Path, k: usize) -> PathBuf {
        let p = &self.points[k];
        out.join("points")
            .join(format!("{k:03}_rpm{}_seed{}", p.rpm, p.seed))
    }

    /// The stored result of point `k`, if it is current.
    pub fn stored(&self, out: &Path, k: usize) -> Option<SweepResult> {
        let dir = self.point_dir(out, k);
        let mut r: SweepResult = point_store::read(&dir, &self.signature(k))?;
        if r.shell_bonds_broken_per_pod.is_none() {
            r.shell_bonds_broken_per_pod = shell_damage(&dir.join("pods.csv"));
        }
        Some(r)
    }

    /// Runs point `k` alone (its inner loops use the current thread pool) and stores it; a
    /// point already stored and current is returned as it is, not run again.
    pub fn run_point(&self, out: &Path, k: usize, mode: ProgressMode) -> Result<SweepResult> {
        if k >= self.points.len() {
            return Err(Error::Input(InputError::file(
                &PathBuf::from(format!("--point {k}")),
                format!(
                    "the sweep has {} points (0 to {})",
                    self.points.len(),
                    self.points.len() - 1
                ),
            )));
        }
        let dir = self.point_dir(out, k);
        // One process per point: a second one given the same point (a scheduler's retry, a
        // user's second terminal) is refused instead of writing into the same directory.
        let _lock = PointLock::acquire(&dir, &format!("point {k}"))?;
        if let Some(r) = self.stored(out, k) {
            return Ok(r);
        }
        let start = std::time::Instant::now();
        // A point stopped part-way (a killed job, a reboot) continues from its checkpoint.
        let overrides = self.point_overrides(k);
        let result = if can_resume(&dir, &self.sheller, &overrides) {
            resume_sheller(&dir, mode, None)
        } else {
            run_sheller(&self.sheller, &overrides, &dir, mode, None)
        };
        let (_, report) = match result {
            Ok(r) => r,
            Err(e) => {
                point_store::write_error(&dir, &e.to_string());
                return Err(e);
            }
        };
        let p = &self.points[k];
        let r = SweepResult {
            rpm: p.rpm,
            seed: p.seed,
            fed: report.fed,
            shelling_rate: report.shelling_rate,
            breakage_rate: report.breakage_rate,
            shell_bonds_broken_per_pod: Some(
                report
                    .pods
                    .iter()
                    .map(|p| p.shell_bonds_broken as f64)
                    .sum::<f64>()
                    / report.fed.max(1) as f64,
            ),
            drum_power: report.drum_power,
            drum_rpm_mean: report.drum_rpm,
            wall_seconds: start.elapsed().as_secs_f64(),
            signature: self.signature(k),
        };
        point_store::write(&dir, &r)?;
        Ok(r)
    }

    /// Runs every point not yet stored, `concurrent` at a time; a failing point is reported
    /// and the others go on. Returns the failures (point, message).
    pub fn run_missing(&self, out: &Path, quiet: bool) -> Result<Vec<(usize, String)>> {
        let todo: Vec<usize> = (0..self.points.len())
            .filter(|&k| self.stored(out, k).is_none())
            .collect();
        let total = self.points.len();
        let bar = point_store::points_bar("sweep", total, total - todo.len(), quiet);
        point_store::run_concurrently(&todo, self.spec.concurrent, &bar, |k| {
            self.run_point(out, k, ProgressMode::Lines)
                .err()
                .map(|e| e.to_string())
        })
    }

    /// Merges the stored points into `sweep.csv`, `sweep.md` and PNG plots; returns the
    /// table text and the files.
    pub fn collect(&self, out: &Path) -> Result<(String, Vec<PathBuf>)> {
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        let results: Vec<Option<SweepResult>> = (0..self.points.len())
            .map(|k| self.stored(out, k))
            .collect();
        let mut speeds: Vec<f64> = self.points.iter().map(|p| p.rpm).collect();
        speeds.dedup();
        let rows: Vec<SpeedRow> = speeds.iter().map(|&s| SpeedRow::new(s, &results)).collect();
        let missing: Vec<usize> = (0..self.points.len())
            .filter(|&k| results[k].is_none())
            .collect();
        let csv = sweep_csv(&results);
        let md = sweep_md(&rows, &missing);
        let mut files = Vec::new();
        for (name, text) in [("sweep.csv", &csv), ("sweep.md", &md)] {
            let p = out.join(name);
            std::fs::write(&p, text).map_err(|e| Error::io(&p, e))?;
            files.push(p);
        }
        let have: Vec<&SpeedRow> = rows.iter().filter(|r| !r.points.is_empty()).collect();
        if !have.is_empty() {
            files.extend(sweep_charts(&have, out)?);
        }
        Ok((md, files))
    }
}

/// The points of one drum speed and the mean ± std of their shelling rate (%), kernel
/// breakage rate (%), drum power (W) and broken shell bonds per pod, in that order.
struct SpeedRow<'a> {
    /// Drum speed, rpm.
    rpm: f64,
    points: Vec<&'a SweepResult>,
    stats: [(f64, f64); 4],
}

impl<'a> SpeedRow<'a> {
    /// The row of speed `rpm` among the stored `results`.
    fn new(rpm: f64, results: &'a [Option<SweepResult>]) -> Self {
        let points: Vec<&SweepResult> = results.iter().flatten().filter(|r| r.rpm == rpm).collect();
        let stat = |f: &dyn Fn(&SweepResult) -> f64| {
            mean_std(&points.iter().map(|r| f(r)).collect::<Vec<_>>())
        };
        let stats = [
            stat(&|r| 100.0 * r.shelling_rate),
            stat(&|r| 100.0 * r.breakage_rate),
            stat(&|r| r.drum_power),
            stat(&|r| r.shell_bonds_broken_per_pod.unwrap_or(f64::NAN)),
        ];
        SpeedRow { rpm, points, stats }
    }
}

/// `sweep.csv`: one row per stored point.
fn sweep_csv(results: &[Option<SweepResult>]) -> String {
    let mut csv = String::from("rpm,seed,fed,shelling_rate,breakage_rate,shell_bonds_broken_per_pod,drum_power_W,drum_rpm_mean,wall_seconds\n");
    for r in results.iter().flatten() {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{}",
            r.rpm,
            r.seed,
            r.fed,
            r.shelling_rate,
            r.breakage_rate,
            r.shell_bonds_broken_per_pod.unwrap_or(f64::NAN),
            r.drum_power,
            r.drum_rpm_mean,
            r.wall_seconds
        );
    }
    csv
}

/// `sweep.md`: one table row per speed, then the `missing` points, if any.
fn sweep_md(rows: &[SpeedRow], missing: &[usize]) -> String {
    let mut md = String::from(
        "| drum rpm | seeds | shelling rate (%) | kernel breakage (%) | broken shell bonds per pod | drum power to pods (W) |\n|---|---|---|---|---|---|\n",
    );
    for row in rows {
        let [sh, bk, pw, dm] = row.stats;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            row.rpm,
            row.points.len(),
            fmt_ms(sh),
            fmt_ms(bk),
            fmt_ms(dm),
            fmt_ms(pw)
        );
    }
    let by_speed = |a: &&SpeedRow, b: &&SpeedRow| a.rpm.total_cmp(&b.rpm);
    if let (Some(lo), Some(hi)) = (rows.iter().min_by(by_speed), rows.iter().max_by(by_speed)) {
        if lo.rpm != hi.rpm {
            trend_md(&mut md, lo, hi);
        }
    }
    if !missing.is_empty() {
        let _ = writeln!(md, "\nmissing points (not run or failed): {missing:?}");
    }
    md
}

/// The change of each response from the lowest speed `lo` to the highest `hi`, against twice
/// its standard error (a line saying why not when either speed has fewer than two seeds).
fn trend_md(md: &mut String, lo: &SpeedRow, hi: &SpeedRow) {
    let _ = writeln!(
        md,
        "\nFrom {} to {} rpm: the change of the mean against twice its standard error \
         (Welch, each speed's own seed scatter).\n",
        lo.rpm, hi.rpm
    );
    let names = [
        "shelling rate (%)",
        "kernel breakage (%)",
        "drum power to pods (W)",
        "broken shell bonds per pod",
    ];
    let mut rows = String::new();
    for (k, name) in names.iter().enumerate() {
        let at = |r: &SpeedRow| (r.stats[k].0, r.stats[k].1, r.points.len());
        let Some(t) = SpeedTrend::between(at(lo), at(hi)) else {
            continue;
        };
        let verdict = match t.verdict() {
            TrendVerdict::Beyond => "beyond 2 SE",
            TrendVerdict::Within => "within 2 SE",
            TrendVerdict::NoChange => "no change (every seed the same)",
        };
        let _ = writeln!(
            rows,
            "| {name} | {:+.1} | {:.1} | {:.1} | {verdict} |",
            t.change,
            t.std_error,
            t.ratio()
        );
    }
    if rows.is_empty() {
        let _ = writeln!(
            md,
            "Not yet: each of the two speeds needs at least two stored seeds ({} and {} now).",
            lo.points.len(),
            hi.points.len()
        );
    } else {
        md.push_str("| response | change | standard error | \\|change\\| / SE | verdict |\n|---|---|---|---|---|\n");
        md.push_str(&rows);
    }
}

/// The sweep's plots against drum speed, points per seed and lines through the means:
/// rates, drum power, shell damage. `have` are the speeds with points.
fn sweep_charts(have: &[&SpeedRow], out: &Path) -> Result<Vec<PathBuf>> {
    let mean = |pick: usize| -> Vec<(f64, f64)> {
        have.iter().map(|r| (r.rpm, r.stats[pick].0)).collect()
    };
    let each = |f: &dyn Fn(&SweepResult) -> f64| -> Vec<(f64, f64)> {
        have.iter()
            .flat_map(|r| r.points.iter().map(|x| (r.rpm, f(x))))
            .collect()
    };
    let mut files = Vec::new();
    let png = out.join("sweep_rates.png");
    chart(
        &png,
        "Shelling and kernel breakage against drum speed (points: seeds; lines: means)",
        "drum speed (rpm)",
        "%",
        &[
            Series::new("shelling, each seed", each(&|r| 100.0 * r.shelling_rate)),
            Series::new("breakage, each seed", each(&|r| 100.0 * r.breakage_rate)),
        ],
        &[
            Series::new("shelling rate (mean)", mean(0)),
            Series::new("kernel breakage rate (mean)", mean(1)),
        ],
    )?;
    files.push(png);
    let png = out.join("sweep_power.png");
    chart(
        &png,
        "Drum power to the pods against drum speed",
        "drum speed (rpm)",
        "W",
        &[Series::new("each seed", each(&|r| r.drum_power))],
        &[Series::new("mean", mean(2))],
    )?;
    files.push(png);
    let png = out.join("sweep_shell_damage.png");
    chart(
        &png,
        "Broken shell bonds per pod against drum speed",
        "drum speed (rpm)",
        "broken shell bonds per pod",
        &[Series::new(
            "each seed",
            each(&|r| r.shell_bonds_broken_per_pod.unwrap_or(f64::NAN)),
        )],
        &[Series::new("mean", mean(3))],
    )?;
    files.push(png);
    Ok(files)
}

/// Broken shell bonds per pod from a point's `pods.csv` (column `shell_bonds_broken`).
fn shell_damage(pods_csv: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(pods_csv).ok()?;
    let mut lines = text.lines();
    let col = lines
        .next()?
        .split(',')
        .position(|h| h == "shell_bonds_broken")?;
    let v: Vec<f64> = lines
        .filter_map(|l| l.split(',').nth(col)?.parse().ok())
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Mean and sample standard deviation (the deviation NaN for one value; both NaN for none).
fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    // One sample has no spread to estimate: NaN, which the table prints as "one seed".
    let s = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    (m, s)
}

fn fmt_ms((m, s): (f64, f64)) -> String {
    if m.is_nan() {
        "—".into()
    } else if s.is_nan() {
        format!("{m:.1} (one seed)")
    } else {
        format!("{m:.1} ± {s:.1}")
    }
}

/// The text that decides what a point computes: the sheller file and the files it names.
fn fingerprint_inputs(sheller: &Path) -> Result<String> {
    let mut text = std::fs::read_to_string(sheller).map_err(|e| Error::io(sheller, e))?;
    if let Ok((c, d)) = super::config::ShellerConfig::load(sheller, &[]) {
        for f in [&c.materials, &c.machine] {
            let p = d.dir().join(f);
            if let Ok(t) = std::fs::read_to_string(&p) {
                text.push_str(&t);
            }
        }
    }
    Ok(text)
}

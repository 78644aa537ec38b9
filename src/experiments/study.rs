//! Designed-experiment studies that drive real simulations (`arachis doe run STUDY.ron`):
//! factors (override paths into an experiment file, with low and high levels), a design, and
//! the response of each point — the critical load of the compression test. Points run several
//! at once; each finished point is written to disk at once (atomically), so a rerun continues
//! where a study stopped and retries only the failed and missing points. Then the analysis
//! and the report (Markdown, CSV, PNG). [`run_study_with`] measures the points with another
//! [`PodResponse`] (a known function in tests).

use super::compression_config::CompressionConfig;
use super::response::{CompressionTest, PodResponse};
use crate::doe::{
    analyze_factors, box_behnken, fractional_factorial, full_factorial, plackett_burman, report,
    Analysis, Dataset, Design, Factor, Goal, Levels, ModelKind,
};
use crate::error::{Error, InputError, Result};
use crate::field_check::{
    at_least_one, finite, not_empty, positive, within, Checked, FieldError, Interval, Nested,
};
use crate::io::document::{self, Document, Override};
use crate::io::point_store::{self, StoredPoint};
use crate::io::ron_paths::resolve_names;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One factor of a study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFactor {
    /// Name in the tables and equations (e.g. "A1").
    pub name: String,
    /// Override path into the experiment file (e.g.
    /// `materials.interactions[shell,shell].bond.normal_stiffness`); several paths move
    /// together when separated by `+` (e.g. critical normal and shear stress as one factor).
    pub path: String,
    /// Real value at coded −1.
    pub low: f64,
    /// Real value at coded +1.
    pub high: f64,
    /// Levels on a log scale: the factor's axis (and its coded units, tables and equations)
    /// is log10 of the value, for parameters that span decades.
    #[serde(default)]
    pub log: bool,
}

impl StudyFactor {
    /// The factor's axis value for a parameter value.
    pub fn axis(&self, value: f64) -> f64 {
        if self.log {
            value.log10()
        } else {
            value
        }
    }

    /// The parameter value for an axis value.
    pub fn value(&self, axis: f64) -> f64 {
        if self.log {
            10f64.powf(axis)
        } else {
            axis
        }
    }

    /// Checks the levels (finite and different, positive on a log scale) and the path.
    fn validate(&self) -> Checked {
        if self.log {
            positive("low", self.low)
                .and_then(|()| positive("high", self.high))
                .map_err(|e| e.context("a log factor needs positive levels"))?;
        }
        finite("low", self.low)?;
        finite("high", self.high)?;
        if self.high == self.low {
            return Err(FieldError::new(
                "high",
                format!("must differ from low ({})", self.low),
            ));
        }
        if self.path.split('+').any(|p| p.trim().is_empty()) {
            return Err(FieldError::new("path", "empty path"));
        }
        Ok(())
    }
}

/// The design of a study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum StudyDesign {
    /// Plackett–Burman screening with this many runs (8, 12, 16, 20).
    PlackettBurman {
        /// Runs.
        runs: usize,
    },
    /// Two-level full factorial.
    FullFactorial,
    /// Two-level fractional factorial from generators such as "D=ABC".
    Fractional {
        /// Generators.
        generators: Vec<String>,
    },
    /// Box–Behnken response surface with centre points.
    BoxBehnken {
        /// Centre points.
        centre_points: usize,
    },
    /// Explicit points in coded units (e.g. a steepest-ascent path).
    Points(Vec<Vec<f64>>),
}

/// A study file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename = "Study")]
pub struct Study {
    /// Experiment file (a compression test), relative to the study file.
    pub experiment: String,
    /// Overrides applied to every point (`path=value`).
    #[serde(default)]
    pub set: Vec<String>,
    /// The factors.
    pub factors: Vec<StudyFactor>,
    /// The design.
    pub design: StudyDesign,
    /// Model fitted to the results: "linear", "interaction", "quadratic", or "none" (just
    /// the data table, e.g. for a steepest-ascent path).
    pub model: String,
    /// Factors in the model (default: all).
    #[serde(default)]
    pub model_factors: Vec<String>,
    /// Target response for the optimisation (the physical critical load, N).
    #[serde(default)]
    pub target: Option<f64>,
    /// Points simulated at once.
    #[serde(default = "two")]
    pub concurrent: usize,
    /// Path of a seed in the experiment that each point sets to its own value (point index
    /// + 1), so that repeated points (centre points) are replicates with their own pod.
    #[serde(default)]
    pub vary_seed: Option<String>,
    /// Lattice orientations per point (default 1: the pod as the experiment gives it). With
    /// more, each point runs the compression once for each of the uniformly random
    /// orientations 0, 1, … of the shell's lattice ([`super::resolution::lattice_rotation`])
    /// and its response is their mean: a machine meets its pods in every orientation.
    #[serde(default = "one")]
    pub orientations: usize,
}

fn one() -> usize {
    1
}

fn two() -> usize {
    2
}

/// The outcome of one point, as stored on disk.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// Coded levels.
    pub coded: Vec<f64>,
    /// Real levels.
    pub real: Vec<f64>,
    /// Response: the critical load, N, or the highest force when the curve shows no sharp
    /// drop within the test (`sharp_drop` false).
    pub response: f64,
    /// Whether the shell failed with a sharp drop within the test (with several
    /// orientations: in every one).
    pub sharp_drop: bool,
    /// The response of each lattice orientation, N (empty for a single one).
    #[serde(default)]
    pub orientation_responses: Vec<f64>,
    /// Wall time, s.
    pub wall_seconds: f64,
    /// Fingerprint of what the point ran (experiment file and overrides); a stored result
    /// with another fingerprint is stale and is run again.
    pub signature: String,
}

/// FNV-1a, 64 bits: a stable fingerprint (not for security).
fn fingerprint(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in p.bytes().chain(std::iter::once(0)) {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// The fingerprint of a point: the experiment's text and its overrides (also the sweep's).
pub(crate) fn point_signature(experiment_text: &str, ov: &[Override]) -> String {
    let texts: Vec<String> = ov.iter().map(|o| o.to_string()).collect();
    let mut parts: Vec<&str> = vec![experiment_text];
    parts.extend(texts.iter().map(|s| s.as_str()));
    fingerprint(&parts)
}

/// What a study run reports.
pub struct StudyOutcome {
    /// Results by point (None: failed).
    pub points: Vec<Option<PointResult>>,
    /// Failures: (point, message).
    pub failures: Vec<(usize, String)>,
    /// The analysis, when every point succeeded.
    pub analysis: Option<Analysis>,
    /// Files of the report.
    pub files: Vec<PathBuf>,
}

impl Study {
    /// Writes the study as a study file at `path` (its directory created), to be run from it
    /// and kept beside its outputs.
    pub fn write(&self, path: &Path) -> Result<()> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        let text = ron::ser::to_string_pretty(self, Default::default())
            .map_err(|e| Error::Run(format!("cannot encode the study {}: {e}", path.display())))?;
        std::fs::write(path, text).map_err(|e| Error::io(path, e))
    }

    /// Loads a study file.
    pub fn load(path: &Path, overrides: &[Override]) -> Result<(Self, Document)> {
        let (s, doc): (Study, Document) = document::load(path, overrides, &[])?;
        s.validate(&doc)?;
        Ok((s, doc))
    }

    /// Checks the factors, the model, the overrides and the counts.
    fn validate(&self, doc: &Document) -> Result<()> {
        Ok(doc.check(self.check())?)
    }

    /// [`Self::validate`] with paths from the file's root.
    fn check(&self) -> Checked {
        not_empty("factors", &self.factors, "factor")?;
        for (k, f) in self.factors.iter().enumerate() {
            f.validate().under(format_args!("factors.{k}"))?;
        }
        if self.model != "none" {
            self.model
                .parse::<ModelKind>()
                .map_err(|m| FieldError::new("model", m))?;
        }
        for s in &self.set {
            Override::parse(s).map_err(|m| FieldError::new("set", m))?;
        }
        within(
            "orientations",
            self.orientations as f64,
            Interval::Closed(1.0, 64.0),
        )?;
        at_least_one("concurrent", self.concurrent as u64)
    }

    /// The design in coded units.
    pub fn design(&self, doc: &Document) -> Result<Design> {
        let k = self.factors.len();
        let d = match &self.design {
            StudyDesign::PlackettBurman { runs } => plackett_burman(*runs, k),
            StudyDesign::FullFactorial => full_factorial(k),
            StudyDesign::Fractional { generators } => {
                let g: Vec<&str> = generators.iter().map(|s| s.as_str()).collect();
                fractional_factorial(k, &g)
            }
            StudyDesign::BoxBehnken { centre_points } => box_behnken(k, *centre_points),
            StudyDesign::Points(p) => {
                if p.iter().any(|r| r.len() != k) {
                    return Err(doc
                        .error("design", format!("every point needs {k} coded levels"))
                        .into());
                }
                Ok(Design { runs: p.clone() })
            }
        };
        d.map_err(|e| Error::Input(doc.error("design", e.to_string())))
    }

    /// The factors on their axes (log10 for log factors).
    pub fn doe_factors(&self) -> Vec<Factor> {
        self.factors
            .iter()
            .map(|f| Factor::new(&f.name, f.axis(f.low), f.axis(f.high)).expect("validated"))
            .collect()
    }
}

/// The overrides of point `k` at axis levels `real`: the study's `set`, the point's seed,
/// then each factor's path(s) at its value.
pub fn point_overrides(study: &Study, k: usize, real: &[f64]) -> Vec<Override> {
    let mut ov: Vec<Override> = study
        .set
        .iter()
        .map(|s| Override::parse(s).expect("validated"))
        .collect();
    if let Some(p) = &study.vary_seed {
        ov.push(Override {
            path: p.clone(),
            value: (k + 1).to_string(),
        });
    }
    for (f, a) in study.factors.iter().zip(real) {
        for p in f.path.split('+') {
            ov.push(Override {
                path: p.trim().to_string(),
                value: format!("{:e}", f.value(*a)),
            });
        }
    }
    ov
}

fn point_dir(out: &Path, k: usize) -> PathBuf {
    out.join("points").join(format!("{k:03}"))
}

fn read_point(out: &Path, k: usize, signature: &str) -> Option<PointResult> {
    point_store::read(&point_dir(out, k), signature)
}

impl StoredPoint for PointResult {
    fn signature(&self) -> &str {
        &self.signature
    }
}

/// A loaded study ready to run: its design, the real levels of each point, the experiment
/// file and each point's fingerprint.
struct Plan {
    study: Study,
    design: Design,
    factors: Vec<Factor>,
    real: Vec<Vec<f64>>,
    experiment: PathBuf,
    signatures: Vec<String>,
}

impl Plan {
    /// Loads the study at `path`, checks its experiment and factor paths, and fingerprints
    /// its points.
    fn load(path: &Path, overrides: &[Override]) -> Result<Self> {
        let (study, doc) = Study::load(path, overrides)?;
        let design = study.design(&doc)?;
        let factors = study.doe_factors();
        let real = design
            .to_real(&factors)
            .map_err(|e| Error::Input(doc.error("design", e.to_string())))?;
        let experiment = doc.dir().join(&study.experiment);
        if !experiment.exists() {
            return Err(InputError::field(
                &doc.path,
                doc.index.line("experiment"),
                "experiment",
                format!("no such file {}", experiment.display()),
            )
            .into());
        }
        check_paths(&study, &doc, &experiment, &real[0])?;
        let texts = ExperimentTexts::read(&experiment)?;
        let signatures = (0..design.len())
            .map(|k| texts.signature(&study, k, &real[k]))
            .collect();
        Ok(Plan {
            study,
            design,
            factors,
            real,
            experiment,
            signatures,
        })
    }

    fn stored(&self, out: &Path, k: usize) -> Option<PointResult> {
        read_point(out, k, &self.signatures[k])
    }

    /// Runs point `k` and stores its result; the failure, if it failed.
    fn run_point(&self, out: &Path, k: usize, response: &dyn PodResponse) -> Option<String> {
        let dir = point_dir(out, k);
        let ov = point_overrides(&self.study, k, &self.real[k]);
        let start = std::time::Instant::now();
        match response.measure(&self.experiment, &ov, &dir, self.study.orientations) {
            Ok(load) => {
                let res = PointResult {
                    coded: self.design.runs[k].clone(),
                    real: self.real[k].clone(),
                    response: load.load,
                    sharp_drop: load.sharp_drop,
                    orientation_responses: load.by_orientation,
                    wall_seconds: start.elapsed().as_secs_f64(),
                    signature: self.signatures[k].clone(),
                };
                point_store::write(&dir, &res)
                    .err()
                    .map(|e| format!("cannot write the result: {e}"))
            }
            Err(e) => {
                let msg = e.to_string();
                point_store::write_error(&dir, &msg);
                Some(msg)
            }
        }
    }
}

/// Checks every factor path against the experiment file before anything runs.
fn check_paths(study: &Study, doc: &Document, experiment: &Path, real: &[f64]) -> Result<()> {
    let probe = point_overrides(study, 0, real);
    CompressionConfig::load(experiment, &probe)
        .and_then(|(c, d)| c.prepare(&d, &probe).map(|_| ()))
        .map_err(|e| {
            Error::Input(doc.error(
                "factors",
                format!("a factor's path does not fit the experiment: {e}"),
            ))
        })
}

/// The texts that decide what a point computes: the experiment file and the material file
/// it names.
struct ExperimentTexts {
    experiment: String,
    materials: Option<String>,
    /// The experiment's text followed by its materials', which every fingerprint covers.
    fingerprinted: String,
}

impl ExperimentTexts {
    fn read(experiment: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(experiment).map_err(|e| Error::io(experiment, e))?;
        let materials = match CompressionConfig::load(experiment, &[]) {
            Ok((c, d)) => {
                let m = d.dir().join(&c.materials);
                Some(std::fs::read_to_string(&m).map_err(|e| Error::io(&m, e))?)
            }
            Err(_) => None,
        };
        let fingerprinted = text.clone() + materials.as_deref().unwrap_or("");
        Ok(ExperimentTexts {
            experiment: text,
            materials,
            fingerprinted,
        })
    }

    /// The fingerprint of point `k` at axis levels `real`. Name-addressed paths count as the
    /// index paths they resolve to, so `interactions[shell,shell]` and `interactions.2` (the
    /// same element) give one fingerprint.
    fn signature(&self, study: &Study, k: usize, real: &[f64]) -> String {
        let mut ov = point_overrides(study, k, real);
        if study.orientations > 1 {
            ov.push(Override {
                path: "orientations".into(),
                value: study.orientations.to_string(),
            });
        }
        let ov: Vec<Override> = ov.iter().map(|o| self.resolved(o)).collect();
        point_signature(&self.fingerprinted, &ov)
    }

    /// `o` with its path's names resolved to indices in the file it reaches (kept as given
    /// where they do not resolve; the run reports that).
    fn resolved(&self, o: &Override) -> Override {
        let path = match (o.path.strip_prefix("materials."), &self.materials) {
            (Some(rest), Some(m)) => resolve_names(m, rest).map(|p| format!("materials.{p}")),
            _ => resolve_names(&self.experiment, &o.path),
        };
        Override {
            path: path.unwrap_or_else(|_| o.path.clone()),
            value: o.value.clone(),
        }
    }
}

/// Runs the points `todo`, `concurrent` at once; the failures, sorted by point.
fn run_points(
    plan: &Plan,
    todo: &[usize],
    out: &Path,
    quiet: bool,
    response: &dyn PodResponse,
) -> Result<Vec<(usize, String)>> {
    let total = plan.design.len();
    let bar = point_store::points_bar("study", total, total - todo.len(), quiet);
    point_store::run_concurrently(todo, plan.study.concurrent, &bar, |k| {
        plan.run_point(out, k, response)
    })
}

/// Writes the data table (`data.csv`: real levels and response) and the run table
/// (`points.csv`: sharp drop, wall time) of the points that finished.
fn write_tables(study: &Study, points: &[Option<PointResult>], out: &Path) -> Result<[PathBuf; 2]> {
    let names: Vec<&str> = study.factors.iter().map(|f| f.name.as_str()).collect();
    let mut csv = format!("{},critical_load_N\n", names.join(","));
    let mut flags = String::from("point,sharp_drop,wall_seconds\n");
    for (k, p) in points.iter().enumerate() {
        if let Some(p) = p {
            let row: Vec<String> = p.real.iter().map(|v| format!("{v:e}")).collect();
            csv.push_str(&format!("{},{}\n", row.join(","), p.response));
            flags.push_str(&format!("{k},{},{}\n", p.sharp_drop, p.wall_seconds));
        }
    }
    let data_path = out.join("data.csv");
    std::fs::write(&data_path, &csv).map_err(|e| Error::io(&data_path, e))?;
    let flags_path = out.join("points.csv");
    std::fs::write(&flags_path, &flags).map_err(|e| Error::io(&flags_path, e))?;
    Ok([data_path, flags_path])
}

/// The study's model fitted to the finished points (and its optimum for the study's target),
/// with its report written into `out`; the report's files are added to `files`.
fn analyse(
    plan: &Plan,
    points: &[Option<PointResult>],
    data_path: &Path,
    out: &Path,
    files: &mut Vec<PathBuf>,
) -> Result<Analysis> {
    let study = &plan.study;
    let data = Dataset {
        path: data_path.to_path_buf(),
        factor_names: study.factors.iter().map(|f| f.name.clone()).collect(),
        response_name: "critical_load_N".into(),
        x: points.iter().flatten().map(|p| p.real.clone()).collect(),
        y: points.iter().flatten().map(|p| p.response).collect(),
    };
    let names: Vec<&str> = if study.model_factors.is_empty() {
        data.factor_names.iter().map(|s| s.as_str()).collect()
    } else {
        study.model_factors.iter().map(|s| s.as_str()).collect()
    };
    let model: ModelKind = study.model.parse().expect("validated");
    let mut a = analyze_factors(&data, &names, model, Levels::Ranges(plan.factors.clone()))?;
    if let Some(t) = study.target {
        a = a.with_optimum(Goal::Target(t))?;
    }
    files.extend(report::write_report(&a, out)?);
    Ok(a)
}

/// Runs (or continues) a study and writes its report into `out`.
pub fn run_study(
    path: &Path,
    overrides: &[Override],
    out: &Path,
    quiet: bool,
) -> Result<StudyOutcome> {
    run_study_with(path, overrides, out, quiet, &CompressionTest)
}

/// [`run_study`] with each point measured by `response` instead of the compression test.
pub fn run_study_with(
    path: &Path,
    overrides: &[Override],
    out: &Path,
    quiet: bool,
    response: &dyn PodResponse,
) -> Result<StudyOutcome> {
    let plan = Plan::load(path, overrides)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let todo: Vec<usize> = (0..plan.design.len())
        .filter(|&k| plan.stored(out, k).is_none())
        .collect();
    let failures = run_points(&plan, &todo, out, quiet, response)?;
    let points: Vec<Option<PointResult>> = (0..plan.design.len())
        .map(|k| plan.stored(out, k))
        .collect();
    let [data_path, flags_path] = write_tables(&plan.study, &points, out)?;
    let mut files = vec![data_path.clone(), flags_path];
    let complete = failures.is_empty() && points.iter().all(|p| p.is_some());
    let analysis = if plan.study.model != "none" && complete {
        Some(analyse(&plan, &points, &data_path, out, &mut files)?)
    } else {
        None
    };
    Ok(StudyOutcome {
        points,
        failures,
        analysis,
        files,
    })
}

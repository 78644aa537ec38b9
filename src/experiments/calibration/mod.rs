//! The paper's calibration chain (section 2.2.3) of a pod's bond parameters to the physical
//! critical load: range finding ([`range`]) → Plackett–Burman screening of the eight bond
//! parameters ([`screening`]) → steepest ascent along the significant ones ([`ascent`]) →
//! Box–Behnken around the best step and the quadratic model's optimum ([`box_behnken`]) → a
//! verification run at the optimum ([`verification`]).
//!
//! Each stage writes its runs under the chain's output directory (`0_range/`, `1_pb.ron` and
//! `1_pb/`, `2_ascent…`, `3_box_behnken…`, `4_verification/`); the designed stages run as
//! studies, so a rerun continues from the points already stored. Every measurement goes
//! through a [`PodResponse`]: the compression test in a real calibration, a known analytic
//! function in tests.

pub mod ascent;
pub mod box_behnken;
pub mod factors;
pub mod range;
pub mod screening;
pub mod verification;

use super::response::{PodLoad, PodResponse};
use super::study::{run_study_with, Study, StudyDesign, StudyFactor, StudyOutcome};
use crate::error::{Error, InputError, Result};
use crate::field_check::{at_least_one, positive};
use crate::io::document::Override;
use std::path::{Path, PathBuf};

/// The physical critical load of a pod (paper, section 2.2.3), N.
pub const PHYSICAL_CRITICAL_LOAD: f64 = 41.85;

/// What the chain calibrates and where it writes.
#[derive(Clone, Debug)]
pub struct Chain {
    /// The compression test file every run starts from.
    pub experiment: PathBuf,
    /// Overrides applied to every run (`path=value`): the pod's resolution and form.
    pub resolution: Vec<String>,
    /// Lattice orientations per run (each run's load is their mean).
    pub orientations: usize,
    /// The critical load to calibrate to, N.
    pub target: f64,
    /// Output directory.
    pub out: PathBuf,
    /// No progress lines or bars on the terminal.
    pub quiet: bool,
}

/// What every stage found.
pub struct Calibration {
    /// Range finding's scales of the paper's shell bonds.
    pub range: range::RangeFinding,
    /// The screening's effects and the factors of the response surface.
    pub screening: screening::Screening,
    /// The ascent's path and its best step.
    pub ascent: ascent::Ascent,
    /// The Box–Behnken study and its analysis.
    pub surface: box_behnken::Surface,
    /// The calibrated bonds and their verification run.
    pub verification: verification::Verification,
}

/// Runs (or continues) the whole chain.
pub fn run_chain(chain: &Chain, response: &dyn PodResponse) -> Result<Calibration> {
    chain.validate()?;
    chain.say("0. Range finding");
    let range = range::find_range(chain, response)?;
    let factors = screening::screening_factors(&range);
    let screening = screening::screen(chain, &factors, response)?;
    let ascent = ascent::ascend(chain, &factors, &screening, response)?;
    let (bb_factors, fixed) = box_behnken::region(&factors, &screening, &ascent);
    let surface = box_behnken::fit_surface(chain, bb_factors, fixed, response)?;
    let verification = verification::verify(chain, &surface, response)?;
    Ok(Calibration {
        range,
        screening,
        ascent,
        surface,
        verification,
    })
}

impl Chain {
    /// Refuses a chain that could not finish (checked before the first run): no orientations,
    /// or a target load that is not a positive force.
    pub fn validate(&self) -> Result<()> {
        at_least_one("--orientations", self.orientations as u64)
            .and_then(|()| positive("target", self.target))
            .map_err(|e| Error::Input(InputError::file(&PathBuf::from(&e.field), e.reason)))
    }

    /// A progress line on the terminal (none when quiet).
    fn say(&self, line: &str) {
        if !self.quiet {
            println!("{line}");
        }
    }

    /// The resolution's overrides followed by `set`'s.
    fn overrides(&self, set: &[String]) -> Result<Vec<Override>> {
        self.resolution
            .iter()
            .chain(set)
            .map(|s| {
                Override::parse(s).map_err(|m| {
                    Error::Input(InputError::file(&PathBuf::from(format!("--set {s}")), m))
                })
            })
            .collect()
    }

    /// One measurement of the pod under the resolution and `set`, written into `dir`.
    fn measure(&self, response: &dyn PodResponse, set: &[String], dir: &Path) -> Result<PodLoad> {
        let ov = self.overrides(set)?;
        response.measure(&self.experiment, &ov, dir, self.orientations)
    }

    /// A stage's study: the resolution and `set` on every point, two points at once.
    fn study(
        &self,
        design: StudyDesign,
        model: &str,
        factors: Vec<StudyFactor>,
        set: Vec<String>,
    ) -> Study {
        Study {
            experiment: self.experiment.display().to_string(),
            set: self.resolution.iter().cloned().chain(set).collect(),
            factors,
            design,
            model: model.into(),
            model_factors: Vec::new(),
            target: None,
            concurrent: 2,
            vary_seed: None,
            orientations: self.orientations,
        }
    }

    /// Writes `study` as `name` (e.g. `1_pb.ron`) and runs it into the directory of that
    /// name without the extension.
    fn run_study(
        &self,
        name: &str,
        study: &Study,
        response: &dyn PodResponse,
    ) -> Result<StudyOutcome> {
        let path = self.out.join(name);
        study.write(&path)?;
        let dir = self.out.join(name.trim_end_matches(".ron"));
        run_study_with(&path, &[], &dir, self.quiet, response)
    }
}

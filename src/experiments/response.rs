//! What a design point measures: the load a pod carries in the compression test. The study
//! runner and the calibration chain ask a [`PodResponse`] for it, so that tests can drive them
//! with a known analytic response instead of simulations that take minutes.

use super::compression_config::compress;
use crate::error::Result;
use crate::io::document::Override;
use std::path::Path;

/// The load of one pod (or the mean over its lattice orientations).
#[derive(Clone, Debug, PartialEq)]
pub struct PodLoad {
    /// The critical load, N, or the highest force when the curve shows no sharp drop within
    /// the test (`sharp_drop` false).
    pub load: f64,
    /// Whether the shell failed with a sharp drop within the test (with several
    /// orientations: in every one).
    pub sharp_drop: bool,
    /// The load of each lattice orientation, N (empty for a single one).
    pub by_orientation: Vec<f64>,
}

/// The measurement behind a design point.
pub trait PodResponse: Sync {
    /// The load of the pod of `experiment` (a compression test file) under `overrides`, its
    /// outputs written into `dir`, over `orientations` lattice orientations.
    fn measure(
        &self,
        experiment: &Path,
        overrides: &[Override],
        dir: &Path,
        orientations: usize,
    ) -> Result<PodLoad>;
}

/// The real measurement: the compression simulation ([`compress_oriented`]).
pub struct CompressionTest;

impl PodResponse for CompressionTest {
    fn measure(
        &self,
        experiment: &Path,
        overrides: &[Override],
        dir: &Path,
        orientations: usize,
    ) -> Result<PodLoad> {
        let (load, sharp_drop, by_orientation) =
            compress_oriented(experiment, overrides, dir, orientations)?;
        Ok(PodLoad {
            load,
            sharp_drop,
            by_orientation,
        })
    }
}

/// The response of one point: the critical load (or the highest force without a sharp drop)
/// of the compression with overrides `ov`, written into `dir`; with `orientations` > 1 the
/// mean over that many lattice orientations (each in `dir/orientation_k`), whether every one
/// dropped sharply, and each one's response.
pub fn compress_oriented(
    experiment: &Path,
    ov: &[Override],
    dir: &Path,
    orientations: usize,
) -> Result<(f64, bool, Vec<f64>)> {
    let one = |ov: &[Override], dir: &Path| -> Result<(f64, bool)> {
        let (_, rep) = compress(experiment, ov, dir)?;
        let highest = rep.result.curve.iter().map(|p| p.force).fold(0.0, f64::max);
        Ok((
            rep.critical_load.unwrap_or(highest),
            rep.critical_load.is_some(),
        ))
    };
    if orientations <= 1 {
        let (f, sharp) = one(ov, dir)?;
        return Ok((f, sharp, Vec::new()));
    }
    let mut forces = Vec::with_capacity(orientations);
    let mut all_sharp = true;
    for k in 0..orientations {
        let [x, y, z] = super::resolution::lattice_rotation(k);
        let mut turned = ov.to_vec();
        turned.push(Override {
            path: "pod.shell.lattice_rotation".into(),
            value: format!("({x:e}, {y:e}, {z:e})"),
        });
        let (f, sharp) = one(&turned, &dir.join(format!("orientation_{k}")))?;
        forces.push(f);
        all_sharp &= sharp;
    }
    let mean = forces.iter().sum::<f64>() / orientations as f64;
    Ok((mean, all_sharp, forces))
}

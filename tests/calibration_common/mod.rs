//! A known analytic pod for the calibration tests: its load is a function of the bond
//! parameters the overrides set, so the chain's stages run in milliseconds per point.
#![allow(dead_code)] // each test binary uses its own subset

use arachis::error::Result;
use arachis::experiments::calibration::factors::{BondFactor, BondField, BondGroup};
use arachis::experiments::calibration::{Chain, PHYSICAL_CRITICAL_LOAD};
use arachis::experiments::response::{PodLoad, PodResponse};
use arachis::io::document::Override;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// What one measurement was asked for.
pub struct Asked {
    overrides: Vec<Override>,
}

impl Asked {
    /// The last value set at `path`.
    pub fn value(&self, path: &str) -> Option<f64> {
        let o = self.overrides.iter().rev().find(|o| o.path == path)?;
        o.value.parse().ok()
    }

    /// A bond parameter's value, `default` where no override sets it.
    pub fn bond(&self, group: BondGroup, field: BondField, default: f64) -> f64 {
        self.value(&group.path(field)).unwrap_or(default)
    }

    /// Whether the run is range finding's unbreakable pod (pressed to a set displacement).
    pub fn elastic(&self) -> bool {
        self.value("test.max_displacement").is_some()
    }

    /// Factor `f`'s coded level (−1 … 1 across its range, log scale).
    pub fn coded(&self, f: &BondFactor) -> f64 {
        let v = self.bond(f.group, f.field, (f.low * f.high).sqrt()).log10();
        let (lo, hi) = (f.low.log10(), f.high.log10());
        (2.0 * v - lo - hi) / (hi - lo)
    }

    /// A deterministic scatter in [−1, 1] drawn from the overrides (as a pod's packing
    /// scatters a real load).
    pub fn scatter(&self) -> f64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in self
            .overrides
            .iter()
            .flat_map(|o| o.to_string().into_bytes())
        {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
        (h % 2001) as f64 / 1000.0 - 1.0
    }
}

/// A response from a function of what was asked; it counts its measurements.
pub struct Synthetic<F> {
    pub load: F,
    pub calls: AtomicUsize,
}

impl<F: Fn(&Asked) -> f64 + Sync> Synthetic<F> {
    pub fn new(load: F) -> Self {
        Synthetic {
            load,
            calls: AtomicUsize::new(0),
        }
    }

    pub fn calls(&self) -> usize {
        self.calls.load(Ordering::SeqCst)
    }

    /// The load for `overrides`, without counting a measurement.
    pub fn at(&self, overrides: &[Override]) -> f64 {
        (self.load)(&Asked {
            overrides: overrides.to_vec(),
        })
    }
}

impl<F: Fn(&Asked) -> f64 + Sync> PodResponse for Synthetic<F> {
    fn measure(
        &self,
        _experiment: &Path,
        overrides: &[Override],
        _dir: &Path,
        _orientations: usize,
    ) -> Result<PodLoad> {
        self.calls.fetch_add(1, Ordering::SeqCst);
        Ok(PodLoad {
            load: self.at(overrides),
            sharp_drop: true,
            by_orientation: Vec::new(),
        })
    }
}

/// The chain on the coarse compression test (its file is only checked, never run), quiet,
/// into `out`.
pub fn chain(out: &Path) -> Chain {
    Chain {
        experiment: PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("examples/studies/compression_coarse.ron"),
        resolution: vec!["pod.shell.sphere_radius=6e-4".into()],
        orientations: 1,
        target: PHYSICAL_CRITICAL_LOAD,
        out: out.to_path_buf(),
        quiet: true,
    }
}

/// `path=value` overrides.
pub fn overrides(set: &[String]) -> Vec<Override> {
    set.iter().map(|s| Override::parse(s).unwrap()).collect()
}

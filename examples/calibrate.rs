//! The paper's calibration chain (section 2.2.3, `arachis::experiments::calibration`), run end
//! to end on a coarse pod (0.6 mm shell spheres): range finding → Plackett–Burman screening of
//! the eight bond parameters → steepest ascent along the significant ones → Box–Behnken around
//! the best step → the quadratic model's optimum for the physical critical load (41.85 N) → a
//! verification run at the optimum.
//!
//! `cargo run --release --example calibrate` (outputs and reports in `out/calibrate`).
//!
//! The coarse-graining rule does not keep a pod's critical load across resolutions (docs/calibration.md,
//! validation), so a machine run should use bonds calibrated at its own resolution:
//! `cargo run --release --example calibrate -- --sheet --shell-radius 0.0008 --kernel-radius
//! 0.0008 --orientations 8 --out out/calibrate_sheet_0.8mm` calibrates the sheller's pod: a
//! sheet shell, each design point the mean critical load over 8 lattice orientations.
//!
//! With the paper's bond parameters this model's pod is far weaker and more compliant than a
//! real pod (it fails at ≈0.15 N, docs/calibration.md's validation section says why), so the chain starts
//! where the paper says it started — "the range of bonding parameter values that best matched
//! the actual compression tests" — with a range-finding stage: the shell bonds' stiffness is
//! scaled (secant steps, to 1 %) so an unbreakable pod carries 41.85 N at 1.2 mm, then their
//! strength so the pod fails near 41.85 N. The screening ranges are centred there (the paper's
//! relative widths); the kernel ranges are the paper's. Factors are on log scales (bond
//! parameters span decades).

use arachis::error::Result;
use arachis::experiments::calibration::{run_chain, Chain, PHYSICAL_CRITICAL_LOAD};
use arachis::experiments::response::CompressionTest;
use clap::Parser;
use std::path::{Path, PathBuf};

/// The calibration chain on a pod of the resolution given.
#[derive(Parser)]
struct Args {
    /// Shell sphere radius, m (the study file's 0.6 mm if not given).
    #[arg(long)]
    shell_radius: Option<f64>,
    /// Kernel sphere radius, m (the pod model's default if not given).
    #[arg(long)]
    kernel_radius: Option<f64>,
    /// Keep the kernel material's density instead of matching the reference kernels' mass
    /// (`coarse_graining.match_kernel_mass: false`, as the sheller's pods).
    #[arg(long)]
    kernel_density_kept: bool,
    /// Lattice orientations per design point: each point's response is the mean critical load
    /// over this many uniformly random orientations of the shell's lattice (1: the lattice as
    /// the pod file places it).
    #[arg(long, default_value_t = 1)]
    orientations: usize,
    /// Build the shell as one sheet of spheres on the outer surface (`pod.shell.form=Sheet`)
    /// instead of a clipped lattice.
    #[arg(long)]
    sheet: bool,
    /// Output directory.
    #[arg(long, default_value = "out/calibrate")]
    out: PathBuf,
}

impl Args {
    /// The chain: the coarse compression test at the resolution asked for.
    fn chain(&self) -> Chain {
        let mut resolution = Vec::new();
        if let Some(r) = self.shell_radius {
            resolution.push(format!("pod.shell.sphere_radius={r:e}"));
        }
        if let Some(r) = self.kernel_radius {
            resolution.push(format!("pod.kernels.sphere_radius={r:e}"));
        }
        if self.kernel_density_kept {
            resolution.push("coarse_graining.match_kernel_mass=false".into());
        }
        if self.sheet {
            resolution.push("pod.shell.form=Sheet".into());
        }
        Chain {
            experiment: Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("examples/studies/compression_coarse.ron"),
            resolution,
            orientations: self.orientations,
            target: PHYSICAL_CRITICAL_LOAD,
            out: self.out.clone(),
            quiet: false,
        }
    }
}

fn main() -> std::process::ExitCode {
    arachis::io::pipe::end_quietly_on_closed_pipe();
    let args = Args::parse();
    let run = || -> Result<()> {
        let pool = rayon::ThreadPoolBuilder::new()
            .build()
            .map_err(|e| arachis::error::Error::Run(format!("thread pool: {e}")))?;
        pool.install(|| run_chain(&args.chain(), &CompressionTest).map(|_| ()))
    };
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

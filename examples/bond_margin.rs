//! How close the bonds of a stored run come to their strength: reads a checkpoint (a sheller
//! run's, `OUT/checkpoints/ckpt_*.bin`), runs it on for `--steps` steps and, after every step,
//! takes each intact bond's load as a fraction of its strength, max(σ/σc, τ/τc) (the bond law's
//! stresses, docs/physics.md). Prints, per material pair, the bonds watched, the ones that broke
//! in the window, and the quantiles of the peak fraction over the window of those that held.
//! A pair with no breakage in a run reads here how far from breaking its bonds stay;
//! `--strength kernel-kernel=8e5` runs the window with other strengths for one pair and adds
//! the broken kernels at its start and end.
//!
//! ```sh
//! cargo run --release --example bond_margin -- out/sheller/checkpoints/ckpt_000000300000.bin --steps 20000
//! ```

use arachis::checkpoint;
use arachis::run::RunState;
use arachis::sheller::outcome;
use arachis::solver::Simulation;
use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "How close a stored run's bonds come to their strength")]
struct Cli {
    /// The checkpoint to run on from.
    checkpoint: PathBuf,
    /// Steps to watch.
    #[arg(long, default_value_t = 20_000)]
    steps: u64,
    /// Give one material pair's bonds other strengths before the window, as
    /// `MATERIAL-MATERIAL=PA` (σc = τc = PA, Pa; for example `kernel-kernel=8e5`, the low end of
    /// the paper's kernel range); the report then adds the broken kernels at the start and end.
    #[arg(long, value_name = "A-B=PA", value_parser = parse_strength)]
    strength: Option<(String, String, f64)>,
}

/// `A-B=PA` → (A, B, PA).
fn parse_strength(text: &str) -> Result<(String, String, f64), String> {
    let (pair, pa) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}`: expected MATERIAL-MATERIAL=PA"))?;
    let (a, b) = pair
        .split_once('-')
        .ok_or_else(|| format!("`{pair}`: expected MATERIAL-MATERIAL"))?;
    let pa: f64 = pa
        .parse()
        .map_err(|e| format!("`{pa}`: not a stress in Pa ({e})"))?;
    if !(pa > 0.0 && pa.is_finite()) {
        return Err(format!("`{pa}`: a strength must be positive"));
    }
    Ok((a.to_string(), b.to_string(), pa))
}

/// Sets σc = τc = `pa` on the sections of the bonds between materials `a` and `b` (either
/// order); returns how many bonds that is, or an error naming a material the run lacks.
fn set_strength(sim: &mut Simulation, (a, b, pa): &(String, String, f64)) -> Result<usize, String> {
    let index = |name: &str| {
        sim.materials
            .iter()
            .position(|m| m.name == name)
            .ok_or_else(|| format!("the run has no material `{name}`"))
    };
    let (ia, ib) = (index(a)? as u16, index(b)? as u16);
    let p = &sim.particles;
    let mut sections = std::collections::BTreeSet::new();
    let mut count = 0;
    for bond in &sim.bonds.list {
        let (mi, mj) = (p.material[bond.i as usize], p.material[bond.j as usize]);
        if (mi, mj) == (ia, ib) || (mi, mj) == (ib, ia) {
            sections.insert(bond.section as usize);
            count += 1;
        }
    }
    for k in sections {
        let sec = &mut sim.bonds.sections[k];
        (sec.sigma_c, sec.tau_c) = (*pa, *pa);
    }
    Ok(count)
}

/// Broken kernels of the pods present, by the sheller's rule.
fn broken_kernels(sim: &Simulation) -> usize {
    outcome::pods_present(sim)
        .into_iter()
        .map(|pod| outcome::pod_result(sim, pod, |_| String::new()).kernels_broken)
        .sum()
}

/// Every bond's peak load fraction over the window, by bond id.
struct Watch {
    /// Material pair of each bond (index into `names`).
    pair: Vec<usize>,
    /// Material pairs, by name.
    names: Vec<(String, String)>,
    /// Peak fraction of its strength (NaN: not intact at the start, so not watched).
    peak: Vec<f64>,
    /// Watched bonds that broke in the window.
    broke: Vec<bool>,
}

impl Watch {
    /// The watch of `sim`'s bonds intact now.
    fn new(sim: &Simulation) -> Self {
        let n = sim
            .bonds
            .list
            .iter()
            .map(|b| b.id as usize + 1)
            .max()
            .unwrap_or(0);
        let mut w = Watch {
            pair: vec![0; n],
            names: Vec::new(),
            peak: vec![f64::NAN; n],
            broke: vec![false; n],
        };
        let p = &sim.particles;
        for b in &sim.bonds.list {
            let (mi, mj) = (p.material[b.i as usize], p.material[b.j as usize]);
            let key = (
                sim.materials[mi.min(mj) as usize].name.clone(),
                sim.materials[mi.max(mj) as usize].name.clone(),
            );
            let k = w.names.iter().position(|x| *x == key).unwrap_or_else(|| {
                w.names.push(key);
                w.names.len() - 1
            });
            w.pair[b.id as usize] = k;
            if b.is_intact() {
                w.peak[b.id as usize] = 0.0;
            }
        }
        w.update(sim);
        w
    }

    /// Raises each watched intact bond's peak to this step's fraction max(σ/σc, τ/τc), and
    /// marks the watched bonds that are no longer intact.
    fn update(&mut self, sim: &Simulation) {
        for b in &sim.bonds.list {
            let id = b.id as usize;
            // Bonds formed after the start, and those broken before it, are not watched.
            if self.peak.get(id).is_none_or(|p| p.is_nan()) {
                continue;
            }
            if !b.is_intact() {
                self.broke[id] = true;
                continue;
            }
            let sec = sim.bonds.section(b);
            let (sigma, tau) = b.load.stresses(sec);
            self.peak[id] = self.peak[id].max((sigma / sec.sigma_c).max(tau / sec.tau_c));
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let state: RunState = match checkpoint::read(&cli.checkpoint) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut sim = state.sim;
    sim.restore_schedules();
    let weakened = match cli.strength.as_ref().map(|s| set_strength(&mut sim, s)) {
        Some(Err(e)) => {
            eprintln!("error: --strength: {e}");
            return ExitCode::FAILURE;
        }
        Some(Ok(n)) => Some((n, broken_kernels(&sim))),
        None => None,
    };
    let t0 = sim.time;
    let mut watch = Watch::new(&sim);
    for _ in 0..cli.steps {
        sim.step();
        watch.update(&sim);
    }
    println!(
        "{} steps from t = {t0:.4} s to {:.4} s ({} spheres)",
        cli.steps,
        sim.time,
        sim.particles.len()
    );
    let summaries: Vec<(String, usize, usize, Vec<f64>)> = watch
        .names
        .iter()
        .enumerate()
        .map(|(k, (a, b))| {
            let of_pair = |id: &usize| watch.pair[*id] == k && !watch.peak[*id].is_nan();
            let ids: Vec<usize> = (0..watch.peak.len()).filter(of_pair).collect();
            let broke = ids.iter().filter(|&&id| watch.broke[id]).count();
            let mut held: Vec<f64> = ids
                .iter()
                .filter(|&&id| !watch.broke[id])
                .map(|&id| watch.peak[id])
                .collect();
            held.sort_by(f64::total_cmp);
            (format!("{a}–{b}"), ids.len(), broke, held)
        })
        .filter(|(_, watched, _, _)| *watched > 0)
        .collect();
    println!(
        "| bonds | watched | broke | median peak (held) | 99 % peak (held) | largest peak (held) |"
    );
    println!("|---|---|---|---|---|---|");
    for (name, watched, broke, held) in &summaries {
        let q = |f: f64| {
            held.get(((held.len().max(1) - 1) as f64 * f).round() as usize)
                .copied()
                .unwrap_or(f64::NAN)
        };
        println!(
            "| {name} | {watched} | {broke} | {:.3} | {:.3} | {:.3} |",
            q(0.5),
            q(0.99),
            q(1.0)
        );
    }
    // How many would have reached a weaker strength: a bond's loads do not depend on its
    // strength until it breaks, so one whose peak reached a share s of its strength would
    // have broken (at the latest then) with strengths s times these.
    println!("\nbonds whose peak reached a share of their strength (broken ones included):");
    let shares = [0.01, 0.02, 0.05, 0.1, 0.5];
    let head: Vec<String> = shares
        .iter()
        .map(|s| format!("≥ {} %", 100.0 * s))
        .collect();
    println!("| bonds | {} |", head.join(" | "));
    println!("|---|{}", "---|".repeat(shares.len()));
    for (name, _, broke, held) in &summaries {
        let reached: Vec<String> = shares
            .iter()
            .map(|&s| (broke + held.iter().filter(|&&p| p >= s).count()).to_string())
            .collect();
        println!("| {name} | {} |", reached.join(" | "));
    }
    if let (Some((n, before)), Some((a, b, pa))) = (weakened, &cli.strength) {
        println!(
            "\n{n} {a}–{b} bonds at σc = τc = {pa:.3e} Pa: broken kernels {before} at the \
             start, {} at the end",
            broken_kernels(&sim)
        );
    }
    ExitCode::SUCCESS
}

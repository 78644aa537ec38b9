//! Size checks before allocation: a run whose particle count, estimated from its input before
//! anything is placed, would not fit this machine's memory (or a `--max-particles` limit) is
//! refused with one line giving the count and the estimate, instead of aborting mid-allocation.
//!
//! The estimate is [`BYTES_PER_SPHERE`] per sphere. The limit is the smallest of the machine's
//! memory (`MemTotal`), the process's cgroup limit (`memory.max`) and its address-space limit
//! (`ulimit -v`), where the system reports them.

use std::sync::atomic::{AtomicU64, Ordering};

/// Memory a sphere costs, bytes: its state, its share of neighbour pairs, contact histories
/// and bonds, with headroom. Measured (max RSS): 0.43 KiB per sphere added to a loose lattice,
/// 1.2 KiB per sphere of bonded pods in the sheller (3.2 bonds per sphere).
pub const BYTES_PER_SPHERE: f64 = 2048.0;

/// The `--max-particles` limit of this process (`u64::MAX`: none given).
static MAX_PARTICLES: AtomicU64 = AtomicU64::new(u64::MAX);

/// Sets the particle limit of this process (`--max-particles`); it applies to every run the
/// process starts. Without it, `ARACHIS_MAX_PARTICLES` is read, so that child runs and
/// scheduler tasks inherit a limit.
pub fn set_max_particles(n: u64) {
    MAX_PARTICLES.store(n, Ordering::Relaxed);
}

fn max_particles() -> Option<u64> {
    match MAX_PARTICLES.load(Ordering::Relaxed) {
        u64::MAX => std::env::var("ARACHIS_MAX_PARTICLES")
            .ok()
            .and_then(|v| v.trim().parse().ok()),
        n => Some(n),
    }
}

/// A value in `/proc/meminfo` (kB) as bytes.
fn meminfo(key: &str) -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// The cgroup v2 memory limit of this process, bytes.
fn cgroup_limit() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let path = text.lines().find_map(|l| l.strip_prefix("0::"))?;
    let max = std::fs::read_to_string(format!("/sys/fs/cgroup{path}/memory.max")).ok()?;
    max.trim().parse().ok()
}

/// The address-space limit (`ulimit -v`) of this process, bytes.
fn address_space_limit() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

/// The memory a run may use, bytes, and where the figure comes from.
pub fn memory_limit() -> Option<(f64, &'static str)> {
    [
        (meminfo("MemTotal:"), "this machine's memory"),
        (cgroup_limit(), "this process's cgroup limit"),
        (
            address_space_limit(),
            "this process's address-space limit (ulimit -v)",
        ),
    ]
    .into_iter()
    .filter_map(|(v, what)| v.map(|v| (v, what)))
    .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// `bytes` in the largest binary unit that keeps it at least 1.
fn human(bytes: f64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = bytes;
    let mut k = 0;
    while v >= 1024.0 && k + 1 < units.len() {
        v /= 1024.0;
        k += 1;
    }
    format!("{v:.1} {}", units[k])
}

/// Checks that `spheres` (an estimate made before placing anything) fits; the message says
/// the count, the memory estimate, the limit it exceeds and `remedy` (what the user can change).
pub fn check(spheres: f64, remedy: &str) -> Result<(), String> {
    let estimate = spheres * BYTES_PER_SPHERE;
    if let Some(max) = max_particles() {
        if !(spheres <= max as f64) {
            return Err(format!(
                "asks for {spheres:.3e} spheres (about {} of memory), more than the limit of {max} \
                 particles (--max-particles or ARACHIS_MAX_PARTICLES); {remedy}",
                human(estimate)
            ));
        }
    }
    if let Some((limit, what)) = memory_limit() {
        if !(estimate <= limit) {
            return Err(format!(
                "asks for {spheres:.3e} spheres, about {} of memory at {} per sphere, more than \
                 {what} ({}); {remedy}",
                human(estimate),
                human(BYTES_PER_SPHERE),
                human(limit)
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_count_beyond_any_memory_is_refused_with_the_count_and_the_estimate() {
        let e = check(3e10, "fewer").expect_err("3e10 spheres do not fit");
        assert!(e.contains("3.000e10 spheres") && e.contains("TiB"), "{e}");
        assert!(check(1000.0, "fewer").is_ok());
        assert!(check(f64::NAN, "fewer").is_err() || memory_limit().is_none());
    }

    #[test]
    fn sizes_read_in_binary_units() {
        assert_eq!(human(512.0), "512.0 B");
        assert_eq!(human(3.0 * 1024.0 * 1024.0 * 1024.0), "3.0 GiB");
    }
}

//! Sweeps on a Slurm cluster: `arachis sweep FILE --slurm` writes a job array with one task
//! per point still to run (`--point $SLURM_ARRAY_TASK_ID`) and a collect job that waits for it
//! (`--dependency=afterok`). A point that failed is simply missing, so writing the scripts
//! again resubmits only what is missing; the point lock keeps a retried task from running a
//! point twice at once.

use super::sweep::Sweep;
use crate::error::{Error, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What the job scripts ask of the scheduler.
#[derive(Clone, Debug, PartialEq)]
pub struct SlurmOptions {
    /// Partition (`--partition`); the cluster's default when None.
    pub partition: Option<String>,
    /// Wall-time limit of each point (`--time`, Slurm's formats: `02:00:00`, `1-00:00:00`).
    pub time: String,
    /// Cores per point (`--cpus-per-task`); the point's thread pool uses them all.
    pub cpus_per_task: usize,
}

/// The scripts written and the command that submits them.
#[derive(Clone, Debug, PartialEq)]
pub struct SlurmJob {
    /// Points the array runs (those not stored yet).
    pub points: Vec<usize>,
    /// The array job script (None when every point is done).
    pub array_script: Option<PathBuf>,
    /// The collect job script.
    pub collect_script: PathBuf,
    /// `submit.sh`: submits the array, then the collect job depending on it.
    pub submit_script: PathBuf,
    /// The shell command to type (or that `submit.sh` holds).
    pub command: String,
}

/// Everything a task needs to run the sweep as this process was asked to.
pub struct SweepCommand<'a> {
    /// The `arachis` executable, absolute.
    pub arachis: &'a Path,
    /// The sweep file, absolute.
    pub sweep_file: &'a Path,
    /// The output directory, absolute.
    pub out: &'a Path,
    /// The `--set` overrides given on the command line, as typed.
    pub set: &'a [String],
}

/// Quotes `s` for a POSIX shell.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Slurm's array syntax for sorted indices: `0-3,5,7-8`.
pub fn array_spec(points: &[usize]) -> String {
    let mut spec = String::new();
    let mut k = 0;
    while k < points.len() {
        let mut end = k;
        while end + 1 < points.len() && points[end + 1] == points[end] + 1 {
            end += 1;
        }
        if !spec.is_empty() {
            spec.push(',');
        }
        if end > k {
            let _ = write!(spec, "{}-{}", points[k], points[end]);
        } else {
            let _ = write!(spec, "{}", points[k]);
        }
        k = end + 1;
    }
    spec
}

impl SweepCommand<'_> {
    /// The `arachis sweep …` line with `tail` (`--point …` or `--collect`).
    fn line(&self, tail: &str) -> String {
        let mut s = format!(
            "exec {} sweep {} --out {} {tail} --quiet",
            quote(&self.arachis.to_string_lossy()),
            quote(&self.sweep_file.to_string_lossy()),
            quote(&self.out.to_string_lossy()),
        );
        for o in self.set {
            let _ = write!(s, " --set {}", quote(o));
        }
        s
    }
}

fn header(name: &str, opts: &SlurmOptions, log: &Path, extra: &str) -> String {
    let mut s = format!(
        "#!/bin/bash\n# Written by `arachis sweep --slurm`; rewrite it with the same command after a change.\n\
         #SBATCH --job-name={name}\n#SBATCH --cpus-per-task={}\n#SBATCH --time={}\n#SBATCH --output={}\n",
        opts.cpus_per_task,
        opts.time,
        log.display()
    );
    if let Some(p) = &opts.partition {
        let _ = writeln!(s, "#SBATCH --partition={p}");
    }
    s.push_str(extra);
    s.push_str("set -euo pipefail\nexport RAYON_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"\n");
    s
}

fn write_script(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::io(path, e))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
            .map_err(|e| Error::io(path, e))?;
    }
    Ok(())
}

/// Writes `out/slurm/{points.sbatch, collect.sbatch, submit.sh}` for the points of `sweep`
/// not yet stored in `out`.
pub fn write_job(sweep: &Sweep, cmd: &SweepCommand, opts: &SlurmOptions) -> Result<SlurmJob> {
    if opts.cpus_per_task == 0 {
        return Err(Error::Input(crate::error::InputError::file(
            Path::new("--cpus-per-task"),
            "at least 1",
        )));
    }
    let dir = cmd.out.join("slurm");
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs).map_err(|e| Error::io(&logs, e))?;
    let points: Vec<usize> = (0..sweep.points.len())
        .filter(|&k| sweep.stored(cmd.out, k).is_none())
        .collect();
    let collect_script = dir.join("collect.sbatch");
    let mut collect = header(
        "arachis-sweep-collect",
        &SlurmOptions {
            cpus_per_task: 1,
            ..opts.clone()
        },
        &logs.join("collect_%j.log"),
        "",
    );
    collect.push_str(&cmd.line("--collect"));
    collect.push('\n');
    write_script(&collect_script, &collect)?;
    let submit_script = dir.join("submit.sh");
    let (array_script, submit) = if points.is_empty() {
        match std::fs::remove_file(dir.join("points.sbatch")) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(Error::io(&dir.join("points.sbatch"), e))
            }
            _ => {}
        }
        (
            None,
            format!("sbatch {}\n", quote(&collect_script.to_string_lossy())),
        )
    } else {
        let path = dir.join("points.sbatch");
        let mut text = header(
            "arachis-sweep-points",
            opts,
            &logs.join("point_%a.log"),
            &format!("#SBATCH --array={}\n", array_spec(&points)),
        );
        text.push_str(&cmd.line("--point \"$SLURM_ARRAY_TASK_ID\""));
        text.push('\n');
        write_script(&path, &text)?;
        let submit = format!(
            "jid=$(sbatch --parsable {})\njid=${{jid%%;*}}\necho \"Submitted batch job $jid (the points)\"\n\
             sbatch --dependency=afterok:\"$jid\" {}\n",
            quote(&path.to_string_lossy()),
            quote(&collect_script.to_string_lossy())
        );
        (Some(path), submit)
    };
    write_script(
        &submit_script,
        &format!("#!/bin/bash\n# Submits the sweep's array job, then its collect job.\nset -euo pipefail\n{submit}"),
    )?;
    Ok(SlurmJob {
        points,
        array_script,
        collect_script,
        command: format!("bash {}", quote(&submit_script.to_string_lossy())),
        submit_script,
    })
}

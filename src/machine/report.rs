//! Outputs of a machine run: `parts.csv` (per part force, torque, speed, power and work, at
//! the series interval) and `parts_summary.csv` (mean and RMS of every column over the
//! averaging window, every step inside it counted).

use super::meter::COLUMNS;
use super::Machine;
use crate::boundary::{Body, BodyLoad};
use crate::error::{Error, Result};
use crate::io::series::SeriesWriter;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn header(machine: &Machine) -> Vec<String> {
    let mut header = vec!["time".to_string()];
    for name in machine.part_names() {
        for c in COLUMNS {
            header.push(format!("{name}_{c}"));
        }
        header.push(format!("{name}_work"));
        header.push(format!("{name}_motor_work"));
    }
    header
}

/// Writes `parts.csv` row by row.
pub struct PartsWriter {
    series: SeriesWriter,
}

impl PartsWriter {
    /// Creates `dir/parts.csv` with a header naming each part's columns
    /// (`drum_fx … drum_motor_torque, drum_work, drum_motor_work`).
    pub fn create(dir: &Path, machine: &Machine) -> Result<Self> {
        Ok(PartsWriter {
            series: SeriesWriter::create(&dir.join("parts.csv"), &header(machine))?,
        })
    }

    /// Reopens `dir/parts.csv` of a resumed run, cut back to its first `rows` rows.
    pub fn reopen(dir: &Path, machine: &Machine, rows: u64) -> Result<Self> {
        Ok(PartsWriter {
            series: SeriesWriter::reopen(&dir.join("parts.csv"), &header(machine), rows)?,
        })
    }

    /// Appends the row at time `t` from the synced bodies and the last loads.
    pub fn row(
        &mut self,
        t: f64,
        machine: &Machine,
        bodies: &[Body],
        loads: &[BodyLoad],
    ) -> Result<()> {
        let mut row = vec![t];
        for (s, (_, m)) in machine.samples(bodies, loads).iter().zip(machine.meters()) {
            row.extend_from_slice(&s.values());
            row.push(m.work);
            row.push(m.motor_work);
        }
        self.series.row(&row)
    }

    /// Flushes the file.
    pub fn flush(&mut self) -> Result<()> {
        self.series.flush()
    }
}

/// Writes `dir/parts_summary.csv`: one row per part and column with the mean and RMS over the
/// window; returns the path.
pub fn write_summary(dir: &Path, machine: &Machine, run_end: f64) -> Result<PathBuf> {
    let path = dir.join("parts_summary.csv");
    let (a, b) = machine.window().unwrap_or((0.0, run_end));
    let mut text = String::from("part,quantity,mean,rms,window_start,window_end,steps\n");
    for (name, m) in machine.meters() {
        let (mean, rms) = (m.window.mean(), m.window.rms());
        for (k, c) in COLUMNS.iter().enumerate() {
            let _ = writeln!(
                text,
                "{name},{c},{},{},{a},{b},{}",
                mean[k], rms[k], m.window.steps
            );
        }
        let _ = writeln!(text, "{name},work_total,{},,{a},{b},", m.work);
        let _ = writeln!(text, "{name},motor_work_total,{},,{a},{b},", m.motor_work);
    }
    std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    Ok(path)
}

/// One line per part for the console: mean torque about the axis, speed and power over the
/// window.
pub fn summary_lines(machine: &Machine) -> Vec<String> {
    machine
        .meters()
        .into_iter()
        .map(|(name, m)| {
            if m.window.steps == 0 {
                return format!(
                    "part {name}: no step of the run fell in its averaging window \
                     (see `window` in the machine file)"
                );
            }
            let mean = m.window.mean();
            let rms = m.window.rms();
            format!(
                "part {name}: over {} steps, torque about axis mean {:.5e} N·m (RMS {:.5e}), \
                 speed mean {:.4} rad/s, power mean {:.5e} W; |F| mean ({:.4e}, {:.4e}, {:.4e}) N",
                m.window.steps, mean[6], rms[6], mean[7], mean[8], mean[0], mean[1], mean[2]
            )
        })
        .collect()
}

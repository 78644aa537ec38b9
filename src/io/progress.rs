//! Progress of a long run: a bar with ETA and particle-steps per second on a terminal, plain
//! log lines otherwise (or with `--quiet`).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Interval between plain log lines.
const LOG_EVERY: Duration = Duration::from_secs(10);

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProgressMode {
    /// A bar when stderr is a terminal, log lines otherwise.
    Auto,
    /// Log lines only.
    Lines,
    /// Nothing at all (library use, tests, parallel studies).
    Silent,
}

/// Reports progress through a run of `total` steps.
pub struct Progress {
    bar: Option<ProgressBar>,
    lines: bool,
    label: String,
    total: u64,
    start: Instant,
    last_log: Instant,
    start_step: u64,
}

impl Progress {
    /// Starts reporting a run of `total` steps (resumed at `start_step`).
    pub fn new(mode: ProgressMode, label: &str, total: u64, start_step: u64) -> Self {
        let bar = (mode == ProgressMode::Auto && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template(
                    "{prefix} [{bar:40}] {percent:>3}% {elapsed_precise} ETA {eta_precise} {msg}",
                )
                .expect("static template")
                .progress_chars("=> "),
            );
            b.set_prefix(label.to_string());
            b.set_position(start_step);
            b
        });
        Progress {
            lines: bar.is_none() && mode != ProgressMode::Silent,
            bar,
            label: label.to_string(),
            total,
            start: Instant::now(),
            last_log: Instant::now(),
            start_step,
        }
    }

    /// Updates at `step` with `particles` particles.
    pub fn update(&mut self, step: u64, particles: usize) {
        let elapsed = self.start.elapsed().as_secs_f64().max(1e-9);
        let rate = (step - self.start_step) as f64 * particles as f64 / elapsed;
        if let Some(b) = &self.bar {
            b.set_position(step);
            b.set_message(format!("{:.2} M particle-steps/s", rate / 1e6));
        } else if self.lines && (self.last_log.elapsed() >= LOG_EVERY || step == self.total) {
            self.last_log = Instant::now();
            eprintln!(
                "{}: step {step}/{} ({:.1} %), {:.1} s elapsed, {:.2} M particle-steps/s",
                self.label,
                self.total,
                100.0 * step as f64 / self.total.max(1) as f64,
                elapsed,
                rate / 1e6
            );
        }
    }

    /// Ends the report.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish();
        }
    }

    /// Wall time since the start, s.
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

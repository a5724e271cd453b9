//! Progress output: a one-line live bar on a terminal, one plain line per iteration otherwise.
use crate::log::messages::IterationMetrics;
use std::io::{IsTerminal, Write};
use std::time::Instant;

/// How progress is shown (`--progress`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProgressMode {
    /// A bar if stderr is a terminal, plain lines otherwise.
    Auto,
    /// One plain line per iteration on stderr.
    Lines,
    /// Nothing.
    Quiet,
}

/// A running progress display.
pub struct Progress {
    mode: ProgressMode,
    total: u64,
    start_step: u64,
    started: Instant,
    last_return: Option<f64>,
}

impl ProgressMode {
    /// Starts showing progress towards `total` steps from `start_step` (a resumed run's).
    pub fn start(self, total: u64, start_step: u64) -> Progress {
        let mode = match self {
            ProgressMode::Auto if std::io::stderr().is_terminal() => ProgressMode::Auto,
            ProgressMode::Auto => ProgressMode::Lines,
            m => m,
        };
        Progress { mode, total, start_step, started: Instant::now(), last_return: None }
    }
}

fn fmt_duration(s: f64) -> String {
    let s = s.max(0.0) as u64;
    format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

impl Progress {
    /// Shows one finished iteration.
    pub fn update(&mut self, m: &IterationMetrics) {
        if m.episode_return_mean.is_some() {
            self.last_return = m.episode_return_mean;
        }
        let elapsed = self.started.elapsed().as_secs_f64();
        let rate = m.global_step.saturating_sub(self.start_step) as f64 / elapsed.max(1e-9);
        let eta = (self.total.saturating_sub(m.global_step)) as f64 / rate.max(1e-9);
        let ret = self.last_return.map_or_else(|| "—".to_string(), |r| format!("{r:.1}"));
        let mut err = std::io::stderr().lock();
        match self.mode {
            ProgressMode::Auto => {
                let frac = (m.global_step as f64 / self.total.max(1) as f64).min(1.0);
                let width = 30;
                let filled = (frac * width as f64) as usize;
                let _ = write!(
                    err,
                    "\r[{}{}] {:>5.1}% {}/{} steps | return {} | {:.0} steps/s | ETA {}   ",
                    "#".repeat(filled),
                    "-".repeat(width - filled),
                    100.0 * frac,
                    m.global_step,
                    self.total,
                    ret,
                    rate,
                    fmt_duration(eta)
                );
                let _ = err.flush();
            }
            ProgressMode::Lines => {
                let _ = writeln!(
                    err,
                    "iter {} step {}/{} return {} len {} steps/s {:.0} (env {:.0}) update {:.2}s ETA {}",
                    m.iteration,
                    m.global_step,
                    self.total,
                    ret,
                    m.episode_length_mean.map_or_else(|| "—".to_string(), |l| format!("{l:.0}")),
                    rate,
                    m.env_steps_per_s,
                    m.update_s,
                    fmt_duration(eta)
                );
            }
            ProgressMode::Quiet => {}
        }
    }

    /// Ends the display (newline after a bar).
    pub fn finish(&mut self) {
        if self.mode == ProgressMode::Auto {
            eprintln!();
        }
    }
}

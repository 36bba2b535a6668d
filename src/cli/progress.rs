//! Progress of a sweep on stderr: a bar on a terminal, else (a log file, a CI job, a
//! pipe) a line every few seconds, so a long run is seen to move. `--quiet` silences both.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Seconds between two progress lines on a non-terminal stderr, unless the environment
/// variable `PARATOL_PROGRESS_EVERY` gives another number of seconds (README).
const EVERY: Duration = Duration::from_secs(5);

fn every() -> Duration {
    std::env::var("PARATOL_PROGRESS_EVERY")
        .ok()
        .and_then(|s| s.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0)
        .map_or(EVERY, Duration::from_secs_f64)
}

/// A bar, or lines.
pub enum Progress {
    Bar(indicatif::ProgressBar),
    Lines(Lines),
}

/// Counted poses and when the last line was printed.
pub struct Lines {
    label: String,
    total: AtomicU64,
    every: Duration,
    done: AtomicU64,
    /// A line was printed: the run is long enough for a last one at the end.
    printed: AtomicBool,
    started: Instant,
    last: Mutex<Instant>,
}

impl Progress {
    /// None with `quiet`; a bar on a terminal; lines otherwise. `label` names the run.
    pub fn new(total: u64, quiet: bool, label: String) -> Option<Progress> {
        if quiet {
            return None;
        }
        if !std::io::stderr().is_terminal() {
            return Some(Progress::Lines(Lines::new(total, label)));
        }
        let bar = indicatif::ProgressBar::new(total);
        let style = indicatif::ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} poses, {per_sec}, {eta} left",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
        bar.set_style(style.progress_chars("=> "));
        bar.set_message(label);
        Some(Progress::Bar(bar))
    }

    /// One pose done (from any worker thread).
    pub fn inc(&self) {
        match self {
            Progress::Bar(b) => b.inc(1),
            Progress::Lines(l) => l.inc(),
        }
    }

    pub fn finish(self) {
        match self {
            Progress::Bar(b) => b.finish_and_clear(),
            Progress::Lines(l) => l.finish(),
        }
    }
}

impl Lines {
    /// Lines over `total` poses (set later with [`Lines::set_total`] when not yet known).
    pub fn new(total: u64, label: String) -> Lines {
        let now = Instant::now();
        Lines {
            label,
            total: AtomicU64::new(total),
            every: every(),
            done: AtomicU64::new(0),
            printed: AtomicBool::new(false),
            started: now,
            last: Mutex::new(now),
        }
    }

    pub fn set_total(&self, total: u64) {
        self.total.store(total, Ordering::Relaxed);
    }

    /// The last line, when the run printed any.
    pub fn finish(&self) {
        if self.printed.load(Ordering::Relaxed) {
            self.line(self.done.load(Ordering::Relaxed));
        }
    }

    pub fn inc(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let Ok(mut last) = self.last.try_lock() else {
            return;
        };
        if last.elapsed() >= self.every {
            *last = Instant::now();
            self.printed.store(true, Ordering::Relaxed);
            self.line(done);
        }
    }

    fn line(&self, done: u64) {
        let total = self.total.load(Ordering::Relaxed);
        let s = self.started.elapsed().as_secs_f64();
        let rate = done as f64 / s.max(1e-9);
        let left = if rate > 0.0 {
            format!(", {:.0} s left", (total.saturating_sub(done)) as f64 / rate)
        } else {
            String::new()
        };
        eprintln!(
            "{}: {done}/{total} poses in {s:.0} s ({rate:.1} poses/s{left})",
            self.label
        );
    }
}

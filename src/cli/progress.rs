//! The progress line on stderr for passes over input files: an indicatif bar (percentage,
//! rate, time left) that appears once a pass has taken more than a second, installed only when
//! stderr is a terminal and `--quiet` was not given. The library reports the bytes read
//! through [`modalkit::progress`].

use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use modalkit::progress::{PassProgress, Progress};

use super::common::Ctx;
use modalkit::text::cut_cell;

/// A pass shorter than this shows no bar at all.
const SHOW_AFTER: Duration = Duration::from_secs(1);

struct Bars;

struct Pass {
    what: String,
    total: Option<u64>,
    start: Instant,
    done: u64,
    bar: Option<ProgressBar>,
}

impl Progress for Bars {
    fn begin(&self, what: &str, total: Option<u64>) -> Box<dyn PassProgress> {
        Box::new(Pass {
            what: cut_cell(what),
            total,
            start: Instant::now(),
            done: 0,
            bar: None,
        })
    }
}

impl Pass {
    fn show(&self) -> ProgressBar {
        // Hidden while it is set up, so its first line already shows where the pass is.
        let target = ProgressDrawTarget::hidden();
        let (bar, template) = match self.total {
            Some(n) => (
                ProgressBar::with_draw_target(Some(n), target),
                "{msg} [{bar:30}] {percent:>3}% {binary_bytes_per_sec} eta {eta}",
            ),
            None => (
                ProgressBar::with_draw_target(None, target),
                "{msg} {spinner} {binary_bytes} {binary_bytes_per_sec}",
            ),
        };
        if let Ok(style) = ProgressStyle::with_template(template) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(format!("reading {}", self.what));
        // The bytes read before the bar appeared are not a step of its rate estimate.
        bar.set_position(self.done);
        bar.reset_eta();
        bar.set_draw_target(ProgressDrawTarget::stderr());
        bar
    }
}

impl PassProgress for Pass {
    fn advance(&mut self, bytes: u64) {
        self.done += bytes;
        if let Some(bar) = &self.bar {
            bar.set_position(self.done);
        } else if self.start.elapsed() >= SHOW_AFTER {
            self.bar = Some(self.show());
        }
    }
}

impl Drop for Pass {
    fn drop(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

/// Installs the bars when `ctx` allows progress (stderr a terminal, no `--quiet`).
pub fn install(ctx: &Ctx) {
    if ctx.progress_enabled() {
        modalkit::progress::set_reporter(Box::new(Bars));
    }
}

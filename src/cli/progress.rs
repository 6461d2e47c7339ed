//! Progress bars, one per running unit, hidden by `--quiet`.

use crate::protocols::{Progress, ProgressSink, RunContext, SnapshotFactory};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::collections::HashMap;
use std::sync::Mutex;

/// The bars of one command.
pub struct Bars {
    multi: MultiProgress,
    bars: Mutex<HashMap<String, ProgressBar>>,
    style: ProgressStyle,
}

impl Bars {
    /// Bars drawn to the terminal, or hidden when `quiet`.
    pub fn new(quiet: bool) -> Self {
        let multi = MultiProgress::new();
        if quiet {
            multi.set_draw_target(ProgressDrawTarget::hidden());
        }
        Self {
            multi,
            bars: Mutex::new(HashMap::new()),
            style: ProgressStyle::with_template("{prefix:>18} [{bar:30}] {percent:>3}% {msg}")
                .expect("a valid template")
                .progress_chars("=> "),
        }
    }

    /// A run context reporting to these bars, with the interrupt flag and `snapshots`.
    pub fn context<'a>(&'a self, snapshots: Option<&'a dyn SnapshotFactory>) -> RunContext<'a> {
        RunContext {
            snapshots,
            progress: Some(self),
            interrupt: Some(&super::INTERRUPT),
        }
    }
}

impl ProgressSink for Bars {
    /// Show `p` on its unit's bar (made on first sight).
    fn progress(&self, p: &Progress<'_>) {
        let Ok(mut bars) = self.bars.lock() else {
            return;
        };
        let bar = bars.entry(p.unit.to_string()).or_insert_with(|| {
            self.multi.add(
                ProgressBar::new(1000)
                    .with_style(self.style.clone())
                    .with_prefix(p.unit.to_string()),
            )
        });
        let frac = if p.total > 0.0 { p.done / p.total } else { 0.0 };
        bar.set_position((1000.0 * frac.clamp(0.0, 1.0)) as u64);
        bar.set_message(p.what.to_string());
    }
}

impl Bars {
    /// Close the bar of `unit` with `message`.
    pub fn finish(&self, unit: &str, message: &str) {
        if let Ok(bars) = self.bars.lock() {
            if let Some(b) = bars.get(unit) {
                b.finish_with_message(message.to_string());
            }
        }
    }
}

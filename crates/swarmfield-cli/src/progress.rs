//! The progress bar of `run`: an observer of the simulation ([`swarmfield::sim::Observer`]).
//!
//! A run that ends within [`QUIET_FOR`] shows nothing; a longer one shows its steps against the
//! step budget (`max_steps`: most runs end sooner, when every drone has arrived, so there is no
//! ETA) and the simulated time on standard error, and clears the bar when the flight ends. Nothing is drawn with
//! `--json` or when standard output or standard error is not a terminal (piped, redirected, in
//! tests), so no output a program reads ever changes.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal as _;
use std::time::{Duration, Instant};
use swarmfield::sim::{Observer, StepView, TerminationReason};

/// A run shorter than this shows no bar.
pub const QUIET_FOR: Duration = Duration::from_millis(1500);

/// The clock is read every this many steps (a step is far longer than a clock read, but the
/// bar needs no finer resolution).
const CHECK_EVERY: usize = 16;

/// Progress of one simulation, drawn once it has run for [`QUIET_FOR`].
pub struct RunProgress {
    enabled: bool,
    started: Instant,
    bar: Option<ProgressBar>,
}

impl RunProgress {
    /// A bar for a run; `wanted` is false for machine-read output (`--json`).
    #[must_use]
    pub fn new(wanted: bool) -> Self {
        let enabled = wanted && std::io::stdout().is_terminal() && std::io::stderr().is_terminal();
        Self { enabled, started: Instant::now(), bar: None }
    }

    /// A bar that starts where the run is: `step` of `max_steps`, after the quiet time.
    fn start_bar(&self, step: usize, max_steps: usize) -> ProgressBar {
        let bar = ProgressBar::with_draw_target(Some(max_steps as u64), ProgressDrawTarget::stderr())
            .with_elapsed(self.started.elapsed())
            .with_position(step as u64);
        if let Ok(style) = ProgressStyle::with_template("{elapsed_precise} [{bar:30}] step {pos}/{len}  {msg}") {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    }
}

impl Observer for RunProgress {
    fn observe(&mut self, view: &StepView<'_>) {
        if !self.enabled || !view.step.is_multiple_of(CHECK_EVERY) {
            return;
        }
        if self.bar.is_none() && self.started.elapsed() >= QUIET_FOR {
            self.bar = Some(self.start_bar(view.step, view.max_steps));
        }
        if let Some(bar) = &self.bar {
            bar.set_position(view.step as u64);
            bar.set_message(format!("t = {:.1} s", view.time_s));
        }
    }

    fn finished(&mut self, _view: &StepView<'_>, _reason: TerminationReason) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarmfield::math::Vec3;

    fn view(step: usize) -> StepView<'static> {
        const NOWHERE: [Vec3; 1] = [Vec3::ZERO];
        StepView { step, max_steps: 1000, time_s: 0.05 * step as f64, positions: &NOWHERE, velocities: &NOWHERE }
    }

    /// A progress observer that started `ago` before now.
    fn started(enabled: bool, ago: Duration) -> RunProgress {
        let started = Instant::now().checked_sub(ago).expect("the clock is past the quiet time");
        RunProgress { enabled, started, bar: None }
    }

    #[test]
    fn a_short_run_shows_nothing_and_a_long_one_a_bar_that_is_cleared() {
        let mut short = started(true, Duration::ZERO);
        short.observe(&view(CHECK_EVERY));
        assert!(short.bar.is_none(), "no bar within the quiet time");
        let mut long = started(true, QUIET_FOR * 2);
        long.observe(&view(CHECK_EVERY - 1));
        assert!(long.bar.is_none(), "the clock is read only every CHECK_EVERY steps");
        long.observe(&view(2 * CHECK_EVERY));
        assert_eq!(long.bar.as_ref().map(ProgressBar::position), Some(2 * CHECK_EVERY as u64));
        assert_eq!(long.bar.as_ref().and_then(ProgressBar::length), Some(1000));
        long.finished(&view(2 * CHECK_EVERY), TerminationReason::AllReached);
        assert!(long.bar.is_none());
    }

    #[test]
    fn no_bar_for_json_or_without_a_terminal() {
        let mut quiet = started(false, QUIET_FOR * 2);
        quiet.observe(&view(CHECK_EVERY));
        assert!(quiet.bar.is_none());
        // Tests run with captured, non-terminal output.
        assert!(!RunProgress::new(true).enabled || std::io::stderr().is_terminal());
        assert!(!RunProgress::new(false).enabled);
    }
}

//! A test hook, not a user feature: it lets the interruption tests send Ctrl-C at a known
//! point instead of after a guessed sleep.
//!
//! With `SWARMFIELD_TEST_PAUSE_AFTER=N` (a positive integer) in the environment, `run` pauses
//! after its N-th simulation step and `sweep` after its N-th written result line: the command
//! prints `test hook: paused after N steps` (or `jobs`) on stderr and waits until Ctrl-C is
//! requested, at most [`MAX_PAUSE`]. A test reads that line, then sends SIGINT, so the signal
//! arrives while the command is provably mid-way: `run` has written nothing yet, and a
//! `sweep --threads 1` has written exactly N lines. Without the variable, or with a value that
//! is not a positive integer, nothing changes.

use crate::commands::interrupt;
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use swarmfield::sim::{Observer, StepView};

/// The environment variable that sets the pause point.
const VAR: &str = "SWARMFIELD_TEST_PAUSE_AFTER";
/// The longest pause: after it the command goes on as if no hook were set.
const MAX_PAUSE: Duration = Duration::from_secs(60);

fn pause_after() -> Option<usize> {
    static AFTER: OnceLock<Option<usize>> = OnceLock::new();
    *AFTER.get_or_init(|| std::env::var(VAR).ok()?.trim().parse().ok().filter(|&n| n > 0))
}

/// Pauses (see the module docs) when `done` units of work, named by `unit`, are the
/// configured count.
pub fn reached(done: usize, unit: &str) {
    if pause_after() != Some(done) {
        return;
    }
    eprintln!("test hook: paused after {done} {unit}");
    let start = Instant::now();
    // `run` never sees the flag: its Ctrl-C handler ends the process during this wait.
    while !interrupt::requested() && start.elapsed() < MAX_PAUSE {
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The hook as a simulation observer: pauses after the configured step.
pub struct PauseAfterStep;

impl Observer for PauseAfterStep {
    fn observe(&mut self, view: &StepView<'_>) {
        reached(view.step, "steps");
    }
}

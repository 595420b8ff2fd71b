//! Observers of a running simulation: the trajectory recorder ([`super::Recorder`]), and
//! whatever a caller hooks in (the command line's progress bar, a streaming writer, a test's
//! step counter) through [`super::Simulation::run_with`].
//!
//! An observer sees the state at the start (step 0), after every step and once at the end; it
//! only reads, so no observer changes a result. The core knows nothing about terminals or
//! files: those observers live with the program that draws or writes.

use super::TerminationReason;
use crate::math::{Real, Vec3};

/// The simulation's state after a step (or at its start), as observers see it.
#[derive(Clone, Copy, Debug)]
pub struct StepView<'a> {
    /// Steps taken.
    pub step: usize,
    /// The step budget (`max_steps`): a run never takes more.
    pub max_steps: usize,
    /// Simulated time (s).
    pub time_s: Real,
    /// Positions, one per drone.
    pub positions: &'a [Vec3],
    /// Velocities, one per drone.
    pub velocities: &'a [Vec3],
}

/// Hooks into a running simulation.
///
/// ```
/// use swarmfield::sim::{Observer, StepView, TerminationReason};
/// use swarmfield::{Scenario, SimOptions, Simulation, scenario::Format};
/// /// Counts the steps it sees.
/// #[derive(Default)]
/// struct Steps { seen: usize, done: Option<TerminationReason> }
/// impl Observer for Steps {
///     fn observe(&mut self, view: &StepView<'_>) { self.seen = view.step; }
///     fn finished(&mut self, _view: &StepView<'_>, reason: TerminationReason) { self.done = Some(reason); }
/// }
/// let s = Scenario::from_str_as("[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[3.0,0.0,0.0]\n", Format::Toml, "x.toml").unwrap();
/// let mut steps = Steps::default();
/// let outcome = Simulation::new(&s, SimOptions::default()).run_with(&mut steps);
/// assert_eq!(steps.seen, outcome.report.steps);
/// assert_eq!(steps.done, Some(TerminationReason::AllReached));
/// ```
pub trait Observer {
    /// Called with the state at the start of a run and after every step.
    fn observe(&mut self, view: &StepView<'_>);

    /// Called once when the simulation has stopped, with its final state.
    fn finished(&mut self, _view: &StepView<'_>, _reason: TerminationReason) {}
}

/// The observer that does nothing ([`super::Simulation::run`]).
impl Observer for () {
    fn observe(&mut self, _view: &StepView<'_>) {}
}

/// Two observers shown the same states, the first first.
///
/// ```
/// use swarmfield::sim::{Observer, StepView};
/// struct Count(usize);
/// impl Observer for Count {
///     fn observe(&mut self, _view: &StepView<'_>) { self.0 += 1; }
/// }
/// let mut both = (Count(0), Count(10));
/// both.observe(&StepView { step: 0, max_steps: 1, time_s: 0.0, positions: &[], velocities: &[] });
/// assert_eq!((both.0.0, both.1.0), (1, 11));
/// ```
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn observe(&mut self, view: &StepView<'_>) {
        self.0.observe(view);
        self.1.observe(view);
    }

    fn finished(&mut self, view: &StepView<'_>, reason: TerminationReason) {
        self.0.finished(view, reason);
        self.1.finished(view, reason);
    }
}

//! Recorded trajectories: every k-th step of every drone (plus the last), or nothing. The
//! [`Recorder`] is an [`Observer`] of the simulation like any other.

use super::{Observer, StepView, TerminationReason};
use crate::math::{Real, Vec3};
use serde::Serialize;

/// What the simulation keeps in memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Record {
    /// Nothing but the final state (constant memory per drone).
    None,
    /// Every `k`-th step (`k >= 1`), plus the first and the last.
    Every(usize),
}

/// One recorded instant.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frame {
    /// Simulated time (s).
    pub time_s: Real,
    /// Step index.
    pub step: usize,
    /// Positions, one per drone.
    pub positions: Vec<Vec3>,
    /// Velocities, one per drone.
    pub velocities: Vec<Vec3>,
}

/// A recorded flight.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Trajectory {
    /// Frames in time order.
    pub frames: Vec<Frame>,
}

impl Trajectory {
    /// The path of drone `i` through the recorded frames.
    ///
    /// ```
    /// use swarmfield::sim::{Frame, Trajectory};
    /// use swarmfield::math::Vec3;
    /// let t = Trajectory { frames: vec![Frame { time_s: 0.0, step: 0, positions: vec![Vec3::ONE], velocities: vec![Vec3::ZERO] }] };
    /// assert_eq!(t.path(0), vec![Vec3::ONE]);
    /// ```
    #[must_use]
    pub fn path(&self, i: usize) -> Vec<Vec3> {
        self.frames.iter().map(|f| f.positions[i]).collect()
    }
}

/// The observer that records a [`Trajectory`]: the start, every `k`-th step and the last
/// (nothing with [`Record::None`]).
///
/// ```
/// use swarmfield::sim::{Observer, Record, Recorder, StepView, TerminationReason};
/// use swarmfield::math::Vec3;
/// let mut recorder = Recorder::new(Record::Every(2));
/// let positions = [Vec3::ZERO];
/// for step in 0..=5 {
///     recorder.observe(&StepView { step, max_steps: 9, time_s: 0.5 * step as f64, positions: &positions, velocities: &positions });
/// }
/// let last = StepView { step: 5, max_steps: 9, time_s: 2.5, positions: &positions, velocities: &positions };
/// recorder.finished(&last, TerminationReason::AllReached);
/// let steps: Vec<usize> = recorder.trajectory().frames.iter().map(|f| f.step).collect();
/// assert_eq!(steps, vec![0, 2, 4, 5]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Recorder {
    record: Record,
    trajectory: Trajectory,
}

impl Recorder {
    /// A recorder keeping what `record` says.
    #[must_use]
    pub fn new(record: Record) -> Self {
        Self { record, trajectory: Trajectory::default() }
    }

    /// What it keeps.
    #[must_use]
    pub fn record(&self) -> Record {
        self.record
    }

    /// The frames so far.
    #[must_use]
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The recorded trajectory.
    #[must_use]
    pub fn into_trajectory(self) -> Trajectory {
        self.trajectory
    }

    fn push(&mut self, view: &StepView<'_>) {
        if self.trajectory.frames.last().is_some_and(|f| f.step == view.step) {
            return;
        }
        self.trajectory.frames.push(Frame {
            time_s: view.time_s,
            step: view.step,
            positions: view.positions.to_vec(),
            velocities: view.velocities.to_vec(),
        });
    }
}

impl Observer for Recorder {
    fn observe(&mut self, view: &StepView<'_>) {
        if let Record::Every(k) = self.record
            && view.step.is_multiple_of(k.max(1))
        {
            self.push(view);
        }
    }

    fn finished(&mut self, view: &StepView<'_>, _reason: TerminationReason) {
        if self.record != Record::None {
            self.push(view);
        }
    }
}

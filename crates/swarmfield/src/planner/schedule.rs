//! What changes with the planner clock: where the moving obstacles are
//! ([`crate::obstacle::MovingSnapshot`]) and a moving formation's goals
//! ([`crate::formation::FormationSchedule`]). The planner evaluates both at the time of the
//! positions each [`super::Planner::command`] receives.

use crate::formation::{Formation, FormationSchedule};
use crate::math::{Real, Vec3};
use crate::obstacle::{MovingSnapshot, Obstacles};

/// The planner clock and what depends on it.
#[derive(Clone, Debug, Default)]
pub(super) struct Schedule {
    /// Planner time (s): the time of the positions the next command receives.
    pub(super) time_s: Real,
    /// The moving obstacles at `time_s`.
    pub(super) moving_now: MovingSnapshot,
    /// The formation, if it moves.
    pub(super) formation: Option<FormationSchedule>,
}

impl Schedule {
    /// At time zero, following `formation` if it moves.
    pub(super) fn new(formation: Option<Formation>) -> Self {
        Self { formation: formation.filter(Formation::is_moving).map(FormationSchedule::new), ..Self::default() }
    }

    /// Sets the clock to `t` (zero when not finite) and evaluates the moving obstacles and the
    /// formation's goals there.
    pub(super) fn set_time(&mut self, t: Real, obstacles: &Obstacles, goals: &mut [Vec3]) {
        self.time_s = if t.is_finite() { t } else { 0.0 };
        self.moving_now.update(obstacles, self.time_s);
        if let Some(f) = &self.formation {
            f.place_goals(self.time_s, goals);
        }
    }

    /// The leader sets off at the current time once every member is within `tolerance` of its
    /// slot.
    pub(super) fn depart_when_formed(&mut self, positions: &[Vec3], goals: &[Vec3], tolerance: Real) {
        if let Some(f) = &mut self.formation {
            f.depart_when_formed(positions, goals, tolerance, self.time_s);
        }
    }

    /// Stops following the formation: its goals stay where they are.
    pub(super) fn release_formation(&mut self) {
        self.formation = None;
    }

    /// When the leader set off (s).
    pub(super) fn departed_s(&self) -> Option<Real> {
        self.formation.as_ref().and_then(FormationSchedule::departed_s)
    }

    /// Whether the goals have stopped moving.
    pub(super) fn goals_settled(&self) -> bool {
        self.formation.as_ref().is_none_or(|f| f.settled(self.time_s))
    }
}

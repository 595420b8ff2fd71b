//! A moving formation's timetable: the virtual leader holds at the start of its route until
//! every member is within its goal tolerance of its slot, then flies the route.
//!
//! With the leader's departure at planner time `t_d`, leader time is `tau = t - t_d` (`0`
//! before it sets off), and member `i`'s goal at planner time `t` is its slot `S_k(tau)`
//! ([`Formation::slot_position`]). The goals stop moving once `tau >= T`, the route's duration.

use super::Formation;
use crate::math::{Real, Vec3};

/// The schedule of a moving formation's goals.
///
/// ```
/// use swarmfield::formation::{Formation, FormationSchedule, FormationShape, LeaderRoute, Member};
/// use swarmfield::math::Vec3;
/// let route = LeaderRoute::new(vec![Vec3::ZERO, Vec3::X * 4.0], 2.0, 1.0);
/// let f = Formation {
///     shape: FormationShape::Custom, spacing: 1.0, center: Vec3::ZERO, heading_deg: 0.0, pitch_deg: 0.0,
///     offsets: vec![Vec3::Y], route: Some(route), members: vec![Member { drone: 0, slot: 0 }],
/// };
/// let mut schedule = FormationSchedule::new(f);
/// let mut goals = vec![Vec3::ZERO];
/// schedule.place_goals(0.0, &mut goals);
/// assert_eq!(goals[0], Vec3::Y);
/// // The member is on its slot at t = 1 s: the leader sets off and flies for 2 s.
/// schedule.depart_when_formed(&[Vec3::Y], &goals, 0.1, 1.0);
/// schedule.place_goals(2.0, &mut goals);
/// assert!((goals[0] - Vec3::new(2.0, 1.0, 0.0)).length() < 1e-12);
/// assert!(!schedule.settled(2.0) && schedule.settled(3.0));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct FormationSchedule {
    formation: Formation,
    /// Planner time at which the leader set off (s).
    departed_s: Option<Real>,
}

impl FormationSchedule {
    /// The schedule of `formation`, its leader not yet departed.
    #[must_use]
    pub fn new(formation: Formation) -> Self {
        Self { formation, departed_s: None }
    }

    /// The formation.
    #[must_use]
    pub fn formation(&self) -> &Formation {
        &self.formation
    }

    /// When the leader set off (planner time, s); `None` before.
    #[must_use]
    pub fn departed_s(&self) -> Option<Real> {
        self.departed_s
    }

    /// Sets each member's entry of `goals` to its slot at planner time `t`.
    pub fn place_goals(&self, t: Real, goals: &mut [Vec3]) {
        let leader_t = self.departed_s.map_or(0.0, |d| t - d);
        for m in &self.formation.members {
            if let Some(g) = goals.get_mut(m.drone) {
                *g = self.formation.slot_position(m.slot, leader_t);
            }
        }
    }

    /// Starts the leader at planner time `t` once every member's position is within
    /// `tolerance` of its goal (its slot); nothing once it has left.
    pub fn depart_when_formed(&mut self, positions: &[Vec3], goals: &[Vec3], tolerance: Real, t: Real) {
        if self.departed_s.is_some() {
            return;
        }
        if self.formation.members.iter().all(|m| positions[m.drone].distance(goals[m.drone]) <= tolerance) {
            self.departed_s = Some(t);
        }
    }

    /// Whether the goals have stopped moving at planner time `t`: the leader has flown the
    /// whole route.
    #[must_use]
    pub fn settled(&self, t: Real) -> bool {
        self.departed_s.is_some_and(|d| t - d >= self.formation.duration_s())
    }
}

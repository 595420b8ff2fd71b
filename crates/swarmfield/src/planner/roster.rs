//! The drones of a planner: their ids and own limits, and the calls that change who flies where
//! ([`Planner::set_goals`], [`Planner::add_drone`], [`Planner::remove_drone`]).
//!
//! A drone's random stream (its escape directions) is fixed when it joins: the `k`-th drone to
//! join a planner, counting from 0 over its whole life, draws from stream `k` of the seed. The
//! drones of a scenario are its first, so a planner that never changes its roster is the batch
//! run's.

use super::Planner;
use super::checks;
use super::step::DroneMemory;
use crate::error::{Error, Result};
use crate::math::{Real, Vec3};
use crate::params::DroneLimits;
use crate::spatial::NearList;

/// The drones' ids and limits, in planner order.
#[derive(Clone, Debug)]
pub(super) struct Roster {
    seed: u64,
    ids: Vec<String>,
    limits: Vec<DroneLimits>,
    /// Drones that ever joined (the next one's random stream).
    joined: usize,
}

impl Roster {
    pub(super) fn new(seed: u64, ids: Vec<String>, limits: Vec<DroneLimits>) -> Self {
        let joined = ids.len();
        Self { seed, ids, limits, joined }
    }

    /// Fresh memory for the `k`-th drone to join.
    pub(super) fn memory(&self, k: usize) -> DroneMemory {
        DroneMemory::new(self.seed, k)
    }

    pub(super) fn ids(&self) -> &[String] {
        &self.ids
    }

    pub(super) fn limits(&self) -> &[DroneLimits] {
        &self.limits
    }

    /// The largest safety radius of any drone (0 without drones), and whether every drone has
    /// it; one pass over the limits, which every step takes.
    pub(super) fn largest_radius(&self) -> (Real, bool) {
        let (mut largest, mut first, mut same) = (0.0, None, true);
        for l in &self.limits {
            largest = Real::max(largest, l.safety_radius);
            same &= *first.get_or_insert(l.safety_radius) == l.safety_radius;
        }
        (largest, same && first.is_none_or(|r| r == largest))
    }

    /// The position of drone `id`.
    fn index_of(&self, id: &str) -> Result<usize> {
        self.ids.iter().position(|known| known == id).ok_or_else(|| Error::InvalidParameter {
            field: "id".into(),
            value: format!("{id:?}"),
            rule: "must be the id of a drone of the planner".into(),
        })
    }
}

impl Planner {
    /// Gives the drones named by id new goals, from the next command on. A drone whose goal
    /// changes starts its stall detection afresh and ends an escape in progress (its old
    /// progress says nothing about the new goal); a moving formation's schedule ends (the
    /// goals are the caller's from then on). Nothing changes when any entry is refused.
    ///
    /// ```
    /// use swarmfield::{Planner, PlannerParams, Vec3};
    /// let mut p = Planner::from_parts(vec![Vec3::X, Vec3::Y], Vec::new(), PlannerParams::default(), 1).unwrap();
    /// p.set_goals(&[("d2", Vec3::new(0.0, 5.0, 0.0))]).unwrap();
    /// assert_eq!(p.goals()[1], Vec3::new(0.0, 5.0, 0.0));
    /// assert!(p.set_goals(&[("d9", Vec3::ZERO)]).is_err());
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an unknown id or a goal that is not finite or beyond
    /// [`crate::scenario::MAX_MAGNITUDE`].
    pub fn set_goals<S: AsRef<str>>(&mut self, goals: &[(S, Vec3)]) -> Result<()> {
        let mut changes = Vec::with_capacity(goals.len());
        for (id, goal) in goals {
            let i = self.roster.index_of(id.as_ref())?;
            checks::first(crate::scenario::checks::point_problem(&format!("goals[{:?}]", id.as_ref()), *goal))?;
            changes.push((i, *goal));
        }
        self.schedule.release_formation();
        for (i, goal) in changes {
            if self.goals[i] != goal {
                self.goals[i] = goal;
                self.drones[i].escape.restart();
                self.drones[i].filter.blocked = Default::default();
                self.drones[i].progress = Default::default();
            }
        }
        Ok(())
    }

    /// Adds a drone with `id` flying to `goal` under its own `limits`
    /// ([`crate::PlannerParams::drone_limits`] for the planner's): it is the last of
    /// [`Planner::ids`], so every later [`Planner::command`] takes its position and velocity
    /// last.
    ///
    /// ```
    /// use swarmfield::{Planner, PlannerParams, Vec3};
    /// let params = PlannerParams::default();
    /// let mut p = Planner::from_parts(vec![Vec3::X * 5.0], Vec::new(), params, 1).unwrap();
    /// let slow = swarmfield::DroneLimits { max_speed: 0.5, ..params.drone_limits() };
    /// p.add_drone("scout", Vec3::new(0.0, 5.0, 0.0), slow).unwrap();
    /// assert_eq!(p.ids(), ["d1", "scout"]);
    /// assert!(p.add_drone("scout", Vec3::ZERO, slow).is_err(), "ids are unique");
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an id in use or not 1 to 64 characters without comma or
    /// control characters, a goal that is not finite, or a limit that is not finite and `> 0`.
    pub fn add_drone(&mut self, id: &str, goal: Vec3, limits: DroneLimits) -> Result<()> {
        checks::check_new_drone(&self.roster.ids, id, goal, &limits)?;
        let memory = self.roster.memory(self.roster.joined);
        self.roster.joined += 1;
        self.roster.ids.push(id.to_owned());
        self.roster.limits.push(limits);
        self.goals.push(goal);
        self.drones.push(memory);
        self.near.push(NearList::default());
        self.windows.push_drone();
        self.lists = super::drone_lists(&self.params, self.roster.limits());
        Ok(())
    }

    /// Removes drone `id`: the drones after it move up one place in [`Planner::ids`]. A moving
    /// formation's schedule ends (its members are numbered by place).
    ///
    /// ```
    /// use swarmfield::{Planner, PlannerParams, Vec3};
    /// let mut p = Planner::from_parts(vec![Vec3::X, Vec3::Y, Vec3::Z], Vec::new(), PlannerParams::default(), 1).unwrap();
    /// p.remove_drone("d2").unwrap();
    /// assert_eq!((p.ids(), p.goals()), (&["d1".to_owned(), "d3".to_owned()][..], &[Vec3::X, Vec3::Z][..]));
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an unknown id.
    pub fn remove_drone(&mut self, id: &str) -> Result<()> {
        let i = self.roster.index_of(id)?;
        self.schedule.release_formation();
        self.roster.ids.remove(i);
        self.roster.limits.remove(i);
        self.goals.remove(i);
        self.drones.remove(i);
        self.near.remove(i);
        self.windows.remove_drone(i);
        self.lists = super::drone_lists(&self.params, self.roster.limits());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_largest_radius_and_whether_every_drone_has_it() {
        let roster = |radii: &[Real]| {
            let limits =
                radii.iter().map(|&r| DroneLimits { safety_radius: r, max_speed: 2.0, max_accel: 6.0 }).collect();
            Roster::new(1, (0..radii.len()).map(|i| format!("d{i}")).collect(), limits)
        };
        assert_eq!(roster(&[]).largest_radius(), (0.0, true));
        assert_eq!(roster(&[0.5, 0.5, 0.5]).largest_radius(), (0.5, true));
        assert_eq!(roster(&[0.5, 0.8, 0.5]).largest_radius(), (0.8, false));
        assert_eq!(roster(&[0.8, 0.5]).largest_radius(), (0.8, false));
    }
}

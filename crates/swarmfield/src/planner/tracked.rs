//! Obstacles the caller measures (another aircraft, a person, a vehicle), kept by id.
//!
//! A tracked obstacle is a bounded shape as measured at a time `t_m`, moving at a measured
//! velocity `u`; at planner time `t` it is the shape translated by `u (t - t_m)`, moving at `u`.
//! The planner flies among tracked obstacles as among a scenario's moving ones (the field's
//! sideways push, the safety filter's moving barriers): they are visited one by one each step and
//! never enter the static obstacles' index, so an update costs O(1) and keeps every cache. A
//! static obstacle the caller knows of for good belongs in the scenario (or
//! [`Planner::set_obstacles`]), where the index finds it in O(log M).

use super::Planner;
use super::checks;
use crate::error::{Error, Result};
use crate::geometry::Shape;
use crate::math::{Real, Vec3};
use crate::obstacle::{MovingSnapshot, MovingState};

/// One tracked obstacle: its shape as measured at `time_s`, and its velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackedObstacle {
    /// The caller's id.
    pub id: String,
    /// Its shape and placement at `time_s`.
    pub shape: Shape,
    /// Its velocity (world units / s).
    pub velocity: Vec3,
    /// When it was measured (s, on the planner's clock).
    pub time_s: Real,
}

impl TrackedObstacle {
    /// Its state at time `t` (s): extrapolated at its velocity.
    #[must_use]
    pub fn at(&self, t: Real) -> MovingState {
        MovingState { shape: self.shape.translated(self.velocity * (t - self.time_s)), velocity: self.velocity }
    }
}

/// The tracked obstacles, in the order they were first tracked.
#[derive(Clone, Debug, Default)]
pub(super) struct Tracked {
    obstacles: Vec<TrackedObstacle>,
}

impl Tracked {
    /// Appends every tracked obstacle at time `t` to `now` (after the scenario's moving ones).
    pub(super) fn place(&self, t: Real, now: &mut MovingSnapshot) {
        now.extend(self.obstacles.iter().map(|o| o.at(t)));
    }

    fn find(&self, id: &str) -> Result<usize> {
        self.obstacles.iter().position(|o| o.id == id).ok_or_else(|| Error::InvalidParameter {
            field: "id".into(),
            value: format!("{id:?}"),
            rule: "must be the id of a tracked obstacle".into(),
        })
    }
}

impl Planner {
    /// Tracks an obstacle: `shape` as measured at `time_s`, moving at `velocity`; an obstacle
    /// already tracked under `id` is replaced. Seen from the next command on.
    ///
    /// ```
    /// use swarmfield::{Planner, PlannerParams, Vec3};
    /// use swarmfield::geometry::{Shape, Sphere};
    /// let mut p = Planner::from_parts(vec![Vec3::X * 9.0], Vec::new(), PlannerParams::default(), 1).unwrap();
    /// let ball = Shape::Sphere(Sphere { center: Vec3::new(3.0, 0.0, 0.0), radius: 1.0 });
    /// p.track_obstacle("walker", ball, Vec3::Y * 0.5, 0.0).unwrap();
    /// p.update_obstacle("walker", Vec3::new(3.0, 1.0, 0.0), Vec3::Y * 0.5, 2.0).unwrap();
    /// assert_eq!(p.tracked_obstacles()[0].shape.center(), Vec3::new(3.0, 1.0, 0.0));
    /// p.remove_obstacle("walker").unwrap();
    /// assert!(p.tracked_obstacles().is_empty());
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a plane, a shape that breaks the scenario's rules (not
    /// finite, a size that is not positive), a velocity or time that is not finite, or an id
    /// that is empty.
    pub fn track_obstacle(&mut self, id: &str, shape: Shape, velocity: Vec3, time_s: Real) -> Result<()> {
        if id.is_empty() {
            return Err(Error::InvalidParameter {
                field: "id".into(),
                value: "\"\"".into(),
                rule: "must not be empty".into(),
            });
        }
        checks::check_tracked(&shape, velocity, time_s)?;
        let obstacle = TrackedObstacle { id: id.to_owned(), shape, velocity, time_s };
        match self.tracked.find(id) {
            Ok(j) => self.tracked.obstacles[j] = obstacle,
            Err(_) => self.tracked.obstacles.push(obstacle),
        }
        self.refresh_moving();
        Ok(())
    }

    /// A new measurement of tracked obstacle `id`: its centre ([`Shape::center`]) at `position`
    /// and its `velocity`, at `time_s`; its shape is kept.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an unknown id, or a position, velocity or time that is
    /// not finite or beyond [`crate::scenario::MAX_MAGNITUDE`].
    pub fn update_obstacle(&mut self, id: &str, position: Vec3, velocity: Vec3, time_s: Real) -> Result<()> {
        let j = self.tracked.find(id)?;
        checks::first(crate::scenario::checks::point_problem("position", position))?;
        let old = &self.tracked.obstacles[j];
        let shape = old.shape.translated(position - old.shape.center());
        checks::check_tracked(&shape, velocity, time_s)?;
        self.tracked.obstacles[j] = TrackedObstacle { shape, velocity, time_s, ..old.clone() };
        self.refresh_moving();
        Ok(())
    }

    /// Stops tracking obstacle `id`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an unknown id.
    pub fn remove_obstacle(&mut self, id: &str) -> Result<()> {
        let j = self.tracked.find(id)?;
        self.tracked.obstacles.remove(j);
        self.refresh_moving();
        Ok(())
    }

    /// The tracked obstacles, as last measured.
    #[must_use]
    pub fn tracked_obstacles(&self) -> &[TrackedObstacle] {
        &self.tracked.obstacles
    }

    /// Places the moving and tracked obstacles at the planner clock again.
    fn refresh_moving(&mut self) {
        self.set_time(self.schedule.time_s);
    }
}

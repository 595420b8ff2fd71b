//! Obstacles in motion: where they are at a time, and their exact clearance over a step.
//!
//! Over a simulation step a drone moves linearly from `a` (at `t0`) to `b` (at `t1`) and a
//! moving obstacle is translated by the piecewise-linear `D(t)` ([`super::Motion`]), so between
//! the motion's breakpoints the drone's position *relative to the obstacle*,
//! `a + (b - a) (t - t0) / (t1 - t0) - D(t)`, moves linearly too; its closest approach is the
//! exact segment clearance of those relative segments against the obstacle at rest
//! ([`Obstacle::step_clearance`], which the metrics use).
//!
//! The planner's field sees the moving obstacles at one instant: a [`MovingSnapshot`] holds each
//! one's shape and velocity at the planner clock (the field turns its push sideways by the
//! velocity, see [`crate::field::FieldParams::sidestep_normal`]).

use super::{Obstacle, Obstacles};
use crate::geometry::Shape;
use crate::math::{Real, Vec3};

/// One moving obstacle at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingState {
    /// Its shape at that instant.
    pub shape: Shape,
    /// Its velocity (world units / s).
    pub velocity: Vec3,
}

/// The moving obstacles at one instant, in scenario order.
///
/// ```
/// use swarmfield::geometry::{Shape, Sphere};
/// use swarmfield::math::Vec3;
/// use swarmfield::obstacle::{Motion, MovingSnapshot, Obstacle, Obstacles};
/// let ball = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }), motion: Some(Motion::Velocity(Vec3::X)) };
/// let obstacles = Obstacles::new(vec![ball]);
/// let mut now = MovingSnapshot::default();
/// now.update(&obstacles, 2.0);
/// assert_eq!(now.states()[0].shape.center(), Vec3::X * 2.0);
/// assert_eq!(now.states()[0].velocity, Vec3::X);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MovingSnapshot {
    states: Vec<MovingState>,
}

impl MovingSnapshot {
    /// Places every moving obstacle of `obstacles` at time `t` (s).
    pub fn update(&mut self, obstacles: &Obstacles, t: Real) {
        self.states.clear();
        self.states.extend(obstacles.moving().map(|(_, o)| MovingState {
            shape: o.shape_at(t),
            velocity: o.motion.as_ref().map_or(Vec3::ZERO, |m| m.velocity_at(t)),
        }));
    }

    /// Appends states (the planner's tracked obstacles) after the scenario's moving ones.
    pub fn extend(&mut self, states: impl IntoIterator<Item = MovingState>) {
        self.states.extend(states);
    }

    /// The moving obstacles' states, in scenario order.
    #[must_use]
    pub fn states(&self) -> &[MovingState] {
        &self.states
    }

    /// Whether there is no moving obstacle.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }
}

/// A moving obstacle over one step from `t0` to `t1`: its shape at `t0` and how far its
/// reference point travels, for a cheap reach test before [`Obstacle::step_clearance`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMotion {
    /// The shape at the start of the step.
    pub start: Shape,
    /// Distance its reference point travels over the step (world units).
    pub travel: Real,
}

impl Obstacle {
    /// The obstacle's shape at time `t` (s).
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::obstacle::{Motion, Obstacle};
    /// use swarmfield::math::Vec3;
    /// let o = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }), motion: Some(Motion::Velocity(Vec3::X)) };
    /// assert_eq!(o.shape_at(3.0).center(), Vec3::X * 3.0);
    /// ```
    #[must_use]
    pub fn shape_at(&self, t: Real) -> Shape {
        match &self.motion {
            None => self.shape,
            Some(m) => self.shape.translated(m.displacement(t)),
        }
    }

    /// Whether the obstacle moves.
    #[must_use]
    pub fn is_moving(&self) -> bool {
        self.motion.is_some()
    }

    /// Where the obstacle is at `t0` and how far it travels until `t1`.
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::obstacle::{Motion, Obstacle};
    /// use swarmfield::math::Vec3;
    /// let o = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }), motion: Some(Motion::Velocity(Vec3::Y)) };
    /// let m = o.over_step(1.0, 1.5);
    /// assert_eq!((m.start.center(), m.travel), (Vec3::Y, 0.5));
    /// ```
    #[must_use]
    pub fn over_step(&self, t0: Real, t1: Real) -> StepMotion {
        let start = self.shape_at(t0);
        StepMotion { start, travel: self.shape_at(t1).center().distance(start.center()) }
    }

    /// Exact minimum signed surface distance of a point moving linearly from `a` (at `t0`) to
    /// `b` (at `t1`) to the obstacle moving as it does over that interval.
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::obstacle::{Motion, Obstacle};
    /// use swarmfield::math::Vec3;
    /// // A sphere moving +x at 1 unit/s; a point moving along with it never gets closer.
    /// let o = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }), motion: Some(Motion::Velocity(Vec3::X)) };
    /// let d = o.step_clearance(Vec3::new(0.0, 3.0, 0.0), Vec3::new(1.0, 3.0, 0.0), 0.0, 1.0);
    /// assert!((d - 2.0).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn step_clearance(&self, a: Vec3, b: Vec3, t0: Real, t1: Real) -> Real {
        let Some(m) = &self.motion else { return self.shape.segment_distance(a, b) };
        let span = t1 - t0;
        let at = |t: Real| {
            let s = if span > 0.0 { (t - t0) / span } else { 0.0 };
            a.lerp(b, s) - m.displacement(t)
        };
        // The pieces between t0, the breakpoints and t1, in order (nothing is collected: the
        // metrics call this for every drone near a moving obstacle at every step).
        let (mut from, mut least) = (t0, Real::INFINITY);
        for t in m.breakpoints_between(t0, t1).chain(std::iter::once(t1)) {
            least = least.min(self.shape.segment_distance(at(from), at(t)));
            from = t;
        }
        least
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Cuboid;
    use crate::obstacle::{Motion, Waypoint};

    #[test]
    fn step_clearance_matches_time_sampling() {
        let o = Obstacle {
            shape: Shape::Box(Cuboid { center: Vec3::ZERO, size: Vec3::new(1.0, 2.0, 1.0) }),
            motion: Some(Motion::Waypoints(vec![
                Waypoint { time_s: 0.0, position: Vec3::ZERO },
                Waypoint { time_s: 0.4, position: Vec3::new(2.0, 0.0, 0.0) },
                Waypoint { time_s: 1.0, position: Vec3::new(2.0, 3.0, 0.0) },
            ])),
        };
        let (a, b) = (Vec3::new(4.0, -1.0, 0.3), Vec3::new(-1.0, 2.0, 0.0));
        let n = 20_000;
        let sampled = (0..=n)
            .map(|i| {
                let s = f64::from(i) / f64::from(n);
                o.shape_at(s).distance(a.lerp(b, s)).distance
            })
            .fold(f64::INFINITY, f64::min);
        let exact = o.step_clearance(a, b, 0.0, 1.0);
        assert!(exact <= sampled + 1e-12 && sampled - exact < 1e-3, "{exact} vs {sampled}");
    }
}

//! Obstacles, static and moving: one concept that the field, the metrics, the shortcut and the
//! timing all ask through the same calls.
//!
//! An [`Obstacle`] is a [`Shape`] placed at `t = 0` and, for a moving one, a [`Motion`]. What
//! each part of the planner needs from it, in world units:
//! - the field: the signed surface distance and outward normal of the static shapes
//!   ([`Shape::distance`]) and of the moving ones at the planner clock ([`MovingSnapshot`]);
//! - the metrics: the exact clearance over a step, [`Shape::segment_distance`] for a static
//!   obstacle and [`Obstacle::step_clearance`] for a moving one (both move during the step);
//! - the shortcut and the timing, which have no clock of their own: the distance to everything
//!   the obstacle sweeps from `t = 0` on ([`Obstacle::swept_segment_distance`], with the cheap
//!   [`Obstacle::swept_lower_bound`] and the decision [`Obstacle::sweep_clear`]).
//!
//! [`Obstacles`] keeps a scene's obstacles in scenario order and split once into the static
//! ones (indexed by the spatial hierarchy, visited through it) and the moving ones (visited one
//! by one every step).

mod motion;
mod moving;
mod swept;

pub use motion::{Motion, Waypoint};
pub use moving::{MovingSnapshot, MovingState, StepMotion};
pub use swept::path_clear_of_sweeps;

use crate::geometry::{Shape, Sphere};
use crate::math::{Real, Vec3};
use serde::Serialize;

/// One obstacle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Obstacle {
    /// Its shape and placement (at `t = 0` for a moving obstacle).
    pub shape: Shape,
    /// How it moves (`None`: static).
    pub motion: Option<Motion>,
}

/// A scene's obstacles: all of them in scenario order, and the static ones apart.
///
/// ```
/// use swarmfield::geometry::{Shape, Sphere};
/// use swarmfield::math::Vec3;
/// use swarmfield::obstacle::{Motion, Obstacle, Obstacles};
/// let ball = |x: f64, motion| Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::X * x, radius: 1.0 }), motion };
/// let set = Obstacles::new(vec![ball(0.0, None), ball(5.0, Some(Motion::Velocity(Vec3::Y))), ball(9.0, None)]);
/// assert_eq!(set.all().len(), 3);
/// assert_eq!(set.static_obstacles().len(), 2);
/// assert_eq!(set.moving().map(|(j, _)| j).collect::<Vec<_>>(), vec![1]);
/// ```
#[derive(Clone, Debug, Default)]
pub struct Obstacles {
    /// Every obstacle, in scenario order (moving ones at `t = 0`).
    all: Vec<Obstacle>,
    /// The static ones, in scenario order, when some obstacle moves (`None`: every obstacle
    /// is static, and `all` is the list of them, held once).
    fixed: Option<Vec<Obstacle>>,
    /// The static ones as [`Ball`]s, in the same order.
    balls: Vec<Ball>,
}

/// A static obstacle packed for the step's hot loops: a sphere's centre and radius in half a
/// cache line (a whole [`Obstacle`] takes several times that, and a drone's cached obstacles
/// lie anywhere in the scenario's order), or a mark that the obstacle is another shape, to be
/// read from its [`Obstacle`].
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct Ball {
    center: Vec3,
    /// The radius; NaN for a shape that is not a sphere.
    radius: Real,
}

impl Ball {
    /// The packed form of `shape`.
    #[must_use]
    pub(crate) fn of(shape: &Shape) -> Self {
        match shape {
            Shape::Sphere(s) => Self { center: s.center, radius: s.radius },
            _ => Self { center: Vec3::ZERO, radius: Real::NAN },
        }
    }

    /// The sphere, if the obstacle is one.
    #[must_use]
    #[inline]
    pub(crate) fn sphere(&self) -> Option<Sphere> {
        (!self.radius.is_nan()).then_some(Sphere { center: self.center, radius: self.radius })
    }
}

/// Two sets are equal when they hold the same obstacles in the same order (the rest is
/// derived from them).
impl PartialEq for Obstacles {
    fn eq(&self, other: &Self) -> bool {
        self.all == other.all
    }
}

impl Obstacles {
    /// The set of `obstacles` (in scenario order).
    #[must_use]
    pub fn new(obstacles: Vec<Obstacle>) -> Self {
        let fixed = obstacles
            .iter()
            .any(Obstacle::is_moving)
            .then(|| obstacles.iter().filter(|o| !o.is_moving()).cloned().collect::<Vec<_>>());
        let balls = fixed.as_deref().unwrap_or(&obstacles).iter().map(|o| Ball::of(&o.shape)).collect();
        Self { all: obstacles, fixed, balls }
    }

    /// Every obstacle, static and moving, in scenario order (moving ones at `t = 0`).
    #[must_use]
    pub fn all(&self) -> &[Obstacle] {
        &self.all
    }

    /// The static obstacles, in scenario order. Their indices in this slice are the ones the
    /// spatial index and the metrics' static contacts use.
    #[must_use]
    pub fn static_obstacles(&self) -> &[Obstacle] {
        self.fixed.as_deref().unwrap_or(&self.all)
    }

    /// The static obstacles packed ([`Ball`]), one for each of [`Obstacles::static_obstacles`].
    #[must_use]
    pub(crate) fn static_balls(&self) -> &[Ball] {
        &self.balls
    }

    /// The moving obstacles with their index in [`Obstacles::all`].
    pub fn moving(&self) -> impl Iterator<Item = (usize, &Obstacle)> + Clone + '_ {
        self.all.iter().enumerate().filter(|(_, o)| o.is_moving())
    }

    /// Whether any obstacle moves.
    #[must_use]
    pub fn any_moving(&self) -> bool {
        self.fixed.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Cuboid;

    #[test]
    fn the_balls_are_the_static_obstacles_spheres_in_their_order() {
        let ball = |x: Real| Shape::Sphere(Sphere { center: Vec3::X * x, radius: 0.5 + x });
        let cube = Shape::Box(Cuboid { center: Vec3::ZERO, size: Vec3::ONE });
        let set = Obstacles::new(vec![
            Obstacle { shape: ball(1.0), motion: None },
            Obstacle { shape: ball(2.0), motion: Some(Motion::Velocity(Vec3::Y)) },
            Obstacle { shape: cube, motion: None },
            Obstacle { shape: ball(3.0), motion: None },
        ]);
        let spheres: Vec<Option<Sphere>> = set.static_balls().iter().map(Ball::sphere).collect();
        let expected: Vec<Option<Sphere>> = set
            .static_obstacles()
            .iter()
            .map(|o| match o.shape {
                Shape::Sphere(s) => Some(s),
                _ => None,
            })
            .collect();
        assert_eq!(spheres, expected);
        assert_eq!(spheres.len(), 3);
        assert!(spheres[1].is_none());
        // A set equals itself, whatever its packed form holds.
        assert_eq!(set, set.clone());
    }
}

//! The field of moving obstacles.
//!
//! A moving obstacle is a repulsive source like a static one (clearance `rho` to its surface
//! at the planner clock, gain `k1`), with two differences, both for a drone in its path:
//! - the push is turned sideways, out of the obstacle's path ([`FieldParams::sidestep_normal`]);
//! - the goal weight is floored at 1 ([`FieldParams::moving_obstacle_force`]), so a drone that
//!   sits on its goal, where the modified repulsion vanishes, still steps aside.
//!
//! Where the moving obstacles are at that clock is the obstacle module's
//! ([`crate::obstacle::MovingSnapshot`]).

use super::{FieldParams, PreparedWeight, RepulsiveSource, repulsive_force};
use crate::math::{Vec3, unit_or};
use crate::obstacle::MovingSnapshot;

impl FieldParams {
    /// Repulsion on a drone at `p` with goal `goal` of the moving obstacles in `moving` (those
    /// within `rho0`), each pushing along its [`FieldParams::sidestep_normal`].
    ///
    /// ```
    /// use swarmfield::field::FieldParams;
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// use swarmfield::obstacle::{Motion, MovingSnapshot, Obstacle, Obstacles};
    /// use swarmfield::PlannerParams;
    /// let field = FieldParams::from_params(&PlannerParams::default());
    /// let ball = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::X * 3.0, radius: 1.0 }), motion: Some(Motion::Velocity(-Vec3::X)) };
    /// let mut now = MovingSnapshot::default();
    /// now.update(&Obstacles::new(vec![ball]), 0.0);
    /// // Coming head-on: pushed back and to the side.
    /// let f = field.moving_force(Vec3::ZERO, Vec3::ZERO, &now);
    /// assert!(f.x < 0.0 && f.y != 0.0);
    /// ```
    #[must_use]
    pub fn moving_force(&self, p: Vec3, goal: Vec3, moving: &MovingSnapshot) -> Vec3 {
        self.moving_force_with(p, goal, &self.weight.prepared(), moving)
    }

    /// [`FieldParams::moving_force`] with this field's weight prepared by the caller (the
    /// planner keeps it prepared, as for [`FieldParams::total_force`]).
    pub(crate) fn moving_force_with(
        &self,
        p: Vec3,
        goal: Vec3,
        weight: &PreparedWeight,
        moving: &MovingSnapshot,
    ) -> Vec3 {
        if moving.is_empty() {
            return Vec3::ZERO;
        }
        let rho0 = self.influence_distance;
        let sources = moving
            .states()
            .iter()
            .map(|m| {
                let s = self.obstacle_source(&m.shape, p);
                RepulsiveSource { normal: Self::sidestep_normal(s.normal, m.velocity), ..s }
            })
            .filter(|s| s.clearance <= rho0);
        self.moving_obstacle_force_with(p, goal, weight, sources)
    }

    /// Repulsion of moving obstacles on a drone at `p` with goal `goal`.
    ///
    /// A moving obstacle can sweep over a drone that sits on its goal, where the goal weight
    /// `w` (and with it the modified repulsion) vanishes; so its repulsion uses the weight
    /// `max(w, 1)` (the classical field near the goal, the modified one farther out), with
    /// `grad w` where `w > 1` and zero elsewhere: the exact gradient of that potential.
    ///
    /// ```
    /// use swarmfield::field::{FieldParams, RepulsiveSource};
    /// use swarmfield::math::Vec3;
    /// use swarmfield::PlannerParams;
    /// let field = FieldParams::from_params(&PlannerParams::default());
    /// let src = RepulsiveSource { clearance: 0.5, normal: Vec3::X, gain: 9.0 };
    /// // At its goal the drone is still pushed away.
    /// assert!(field.moving_obstacle_force(Vec3::ZERO, Vec3::ZERO, [src]).x > 0.0);
    /// ```
    #[must_use]
    pub fn moving_obstacle_force(
        &self,
        p: Vec3,
        goal: Vec3,
        sources: impl IntoIterator<Item = RepulsiveSource>,
    ) -> Vec3 {
        self.moving_obstacle_force_with(p, goal, &self.weight.prepared(), sources)
    }

    /// [`FieldParams::moving_obstacle_force`] with this field's weight prepared by the caller.
    fn moving_obstacle_force_with(
        &self,
        p: Vec3,
        goal: Vec3,
        weight: &PreparedWeight,
        sources: impl IntoIterator<Item = RepulsiveSource>,
    ) -> Vec3 {
        let (w, grad_w) = weight.eval(p - goal);
        let (w, grad_w) = if w >= 1.0 { (w, grad_w) } else { (1.0, Vec3::ZERO) };
        sources
            .into_iter()
            .map(|source| repulsive_force(&source, self.influence_distance, self.rho_min(), w, grad_w))
            .sum()
    }

    /// The direction in which a moving obstacle pushes a drone: its outward normal `n`, turned
    /// sideways for a drone ahead of the obstacle (`c = n . u_hat > 0` for the obstacle
    /// velocity `u`): `unit(n + c s)` with `s` the unit of `n - c u_hat`, the way out of the
    /// obstacle's path (`u_hat x z`, or any perpendicular for a vertical `u`, exactly head-on).
    /// Pushed along `n` alone, a drone in the path is driven ahead of the obstacle for as long as
    /// it moves; pushed sideways alone, nothing holds it off the obstacle when something else
    /// pushes it back. Head-on the push is 45 degrees between away and sideways; at `c = 0` it is
    /// `n`, so the direction is continuous off the obstacle's axis.
    ///
    /// ```
    /// use swarmfield::field::FieldParams;
    /// use swarmfield::math::Vec3;
    /// // Straight ahead of an obstacle moving +x: half away, half to the side (u x z = -y).
    /// let d = FieldParams::sidestep_normal(Vec3::X, Vec3::X);
    /// assert!((d - Vec3::new(1.0, -1.0, 0.0).normalize()).length() < 1e-12);
    /// // Beside or behind it: the plain normal.
    /// assert_eq!(FieldParams::sidestep_normal(Vec3::Y, Vec3::X), Vec3::Y);
    /// ```
    #[must_use]
    pub fn sidestep_normal(normal: Vec3, obstacle_velocity: Vec3) -> Vec3 {
        let u = unit_or(obstacle_velocity, Vec3::ZERO);
        let along = normal.dot(u);
        if along <= 0.0 {
            return normal;
        }
        let fallback = unit_or(u.cross(Vec3::Z), u.any_orthonormal_vector());
        let side = unit_or(normal - u * along, fallback);
        unit_or(normal + side * along, normal)
    }
}

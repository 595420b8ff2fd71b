//! The kinematic model: a point mass with speed and acceleration limits.
//!
//! Each step of length `dt` (seconds):
//! 1. the APF force `F` (plus any escape push) is read as a desired velocity with unit
//!    mobility: `v_des = F` in world units per second;
//! 2. the component of `v_des` toward the goal is limited to
//!    `min(sqrt(2 a_max rho_g), rho_g / dt)` so the drone can brake to a stop at its goal and
//!    never jumps past it in one step (an arrival limit; lateral motion is not limited). The
//!    curve is continuous-time: in steps of `dt` the velocity tracks it a little late, so a fast
//!    drone can enter its goal's tolerance faster than it can stop from (the timed trajectory
//!    comes back to the goal, [`crate::timing::smooth::Flight::returning_to`]);
//! 3. `|v_des| <= v_max`;
//! 4. the velocity moves toward `v_des` by at most `a_max dt`: `v' = v + clamp(v_des - v, a_max dt)`,
//!    then `|v'| <= v_max`;
//! 5. the position follows with semi-implicit Euler: `x' = x + v' dt`.
//!
//! Steps 1-4 are what the online [`crate::Planner`] returns as a velocity command; step 5 is
//! the batch simulation's vehicle (a user's autopilot in the online case).
//!
//! Each drone has its own `v_max` and `a_max` ([`crate::DroneLimits`]); `dt` is the planner's.
//! A force that is not finite (which validated parameters and states cannot produce) is read as
//! zero here so that the command stays finite, and the planner refuses the step
//! ([`crate::Planner::command`] returns an error naming the drone): a drone never brakes on a
//! NaN without a diagnostic.

use crate::math::{Real, Vec3, clamp_length, unit_or};
use crate::params::DroneLimits;

/// Limits of the point-mass model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    /// Step length (s).
    pub dt: Real,
    /// Speed limit (world units / s).
    pub max_speed: Real,
    /// Acceleration limit (world units / s^2).
    pub max_accel: Real,
}

impl Kinematics {
    /// The limits of a drone with `limits`, stepped every `dt` seconds.
    ///
    /// ```
    /// use swarmfield::kinematics::Kinematics;
    /// use swarmfield::PlannerParams;
    /// let k = Kinematics::for_drone(0.05, &PlannerParams::default().drone_limits());
    /// assert_eq!(k, Kinematics { dt: 0.05, max_speed: 2.0, max_accel: 6.0 });
    /// ```
    #[must_use]
    pub fn for_drone(dt: Real, limits: &DroneLimits) -> Self {
        Self { dt, max_speed: limits.max_speed, max_accel: limits.max_accel }
    }

    /// The velocity for the next step, from the force, the current velocity and the offset to
    /// the goal (`goal - position`).
    ///
    /// ```
    /// use swarmfield::kinematics::Kinematics;
    /// use swarmfield::math::Vec3;
    /// let k = Kinematics { dt: 0.05, max_speed: 2.0, max_accel: 6.0 };
    /// // From rest, a huge force only buys a_max * dt of speed in one step.
    /// let v = k.velocity_command(Vec3::X * 1e6, Vec3::ZERO, Vec3::X * 10.0);
    /// assert!((v.x - 0.3).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn velocity_command(&self, force: Vec3, velocity: Vec3, to_goal: Vec3) -> Vec3 {
        let rho_g = to_goal.length();
        let mut desired = if force.is_finite() { force } else { Vec3::ZERO };
        let g_hat = unit_or(to_goal, Vec3::ZERO);
        let arrival_cap = (2.0 * self.max_accel * rho_g).sqrt().min(rho_g / self.dt);
        let along = desired.dot(g_hat);
        if along > arrival_cap {
            desired -= g_hat * (along - arrival_cap);
        }
        desired = clamp_length(desired, self.max_speed);
        let velocity = if velocity.is_finite() { velocity } else { Vec3::ZERO };
        let dv = clamp_length(desired - velocity, self.max_accel * self.dt);
        clamp_length(velocity + dv, self.max_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_respects_limits() {
        let k = Kinematics { dt: 0.05, max_speed: 2.0, max_accel: 6.0 };
        let v0 = Vec3::new(1.9, 0.3, 0.0);
        let v = k.velocity_command(Vec3::new(-50.0, 80.0, 3.0), v0, Vec3::X * 7.0);
        assert!(v.length() <= 2.0 + 1e-12);
        assert!((v - v0).length() <= 6.0 * 0.05 + 1e-12);
    }

    #[test]
    fn arrival_limit_never_overshoots_from_rest() {
        let k = Kinematics { dt: 0.05, max_speed: 2.0, max_accel: 6.0 };
        let v = k.velocity_command(Vec3::X * 1e3, Vec3::X * 0.3, Vec3::X * 0.01);
        assert!(v.x * k.dt <= 0.01 + 1e-12);
    }

    #[test]
    fn non_finite_inputs_give_finite_command() {
        let k = Kinematics { dt: 0.05, max_speed: 2.0, max_accel: 6.0 };
        let v = k.velocity_command(Vec3::splat(f64::NAN), Vec3::splat(f64::INFINITY), Vec3::X);
        assert!(v.is_finite());
    }
}

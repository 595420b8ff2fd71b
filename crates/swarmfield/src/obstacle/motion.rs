//! How an obstacle moves: a constant `velocity = [vx, vy, vz]` or timed
//! `waypoints = [[t, x, y, z], ...]`.
//!
//! The obstacle's shape is stored at its position at `t = 0`; at time `t` it is translated by
//! `D(t) = X(t) - X(0)` where `X(t)` is its reference point (a sphere's or box's `center`, a
//! cylinder's `base`):
//! - velocity: `X(t) = X(0) + v t`;
//! - waypoints `(t_k, x_k)`: `X(t)` is linear between consecutive waypoints, `x_0` before the
//!   first and the last position after the last (it stays still).
//!
//! Both motions are piecewise linear in time ([`Motion::breakpoints`] lists the corners), which
//! is what makes the exact step clearance of [`super::moving`] and the swept sets of
//! [`super::swept`] possible.

use crate::math::{Real, Vec3};
use serde::Serialize;

/// One timed waypoint of a moving obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Waypoint {
    /// Time (s).
    pub time_s: Real,
    /// Position of the reference point.
    pub position: Vec3,
}

/// How an obstacle moves.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// Constant velocity (world units / s) from `t = 0`.
    Velocity(Vec3),
    /// Timed waypoints, strictly increasing in time, at least one.
    Waypoints(Vec<Waypoint>),
}

impl Motion {
    /// Position of the reference point at `t` for waypoints.
    fn waypoint_position(w: &[Waypoint], t: Real) -> Vec3 {
        let (Some(first), Some(last)) = (w.first(), w.last()) else { return Vec3::ZERO };
        if t <= first.time_s {
            return first.position;
        }
        if t >= last.time_s {
            return last.position;
        }
        let k = w.partition_point(|p| p.time_s <= t).clamp(1, w.len() - 1);
        let (a, b) = (w[k - 1], w[k]);
        let s = ((t - a.time_s) / (b.time_s - a.time_s)).clamp(0.0, 1.0);
        a.position.lerp(b.position, s)
    }

    /// The displacement `D(t) = X(t) - X(0)`.
    ///
    /// ```
    /// use swarmfield::obstacle::{Motion, Waypoint};
    /// use swarmfield::math::Vec3;
    /// let m = Motion::Waypoints(vec![
    ///     Waypoint { time_s: 1.0, position: Vec3::ZERO },
    ///     Waypoint { time_s: 3.0, position: Vec3::X * 4.0 },
    /// ]);
    /// assert_eq!(m.displacement(2.0), Vec3::X * 2.0);
    /// assert_eq!(m.displacement(9.0), Vec3::X * 4.0);
    /// assert_eq!(Motion::Velocity(Vec3::Y).displacement(2.5), Vec3::Y * 2.5);
    /// ```
    #[must_use]
    pub fn displacement(&self, t: Real) -> Vec3 {
        match self {
            Self::Velocity(v) => *v * t,
            Self::Waypoints(w) => Self::waypoint_position(w, t) - Self::waypoint_position(w, 0.0),
        }
    }

    /// The velocity at `t` (world units / s): constant, or that of the current waypoint leg
    /// (zero before the first and after the last waypoint).
    ///
    /// ```
    /// use swarmfield::obstacle::{Motion, Waypoint};
    /// use swarmfield::math::Vec3;
    /// let m = Motion::Waypoints(vec![
    ///     Waypoint { time_s: 0.0, position: Vec3::ZERO },
    ///     Waypoint { time_s: 2.0, position: Vec3::X * 4.0 },
    /// ]);
    /// assert_eq!(m.velocity_at(1.0), Vec3::X * 2.0);
    /// assert_eq!(m.velocity_at(3.0), Vec3::ZERO);
    /// ```
    #[must_use]
    pub fn velocity_at(&self, t: Real) -> Vec3 {
        match self {
            Self::Velocity(v) => *v,
            Self::Waypoints(w) => {
                let (Some(first), Some(last)) = (w.first(), w.last()) else { return Vec3::ZERO };
                if t < first.time_s || t >= last.time_s {
                    return Vec3::ZERO;
                }
                let k = w.partition_point(|p| p.time_s <= t).clamp(1, w.len() - 1);
                (w[k].position - w[k - 1].position) / (w[k].time_s - w[k - 1].time_s)
            }
        }
    }

    /// The reference point's position at `t = 0` for waypoints.
    #[must_use]
    pub fn waypoints_origin(&self) -> Option<Vec3> {
        match self {
            Self::Velocity(_) => None,
            Self::Waypoints(w) => Some(Self::waypoint_position(w, 0.0)),
        }
    }

    /// Times strictly inside `(t0, t1)` at which the motion changes velocity, in order.
    #[must_use]
    pub fn breakpoints(&self, t0: Real, t1: Real) -> Vec<Real> {
        self.breakpoints_between(t0, t1).collect()
    }

    /// [`Motion::breakpoints`] without collecting them (a step's metrics read them per drone).
    pub(crate) fn breakpoints_between(&self, t0: Real, t1: Real) -> impl Iterator<Item = Real> + '_ {
        let waypoints: &[Waypoint] = match self {
            Self::Velocity(_) => &[],
            Self::Waypoints(w) => w,
        };
        waypoints.iter().map(|p| p.time_s).filter(move |&t| t > t0 && t < t1)
    }

    /// The path of the displacement from `t = 0` on: linear pieces, the last one a ray
    /// (`(point, direction, true)`) for a velocity.
    pub(super) fn swept_pieces(&self) -> Vec<(Vec3, Vec3, bool)> {
        match self {
            Self::Velocity(v) => vec![(Vec3::ZERO, *v, true)],
            Self::Waypoints(w) => {
                let mut pts = vec![Vec3::ZERO];
                pts.extend(w.iter().filter(|p| p.time_s > 0.0).map(|p| self.displacement(p.time_s)));
                if pts.len() == 1 {
                    return vec![(Vec3::ZERO, Vec3::ZERO, false)];
                }
                pts.windows(2).map(|p| (p[0], p[1], false)).collect()
            }
        }
    }
}

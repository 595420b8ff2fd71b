//! The flown path, smoothed with the flight's own timing: a uniform cubic B-spline through the
//! recorded positions.
//!
//! The flight is `x_k` at `k dt` (the simulation's steps), with `|x_(k+1) - x_k| <= v_max dt`
//! and a velocity change of at most `a_max dt` per step (the kinematic model). The smoothed
//! trajectory is the uniform cubic B-spline with knot spacing `h = m dt` whose control points
//! are recorded positions, `P_j = z(j h - D)`, with `z` the flight, at rest at `x_0` before it
//! starts and ended by a braking phase (below), and `D` a lag common to the swarm. Because every
//! control point is a recorded position:
//! - **speed**: the velocity's control points `(P_(j+1) - P_j) / h` are mean velocities of the
//!   flight over `m` steps, so `|v| <= v_max` (the curve's derivative lies in their hull);
//! - **acceleration**: its control points `(P_(j+2) - 2 P_(j+1) + P_j) / h^2` are differences of
//!   two such means `h` apart, at most `m a_max dt / h = a_max`;
//! - **rest**: before the lag the control points all equal `x_0` (at rest at the start, with
//!   zero velocity and acceleration, the spline being twice continuously differentiable), and
//!   after the braking phase they all equal its end point;
//! - **swarm**: every drone's curve is the same weighted average (the B-spline basis, with the
//!   same lag) of its own flight, so relative positions follow the flight's relative positions.
//!
//! The flight ends when every drone is inside its goal tolerance, some still moving. Each
//! drone's record is cut where it stays within [`SETTLE_DISTANCE`] of its last position for the
//! rest of the flight, then brakes along its last velocity by `a_max dt` per step until at rest.
//! The jerk of a cubic B-spline is constant on each span; with `max_jerk`, `m` grows until it
//! holds. Clearance and separation are not implied by the construction: the caller certifies
//! them ([`super::certify`], [`super::separation`]) and refines `m` where needed.

use super::{Piece, TimedTrajectory, piece::COEFFS, trajectory::PathSource};
use crate::math::{Real, Vec3};
use crate::sim::StepClock;

/// A drone whose remaining flight stays this close to its last position is taken as settled
/// (world units).
pub const SETTLE_DISTANCE: Real = 1e-3;

/// The recorded flight of one drone, cut where it settles and ended by braking to rest.
#[derive(Clone, Debug, PartialEq)]
pub struct Flight {
    /// Positions every `dt_s` from `t = 0`, ending at rest.
    pub points: Vec<Vec3>,
    /// Step (s).
    pub dt_s: Real,
}

impl Flight {
    /// The flight `positions` (every `dt_s` from 0), cut where it settles and ended by braking
    /// at `max_accel`.
    ///
    /// ```
    /// use swarmfield::timing::smooth::Flight;
    /// use swarmfield::math::Vec3;
    /// // Moving at 1 unit/s when the record ends: braking at 6 units/s^2 with dt 0.1 adds a step.
    /// let f = Flight::new(&[Vec3::ZERO, Vec3::X * 0.1, Vec3::X * 0.2], 0.1, 6.0);
    /// assert_eq!(f.points.len(), 4);
    /// assert!((f.points[3].x - 0.24).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn new(positions: &[Vec3], dt_s: Real, max_accel: Real) -> Self {
        let Some(&last) = positions.last() else { return Self { points: Vec::new(), dt_s } };
        // The first index from which the record stays within SETTLE_DISTANCE of its end.
        let mut cut = positions.len() - 1;
        while cut > 0 && positions[cut - 1].distance(last) <= SETTLE_DISTANCE {
            cut -= 1;
        }
        let mut points = positions[..=cut].to_vec();
        let mut v = if cut > 0 { (positions[cut] - positions[cut - 1]) / dt_s } else { Vec3::ZERO };
        let step = max_accel * dt_s;
        let mut p = positions[cut];
        while v.length() > 0.0 {
            let speed = v.length();
            v *= (1.0 - step / speed).max(0.0);
            if v == Vec3::ZERO || !v.is_finite() {
                break;
            }
            p += v * dt_s;
            points.push(p);
        }
        Self { points, dt_s }
    }

    /// Steps from the start to the end of the motion.
    #[must_use]
    pub fn steps(&self) -> usize {
        self.points.len().saturating_sub(1)
    }

    /// The position at step `k` (at rest before 0 and after the end).
    fn at(&self, k: isize) -> Vec3 {
        let last = self.points.len().saturating_sub(1);
        let i = usize::try_from(k.max(0)).unwrap_or(0).min(last);
        self.points.get(i).copied().unwrap_or(Vec3::ZERO)
    }
}

/// The span count of the smoothed flight with knot spacing `m` steps and lag `lag_steps`.
fn span_range(flight: &Flight, m: usize, lag_steps: usize) -> (isize, isize) {
    let m = m as isize;
    let lag = lag_steps as isize;
    let steps = flight.steps() as isize;
    // P_j = z(j m - lag) leaves x_0 at j_a = floor(lag / m) + 1 and reaches the end point for
    // good at j_b = ceil((steps + lag) / m); span k uses P_(k-1) .. P_(k+2).
    let j_a = lag.div_euclid(m) + 1;
    let j_b = (steps + lag + m - 1).div_euclid(m);
    (j_a - 2, j_b)
}

/// The smallest knot spacing (in steps, at least 1) that keeps the flight, smoothed with lag
/// `lag_steps`, within `max_pieces` pieces.
#[must_use]
pub fn spacing_for(flight: &Flight, max_pieces: usize, lag_steps: usize) -> usize {
    let mut m = flight.steps().div_ceil(max_pieces.saturating_sub(3).max(1)).max(1);
    while m < flight.steps().max(1) {
        let (lo, hi) = span_range(flight, m, lag_steps.max(m));
        if usize::try_from(hi - lo + 1).unwrap_or(usize::MAX) <= max_pieces {
            break;
        }
        m += 1;
    }
    m
}

/// The smoothed flight: the uniform cubic B-spline with knot spacing `m` steps over the
/// recorded positions lagged by `lag_steps >= m` steps (see the module docs).
///
/// ```
/// use swarmfield::timing::smooth::{Flight, smoothed};
/// use swarmfield::math::Vec3;
/// // Accelerating at 2 units/s^2 for 1 s, then cruising at 2 units/s for 2 s.
/// let dt = 0.05;
/// let mut x = vec![Vec3::ZERO];
/// for k in 1..=60 {
///     let v = (k as f64 * 2.0 * dt).min(2.0);
///     x.push(x[k - 1] + Vec3::X * v * dt);
/// }
/// let flight = Flight::new(&x, dt, 6.0);
/// let t = smoothed(&flight, 5, 5);
/// assert!(t.max_speed() <= 2.0 + 1e-9);
/// assert!(t.max_velocity_jump() < 1e-9);
/// assert!(t.end().distance(*flight.points.last().unwrap()) < 1e-9);
/// assert!(t.position(0.0) == Vec3::ZERO && t.velocity(0.0) == Vec3::ZERO);
/// ```
#[must_use]
pub fn smoothed(flight: &Flight, m: usize, lag_steps: usize) -> TimedTrajectory {
    let start = flight.at(0);
    let m = m.max(1);
    let lag = lag_steps.max(m);
    let h = m as Real * flight.dt_s;
    // Knots on the steps' clean-decimal clock (0.65, not 0.6500000000000001), as the frames.
    let clock = StepClock::new(flight.dt_s);
    let knot = |k: isize| clock.time_s(usize::try_from(k).unwrap_or(0) * m);
    let control = |j: isize| flight.at(j * m as isize - lag as isize);
    let (lo, hi) = span_range(flight, m, lag);
    let moving = |k: isize| {
        let [p0, p1, p2, p3] = [control(k - 1), control(k), control(k + 1), control(k + 2)];
        !(p0 == p1 && p1 == p2 && p2 == p3)
    };
    // Constant spans before the first motion and after the last are the rests at the ends;
    // those in between are holds and stay, so the pieces are contiguous.
    let (Some(lo), Some(hi)) = ((lo..=hi).find(|&k| moving(k)), (lo..=hi).rev().find(|&k| moving(k))) else {
        return TimedTrajectory::at_rest(PathSource::Flown, start);
    };
    let mut pieces = Vec::new();
    for k in lo..=hi {
        let [p0, p1, p2, p3] = [control(k - 1), control(k), control(k + 1), control(k + 2)];
        // The span's Bézier control points ((p0 + 4 p1 + p2) / 6, (2 p1 + p2) / 3, ...), written
        // as offsets so that equal neighbours give the point itself, bit for bit (the rests),
        // then its power coefficients in tau = t - k h.
        let b0 = p1 + (p0 - p1 * 2.0 + p2) / 6.0;
        let b1 = p1 + (p2 - p1) / 3.0;
        let b2 = p2 + (p1 - p2) / 3.0;
        let b3 = p2 + (p1 - p2 * 2.0 + p3) / 6.0;
        let mut coeffs = [Vec3::ZERO; COEFFS];
        coeffs[0] = b0;
        coeffs[1] = (b1 - b0) * (3.0 / h);
        coeffs[2] = (b2 - b1 * 2.0 + b0) * (3.0 / (h * h));
        coeffs[3] = (b3 - b2 * 3.0 + b1 * 3.0 - b0) / (h * h * h);
        pieces.push(Piece { t0: knot(k), t1: knot(k + 1), coeffs });
    }
    let start_delay_s = pieces.first().map_or(0.0, |p| p.t0);
    TimedTrajectory { source: PathSource::Flown, start_delay_s, start, pieces }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wiggly flight within the kinematic limits: accelerations of a_max in turning
    /// directions, speed clamped.
    fn wiggly(steps: usize, dt: f64) -> Vec<Vec3> {
        let (v_max, a_max) = (2.0, 6.0);
        let mut x = vec![Vec3::new(1.0, 2.0, 3.0)];
        let mut v = Vec3::ZERO;
        for k in 0..steps {
            let a = k as f64 * 0.37;
            let dv = Vec3::new(a.cos(), a.sin(), (0.5 * a).sin()).normalize() * a_max * dt;
            v += dv;
            if v.length() > v_max {
                v *= v_max / v.length();
            }
            let last = x[x.len() - 1];
            x.push(last + v * dt);
        }
        x
    }

    #[test]
    fn smoothing_keeps_the_kinematic_limits() {
        for &(steps, m) in &[(200, 4), (300, 9), (97, 1), (50, 50)] {
            let flight = Flight::new(&wiggly(steps, 0.05), 0.05, 6.0);
            let t = smoothed(&flight, m, m);
            assert!(t.max_speed() <= 2.0 * (1.0 + 1e-9), "{m}: speed {}", t.max_speed());
            let accel = t.max_derivative(2);
            assert!(accel <= 6.0 * (1.0 + 1e-9), "{m}: accel {accel}");
            assert!(t.max_velocity_jump() < 1e-9 && t.max_position_gap() < 1e-9);
            assert_eq!(t.start, flight.points[0]);
            assert!(t.end().distance(*flight.points.last().unwrap()) < 1e-9);
        }
    }

    #[test]
    fn spacing_fits_the_piece_budget() {
        let flight = Flight::new(&wiggly(1055, 0.05), 0.05, 6.0);
        for budget in [31, 20, 8] {
            let m = spacing_for(&flight, budget, 0);
            let t = smoothed(&flight, m, m);
            assert!(t.pieces.len() <= budget, "{budget}: {} pieces", t.pieces.len());
        }
    }

    #[test]
    fn a_common_lag_starts_later_drones_at_rest() {
        let flight = Flight::new(&wiggly(100, 0.05), 0.05, 6.0);
        let t = smoothed(&flight, 3, 9);
        assert!(t.start_delay_s > 0.0);
        assert_eq!(t.position(t.start_delay_s), flight.points[0]);
    }
}

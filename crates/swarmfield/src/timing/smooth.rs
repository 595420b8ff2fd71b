//! The flown path, smoothed with the flight's own timing: a cubic B-spline through the recorded
//! positions.
//!
//! The flight is `x_k` at `k dt` (the simulation's steps), with `|x_(k+1) - x_k| <= v_max dt`
//! and a velocity change of at most `a_max dt` per step (the kinematic model). The smoothed
//! trajectory is a cubic B-spline ([`super::bspline`]) with knots `q_i` on the steps, delayed
//! by a lag `D` common to the swarm. Each control point is the flight at its Greville abscissa
//! `xi_j = (q_(j+1) + q_(j+2) + q_(j+3)) / 3` (the flight is linear between steps, at rest at
//! `x_0` before it starts and ended by a braking phase, below). Because every control point is
//! a point of the flight:
//! - **speed**: the velocity's control points `3 (P_(j+1) - P_j) / (q_(j+4) - q_(j+1))` are mean
//!   velocities of the flight between two abscissae, so `|v| <= v_max` (the derivative lies in
//!   their hull);
//! - **acceleration**: with uniform knots `h = m dt` apart its control points are differences
//!   of two such means `h` apart, at most `m a_max dt / h = a_max`;
//! - **rest**: before the lag the control points all equal `x_0` (at rest at the start, with
//!   zero velocity and acceleration, the spline being twice continuously differentiable), and
//!   after the braking phase they all equal its end point;
//! - **swarm**: with the same knots and lag, every drone's curve is the same weighted average of
//!   its own flight, so relative positions follow the flight's relative positions.
//!
//! A B-spline through samples lags curvature by about `h^2 a / 6`. Where the knots are uniform
//! the control points are **sharpened**, `P_j = x(xi_j) - (x(xi_(j-1)) - 2 x(xi_j) +
//! x(xi_(j+1))) / 6`, which makes the spline reproduce cubics (an error of order `h^4`), as long
//! as the control polygon keeps the limits: where a difference of it exceeds `max_speed`,
//! `max_accel` or `max_jerk`, the points involved go back to their samples, until none does.
//! Where a piece is not certified clear of an obstacle ([`super::certify`]), its span is split
//! at its middle step ([`refined`]): the curve follows the flight more closely there only.
//!
//! The flight ends when every drone is inside its goal tolerance, some still moving. Each
//! drone's record is cut where it stays within [`SETTLE_DISTANCE`] of its last position for the
//! rest of the flight, then brakes along its last velocity by `a_max dt` per step until at rest;
//! where that stops outside the goal's tolerance the flight ended within, it comes back to the
//! goal ([`Flight::returning_to`]).

use super::blend::PathLimits;
use super::bspline::CubicSpline;
use super::{TimedTrajectory, trajectory::PathSource};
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

    /// The flight ended at `goal` where its braking phase stops outside `tolerance` of it: a
    /// step at rest where the braking stops, then a rest-to-rest move along the line to `goal`
    /// (a triangular speed profile whose speed changes by at most `max_accel dt` per step and
    /// never exceeds `max_speed`), ending at `goal` exactly. Unchanged where the braking stops
    /// within `tolerance`, or where the limits are not positive.
    ///
    /// A drone enters its goal's tolerance, and the flight may end there, still moving. The
    /// arrival limit `sqrt(2 a_max rho_g)` ([`crate::kinematics`]) is continuous-time and in
    /// steps of `dt` the velocity tracks it late, so braking along its last velocity can stop
    /// past the goal (0.124 past it for a lone drone at `max_speed = 5`, `max_accel = 3`,
    /// tolerance 0.1), outside the tolerance the flight was measured against. The move back is
    /// what the drone would fly to settle there.
    ///
    /// ```
    /// use swarmfield::timing::smooth::Flight;
    /// use swarmfield::math::Vec3;
    /// // At 2 units/s, 0.05 before a goal with tolerance 0.1: braking at 6 units/s^2 stops
    /// // 0.235 past it; the flight comes back and ends at the goal, at rest.
    /// let f = Flight::new(&[Vec3::X * 0.85, Vec3::X * 0.95], 0.05, 6.0);
    /// let goal = Vec3::X;
    /// assert!(f.points.last().unwrap().distance(goal) > 0.1);
    /// let back = f.clone().returning_to(goal, 0.1, 2.0, 6.0);
    /// assert_eq!(*back.points.last().unwrap(), goal);
    /// assert_eq!(back.points[..f.points.len()], f.points[..]);
    /// ```
    #[must_use]
    pub fn returning_to(mut self, goal: Vec3, tolerance: Real, max_speed: Real, max_accel: Real) -> Self {
        let step = max_accel * self.dt_s;
        let Some(&stop) = self.points.last() else { return self };
        let gap = goal - stop;
        let distance = gap.length();
        if distance <= tolerance || !(step > 0.0 && max_speed > 0.0 && distance.is_finite()) {
            return self;
        }
        // Moves of c dt min(j, n + 1 - j), j = 1..=n: n dt c T(n) in all, peak speed c ceil(n / 2).
        let total = |n: usize| {
            let k = (n / 2) as Real;
            if n.is_multiple_of(2) { k * (k + 1.0) } else { (k + 1.0) * (k + 1.0) }
        };
        let reach = |n: usize| self.dt_s * total(n) * step.min(max_speed / n.div_ceil(2) as Real);
        let Some(n) = (1..=1_000_000).find(|&n| reach(n) >= distance) else { return self };
        let c = distance / (self.dt_s * total(n));
        let direction = gap / distance;
        self.points.push(stop);
        let mut travelled = 0.0;
        for j in 1..n {
            travelled += j.min(n + 1 - j) as Real;
            self.points.push(stop + direction * (c * self.dt_s * travelled));
        }
        self.points.push(goal);
        self
    }

    /// Steps from the start to the end of the motion.
    #[must_use]
    pub fn steps(&self) -> usize {
        self.points.len().saturating_sub(1)
    }

    /// The position at step `s` (fractional: linear between steps; at rest before 0 and after
    /// the end).
    fn at(&self, s: Real) -> Vec3 {
        let Some(&last) = self.points.last() else { return Vec3::ZERO };
        if s <= 0.0 {
            return self.points[0];
        }
        let k = s.floor();
        let i = k as usize;
        if i + 1 >= self.points.len() {
            return last;
        }
        let f = s - k;
        if f == 0.0 { self.points[i] } else { self.points[i] + (self.points[i + 1] - self.points[i]) * f }
    }
}

/// Uniform knots `m` steps apart, from well before the start to well after the end: the first
/// and last spans are rests (their control points all the start or all the end, sharpened ones
/// included), trimmed from the trajectory.
#[must_use]
pub fn uniform_knots(flight: &Flight, m: usize) -> Vec<isize> {
    let m = m.max(1) as isize;
    let spans = (flight.steps() as isize + m - 1).div_euclid(m);
    (-4..=spans + 6).map(|i| i * m).collect()
}

/// The knots with spans `spans` (indices into the knots: span `k` is `[q_k, q_(k+1)]`) split at
/// their middle step; `None` when none of them is two steps long or more.
#[must_use]
pub fn refined(knots: &[isize], spans: &[usize]) -> Option<Vec<isize>> {
    let mut out = knots.to_vec();
    let mut any = false;
    for &k in spans.iter().rev() {
        let (a, b) = (knots[k], knots[k + 1]);
        if b - a >= 2 {
            out.insert(k + 1, a + (b - a) / 2);
            any = true;
        }
    }
    any.then_some(out)
}

/// The smallest uniform knot spacing (in steps, at least 1) that keeps the smoothed flight
/// within `max_pieces` pieces.
#[must_use]
pub fn spacing_for(flight: &Flight, max_pieces: usize) -> usize {
    // With spacing m the motion spans at most ceil(steps / m) + 3 spans.
    flight.steps().div_ceil(max_pieces.saturating_sub(3).max(1)).max(1)
}

/// The control points on `knots`: the flight at the Greville abscissae, sharpened where the
/// knots are uniform, the window is within the motion and the limits allow (see the module
/// docs).
fn control_points(flight: &Flight, knots: &[isize], limits: &PathLimits) -> Vec<Vec3> {
    let n = knots.len() - 4;
    let xi = |j: usize| (knots[j + 1] + knots[j + 2] + knots[j + 3]) as Real / 3.0;
    let samples: Vec<Vec3> = (0..n).map(|j| flight.at(xi(j))).collect();
    let uniform = |j: usize| {
        j >= 1 && j + 5 < knots.len() && {
            let h = knots[j] - knots[j - 1];
            (j..j + 5).all(|i| knots[i + 1] - knots[i] == h)
        }
    };
    // Not where the window reaches the rests either: the motion starts and ends where the
    // plain spline's does.
    let end = flight.steps() as Real;
    let mut sharp: Vec<bool> = (0..n).map(|j| j + 1 < n && uniform(j) && xi(j - 1) > 0.0 && xi(j + 1) < end).collect();
    let build = |sharp: &[bool]| -> Vec<Vec3> {
        (0..n)
            .map(|j| {
                if sharp[j] {
                    let (a, b, c) = (samples[j - 1], samples[j], samples[j + 1]);
                    b - (a - b * 2.0 + c) / 6.0
                } else {
                    samples[j]
                }
            })
            .collect()
    };
    let limit = |order: usize| match order {
        1 => Some(limits.max_speed),
        2 => Some(limits.max_accel),
        _ => limits.max_jerk,
    };
    let mut points = build(&sharp);
    // Each round unsharpens at least one point, so this ends (with the plain samples at worst).
    loop {
        let spline = CubicSpline { knots: knots.to_vec(), points: points.clone() };
        let mut changed = false;
        for order in 1..=3 {
            let Some(max) = limit(order) else { continue };
            for (j, q) in spline.derivative_points(order, flight.dt_s).iter().enumerate() {
                let involved = &mut sharp[j..=(j + order).min(n - 1)];
                if q.length() > max && involved.iter().any(|&x| x) {
                    involved.iter_mut().for_each(|x| *x = false);
                    changed = true;
                }
            }
        }
        if !changed {
            return points;
        }
        points = build(&sharp);
    }
}

/// The smoothed flight on `knots`, lagged by `lag_steps` (at least the first spans' length, so
/// that it starts at `t >= 0`), and the index of the knot span its first piece covers.
#[must_use]
pub fn smoothed_on(
    flight: &Flight,
    knots: &[isize],
    lag_steps: usize,
    limits: &PathLimits,
) -> (TimedTrajectory, usize) {
    let start = flight.at(0.0);
    let points = control_points(flight, knots, limits);
    let clock = StepClock::new(flight.dt_s);
    let spline = CubicSpline { knots: knots.to_vec(), points };
    match spline.pieces(lag_steps, &clock) {
        None => (TimedTrajectory::at_rest(PathSource::Flown, start), 0),
        Some((first, pieces)) => {
            let start_delay_s = pieces.first().map_or(0.0, |p| p.t0);
            (TimedTrajectory { source: PathSource::Flown, start_delay_s, start, pieces }, first)
        }
    }
}

/// The smoothed flight with uniform knots `m` steps apart, lagged by `lag_steps >= m` steps
/// (see the module docs).
///
/// ```
/// use swarmfield::timing::smooth::{Flight, smoothed};
/// use swarmfield::timing::blend::PathLimits;
/// use swarmfield::math::Vec3;
/// // Accelerating at 2 units/s^2 for 1 s, then cruising at 2 units/s for 2 s.
/// let dt = 0.05;
/// let mut x = vec![Vec3::ZERO];
/// for k in 1..=60 {
///     let v = (k as f64 * 2.0 * dt).min(2.0);
///     x.push(x[k - 1] + Vec3::X * v * dt);
/// }
/// let flight = Flight::new(&x, dt, 6.0);
/// let limits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };
/// let t = smoothed(&flight, 5, 5, &limits);
/// assert!(t.max_speed() <= 2.0 + 1e-9);
/// assert!(t.max_velocity_jump() < 1e-9);
/// assert!(t.end().distance(*flight.points.last().unwrap()) < 1e-9);
/// assert!(t.position(0.0) == Vec3::ZERO && t.velocity(0.0) == Vec3::ZERO);
/// ```
#[must_use]
pub fn smoothed(flight: &Flight, m: usize, lag_steps: usize, limits: &PathLimits) -> TimedTrajectory {
    smoothed_on(flight, &uniform_knots(flight, m), lag_steps.max(m), limits).0
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: PathLimits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };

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
            let t = smoothed(&flight, m, m, &LIMITS);
            assert!(t.max_speed() <= 2.0 * (1.0 + 1e-9), "{m}: speed {}", t.max_speed());
            let accel = t.max_derivative(2);
            assert!(accel <= 6.0 * (1.0 + 1e-9), "{m}: accel {accel}");
            assert!(t.max_velocity_jump() < 1e-9 && t.max_position_gap() < 1e-9);
            assert_eq!(t.start, flight.points[0]);
            assert!(t.end().distance(*flight.points.last().unwrap()) < 1e-9);
        }
    }

    /// Largest distance between the smoothed curve and the flight it follows (lagged), at the
    /// flight's steps, away from its start and end (where both splines are plain).
    fn deviation(t: &TimedTrajectory, flight: &Flight, lag: usize) -> f64 {
        (3 * lag..flight.points.len() - 3 * lag)
            .map(|k| t.position((k + lag) as f64 * flight.dt_s).distance(flight.points[k]))
            .fold(0.0, f64::max)
    }

    #[test]
    fn sharpening_follows_the_flight_closer_within_the_limits() {
        // A circle of radius 3 at up to 1 unit/s, the speed ramping up from rest over 2 s.
        let dt = 0.05;
        let mut angle = 0.0_f64;
        let circle: Vec<Vec3> = (0..400)
            .map(|k| {
                angle += (f64::from(k) * dt / 2.0).min(1.0) * dt / 3.0;
                Vec3::new(3.0 * angle.cos(), 3.0 * angle.sin(), 1.0)
            })
            .collect();
        let flight = Flight::new(&circle, dt, 6.0);
        let knots = uniform_knots(&flight, 20);
        let sharp = smoothed_on(&flight, &knots, 20, &LIMITS).0;
        // Limits that refuse any sharpening leave the plain samples.
        let plain = smoothed_on(&flight, &knots, 20, &PathLimits { max_speed: 0.0, ..LIMITS }).0;
        let (ds, dp) = (deviation(&sharp, &flight, 20), deviation(&plain, &flight, 20));
        assert!(ds < 0.5 * dp, "sharpened {ds} against plain {dp}");
        assert!(sharp.max_speed() <= 2.0 * (1.0 + 1e-9) && sharp.max_derivative(2) <= 6.0 * (1.0 + 1e-9));
        assert_eq!(sharp.end_time_s(), plain.end_time_s(), "the rests are the plain spline's");
        assert_eq!(sharp.start_delay_s, plain.start_delay_s);
    }

    #[test]
    fn a_flight_braking_past_its_goal_comes_back_within_the_kinematic_model() {
        let (dt, a_max, v_max) = (0.05, 6.0, 2.0);
        let mut returned = 0;
        for (speed, lateral, tolerance) in [(2.0, 0.0, 0.1), (1.3, 0.4, 0.05), (0.7, -0.2, 0.02), (2.0, 1.0, 0.05)] {
            let v = Vec3::new(speed, lateral, 0.0).normalize() * speed;
            let goal = Vec3::new(1.0, 0.0, 0.0);
            // From rest, up to `speed` at `a_max`, crossing into the tolerance at the goal's
            // near side.
            let mut record = vec![Vec3::ZERO];
            let mut u = Vec3::ZERO;
            for _ in 0..40 {
                u += (v - u).clamp_length_max(a_max * dt);
                record.push(*record.last().unwrap() + u * dt);
            }
            let shift = goal - Vec3::X * (0.5 * tolerance) - *record.last().unwrap();
            let record: Vec<Vec3> = record.iter().map(|p| *p + shift).collect();
            let braked = Flight::new(&record, dt, a_max);
            let back = braked.clone().returning_to(goal, tolerance, v_max, a_max);
            let stop = *braked.points.last().unwrap();
            if stop.distance(goal) <= tolerance {
                assert_eq!(back, braked, "{speed}: a braking that stops within the tolerance is kept");
                continue;
            }
            assert_eq!(*back.points.last().unwrap(), goal, "{speed}");
            returned += 1;
            let velocities: Vec<Vec3> = back.points.windows(2).map(|w| (w[1] - w[0]) / dt).collect();
            for w in velocities.windows(2) {
                assert!((w[1] - w[0]).length() <= a_max * dt * (1.0 + 1e-9), "{speed}: {:?}", w);
            }
            let last = velocities.last().unwrap().length();
            assert!(last <= a_max * dt * (1.0 + 1e-9), "{speed}: it can stop from its last step");
            assert!(velocities.iter().all(|v| v.length() <= v_max * (1.0 + 1e-9)));
            let t = smoothed(&back, 2, 2, &LIMITS);
            assert!(t.max_speed() <= v_max * (1.0 + 1e-9) && t.max_derivative(2) <= a_max * (1.0 + 1e-9));
            assert!(t.end().distance(goal) < 1e-12);
        }
        assert_eq!(returned, 3, "the fast ones come back, the slow one stops in time");
        // Not positive limits: unchanged.
        let f = Flight::new(&[Vec3::ZERO, Vec3::X * 0.1], dt, a_max);
        assert_eq!(f.clone().returning_to(Vec3::X * -1.0, 0.1, 0.0, a_max), f);
    }

    #[test]
    fn refining_a_span_splits_it_at_its_middle_step() {
        let knots = vec![0, 4, 8, 9, 12];
        assert_eq!(refined(&knots, &[0, 2]), Some(vec![0, 2, 4, 8, 9, 12]));
        assert_eq!(refined(&knots, &[2]), None, "a one-step span cannot be split");
        let flight = Flight::new(&wiggly(200, 0.05), 0.05, 6.0);
        let coarse = uniform_knots(&flight, 10);
        let fine = refined(&coarse, &[8, 9]).unwrap();
        let (a, b) = (smoothed_on(&flight, &coarse, 10, &LIMITS).0, smoothed_on(&flight, &fine, 10, &LIMITS).0);
        assert_eq!(b.pieces.len(), a.pieces.len() + 2);
        assert!(b.max_velocity_jump() < 1e-9 && b.max_position_gap() < 1e-9);
        assert!(b.max_speed() <= 2.0 * (1.0 + 1e-9));
    }

    #[test]
    fn spacing_fits_the_piece_budget() {
        let flight = Flight::new(&wiggly(1055, 0.05), 0.05, 6.0);
        for budget in [31, 20, 8] {
            let m = spacing_for(&flight, budget);
            let t = smoothed(&flight, m, m, &LIMITS);
            assert!(t.pieces.len() <= budget, "{budget}: {} pieces", t.pieces.len());
        }
    }

    #[test]
    fn a_common_lag_starts_later_drones_at_rest() {
        let flight = Flight::new(&wiggly(100, 0.05), 0.05, 6.0);
        let t = smoothed(&flight, 3, 9, &LIMITS);
        assert!(t.start_delay_s > 0.0);
        assert_eq!(t.position(t.start_delay_s), flight.points[0]);
    }
}

//! Timing a polyline without stopping at its corners: blended corners and a smooth speed
//! profile, as polynomial pieces of degree 6.
//!
//! Every speed change uses the quintic smooth step `S(x) = 10 x^3 - 15 x^4 + 6 x^5` (`S(0) = 0`,
//! `S(1) = 1`, `S'` and `S''` zero at both ends): over a duration `tau` the velocity goes from
//! `v_s` to `v_e` as `v(t) = v_s + (v_e - v_s) S(t / tau)`, so velocity, acceleration and jerk are
//! continuous where two such pieces meet. Its peak acceleration is `1.875 |v_e - v_s| / tau` and
//! its peak jerk `(10 / sqrt 3) |v_e - v_s| / tau^2`.
//!
//! For via-points `Q_0 .. Q_N` (unit directions `u_j`, lengths `L_j`):
//! - **corner `i`** (speed `V_i`, duration `T_i`): the velocity turns from `V_i u_(i-1)` to
//!   `V_i u_i` by the smooth step, starting `d_i = V_i T_i / 2` before `Q_i` and ending `d_i`
//!   after it. Its speed never exceeds `V_i`, its acceleration peaks at `1.875 V_i w_i / T_i`
//!   (`w_i = |u_i - u_(i-1)|`), and it stays within `0.15625 d_i sin(theta_i)` of the polyline
//!   (`theta_i` the turn angle; `0.15625 = 2 * int_0^(1/2) S`). The largest blend allowed keeps
//!   that deviation within `share` of the clearance of the two segments beyond the safety radius
//!   (the shortcut checked them with its buffer), and within half of each segment;
//! - **straight `j`**: from `V_j` up to a cruise speed `W_j <= max_speed`, cruise, and down to
//!   `V_(j+1)` over the length `L_j - d_j - d_(j+1)` that the corners leave; corner speeds are
//!   lowered until every straight can make its speed change (a corner at speed 0 is a stop);
//! - the path starts and ends at rest (`V_0 = V_N = 0`).
//!
//! Designs use 98% of `max_accel` and `max_jerk` so that the certified bounds of
//! [`super::certify`], which converge on the true maxima from above, confirm them.

use super::{Piece, TimedTrajectory, piece::COEFFS, trajectory::PathSource};
use crate::math::{Real, Vec3};

/// Kinematic limits of one path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathLimits {
    /// Speed limit (units/s).
    pub max_speed: Real,
    /// Acceleration limit (units/s^2).
    pub max_accel: Real,
    /// Jerk limit (units/s^3), if any.
    pub max_jerk: Option<Real>,
}

/// Peak of `S'`: the smooth step's largest acceleration per unit of speed change and time.
pub const STEP_PEAK_ACCEL: Real = 1.875;
/// Peak of `|S''|` (`10 / sqrt 3`).
pub const STEP_PEAK_JERK: Real = 5.773_502_691_896_258;
/// Largest deviation of a corner blend from its polyline per unit of `d sin(theta)`.
pub const BLEND_DEVIATION: Real = 0.156_25;
/// Share of the limits a design may use.
const DESIGN_SHARE: Real = 0.98;
/// Shortest corner blend (s).
const MIN_CORNER_S: Real = 0.02;
/// Corner speeds below this are a stop (units/s).
const STOP_SPEED: Real = 1e-6;

impl PathLimits {
    /// Shortest time for a speed change of `dv` (units/s) under the design limits.
    fn change_time(&self, dv: Real) -> Real {
        let dv = dv.abs();
        let by_accel = STEP_PEAK_ACCEL * dv / (DESIGN_SHARE * self.max_accel);
        let by_jerk = self.max_jerk.map_or(0.0, |j| (STEP_PEAK_JERK * dv / (DESIGN_SHARE * j)).sqrt());
        by_accel.max(by_jerk)
    }

    /// Duration of a corner at speed `v` with turn `w = |u_i - u_(i-1)|`.
    fn corner_time(&self, v: Real, w: Real) -> Real {
        self.change_time(v * w).max(MIN_CORNER_S)
    }

    /// Length a straight needs to go from `va` over `cruise` to `vb`.
    fn straight_length(&self, va: Real, cruise: Real, vb: Real) -> Real {
        0.5 * (va + cruise) * self.change_time(cruise - va) + 0.5 * (cruise + vb) * self.change_time(cruise - vb)
    }
}

/// One smooth-step piece from `p0` over `duration`, velocity from `v_start` to `v_end`.
///
/// ```
/// use swarmfield::timing::blend::smooth_step_piece;
/// use swarmfield::math::Vec3;
/// let p = smooth_step_piece(Vec3::ZERO, Vec3::ZERO, Vec3::X * 2.0, 1.0, 0.5);
/// assert!((p.end_position() - Vec3::X).length() < 1e-12); // mean speed 1 over 1 s
/// assert!((p.velocity(1.5) - Vec3::X * 2.0).length() < 1e-12);
/// ```
#[must_use]
pub fn smooth_step_piece(p0: Vec3, v_start: Vec3, v_end: Vec3, duration: Real, t0: Real) -> Piece {
    let dv = v_end - v_start;
    let mut coeffs = [Vec3::ZERO; COEFFS];
    coeffs[0] = p0;
    coeffs[1] = v_start;
    if dv != Vec3::ZERO {
        let t3 = duration * duration * duration;
        coeffs[4] = dv * (2.5 / t3);
        coeffs[5] = dv * (-3.0 / (t3 * duration));
        coeffs[6] = dv / (t3 * duration * duration);
    }
    Piece { t0, t1: t0 + duration, coeffs }
}

/// The geometry of a cleaned polyline.
struct Legs {
    points: Vec<Vec3>,
    dirs: Vec<Vec3>,
    lengths: Vec<Real>,
    clearance: Vec<Real>,
}

impl Legs {
    /// Drops repeated points; `clearance[j]` belongs to the segment `points[j]-points[j+1]`.
    fn new(points: &[Vec3], clearance: &[Option<Real>]) -> Self {
        let mut legs = Self { points: Vec::new(), dirs: Vec::new(), lengths: Vec::new(), clearance: Vec::new() };
        let Some(&first) = points.first() else { return legs };
        legs.points.push(first);
        for (j, &p) in points.iter().enumerate().skip(1) {
            let last = *legs.points.last().unwrap_or(&first);
            let c = clearance.get(j - 1).copied().flatten().unwrap_or(Real::INFINITY);
            let length = p.distance(last);
            if length < 1e-9 {
                // The repeated point's segment is a point: its clearance joins its neighbour's.
                if let Some(prev) = legs.clearance.last_mut() {
                    *prev = prev.min(c);
                }
                continue;
            }
            legs.points.push(p);
            legs.dirs.push((p - last) / length);
            legs.lengths.push(length);
            legs.clearance.push(c);
        }
        legs
    }
}

/// One corner's blend: speed, duration and the distance it takes on each leg.
#[derive(Clone, Copy, Debug, Default)]
struct Corner {
    speed: Real,
    duration: Real,
    reach: Real,
}

fn corner_with(limits: &PathLimits, speed: Real, w: Real) -> Corner {
    if speed < STOP_SPEED {
        return Corner::default();
    }
    let duration = limits.corner_time(speed, w);
    Corner { speed, duration, reach: 0.5 * speed * duration }
}

/// The fastest corner whose reach is at most `max_reach`, by bisection on the speed (the
/// reach grows with the speed).
fn fastest_corner(limits: &PathLimits, w: Real, max_reach: Real) -> Corner {
    let full = corner_with(limits, limits.max_speed, w);
    if full.reach <= max_reach {
        return full;
    }
    let (mut lo, mut hi) = (0.0, limits.max_speed);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if corner_with(limits, mid, w).reach <= max_reach { lo = mid } else { hi = mid }
    }
    corner_with(limits, lo, w)
}

/// Times the polyline `points` (segment `j` has clearance `clearance[j]` beyond the safety
/// radius, `None` without obstacles) without stopping at its corners, starting at `t = 0` at
/// rest at the first point and ending at rest at the last. Corner blends use at most `share`
/// (in `[0, 1]`) of the clearance of their segments; `share = 0` stops at every corner.
///
/// ```
/// use swarmfield::timing::blend::{along_path, PathLimits};
/// use swarmfield::math::Vec3;
/// let limits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };
/// let square = [Vec3::ZERO, Vec3::X * 10.0, Vec3::new(10.0, 10.0, 0.0)];
/// let smooth = along_path(&square, &[Some(1.0), Some(1.0)], limits, 1.0);
/// let stop = along_path(&square, &[Some(1.0), Some(1.0)], limits, 0.0);
/// assert!(smooth.end_time_s() < stop.end_time_s());
/// assert!(smooth.max_velocity_jump() < 1e-9);
/// assert!(smooth.end().distance(square[2]) < 1e-9);
/// ```
#[must_use]
pub fn along_path(points: &[Vec3], clearance: &[Option<Real>], limits: PathLimits, share: Real) -> TimedTrajectory {
    let legs = Legs::new(points, clearance);
    let start = points.first().copied().unwrap_or(Vec3::ZERO);
    let n = legs.dirs.len();
    if n == 0 {
        return TimedTrajectory::at_rest(PathSource::Shortened, start);
    }
    // corners[i] is at points[i]; the ends are stops.
    let mut corners = vec![Corner::default(); n + 1];
    let mut turns = vec![0.0; n + 1];
    for i in 1..n {
        let (u0, u1) = (legs.dirs[i - 1], legs.dirs[i]);
        turns[i] = (u1 - u0).length();
        let sin = u0.cross(u1).length();
        let room = share * legs.clearance[i - 1].min(legs.clearance[i]);
        let by_clearance = if room <= 0.0 {
            0.0
        } else if sin > 1e-12 {
            room / (BLEND_DEVIATION * sin)
        } else {
            Real::INFINITY
        };
        let max_reach = by_clearance.min(0.5 * legs.lengths[i - 1]).min(0.5 * legs.lengths[i]);
        corners[i] = fastest_corner(&limits, turns[i], max_reach);
    }
    // Lower corner speeds until every straight can make its speed change.
    for _ in 0..100_000 {
        let Some(j) = (0..n).find(|&j| {
            let (a, b) = (corners[j], corners[j + 1]);
            let room = legs.lengths[j] - a.reach - b.reach;
            room < limits.straight_length(a.speed, a.speed.max(b.speed), b.speed) - 1e-12
        }) else {
            break;
        };
        let i = if corners[j].speed >= corners[j + 1].speed { j } else { j + 1 };
        corners[i] = corner_with(&limits, 0.9 * corners[i].speed, turns[i]);
    }
    let mut pieces = Vec::new();
    let mut t = 0.0;
    for j in 0..n {
        let (a, b, u) = (corners[j], corners[j + 1], legs.dirs[j]);
        let room = (legs.lengths[j] - a.reach - b.reach).max(0.0);
        let cruise = cruise_speed(&limits, a.speed, b.speed, room);
        let mut p = legs.points[j] + u * a.reach;
        let mut push = |pieces: &mut Vec<Piece>, v_start: Real, v_end: Real, duration: Real| {
            // A piece too short to change the clock is left out (it moves by under 1e-11 units).
            if duration > 1e-12 && t + duration > t {
                let piece = smooth_step_piece(p, u * v_start, u * v_end, duration, t);
                p = piece.end_position();
                t = piece.t1;
                pieces.push(piece);
            }
        };
        push(&mut pieces, a.speed, cruise, limits.change_time(cruise - a.speed));
        let cruise_length = room - limits.straight_length(a.speed, cruise, b.speed);
        if cruise > 0.0 {
            push(&mut pieces, cruise, cruise, cruise_length.max(0.0) / cruise);
        }
        push(&mut pieces, cruise, b.speed, limits.change_time(cruise - b.speed));
        if j + 1 < n && b.speed > 0.0 {
            let q = legs.points[j + 1];
            let piece = smooth_step_piece(q - u * b.reach, u * b.speed, legs.dirs[j + 1] * b.speed, b.duration, t);
            t = piece.t1;
            pieces.push(piece);
        }
    }
    TimedTrajectory { source: PathSource::Shortened, start_delay_s: 0.0, start, pieces }
}

/// The highest cruise speed in `[max(va, vb), max_speed]` whose speed changes fit `room`.
fn cruise_speed(limits: &PathLimits, va: Real, vb: Real, room: Real) -> Real {
    let lo = va.max(vb);
    if limits.straight_length(va, limits.max_speed, vb) <= room {
        return limits.max_speed;
    }
    let (mut lo, mut hi) = (lo, limits.max_speed);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if limits.straight_length(va, mid, vb) <= room { lo = mid } else { hi = mid }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: PathLimits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };

    #[test]
    fn a_straight_line_is_a_smooth_trapezoid() {
        let t = along_path(&[Vec3::ZERO, Vec3::X * 10.0], &[None], LIMITS, 1.0);
        assert_eq!(t.pieces.len(), 3);
        let ramp = LIMITS.change_time(2.0);
        // Accelerating and braking at the smooth step's mean rate takes `ramp` each.
        assert!((t.end_time_s() - (10.0 / 2.0 + ramp)).abs() < 1e-9, "{}", t.end_time_s());
        assert!(t.end().distance(Vec3::X * 10.0) < 1e-12);
        assert!(t.max_speed() <= 2.0 + 1e-9);
    }

    #[test]
    fn a_corner_stays_within_its_share_of_the_clearance() {
        let pts = [Vec3::ZERO, Vec3::X * 6.0, Vec3::new(6.0, 6.0, 0.0)];
        let t = along_path(&pts, &[Some(0.2), Some(0.2)], LIMITS, 1.0);
        let mut worst: f64 = 0.0;
        let end = t.end_time_s();
        for k in 0..=20_000 {
            let p = t.position(end * f64::from(k) / 20_000.0);
            // Distance to the polyline: the nearer of the two legs.
            let d0 = Vec3::new(p.x.clamp(0.0, 6.0), 0.0, 0.0).distance(p);
            let d1 = Vec3::new(6.0, p.y.clamp(0.0, 6.0), 0.0).distance(p);
            worst = worst.max(d0.min(d1));
        }
        assert!(worst <= 0.2 + 1e-9 && worst > 0.1, "deviation {worst}");
        // It does not stop at the corner.
        let slowest = (0..=1000).map(|k| t.velocity(end * f64::from(k) / 1000.0).length());
        assert!(slowest.skip(100).take(800).fold(f64::INFINITY, f64::min) > 0.5);
    }

    #[test]
    fn no_room_means_a_stop_at_the_corner() {
        let pts = [Vec3::ZERO, Vec3::X * 3.0, Vec3::new(3.0, 3.0, 0.0)];
        let t = along_path(&pts, &[Some(0.0), Some(1.0)], LIMITS, 1.0);
        let at_corner =
            t.knots().iter().any(|&(time, p)| p.distance(pts[1]) < 1e-12 && t.velocity(time).length() < 1e-9);
        assert!(at_corner, "stops at the corner");
    }

    #[test]
    fn a_reversal_turns_on_the_segment() {
        let pts = [Vec3::ZERO, Vec3::X * 4.0, Vec3::ZERO];
        let t = along_path(&pts, &[Some(0.0), Some(0.0)], LIMITS, 1.0);
        // Zero clearance allows no deviation; a reversal has none, so it need not stop... but
        // a zero share of zero room stops.
        assert!(t.max_velocity_jump() < 1e-9);
        assert!(t.end().distance(Vec3::ZERO) < 1e-9);
        let t = along_path(&pts, &[Some(1.0), Some(1.0)], LIMITS, 1.0);
        for k in 0..=1000 {
            let p = t.position(t.end_time_s() * f64::from(k) / 1000.0);
            assert!(p.y.abs() < 1e-12 && p.z.abs() < 1e-12 && p.x <= 4.0 + 1e-12);
        }
    }

    #[test]
    fn jerk_limit_lengthens_the_ramps() {
        let jerky = PathLimits { max_jerk: Some(5.0), ..LIMITS };
        let a = along_path(&[Vec3::ZERO, Vec3::X * 10.0], &[None], LIMITS, 1.0);
        let b = along_path(&[Vec3::ZERO, Vec3::X * 10.0], &[None], jerky, 1.0);
        assert!(b.end_time_s() > a.end_time_s());
        assert!(b.max_derivative(3) <= 5.0 * (1.0 + 1e-9), "{}", b.max_derivative(3));
    }
}

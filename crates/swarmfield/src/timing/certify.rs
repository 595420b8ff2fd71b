//! Certificates for one timed trajectory: the kinematic limits and the clearance to every
//! obstacle, both over continuous time.
//!
//! **Limits.** The speed, acceleration and jerk of a piece are polynomials whose Bézier control
//! points bound them; [`super::bezier::Bezier::max_norm_upper`] splits until the bound is within
//! `1e-9` of the true maximum, so a trajectory passes when that bound is within
//! [`LIMIT_TOLERANCE`] of the limit.
//!
//! **Clearance.** Over a sub-interval `[t_a, t_b]` of a piece, the curve stays within the chord
//! deviation `delta` ([`super::bezier::Bezier::chord_deviation`]) of the point moving linearly
//! from `p(t_a)` to `p(t_b)` over the same times. So the clearance is at least the exact
//! clearance of that linear motion minus `delta` minus the safety radius, where the linear
//! motion is measured
//! - against everything a moving obstacle sweeps from `t = 0` on ([`Clock::Swept`], for a
//!   trajectory that may still be delayed or slowed: its times are not final), with
//!   [`Obstacle::sweep_clear`];
//! - or against the obstacle where it is at those times ([`Clock::Timed`], for the smoothed flown
//!   path, whose times are the flight's), with [`Obstacle::step_clearance`].
//!
//! Static obstacles (world surfaces included) are the same under both. An interval that does
//! not pass is split in two and only its failing obstacles are checked again, down to
//! [`MAX_DEPTH`] halvings; an interval still failing there fails the certificate. The rests
//! before the first piece and after the last (until `horizon_s`) are checked as points.

use super::TimedTrajectory;
use super::bezier::Bezier;
use super::blend::PathLimits;
use super::trajectory::LIMIT_TOLERANCE;
use crate::math::{Real, Vec3};
use crate::obstacle::Obstacle;

/// How the clearance to a moving obstacle is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Clock {
    /// Against everything it sweeps from `t = 0` on: valid for any timing of the path.
    Swept,
    /// Against where it is at the trajectory's own times.
    Timed,
}

/// Most halvings of one piece in the clearance certificate.
pub const MAX_DEPTH: usize = 24;

/// Whether the trajectory keeps `limits` (speed, acceleration, and jerk when limited) over
/// every piece.
///
/// ```
/// use swarmfield::timing::{blend::{along_path, PathLimits}, certify::within_limits};
/// use swarmfield::math::Vec3;
/// let limits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };
/// let t = along_path(&[Vec3::ZERO, Vec3::X * 3.0, Vec3::new(3.0, 2.0, 1.0)], &[None, None], limits, 1.0);
/// assert!(within_limits(&t, &limits));
/// assert!(!within_limits(&t, &PathLimits { max_accel: 3.0, ..limits }));
/// ```
#[must_use]
pub fn within_limits(t: &TimedTrajectory, limits: &PathLimits) -> bool {
    // `t.max_derivative(order) <= bound` for each order, decided piece by piece by
    // `max_norm_at_most` (the same answer), each piece's curve and derivatives formed once.
    let bound = |limit: Real| limit * (1.0 + LIMIT_TOLERANCE);
    let (speed, accel, jerk) = (bound(limits.max_speed), bound(limits.max_accel), limits.max_jerk.map(bound));
    let at_most = |b: &Bezier, limit: Real| b.max_norm_at_most(limit, LIMIT_TOLERANCE);
    // A trajectory without pieces has maxima of 0.
    speed >= 0.0
        && accel >= 0.0
        && jerk.is_none_or(|j| j >= 0.0)
        && t.pieces.iter().all(|p| {
            let d = p.duration();
            let v = p.bezier().derivative(d);
            at_most(&v, speed) && {
                let a = v.derivative(d);
                at_most(&a, accel) && jerk.is_none_or(|j| at_most(&a.derivative(d), j))
            }
        })
}

/// Whether the linear motion from `a` at `t_a` to `b` at `t_b`, widened by `margin`, keeps the
/// obstacle beyond `safety_radius`.
fn chord_clear(o: &Obstacle, a: Vec3, b: Vec3, span: (Real, Real), margin: Real, clock: Clock) -> bool {
    let need = |d: Real| d - margin >= 0.0;
    if clock == Clock::Timed && o.is_moving() {
        // Where the obstacle is over those times: exact and cheap, and never below the
        // clearance to all it sweeps, so the sweep (a search along its whole path, which a
        // chord near that path makes long) could only agree or fail where this passes.
        return need(o.step_clearance(a, b, span.0, span.1));
    }
    o.sweep_clear(a, b, need)
}

fn curve_clear(
    curve: &Bezier,
    span: (Real, Real),
    candidates: &[&Obstacle],
    safety_radius: Real,
    clock: Clock,
    depth: usize,
) -> bool {
    let (a, b) = (curve.points[0], curve.points[curve.degree]);
    let margin = safety_radius + curve.chord_deviation();
    let failing: Vec<&Obstacle> =
        candidates.iter().copied().filter(|o| !chord_clear(o, a, b, span, margin, clock)).collect();
    if failing.is_empty() {
        return true;
    }
    if depth >= MAX_DEPTH || curve.degree < 2 {
        return false;
    }
    let (l, r) = curve.split(0.5);
    let mid = 0.5 * (span.0 + span.1);
    curve_clear(&l, (span.0, mid), &failing, safety_radius, clock, depth + 1)
        && curve_clear(&r, (mid, span.1), &failing, safety_radius, clock, depth + 1)
}

/// Whether the trajectory keeps every obstacle beyond `safety_radius` (clearance `>= 0`)
/// from `t = 0` to `horizon_s`, certified as in the module docs.
///
/// ```
/// use swarmfield::timing::{blend::{along_path, PathLimits}, certify::{clear_of_obstacles, Clock}};
/// use swarmfield::geometry::{Shape, Sphere};
/// use swarmfield::obstacle::Obstacle;
/// use swarmfield::math::Vec3;
/// let limits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };
/// let ball = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::new(5.0, 1.2, 0.0), radius: 0.5 }), motion: None };
/// let t = along_path(&[Vec3::ZERO, Vec3::X * 10.0], &[Some(0.2)], limits, 1.0);
/// assert!(clear_of_obstacles(&t, &[ball.clone()], 0.5, Clock::Swept, 20.0));
/// assert!(!clear_of_obstacles(&t, &[ball], 0.8, Clock::Swept, 20.0));
/// ```
#[must_use]
pub fn clear_of_obstacles(
    t: &TimedTrajectory,
    obstacles: &[Obstacle],
    safety_radius: Real,
    clock: Clock,
    horizon_s: Real,
) -> bool {
    uncleared_pieces(t, obstacles, safety_radius, clock, horizon_s).is_some_and(|p| p.is_empty())
}

/// The pieces of `t` that are not certified clear (their indices), or `None` when one of its
/// rests is not (no change of the curve can help that).
#[must_use]
pub fn uncleared_pieces(
    t: &TimedTrajectory,
    obstacles: &[Obstacle],
    safety_radius: Real,
    clock: Clock,
    horizon_s: Real,
) -> Option<Vec<usize>> {
    let all: Vec<&Obstacle> = obstacles.iter().collect();
    let rest = |p: Vec3, from: Real, to: Real| {
        all.iter().all(|o| chord_clear(o, p, p, (from, to.max(from)), safety_radius, clock))
    };
    if !rest(t.start, 0.0, t.start_delay_s) || !rest(t.end(), t.end_time_s(), horizon_s) {
        return None;
    }
    let failing = |p: &super::Piece| !curve_clear(&p.bezier(), (p.t0, p.t1), &all, safety_radius, clock, 0);
    Some(t.pieces.iter().enumerate().filter(|(_, p)| failing(p)).map(|(k, _)| k).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Shape, Sphere};
    use crate::obstacle::Motion;
    use crate::timing::blend::along_path;

    const LIMITS: PathLimits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };

    #[test]
    fn the_certificate_agrees_with_dense_sampling_on_a_grazing_corner() {
        // A ball inside the corner of an L: the blend cuts toward it.
        let pts = [Vec3::ZERO, Vec3::X * 6.0, Vec3::new(6.0, 6.0, 0.0)];
        let ball = |r: f64| Obstacle {
            shape: Shape::Sphere(Sphere { center: Vec3::new(4.0, 2.0, 0.0), radius: r }),
            motion: None,
        };
        let t = along_path(&pts, &[Some(0.4), Some(0.4)], LIMITS, 1.0);
        let end = t.end_time_s();
        for r in [0.5, 0.9, 1.1, 1.3, 1.45] {
            let o = ball(r);
            let sampled = (0..=40_000)
                .map(|k| o.shape.distance(t.position(end * f64::from(k) / 40_000.0)).distance)
                .fold(f64::INFINITY, f64::min);
            let certified = clear_of_obstacles(&t, std::slice::from_ref(&o), 0.5, Clock::Swept, end);
            // Certified clear implies sampled clear; a clear margin of 1 mm is always certified.
            assert!(!certified || sampled >= 0.5 - 1e-12, "r {r}: certified but sampled {sampled}");
            assert!(certified || sampled < 0.5 + 1e-3, "r {r}: not certified with sampled {sampled}");
        }
    }

    proptest::proptest! {
        #[test]
        fn within_limits_decides_as_the_certified_maxima_do(
            pts in proptest::collection::vec(proptest::array::uniform3(-5.0..5.0f64), 2..6),
            share in 0.0..1.0f64,
            which in 0usize..3,
            rel in proptest::sample::select(vec![0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 0.05, -0.05]),
        ) {
            let points: Vec<Vec3> = pts.iter().map(|&p| Vec3::from(p)).collect();
            let jerk = PathLimits { max_jerk: Some(40.0), ..LIMITS };
            let t = along_path(&points, &vec![None; points.len() - 1], jerk, share);
            let ok = |value: Real, limit: Real| value <= limit * (1.0 + LIMIT_TOLERANCE);
            let maxima = [t.max_derivative(1), t.max_derivative(2), t.max_derivative(3)];
            // One limit set just around its certified maximum, the others as they are.
            let mut limits = jerk;
            let at = maxima[which] * (1.0 + rel);
            match which {
                0 => limits.max_speed = at,
                1 => limits.max_accel = at,
                _ => limits.max_jerk = Some(at),
            }
            let expected = ok(maxima[0], limits.max_speed)
                && ok(maxima[1], limits.max_accel)
                && limits.max_jerk.is_none_or(|j| ok(maxima[2], j));
            proptest::prop_assert_eq!(within_limits(&t, &limits), expected);
        }
    }

    #[test]
    fn the_timed_certificate_agrees_with_dense_sampling_against_a_moving_cylinder() {
        use crate::geometry::Cylinder;
        // A drone flies along x while a cylinder crosses its line along y: how close they come
        // depends on when the cylinder crosses (its start `y0`), which the timed clock sees.
        let t = along_path(&[Vec3::ZERO, Vec3::X * 10.0], &[None], LIMITS, 1.0);
        let end = t.end_time_s();
        for y0 in [-9.0, -7.0, -6.0, -5.5, -5.0, -4.0, -2.0, 3.0] {
            let o = Obstacle {
                shape: Shape::Cylinder(Cylinder { base: Vec3::new(5.0, y0, -2.0), radius: 0.8, height: 4.0 }),
                motion: Some(Motion::Velocity(Vec3::Y * 1.5)),
            };
            let sampled = (0..=20_000)
                .map(|k| {
                    let time = end * f64::from(k) / 20_000.0;
                    o.shape.distance(t.position(time) - Vec3::Y * 1.5 * time).distance
                })
                .fold(f64::INFINITY, f64::min);
            let certified = clear_of_obstacles(&t, std::slice::from_ref(&o), 0.5, Clock::Timed, end);
            assert!(!certified || sampled >= 0.5 - 1e-9, "y0 {y0}: certified but sampled {sampled}");
            assert!(certified || sampled < 0.5 + 1e-2, "y0 {y0}: not certified with sampled {sampled}");
        }
    }

    #[test]
    fn timed_clock_sees_a_moving_obstacle_where_it_is() {
        // A ball reaching the drone's goal (5, 0, 0) at t = 20 s, long after the drone arrived.
        let o = Obstacle {
            shape: Shape::Sphere(Sphere { center: Vec3::new(5.0, -20.0, 0.0), radius: 0.5 }),
            motion: Some(Motion::Velocity(Vec3::Y)),
        };
        let t = along_path(&[Vec3::ZERO, Vec3::X * 5.0], &[None], LIMITS, 1.0);
        assert!(clear_of_obstacles(&t, std::slice::from_ref(&o), 0.5, Clock::Timed, t.end_time_s()));
        assert!(!clear_of_obstacles(&t, std::slice::from_ref(&o), 0.5, Clock::Swept, t.end_time_s()));
        // Resting at its end until t = 30 s, the drone is hit.
        assert!(!clear_of_obstacles(&t, &[o], 0.5, Clock::Timed, 30.0));
    }
}

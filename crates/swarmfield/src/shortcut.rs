//! Regression-search shortcutting (section 2.3 of the paper).
//!
//! For a drone's via-points `Q_1 .. Q_N`: from the anchor `Q_a`, extend `j` while the segment
//! `Q_a Q_(j+1)` keeps a clearance of at least `l0` (the shortcut buffer) beyond the safety
//! radius from every obstacle surface; replace `Q_a .. Q_j` by the segment `Q_a Q_j`, make
//! `Q_j` the anchor and repeat until `Q_N`. A single flown step `Q_a Q_(a+1)` is always kept,
//! so the result is never worse than the flown path. The output is checked segment by segment
//! afterwards: [`Shortcut::keeps_buffer`] is true when every segment that is not a flown step
//! keeps the buffer.
//!
//! Moving obstacles are represented by the set they sweep from `t = 0` on (capsules of their
//! bounding radius around their path, see [`Obstacle::swept_segment_distance`]): a shortcut
//! segment is accepted only if it keeps the buffer from that whole set. Flown steps inside it
//! are kept as flown: they were clear at the times they were flown.

use crate::math::{Real, Vec3};
use crate::obstacle::Obstacle;
use serde::Serialize;

/// A shortened path and its check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Shortcut {
    /// Via-points, from the first flown point to the last.
    pub points: Vec<Vec3>,
    /// Length of the polyline (world units).
    pub length: Real,
    /// Minimum clearance (surface distance minus safety radius) along the polyline, or `None`
    /// without obstacles.
    pub min_clearance: Option<Real>,
    /// Whether every shortcut segment keeps the buffer (flown steps are kept as flown).
    pub keeps_buffer: bool,
}

/// Minimum clearance of the segment `a`-`b` to every obstacle (`None` without obstacles).
///
/// A moving obstacle counts with everything it sweeps from `t = 0` on
/// ([`Obstacle::swept_segment_distance`]): a shortened path has no timing of its own, so a
/// shortcut is only taken where it is clear of the obstacle whenever it is flown.
#[must_use]
pub fn segment_clearance(a: Vec3, b: Vec3, obstacles: &[Obstacle], safety_radius: Real) -> Option<Real> {
    // Branch and bound: an obstacle whose cheap lower bound is not below the best so far cannot
    // change the minimum, so the exact (iterative) query is skipped for it.
    let mut best: Option<Real> = None;
    for o in obstacles {
        if best.is_some_and(|m| o.swept_lower_bound(a, b) >= m) {
            continue;
        }
        let d = o.swept_segment_distance(a, b);
        best = Some(best.map_or(d, |m| m.min(d)));
    }
    best.map(|m| m - safety_radius)
}

/// Shortens `path` against `obstacles` with buffer `buffer` beyond `safety_radius`.
///
/// ```
/// use swarmfield::shortcut::shortcut;
/// use swarmfield::math::Vec3;
/// let zigzag = [Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::new(2.0, 0.0, 0.0)];
/// let s = shortcut(&zigzag, &[], 0.5, 0.2);
/// assert_eq!(s.points, vec![Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0)]);
/// assert_eq!(s.length, 2.0);
/// ```
#[must_use]
pub fn shortcut(path: &[Vec3], obstacles: &[Obstacle], safety_radius: Real, buffer: Real) -> Shortcut {
    // The decision needs no exact minimum: an obstacle whose lower bound already keeps the
    // buffer is skipped, and the first exact violation ends the test.
    let clear = |a: Vec3, b: Vec3| obstacles.iter().all(|o| o.sweep_clear(a, b, |d| d - safety_radius >= buffer));
    let mut points = Vec::new();
    let mut flown_step = Vec::new();
    if let Some(&first) = path.first() {
        points.push(first);
    }
    let mut anchor = 0;
    while anchor + 1 < path.len() {
        let mut j = anchor + 1;
        while j + 1 < path.len() && clear(path[anchor], path[j + 1]) {
            j += 1;
        }
        flown_step.push(j == anchor + 1);
        points.push(path[j]);
        anchor = j;
    }
    let length = points.windows(2).map(|w| w[0].distance(w[1])).sum();
    let mut min_clearance: Option<Real> = None;
    let mut keeps_buffer = true;
    for (w, &is_flown) in points.windows(2).zip(&flown_step) {
        if let Some(c) = segment_clearance(w[0], w[1], obstacles, safety_radius) {
            min_clearance = Some(min_clearance.map_or(c, |m| m.min(c)));
            keeps_buffer &= is_flown || c >= buffer;
        }
    }
    Shortcut { points, length, min_clearance, keeps_buffer }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Shape, Sphere};

    #[test]
    fn shortcut_goes_around_not_through() {
        let obstacle =
            Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::new(5.0, 0.0, 0.0), radius: 1.0 }), motion: None };
        // A path that detours over the sphere.
        let path: Vec<Vec3> = (0..=100)
            .map(|i| {
                let x = f64::from(i) * 0.1;
                Vec3::new(x, 3.0 * (std::f64::consts::PI * x / 10.0).sin(), 0.0)
            })
            .collect();
        let s = shortcut(&path, &[obstacle], 0.5, 0.2);
        assert!(s.keeps_buffer);
        assert!(s.min_clearance.unwrap() >= 0.2 - 1e-12);
        let flown: f64 = path.windows(2).map(|w| w[0].distance(w[1])).sum();
        assert!(s.length < flown);
        assert!(s.points.len() >= 3, "cannot go straight through the sphere");
    }

    /// The floor is an obstacle to the shortcut: a zigzag that keeps the buffer above it is
    /// straightened (and reports the floor's clearance), one that flies lower than the buffer is
    /// kept as flown, never shortened along the floor.
    #[test]
    fn the_shortcut_keeps_the_buffer_from_the_floor() {
        let floor = [Obstacle { shape: Shape::Plane(crate::geometry::Plane::floor(0.0)), motion: None }];
        let zigzag = |height: f64| -> Vec<Vec3> {
            (0..=20).map(|i| Vec3::new(f64::from(i) * 0.5, if i % 2 == 0 { 0.0 } else { 0.3 }, height)).collect()
        };
        let (r, buffer) = (0.5, 0.2);
        let high = shortcut(&zigzag(1.0), &floor, r, buffer);
        assert_eq!(high.points.len(), 2, "straightened");
        assert_eq!(high.min_clearance, Some(0.5));
        assert!(high.keeps_buffer);
        let low = shortcut(&zigzag(r + 0.1), &floor, r, buffer);
        assert_eq!(low.points.len(), 21, "every step kept as flown");
        assert!(low.keeps_buffer, "flown steps are kept as flown");
        assert!((low.min_clearance.unwrap() - 0.1).abs() < 1e-12);
    }
}

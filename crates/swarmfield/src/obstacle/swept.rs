//! The set a moving obstacle sweeps, for the shortcut optimiser, which has no times.
//!
//! [`Obstacle::swept_segment_distance`] measures a segment against the whole set swept by the
//! obstacle from `t = 0` on: the union over the linear pieces of its path of the Minkowski sums
//! `shape + [D_k, D_(k+1)]` (a ray `shape + s v`, `s >= 0`, for a velocity). For each piece,
//! `f(t, s) = d(a + t (b - a) - D(s))` is jointly convex in `(t, s)` (a convex `d` of an affine
//! map), so `g(t) = min_s f(t, s)` is convex too and nested golden-section searches give the
//! exact minimum. For a ray the search in `s` is bounded by
//! `s_hi = max_x ((x - c) . v / |v|^2) + (max_x |x - c| + R_b) / |v| + 1` over the segment's end
//! points `x` (`c` the shape's centre, `R_b` its bounding radius): beyond it the shape is
//! farther from every point of the segment than it is at the projection.
//!
//! [`Obstacle::swept_lower_bound`] is a cheap lower bound of that distance;
//! [`Obstacle::sweep_clear`] decides a clearance with the bound first and the exact value only
//! when the bound does not settle it. A static obstacle sweeps only itself.

use super::Obstacle;
use crate::geometry::{Aabb, convex_min, convex_segment_min};
use crate::math::{Real, Vec3};

impl Obstacle {
    /// A lower bound of [`Obstacle::swept_segment_distance`], cheap to compute: for a static
    /// obstacle [`crate::geometry::Shape::segment_lower_bound`] (the bounding ball; a plane's
    /// exact value); for a moving one the larger of the distance from the segment to the
    /// shape's bounding ball swept along its path and to the bounding box of everything it
    /// sweeps (unbounded along a velocity).
    #[must_use]
    pub fn swept_lower_bound(&self, a: Vec3, b: Vec3) -> Real {
        let Some(m) = &self.motion else {
            return self.shape.segment_lower_bound(a, b);
        };
        let c = self.shape.center();
        let r = self.shape.bounding_radius();
        let swept_box = self.swept_aabb();
        let box_bound = convex_segment_min(a, b, |x| swept_box.distance_to_point(x));
        let ball_bound = m
            .swept_pieces()
            .into_iter()
            .map(|(p, q, ray)| {
                let (p, dir) = (c + p, if ray { q } else { q - p });
                let point = |x: Vec3| {
                    let len_sq = dir.length_squared();
                    let s = if len_sq > 0.0 { (x - p).dot(dir) / len_sq } else { 0.0 };
                    let s = if ray { s.max(0.0) } else { s.clamp(0.0, 1.0) };
                    x.distance(p + dir * s)
                };
                convex_segment_min(a, b, point) - r
            })
            .fold(Real::INFINITY, Real::min);
        // The box distance is unsigned (zero on and inside the hull): it bounds the signed
        // distance from below only where it is positive.
        if box_bound > 0.0 { box_bound.max(ball_bound) } else { ball_bound }
    }

    /// A box holding everything the obstacle sweeps from `t = 0` on: the shape's box for a
    /// static obstacle; for a moving one the union of the shape's box moved over each piece of
    /// its path, unbounded along a velocity's non-zero components (never NaN). The sets that
    /// [`Obstacle::swept_segment_distance`] measures lie inside it, so the distance from a
    /// point to this box never exceeds the distance to the swept set.
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::obstacle::{Motion, Obstacle};
    /// use swarmfield::math::Vec3;
    /// let o = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }), motion: Some(Motion::Velocity(Vec3::X)) };
    /// let b = o.swept_aabb();
    /// assert_eq!((b.min, b.max.y), (Vec3::splat(-1.0), 1.0));
    /// assert_eq!(b.max.x, f64::INFINITY);
    /// ```
    #[must_use]
    pub fn swept_aabb(&self) -> Aabb {
        let bb = self.shape.aabb();
        let Some(m) = &self.motion else { return bb };
        m.swept_pieces().into_iter().fold(bb, |acc, (p, q, ray)| {
            let mut piece =
                Aabb { min: bb.min + p.min(if ray { p } else { q }), max: bb.max + p.max(if ray { p } else { q }) };
            if ray {
                for k in 0..3 {
                    if q[k] < 0.0 {
                        piece.min[k] = Real::NEG_INFINITY;
                    } else if q[k] > 0.0 {
                        piece.max[k] = Real::INFINITY;
                    }
                }
            }
            acc.union(piece)
        })
    }

    /// Exact minimum signed distance of the segment `a`-`b` to the set the obstacle sweeps
    /// over all times `t >= 0` (see the module docs). For a static obstacle this is
    /// [`crate::geometry::Shape::segment_distance`].
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::obstacle::{Motion, Obstacle};
    /// use swarmfield::math::Vec3;
    /// // A unit sphere moving +x from the origin sweeps a half-cylinder of radius 1 along +x.
    /// let o = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }), motion: Some(Motion::Velocity(Vec3::X)) };
    /// let d = o.swept_segment_distance(Vec3::new(50.0, 3.0, -5.0), Vec3::new(50.0, 3.0, 5.0));
    /// assert!((d - 2.0).abs() < 1e-9);
    /// ```
    #[must_use]
    pub fn swept_segment_distance(&self, a: Vec3, b: Vec3) -> Real {
        let Some(m) = &self.motion else { return self.shape.segment_distance(a, b) };
        let shape = self.shape;
        m.swept_pieces()
            .into_iter()
            .map(|(p, q, ray)| {
                let (s_hi, dir) = if ray {
                    let len_sq = q.length_squared();
                    if len_sq <= 0.0 {
                        (0.0, Vec3::ZERO)
                    } else {
                        let c = shape.center();
                        let proj = ((a - c).dot(q) / len_sq).max((b - c).dot(q) / len_sq).max(0.0);
                        let reach = (a - c).length().max((b - c).length()) + shape.bounding_radius();
                        (proj + reach / len_sq.sqrt() + 1.0, q)
                    }
                } else {
                    (1.0, q - p)
                };
                let f = |t: Real, s: Real| shape.distance(a.lerp(b, t) - (p + dir * s)).distance;
                if a == b {
                    convex_min(0.0, s_hi, |s| f(0.0, s))
                } else {
                    convex_min(0.0, 1.0, |t| convex_min(0.0, s_hi, |s| f(t, s)))
                }
            })
            .fold(Real::INFINITY, Real::min)
    }

    /// Whether the segment `a`-`b` is clear of the swept set by the test `clear` on its signed
    /// distance: the cheap [`Obstacle::swept_lower_bound`] first (a monotone `clear` that
    /// accepts the bound accepts the exact value), then [`Obstacle::swept_segment_distance`].
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::obstacle::Obstacle;
    /// use swarmfield::math::Vec3;
    /// let o = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }), motion: None };
    /// let (a, b) = (Vec3::new(-5.0, 3.0, 0.0), Vec3::new(5.0, 3.0, 0.0));
    /// assert!(o.sweep_clear(a, b, |d| d >= 1.5));
    /// assert!(!o.sweep_clear(a, b, |d| d >= 2.5));
    /// ```
    pub fn sweep_clear(&self, a: Vec3, b: Vec3, clear: impl Fn(Real) -> bool) -> bool {
        clear(self.swept_lower_bound(a, b)) || clear(self.swept_segment_distance(a, b))
    }
}

/// Whether every segment of the polyline `points` keeps at least `need` (signed distance) from
/// everything the `moving` obstacles sweep.
#[must_use]
pub fn path_clear_of_sweeps<'a>(moving: impl IntoIterator<Item = &'a Obstacle>, points: &[Vec3], need: Real) -> bool {
    moving.into_iter().all(|o| points.windows(2).all(|w| o.sweep_clear(w[0], w[1], |d| d >= need)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Cuboid, Shape, Sphere};
    use crate::obstacle::{Motion, Waypoint};

    #[test]
    fn swept_distance_is_below_every_instant() {
        let o = Obstacle {
            shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 0.5 }),
            motion: Some(Motion::Velocity(Vec3::new(1.0, 0.5, 0.0))),
        };
        let (a, b) = (Vec3::new(0.0, 8.0, 0.0), Vec3::new(12.0, 2.0, 1.0));
        let swept = o.swept_segment_distance(a, b);
        let mut best = f64::INFINITY;
        for k in 0..4000 {
            let d = o.shape_at(f64::from(k) * 0.01).segment_distance(a, b);
            assert!(swept <= d + 1e-9);
            best = best.min(d);
        }
        // ... and it is the minimum over time (exact, not a loose bound).
        assert!(best - swept < 1e-3, "{swept} vs {best}");
    }

    #[test]
    fn swept_distance_of_waypoints_is_the_minimum_over_time() {
        let o = Obstacle {
            shape: Shape::Box(Cuboid { center: Vec3::new(0.0, 5.0, 0.0), size: Vec3::new(1.0, 2.0, 3.0) }),
            motion: Some(Motion::Waypoints(vec![
                Waypoint { time_s: -1.0, position: Vec3::new(0.0, 6.0, 0.0) },
                Waypoint { time_s: 2.0, position: Vec3::new(6.0, 3.0, 0.0) },
                Waypoint { time_s: 5.0, position: Vec3::new(6.0, -4.0, 1.0) },
            ])),
        };
        let (a, b) = (Vec3::new(-2.0, -3.0, 0.0), Vec3::new(12.0, 1.0, 0.5));
        let swept = o.swept_segment_distance(a, b);
        let best =
            (0..=6000).map(|k| o.shape_at(f64::from(k) * 0.001).segment_distance(a, b)).fold(f64::INFINITY, f64::min);
        assert!(swept <= best + 1e-9 && best - swept < 1e-2, "{swept} vs {best}");
        assert!(o.swept_lower_bound(a, b) <= swept + 1e-12);
    }

    #[test]
    fn lower_bound_never_exceeds_the_swept_distance() {
        let shapes = [
            Shape::Sphere(Sphere { center: Vec3::new(1.0, 2.0, 0.0), radius: 0.7 }),
            Shape::Box(Cuboid { center: Vec3::new(-1.0, 0.0, 2.0), size: Vec3::new(0.5, 3.0, 1.0) }),
            Shape::Cylinder(crate::geometry::Cylinder { base: Vec3::new(2.0, -2.0, 0.0), radius: 0.4, height: 5.0 }),
        ];
        let motions = [
            Motion::Velocity(Vec3::new(-0.3, 0.0, 0.0)),
            Motion::Velocity(Vec3::new(0.5, -1.0, 0.2)),
            Motion::Waypoints(vec![
                Waypoint { time_s: 0.0, position: Vec3::ZERO },
                Waypoint { time_s: 3.0, position: Vec3::new(0.0, 4.0, 0.0) },
            ]),
        ];
        let mut k = 0u32;
        for shape in shapes {
            for motion in &motions {
                let o = Obstacle { shape, motion: Some(motion.clone()) };
                for i in 0..20 {
                    k += 1;
                    let f = f64::from(k);
                    let a = Vec3::new((f * 1.7).sin() * 8.0, (f * 2.3).cos() * 8.0, (f * 0.7).sin() * 3.0);
                    let b = Vec3::new((f * 0.9).cos() * 8.0, (f * 1.1).sin() * 8.0, f64::from(i % 5));
                    assert!(o.swept_lower_bound(a, b) <= o.swept_segment_distance(a, b) + 1e-9, "{a} {b}");
                }
            }
        }
    }
}

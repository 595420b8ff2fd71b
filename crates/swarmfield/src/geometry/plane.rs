//! Planes, the world's surfaces: the solid half-space `n . p <= h` behind a plane with unit
//! outward normal `n` at offset `h` along it.
//!
//! `d(p) = n . p - h` (exact, negative behind the plane), `grad d = n` everywhere. `d` is affine,
//! so its minimum over a segment is at one of its ends. A floor at `z = f` is `n = +z, h = f`; a
//! ceiling at `z = c` is `n = -z, h = -c`; a geofence box is four walls and a floor and a
//! ceiling, each facing inward.
//!
//! A plane is unbounded: its bounding box is infinite along the plane (half-infinite across it
//! for an axis-aligned normal), so the spatial index keeps planes apart from its hierarchy and
//! tests them on every query (see [`crate::spatial::ObstacleIndex`]). A plane never moves.

use super::{Aabb, SurfaceDistance};
use crate::math::{Real, Vec3};
use serde::{Deserialize, Serialize};

/// The solid half-space `normal . p <= offset` (world units; `normal` is a unit vector pointing
/// out of the solid, into free space).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plane {
    /// Unit normal, pointing from the solid into free space.
    pub normal: Vec3,
    /// Position of the plane along `normal`: the plane is `normal . p = offset`.
    pub offset: Real,
}

impl Plane {
    /// The floor `z = height`: solid below.
    ///
    /// ```
    /// use swarmfield::geometry::Plane;
    /// use swarmfield::math::Vec3;
    /// assert_eq!(Plane::floor(1.0).distance(Vec3::new(3.0, 4.0, 2.5)).distance, 1.5);
    /// ```
    #[must_use]
    pub fn floor(height: Real) -> Self {
        Self { normal: Vec3::Z, offset: height }
    }

    /// The ceiling `z = height`: solid above.
    ///
    /// ```
    /// use swarmfield::geometry::Plane;
    /// use swarmfield::math::Vec3;
    /// assert_eq!(Plane::ceiling(4.0).distance(Vec3::new(0.0, 0.0, 1.0)).distance, 3.0);
    /// ```
    #[must_use]
    pub fn ceiling(height: Real) -> Self {
        Self { normal: -Vec3::Z, offset: -height }
    }

    /// Signed distance to the plane (negative behind it) and the outward normal.
    ///
    /// ```
    /// use swarmfield::geometry::Plane;
    /// use swarmfield::math::Vec3;
    /// let wall = Plane { normal: -Vec3::X, offset: -10.0 }; // solid beyond x = 10
    /// let d = wall.distance(Vec3::new(12.0, 0.0, 0.0));
    /// assert_eq!((d.distance, d.normal), (-2.0, -Vec3::X));
    /// ```
    #[must_use]
    pub fn distance(&self, p: Vec3) -> SurfaceDistance {
        SurfaceDistance { distance: self.normal.dot(p) - self.offset, normal: self.normal }
    }

    /// Exact minimum signed distance from the segment `a`-`b`: at one of its ends.
    ///
    /// ```
    /// use swarmfield::geometry::Plane;
    /// use swarmfield::math::Vec3;
    /// let d = Plane::floor(0.0).segment_distance(Vec3::new(0.0, 0.0, 3.0), Vec3::new(5.0, 0.0, 1.0));
    /// assert_eq!(d, 1.0);
    /// ```
    #[must_use]
    pub fn segment_distance(&self, a: Vec3, b: Vec3) -> Real {
        (self.normal.dot(a) - self.offset).min(self.normal.dot(b) - self.offset)
    }

    /// Bounding box of the solid: infinite, except behind an axis-aligned plane.
    ///
    /// ```
    /// use swarmfield::geometry::Plane;
    /// let b = Plane::floor(2.0).aabb();
    /// assert_eq!(b.max.z, 2.0);
    /// assert!(b.min.z.is_infinite() && b.max.x.is_infinite());
    /// ```
    #[must_use]
    pub fn aabb(&self) -> Aabb {
        let mut min = Vec3::splat(Real::NEG_INFINITY);
        let mut max = Vec3::splat(Real::INFINITY);
        for axis in 0..3 {
            let mut unit = Vec3::ZERO;
            unit[axis] = 1.0;
            if self.normal == unit {
                max[axis] = self.offset;
            } else if self.normal == -unit {
                min[axis] = -self.offset;
            }
        }
        Aabb { min, max }
    }

    /// The point of the plane closest to the origin, `offset * normal`: a finite point to stand
    /// for a shape that has no centre.
    ///
    /// ```
    /// use swarmfield::geometry::Plane;
    /// use swarmfield::math::Vec3;
    /// assert_eq!(Plane::ceiling(4.0).foot_of_origin(), Vec3::new(0.0, 0.0, 4.0));
    /// ```
    #[must_use]
    pub fn foot_of_origin(&self) -> Vec3 {
        self.normal * self.offset
    }

    /// The plane moved by `offset` (world units).
    ///
    /// ```
    /// use swarmfield::geometry::Plane;
    /// use swarmfield::math::Vec3;
    /// assert_eq!(Plane::floor(1.0).translated(Vec3::new(5.0, 0.0, 2.0)), Plane::floor(3.0));
    /// ```
    #[must_use]
    pub fn translated(&self, offset: Vec3) -> Self {
        Self { normal: self.normal, offset: self.offset + self.normal.dot(offset) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn arb_plane() -> impl Strategy<Value = Plane> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -5.0..5.0f64)
            .prop_filter("a normal needs a direction", |(x, y, z, _)| x * x + y * y + z * z > 1e-2)
            .prop_map(|(x, y, z, offset)| Plane { normal: Vec3::new(x, y, z).normalize(), offset })
    }

    fn arb_point() -> impl Strategy<Value = Vec3> {
        (-8.0..8.0f64, -8.0..8.0f64, -8.0..8.0f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        /// The distance is the Euclidean distance to the plane's nearest point (found by
        /// projection), signed by the side; the foot `p - d n` lies on the plane.
        #[test]
        fn distance_is_euclidean_and_signed(plane in arb_plane(), p in arb_point()) {
            let d = plane.distance(p);
            let foot = p - d.normal * d.distance;
            prop_assert!((plane.normal.dot(foot) - plane.offset).abs() < 1e-9);
            prop_assert!((p.distance(foot) - d.distance.abs()).abs() < 1e-9);
            // Any other point of the plane is no nearer.
            let along = plane.normal.any_orthonormal_vector();
            prop_assert!(p.distance(foot + along * 0.3) >= d.distance.abs() - 1e-12);
            // Behind the plane (inside the solid) the distance is negative.
            prop_assert_eq!(d.distance < 0.0, plane.normal.dot(p) < plane.offset);
        }

        /// The normal is the gradient of the distance (central differences).
        #[test]
        fn normal_is_the_gradient(plane in arb_plane(), p in arb_point()) {
            let h = 1e-5;
            let f = |q: Vec3| plane.distance(q).distance;
            let g = Vec3::new(
                f(p + Vec3::X * h) - f(p - Vec3::X * h),
                f(p + Vec3::Y * h) - f(p - Vec3::Y * h),
                f(p + Vec3::Z * h) - f(p - Vec3::Z * h),
            ) / (2.0 * h);
            prop_assert!((g - plane.distance(p).normal).length() < 1e-6);
        }

        /// The segment clearance is the minimum over a dense sampling of the segment.
        #[test]
        fn segment_distance_matches_dense_sampling(plane in arb_plane(), a in arb_point(), b in arb_point()) {
            let n = 2000;
            let sampled = (0..=n)
                .map(|i| plane.distance(a.lerp(b, f64::from(i) / f64::from(n))).distance)
                .fold(f64::INFINITY, f64::min);
            prop_assert!((plane.segment_distance(a, b) - sampled).abs() < 1e-9);
        }

        /// The box holds the whole solid: every point behind the plane is inside it.
        #[test]
        fn box_holds_the_solid(plane in arb_plane(), p in arb_point()) {
            let b = plane.aabb();
            if plane.distance(p).distance <= 0.0 {
                prop_assert!(p.cmpge(b.min).all() && p.cmple(b.max).all());
            }
        }
    }

    #[test]
    fn floor_and_ceiling_boxes_bound_their_solid() {
        let floor = Plane::floor(2.0).aabb();
        assert_eq!((floor.max.z, floor.min.z), (2.0, Real::NEG_INFINITY));
        let ceiling = Plane::ceiling(5.0).aabb();
        assert_eq!((ceiling.min.z, ceiling.max.z), (5.0, Real::INFINITY));
        assert!(ceiling.min.x.is_infinite() && ceiling.max.y.is_infinite());
    }

    #[test]
    fn a_moved_plane_keeps_its_distances_relative_to_the_motion() {
        let plane = Plane { normal: Vec3::new(1.0, 2.0, 2.0) / 3.0, offset: 0.5 };
        let (p, v) = (Vec3::new(1.0, -2.0, 4.0), Vec3::new(0.3, 0.7, -1.1));
        let moved = plane.translated(v);
        assert!((moved.distance(p + v).distance - plane.distance(p).distance).abs() < 1e-12);
        assert!((plane.distance(plane.foot_of_origin()).distance).abs() < 1e-12);
    }
}

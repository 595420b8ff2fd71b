//! Spheres: `d(p) = |p - c| - R`, `n(p) = (p - c) / |p - c|`.
//!
//! At the centre itself the normal is undefined; we return `+z` so that the field stays
//! finite and pushes the drone out in a fixed, documented direction.

use super::{Aabb, SurfaceDistance};
use crate::math::{Real, Vec3, segment_closest_t, unit_or};
use serde::{Deserialize, Serialize};

/// A ball with centre `center` and radius `radius` (world units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius, > 0.
    pub radius: Real,
}

impl Sphere {
    /// Signed distance to the surface and outward normal.
    ///
    /// ```
    /// use swarmfield::geometry::Sphere;
    /// use swarmfield::math::Vec3;
    /// let s = Sphere { center: Vec3::ZERO, radius: 1.0 };
    /// assert_eq!(s.distance(Vec3::ZERO).distance, -1.0);
    /// ```
    #[must_use]
    pub fn distance(&self, p: Vec3) -> SurfaceDistance {
        let offset = p - self.center;
        SurfaceDistance { distance: offset.length() - self.radius, normal: unit_or(offset, Vec3::Z) }
    }

    /// Signed distance to the surface: [`Sphere::distance`]'s, bit for bit, without the normal.
    ///
    /// ```
    /// use swarmfield::geometry::Sphere;
    /// use swarmfield::math::Vec3;
    /// let s = Sphere { center: Vec3::ZERO, radius: 1.0 };
    /// assert_eq!(s.signed_distance(Vec3::new(0.0, 3.0, 0.0)), 2.0);
    /// ```
    #[must_use]
    #[inline]
    pub fn signed_distance(&self, p: Vec3) -> Real {
        (p - self.center).length() - self.radius
    }

    /// Exact minimum signed distance from a segment to the surface.
    #[must_use]
    pub fn segment_distance(&self, a: Vec3, b: Vec3) -> Real {
        let t = segment_closest_t(a, b, self.center);
        a.lerp(b, t).distance(self.center) - self.radius
    }

    /// Bounding box.
    #[must_use]
    pub fn aabb(&self) -> Aabb {
        let r = Vec3::splat(self.radius);
        Aabb { min: self.center - r, max: self.center + r }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_matches_dense_sampling() {
        let s = Sphere { center: Vec3::new(1.0, 2.0, 3.0), radius: 0.7 };
        let a = Vec3::new(-3.0, 0.0, 2.0);
        let b = Vec3::new(4.0, 3.5, 4.0);
        let sampled =
            (0..=10_000).map(|i| s.distance(a.lerp(b, f64::from(i) / 10_000.0)).distance).fold(f64::INFINITY, f64::min);
        assert!((s.segment_distance(a, b) - sampled).abs() < 1e-6);
    }

    #[test]
    fn centre_has_finite_normal() {
        let s = Sphere { center: Vec3::ONE, radius: 2.0 };
        let d = s.distance(Vec3::ONE);
        assert!(d.normal.is_finite());
        assert!((d.normal.length() - 1.0).abs() < 1e-12);
    }
}

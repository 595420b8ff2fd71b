//! Obstacle geometry: signed distance to a shape's surface, the outward direction, bounding
//! boxes, and exact segment clearance for the shortcut optimiser.
//!
//! Every shape answers three queries, all in world units:
//! - [`Shape::distance`]: the signed distance `d(p)` from a point to the surface (negative
//!   inside) and the outward unit normal `n(p) = grad d(p)`, which is what the repulsive field
//!   needs (`grad rho = n`);
//! - [`Shape::segment_distance`]: the exact minimum of `d` over a segment, used to check that
//!   a shortcut keeps its buffer;
//! - [`Shape::aabb`]: an axis-aligned bounding box, used by spatial indexes (index by box, not
//!   by centre, so shapes of very different sizes are all found).
//!
//! Shapes: [`Sphere`], axis-aligned [`Cuboid`] (`shape = "box"`) and vertical [`Cylinder`], each
//! in closed form (see their modules); segment clearances of boxes and cylinders minimise their
//! convex signed distance along the segment ([`convex_segment_min`]). The world's surfaces
//! (floor, ceiling, geofence walls, `[world]` in a scenario) are [`Plane`]s: solid half-spaces,
//! unbounded, static, and asked through the same three queries as every other shape.

mod aabb;
mod convex;
mod cuboid;
mod cylinder;
mod plane;
mod sphere;

pub use aabb::Aabb;
pub use convex::{GOLDEN_ITERATIONS, convex_min, convex_segment_min};
pub use cuboid::Cuboid;
pub use cylinder::Cylinder;
pub use plane::Plane;
pub use sphere::Sphere;

use crate::math::{Real, Vec3, segment_closest_t};
use serde::{Deserialize, Serialize};

/// Result of a distance query: signed distance to the surface and outward unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceDistance {
    /// Signed distance from the query point to the surface (negative inside), world units.
    pub distance: Real,
    /// Outward unit normal: the direction in which `distance` grows fastest.
    pub normal: Vec3,
}

/// The closed set of obstacle shapes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Shape {
    /// A ball.
    Sphere(Sphere),
    /// An axis-aligned box (`shape = "box"`).
    Box(Cuboid),
    /// A vertical cylinder.
    Cylinder(Cylinder),
    /// A solid half-space: a world surface (floor, ceiling, wall). Unbounded and static.
    Plane(Plane),
}

impl Shape {
    /// Signed distance from `p` to the surface and the outward normal there.
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// let s = Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 });
    /// let d = s.distance(Vec3::new(3.0, 0.0, 0.0));
    /// assert_eq!(d.distance, 2.0);
    /// assert_eq!(d.normal, Vec3::X);
    /// ```
    #[must_use]
    #[inline]
    pub fn distance(&self, p: Vec3) -> SurfaceDistance {
        match self {
            Self::Sphere(s) => s.distance(p),
            Self::Box(bx) => bx.distance(p),
            Self::Cylinder(c) => c.distance(p),
            Self::Plane(pl) => pl.distance(p),
        }
    }

    /// The signed distance of [`Shape::distance`] alone, bit for bit, without forming the
    /// normal (for a sphere that saves a division; the others take the full value).
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// let s = Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 });
    /// let p = Vec3::new(3.0, 0.4, -0.2);
    /// assert_eq!(s.signed_distance(p), s.distance(p).distance);
    /// ```
    #[must_use]
    #[inline]
    pub fn signed_distance(&self, p: Vec3) -> Real {
        match self {
            Self::Sphere(s) => s.signed_distance(p),
            _ => self.distance(p).distance,
        }
    }

    /// [`Shape::distance`], bit for bit, when its signed distance passes `keep`; `None`
    /// otherwise. A sphere forms its normal (a division) only when the distance is kept: most
    /// candidates of a drone's cached obstacle list are out of reach.
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// let s = Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 });
    /// let p = Vec3::new(3.0, 0.4, -0.2);
    /// assert_eq!(s.distance_if(p, |d| d < 5.0), Some(s.distance(p)));
    /// assert_eq!(s.distance_if(p, |d| d < 1.0), None);
    /// ```
    #[must_use]
    #[inline]
    pub fn distance_if(&self, p: Vec3, keep: impl FnOnce(Real) -> bool) -> Option<SurfaceDistance> {
        match self {
            Self::Sphere(s) => keep(self.signed_distance(p)).then(|| s.distance(p)),
            _ => Some(self.distance(p)).filter(|d| keep(d.distance)),
        }
    }

    /// Exact minimum signed distance from the segment `a`-`b` to the surface.
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// let s = Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 });
    /// let d = s.segment_distance(Vec3::new(-5.0, 2.0, 0.0), Vec3::new(5.0, 2.0, 0.0));
    /// assert!((d - 1.0).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn segment_distance(&self, a: Vec3, b: Vec3) -> Real {
        match self {
            Self::Sphere(s) => s.segment_distance(a, b),
            Self::Box(bx) => bx.segment_distance(a, b),
            Self::Cylinder(c) => c.segment_distance(a, b),
            Self::Plane(pl) => pl.segment_distance(a, b),
        }
    }

    /// A lower bound of [`Shape::segment_distance`], cheap to compute: the distance from the
    /// segment to the ball of [`Shape::bounding_radius`] around [`Shape::center`] (exact for a
    /// sphere), and the exact value for a plane, which has no bounding ball.
    ///
    /// ```
    /// use swarmfield::geometry::{Cuboid, Shape};
    /// use swarmfield::math::Vec3;
    /// let b = Shape::Box(Cuboid { center: Vec3::ZERO, size: Vec3::splat(2.0) });
    /// let (p, q) = (Vec3::new(-5.0, 4.0, 0.0), Vec3::new(5.0, 4.0, 0.0));
    /// assert!(b.segment_lower_bound(p, q) <= b.segment_distance(p, q));
    /// ```
    #[must_use]
    pub fn segment_lower_bound(&self, a: Vec3, b: Vec3) -> Real {
        if let Self::Plane(pl) = self {
            return pl.segment_distance(a, b);
        }
        let c = self.center();
        a.lerp(b, segment_closest_t(a, b, c)).distance(c) - self.bounding_radius()
    }

    /// Whether the shape is unbounded (a plane): its box is infinite, it has no bounding ball.
    ///
    /// ```
    /// use swarmfield::geometry::{Plane, Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// assert!(Shape::Plane(Plane::floor(0.0)).is_unbounded());
    /// assert!(!Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }).is_unbounded());
    /// ```
    #[must_use]
    pub fn is_unbounded(&self) -> bool {
        matches!(self, Self::Plane(_))
    }

    /// Axis-aligned bounding box of the shape.
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// let b = Shape::Sphere(Sphere { center: Vec3::ONE, radius: 2.0 }).aabb();
    /// assert_eq!(b.min, Vec3::splat(-1.0));
    /// ```
    #[must_use]
    pub fn aabb(&self) -> Aabb {
        match self {
            Self::Sphere(s) => s.aabb(),
            Self::Box(bx) => bx.aabb(),
            Self::Cylinder(c) => c.aabb(),
            Self::Plane(pl) => pl.aabb(),
        }
    }

    /// A representative centre point (for drawing and for reports): the centre of a sphere or
    /// box, the centre of a cylinder's axis; for a plane, which has none, the point of the plane
    /// nearest the origin.
    #[must_use]
    pub fn center(&self) -> Vec3 {
        match self {
            Self::Sphere(s) => s.center,
            Self::Box(b) => b.center,
            Self::Cylinder(c) => c.base + Vec3::Z * (0.5 * c.height),
            Self::Plane(pl) => pl.foot_of_origin(),
        }
    }

    /// The shape moved by `offset` (world units).
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Cylinder};
    /// use swarmfield::math::Vec3;
    /// let c = Shape::Cylinder(Cylinder { base: Vec3::ZERO, radius: 1.0, height: 2.0 });
    /// assert_eq!(c.translated(Vec3::X).center(), Vec3::new(1.0, 0.0, 1.0));
    /// ```
    #[must_use]
    pub fn translated(&self, offset: Vec3) -> Self {
        match *self {
            Self::Sphere(s) => Self::Sphere(Sphere { center: s.center + offset, ..s }),
            Self::Box(b) => Self::Box(Cuboid { center: b.center + offset, ..b }),
            Self::Cylinder(c) => Self::Cylinder(Cylinder { base: c.base + offset, ..c }),
            Self::Plane(pl) => Self::Plane(pl.translated(offset)),
        }
    }

    /// Radius of a ball around [`Shape::center`] that holds the whole shape (a sphere's own
    /// radius, a box's half diagonal, a cylinder's `sqrt(R^2 + (H/2)^2)`; infinite for a plane).
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Cuboid};
    /// use swarmfield::math::Vec3;
    /// let b = Shape::Box(Cuboid { center: Vec3::ZERO, size: Vec3::new(2.0, 2.0, 2.0) });
    /// assert!((b.bounding_radius() - 3.0_f64.sqrt()).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn bounding_radius(&self) -> Real {
        match self {
            Self::Sphere(s) => s.radius,
            Self::Box(b) => 0.5 * b.size.length(),
            Self::Cylinder(c) => c.radius.hypot(0.5 * c.height),
            Self::Plane(_) => Real::INFINITY,
        }
    }
}

#[cfg(test)]
mod shape_tests;

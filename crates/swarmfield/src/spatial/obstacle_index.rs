//! A static bounding-volume hierarchy over obstacle bounding boxes.
//!
//! Built once per plan: the boxes are split recursively at the median of their centres along the
//! longest axis of their union, down to leaves of at most [`LEAF_SIZE`] boxes (O(M log M) build,
//! O(M) memory). A query "every box within distance `r` of `P`" descends only into nodes whose
//! box is within `r`, so it costs O(log M + hits). Because obstacles are indexed by their whole
//! bounding box and not by a centre, a sphere of radius 10^4 and one of radius 10^-3 are found
//! alike.
//!
//! Only the obstacles given to [`ObstacleIndex::new`] are indexed: a caller with moving
//! obstacles indexes the static ones and keeps the moving ones in a list of its own.
//!
//! An unbounded obstacle (a world surface, [`crate::geometry::Plane`]) has an infinite box whose
//! centre is not a number, so it cannot be split by the hierarchy. Such boxes are kept in a short
//! list of their own that every query tests with the same box distance (well defined for an
//! infinite box: zero where it is infinite on both sides of an axis), so a caller sees them
//! exactly as it sees the others. A world has at most six.

use crate::geometry::Aabb;
use crate::math::{Real, Vec3};

/// Boxes per leaf.
pub const LEAF_SIZE: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    /// Leaf: first item; inner node: index of the right child (the left child follows the node).
    start: u32,
    /// Leaf: number of items (> 0); inner node: 0.
    count: u32,
}

/// A static index of obstacle bounding boxes.
///
/// ```
/// use swarmfield::spatial::ObstacleIndex;
/// use swarmfield::geometry::{Shape, Sphere};
/// use swarmfield::math::Vec3;
/// let shapes = [
///     Shape::Sphere(Sphere { center: Vec3::new(100.0, 0.0, 0.0), radius: 98.0 }),
///     Shape::Sphere(Sphere { center: Vec3::new(0.0, 3.0, 0.0), radius: 0.01 }),
///     Shape::Sphere(Sphere { center: Vec3::new(0.0, -50.0, 0.0), radius: 1.0 }),
/// ];
/// let index = ObstacleIndex::new(shapes.iter().enumerate().map(|(j, s)| (j, s.aabb())));
/// let mut near = Vec::new();
/// index.for_each_within(Vec3::ZERO, 3.5, |j| near.push(j));
/// near.sort_unstable();
/// assert_eq!(near, vec![0, 1]);
/// ```
#[derive(Clone, Debug, Default)]
pub struct ObstacleIndex {
    nodes: Vec<Node>,
    /// Item boxes in leaf order, with the obstacle index of each.
    items: Vec<Item>,
    /// Boxes that are not finite (unbounded obstacles), tested on every query.
    unbounded: Vec<Item>,
}

/// An obstacle's box and its index.
type Item = (Aabb, u32);

impl ObstacleIndex {
    /// Indexes the given `(obstacle index, bounding box)` pairs.
    #[must_use]
    pub fn new(boxes: impl IntoIterator<Item = (usize, Aabb)>) -> Self {
        let (mut items, unbounded): (Vec<Item>, Vec<Item>) =
            boxes.into_iter().map(|(j, b)| (b, j as u32)).partition(|(b, _)| b.min.is_finite() && b.max.is_finite());
        let mut nodes = Vec::with_capacity(2 * items.len().div_ceil(LEAF_SIZE));
        if !items.is_empty() {
            build(&mut nodes, &mut items, 0);
        }
        Self { nodes, items, unbounded }
    }

    /// Number of indexed obstacles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.items.len() + self.unbounded.len()
    }

    /// Whether nothing is indexed.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Calls `f(j)` once for every indexed obstacle `j` whose bounding box is within `radius`
    /// of `p` (closed: a box at exactly `radius` is reported), the unbounded ones included. The
    /// order is unspecified.
    pub fn for_each_within(&self, p: Vec3, radius: Real, mut f: impl FnMut(usize)) {
        let r_sq = radius * radius;
        for (b, j) in &self.unbounded {
            if dist_sq(b, p) <= r_sq {
                f(*j as usize);
            }
        }
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            if dist_sq(&node.bounds, p) > r_sq {
                continue;
            }
            if node.count > 0 {
                let (lo, hi) = (node.start as usize, (node.start + node.count) as usize);
                for (b, j) in &self.items[lo..hi] {
                    if dist_sq(b, p) <= r_sq {
                        f(*j as usize);
                    }
                }
            } else {
                // Depth is at most log2(M / LEAF_SIZE) + 1 < 64 for any M the scenario allows.
                stack[top] += 1;
                stack[top + 1] = node.start;
                top += 2;
            }
        }
    }

    /// Calls `f(j)` for every indexed obstacle `j` whose bounding box, grown by `radius` on
    /// every side, the segment `a`-`b` meets (closed), the unbounded ones included, until `f`
    /// returns `false`; returns whether it never did. The order is unspecified.
    ///
    /// The grown box is the box's Minkowski sum with a cube of half-edge `radius`, which holds
    /// its sum with a ball of that radius: every box within Euclidean distance `radius` of some
    /// point of the segment is visited (and some up to `sqrt(3) radius` away). A caller that
    /// must not miss a box through rounding adds a small slack to `radius` (the test is
    /// computed in floating point; a NaN in it only lets a box through).
    ///
    /// ```
    /// use swarmfield::spatial::ObstacleIndex;
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// let ball = |x: f64, y: f64| Shape::Sphere(Sphere { center: Vec3::new(x, y, 0.0), radius: 1.0 });
    /// let shapes = [ball(5.0, 2.5), ball(5.0, -4.0), ball(20.0, 0.0)];
    /// let index = ObstacleIndex::new(shapes.iter().enumerate().map(|(j, s)| (j, s.aabb())));
    /// let mut near = Vec::new();
    /// assert!(index.all_near_segment(Vec3::ZERO, Vec3::new(10.0, 0.0, 0.0), 1.5, |j| {
    ///     near.push(j);
    ///     true
    /// }));
    /// assert_eq!(near, vec![0]);
    /// // Stopped at the first `false`.
    /// assert!(!index.all_near_segment(Vec3::ZERO, Vec3::new(30.0, 0.0, 0.0), 5.0, |_| false));
    /// ```
    pub fn all_near_segment(&self, a: Vec3, b: Vec3, radius: Real, mut f: impl FnMut(usize) -> bool) -> bool {
        let d = b - a;
        for (bx, j) in &self.unbounded {
            if segment_meets(bx, a, d, radius) && !f(*j as usize) {
                return false;
            }
        }
        if self.nodes.is_empty() {
            return true;
        }
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = self.nodes[stack[top] as usize];
            if !segment_meets(&node.bounds, a, d, radius) {
                continue;
            }
            if node.count > 0 {
                let (lo, hi) = (node.start as usize, (node.start + node.count) as usize);
                for (bx, j) in &self.items[lo..hi] {
                    if segment_meets(bx, a, d, radius) && !f(*j as usize) {
                        return false;
                    }
                }
            } else {
                // Depth as in `for_each_within`.
                stack[top] += 1;
                stack[top + 1] = node.start;
                top += 2;
            }
        }
        true
    }

    /// Bytes held by the index.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.nodes.capacity() * size_of::<Node>()
            + (self.items.capacity() + self.unbounded.capacity()) * size_of::<Item>()
    }
}

/// Squared distance from `p` to the box; zero inside, and along an axis on which the box is
/// infinite on both sides (never NaN for a finite `p`).
fn dist_sq(b: &Aabb, p: Vec3) -> Real {
    (b.min - p).max(p - b.max).max(Vec3::ZERO).length_squared()
}

/// Whether the segment `a + t d`, `t` in `[0, 1]`, meets the box grown by `radius` on every
/// side (closed; a slab test). Boxes may be infinite on either side of an axis; a NaN in an
/// interval end (an infinite inverse times zero) is ignored by `max`/`min`, which only lets the
/// box through.
fn segment_meets(bx: &Aabb, a: Vec3, d: Vec3, radius: Real) -> bool {
    let (mut lo, mut hi): (Real, Real) = (0.0, 1.0);
    for k in 0..3 {
        let (min, max) = (bx.min[k] - radius, bx.max[k] + radius);
        if d[k] == 0.0 {
            if a[k] < min || a[k] > max {
                return false;
            }
        } else {
            let (t0, t1) = ((min - a[k]) / d[k], (max - a[k]) / d[k]);
            let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
            lo = lo.max(t0);
            hi = hi.min(t1);
            if lo > hi {
                return false;
            }
        }
    }
    true
}

/// Builds the subtree over `items` (whose first item is at `offset` in the whole list) and
/// returns its node index.
fn build(nodes: &mut Vec<Node>, items: &mut [Item], offset: usize) -> usize {
    let bounds = items.iter().map(|(b, _)| *b).reduce(Aabb::union).unwrap_or(Aabb { min: Vec3::ZERO, max: Vec3::ZERO });
    let id = nodes.len();
    if items.len() <= LEAF_SIZE {
        nodes.push(Node { bounds, start: offset as u32, count: items.len() as u32 });
        return id;
    }
    nodes.push(Node { bounds, start: 0, count: 0 });
    let extent = bounds.max - bounds.min;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = items.len() / 2;
    // A total order (centre, then obstacle index), so the tree does not depend on input order
    // of equal centres.
    items.select_nth_unstable_by(mid, |(a, ja), (b, jb)| {
        let ca = a.min[axis] + a.max[axis];
        let cb = b.min[axis] + b.max[axis];
        ca.total_cmp(&cb).then(ja.cmp(jb))
    });
    let (left, right) = items.split_at_mut(mid);
    build(nodes, left, offset);
    let right_id = build(nodes, right, offset + mid);
    nodes[id].start = right_id as u32;
    id
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Plane, Shape, Sphere};
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn finds_exactly_the_boxes_within_radius(
            spheres in proptest::collection::vec(
                ((-50.0..50.0f64, -50.0..50.0f64, -50.0..50.0f64), prop_oneof![0.001..0.01f64, 0.1..3.0f64, 20.0..200.0f64]),
                0..200,
            ),
            queries in proptest::collection::vec((-60.0..60.0f64, -60.0..60.0f64, -60.0..60.0f64), 1..20),
            r in 0.0..8.0f64,
            planes in proptest::collection::vec(
                (0usize..200, prop_oneof![Just(0usize), Just(1), Just(2)], -60.0..60.0f64, any::<bool>()),
                0..7,
            ),
        ) {
            let mut shapes: Vec<Shape> = spheres
                .iter()
                .map(|&((x, y, z), radius)| Shape::Sphere(Sphere { center: Vec3::new(x, y, z), radius }))
                .collect();
            // World surfaces anywhere in the list: axis-aligned ones (a half-infinite box) and a
            // tilted one (an infinite box).
            for &(at, axis, offset, flip) in &planes {
                let mut normal = Vec3::ZERO;
                normal[axis] = if flip { -1.0 } else { 1.0 };
                if axis == 2 && flip {
                    normal = Vec3::new(0.3, -0.4, 1.0).normalize();
                }
                shapes.insert(at.min(shapes.len()), Shape::Plane(Plane { normal, offset }));
            }
            let index = ObstacleIndex::new(shapes.iter().enumerate().map(|(j, s)| (j, s.aabb())));
            prop_assert_eq!(index.len(), shapes.len());
            for &(x, y, z) in &queries {
                let p = Vec3::new(x, y, z);
                let mut found = Vec::new();
                index.for_each_within(p, r, |j| found.push(j));
                found.sort_unstable();
                let expected: Vec<usize> = (0..shapes.len()).filter(|&j| dist_sq(&shapes[j].aabb(), p) <= r * r).collect();
                prop_assert_eq!(&found, &expected);
                // What matters to the callers: every shape whose surface is within r is found.
                for (j, shape) in shapes.iter().enumerate() {
                    if shape.distance(p).distance <= r {
                        prop_assert!(found.contains(&j), "shape {j} at {} not found", shape.distance(p).distance);
                    }
                }
            }
        }
    }

    proptest! {
        /// The segment query visits exactly the boxes that the slab test accepts, and among
        /// them every box within Euclidean distance `r` of the segment.
        #[test]
        fn segment_query_finds_every_box_near_the_segment(
            boxes in proptest::collection::vec(
                ((-40.0..40.0f64, -40.0..40.0f64, -40.0..40.0f64), (0.0..6.0f64, 0.0..6.0f64, 0.0..6.0f64)),
                0..150,
            ),
            unbounded in proptest::collection::vec((prop_oneof![Just(0usize), Just(1), Just(2)], -40.0..40.0f64, any::<bool>()), 0..4),
            segments in proptest::collection::vec(
                ((-50.0..50.0f64, -50.0..50.0f64, -50.0..50.0f64), (-50.0..50.0f64, -50.0..50.0f64, -50.0..50.0f64), 0usize..4),
                1..20,
            ),
            r in 0.0..6.0f64,
        ) {
            let mut all: Vec<Aabb> = boxes
                .iter()
                .map(|&((x, y, z), (w, h, d))| Aabb { min: Vec3::new(x, y, z), max: Vec3::new(x + w, y + h, z + d) })
                .collect();
            for &(axis, offset, below) in &unbounded {
                let mut bx = Aabb { min: Vec3::splat(Real::NEG_INFINITY), max: Vec3::splat(Real::INFINITY) };
                if below { bx.max[axis] = offset } else { bx.min[axis] = offset }
                all.push(bx);
            }
            let index = ObstacleIndex::new(all.iter().copied().enumerate());
            for &((ax, ay, az), (bx, by, bz), flat) in &segments {
                let a = Vec3::new(ax, ay, az);
                // Some segments parallel to an axis plane, or a point.
                let mut b = Vec3::new(bx, by, bz);
                if flat < 3 { b[flat] = a[flat] }
                let b = if flat == 3 && ax > 40.0 { a } else { b };
                let mut found = Vec::new();
                let whole = index.all_near_segment(a, b, r, |j| {
                    found.push(j);
                    true
                });
                prop_assert!(whole);
                found.sort_unstable();
                let expected: Vec<usize> = (0..all.len()).filter(|&j| segment_meets(&all[j], a, b - a, r)).collect();
                prop_assert_eq!(&found, &expected);
                for (j, bx) in all.iter().enumerate() {
                    // A sampled upper bound of the distance from the segment to the box.
                    let near = (0..=200).any(|s| bx.distance_to_point(a.lerp(b, f64::from(s) / 200.0)) <= r);
                    if near {
                        prop_assert!(found.contains(&j), "box {j} within {r} of {a}-{b} not found");
                    }
                }
            }
        }
    }

    #[test]
    fn planes_are_found_near_their_surface_and_not_far_from_it() {
        let floor = Shape::Plane(Plane::floor(0.0));
        let tilted = Shape::Plane(Plane { normal: Vec3::new(1.0, 0.0, 1.0).normalize(), offset: 0.0 });
        let ball = Shape::Sphere(Sphere { center: Vec3::new(0.0, 0.0, 50.0), radius: 1.0 });
        let index = ObstacleIndex::new([floor, tilted, ball].iter().enumerate().map(|(j, s)| (j, s.aabb())));
        let near = |p: Vec3, r: Real| {
            let mut v = Vec::new();
            index.for_each_within(p, r, |j| v.push(j));
            v.sort_unstable();
            v
        };
        // 3 above the floor: within a radius of 3, not within 2.9. The tilted plane's box is the
        // whole space, so it is always a candidate (its exact distance decides).
        assert_eq!(near(Vec3::new(7.0, -4.0, 3.0), 3.0), vec![0, 1]);
        assert_eq!(near(Vec3::new(7.0, -4.0, 3.0), 2.9), vec![1]);
        assert_eq!(near(Vec3::new(0.0, 0.0, 48.5), 1.0), vec![1, 2]);
    }

    #[test]
    fn empty_index_finds_nothing() {
        let index = ObstacleIndex::new(std::iter::empty());
        let mut hits = 0;
        index.for_each_within(Vec3::ZERO, 1e9, |_| hits += 1);
        assert_eq!(hits, 0);
        assert!(index.is_empty());
    }
}

//! A per-drone cached list of nearby obstacles (a Verlet list), refreshed only after the drone
//! has moved.
//!
//! A list built at the anchor `A` with radius `r + m` holds every obstacle whose box is within
//! `r + m` of `A`. While the drone stays within `m` of `A`, every box within `r` of its position
//! `P` is within `r + m` of `A` (triangle inequality), so the list is still a superset of what a
//! fresh radius-`r` query would return and the caller's exact test gives the same result. A
//! drone flying at `v_max` refreshes its list every `m / (v_max dt)` steps instead of querying the
//! hierarchy every step. The list is sorted by obstacle index.
//!
//! A list also keeps what its owner saw through it in one command ([`Seen`]): lower bounds on
//! the clearances of its obstacles and on the centre distances of the owner's neighbours at
//! the command's positions. A reader of the same step (the metrics) skips a whole loop where
//! the bound proves that every pair in it would be skipped one by one.

use super::ObstacleIndex;
use crate::math::{Real, Vec3};

/// A cached superset of the obstacles within a radius of a moving point.
///
/// ```
/// use swarmfield::spatial::{NearList, ObstacleIndex};
/// use swarmfield::geometry::{Shape, Sphere};
/// use swarmfield::math::Vec3;
/// let s = Shape::Sphere(Sphere { center: Vec3::new(4.0, 0.0, 0.0), radius: 1.0 });
/// let index = ObstacleIndex::new([(0, s.aabb())]);
/// let mut near = NearList::default();
/// assert_eq!(near.get(&index, Vec3::ZERO, 3.0, 0.5), &[0]);
/// // Moved less than the margin: the cached list is reused.
/// assert_eq!(near.get(&index, Vec3::new(-0.4, 0.0, 0.0), 3.0, 0.5), &[0]);
/// ```
#[derive(Clone, Debug, Default)]
pub struct NearList {
    anchor: Option<Vec3>,
    /// The radius of the query at the anchor (the caller's radius plus the margin).
    reach: Real,
    items: Vec<u32>,
    /// What the owner saw through the list (forgotten whenever the list changes).
    seen: Seen,
}

/// What a planner's step saw through a drone's list, for a reader of the same step: lower
/// bounds, each at most the value of every pair it covers (world units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Seen {
    /// The planner's command that saw it ([`Seen::NONE`]'s `u64::MAX`: none).
    pub(crate) call: u64,
    /// The safety radius `r` the clearances are of.
    pub(crate) radius: Real,
    /// At most `d_surface(P) - r` of every obstacle of the list, at the command's position `P`.
    pub(crate) clearance: Real,
    /// At most `|P - P_k|^2` of every drone `k` of the drone's neighbour list at the command.
    pub(crate) drone_sq: Real,
}

impl Seen {
    /// Nothing seen.
    pub(crate) const NONE: Self = Self { call: u64::MAX, radius: 0.0, clearance: 0.0, drone_sq: 0.0 };
}

impl Default for Seen {
    fn default() -> Self {
        Self::NONE
    }
}

impl NearList {
    /// Every obstacle whose box is within `radius` of `p`, and possibly some within
    /// `radius + 2 margin`, sorted by index.
    pub fn get(&mut self, index: &ObstacleIndex, p: Vec3, radius: Real, margin: Real) -> &[u32] {
        // Fresh exactly when the list covers the query (`NearList::covering`): a drone flying
        // straight at full speed reaches `|P - A| = margin` to the last bit, where a list that
        // was kept by the plain test `|P - A| <= margin` failed a borrower's check.
        if self.covering(p, radius).is_none() {
            self.items.clear();
            index.for_each_within(p, radius + margin, |j| self.items.push(j as u32));
            self.items.sort_unstable();
            self.anchor = Some(p);
            self.reach = radius + margin;
            self.seen = Seen::NONE;
        }
        &self.items
    }

    /// Keeps what command `seen.call` saw through the list as it is now.
    pub(crate) fn see(&mut self, seen: Seen) {
        self.seen = seen;
    }

    /// What command `call` saw through the list as it is now, if it saw it.
    pub(crate) fn seen_by(&self, call: u64) -> Option<&Seen> {
        (call != u64::MAX && self.seen.call == call).then_some(&self.seen)
    }

    /// The list as it is, when it holds every obstacle whose box is within `radius` of `p`
    /// (by the triangle inequality: `radius` plus the distance from `p` to the anchor is
    /// within the radius queried there, with a relative margin far above rounding), sorted by
    /// index; `None` otherwise. For a reader of another user's lists.
    ///
    /// ```
    /// use swarmfield::spatial::{NearList, ObstacleIndex};
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// let s = Shape::Sphere(Sphere { center: Vec3::new(4.0, 0.0, 0.0), radius: 1.0 });
    /// let index = ObstacleIndex::new([(0, s.aabb())]);
    /// let mut near = NearList::default();
    /// assert_eq!(near.covering(Vec3::ZERO, 1.0), None);
    /// near.get(&index, Vec3::ZERO, 3.0, 0.5);
    /// assert_eq!(near.covering(Vec3::new(0.2, 0.0, 0.0), 3.2), Some(&[0][..]));
    /// assert_eq!(near.covering(Vec3::new(0.2, 0.0, 0.0), 3.4), None);
    /// ```
    #[must_use]
    pub fn covering(&self, p: Vec3, radius: Real) -> Option<&[u32]> {
        let anchor = self.anchor?;
        (radius + anchor.distance(p) <= self.reach * (1.0 - 1e-9)).then_some(&self.items)
    }

    /// Forgets the list (the next [`NearList::get`] queries the index).
    pub fn clear(&mut self) {
        self.anchor = None;
        self.items.clear();
        self.seen = Seen::NONE;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Aabb;
    use crate::rng::DroneRng;

    /// A list that `get` keeps covers the query it was kept for, so a borrower at the same
    /// radius never falls back to a query of its own: a drone flying straight at full speed
    /// reaches the margin exactly (0.1 per step, 9 steps, margin 0.9), where the plain test
    /// `|P - A| <= margin` kept a list that `covering` refused.
    #[test]
    fn a_kept_list_covers_the_query_it_was_kept_for() {
        let s =
            crate::geometry::Shape::Sphere(crate::geometry::Sphere { center: Vec3::new(2.0, 1.0, 0.0), radius: 0.5 });
        let index = ObstacleIndex::new([(0, s.aabb())]);
        let (radius, margin) = (3.6, 0.9);
        let mut near = NearList::default();
        let mut p = Vec3::ZERO;
        for _ in 0..40 {
            near.get(&index, p, radius, margin);
            assert!(near.covering(p, radius).is_some(), "at {p}");
            p += Vec3::X * 0.1;
        }
        let mut rng = DroneRng::new(9, 0);
        for _ in 0..2000 {
            let step = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - Vec3::splat(0.5);
            p += step * 0.4;
            near.get(&index, p, radius, margin);
            assert!(near.covering(p, radius).is_some(), "at {p}");
        }
    }

    /// Whenever a list says it covers a query, it holds every box within the query's radius
    /// (brute force), near and at the edge of its reach.
    #[test]
    fn a_covering_list_holds_every_box_within_the_query() {
        let mut rng = DroneRng::new(5, 0);
        let mut point = |scale: Real| Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * scale;
        let boxes: Vec<Aabb> = (0..400)
            .map(|_| {
                let c = point(20.0);
                let h = point(1.0);
                Aabb { min: c - h, max: c + h }
            })
            .collect();
        let index = ObstacleIndex::new(boxes.iter().copied().enumerate());
        let (mut covered, mut refused) = (0, 0);
        for _ in 0..300 {
            let anchor = point(20.0);
            let mut near = NearList::default();
            near.get(&index, anchor, 3.0, 0.75);
            for _ in 0..20 {
                let p = anchor + (point(2.0) - Vec3::splat(1.0));
                let radius = 2.0 + point(2.0).x;
                match near.covering(p, radius) {
                    Some(items) => {
                        covered += 1;
                        for (j, b) in boxes.iter().enumerate() {
                            if b.distance_to_point(p) <= radius {
                                assert!(items.binary_search(&(j as u32)).is_ok(), "box {j} missing");
                            }
                        }
                    }
                    None => refused += 1,
                }
            }
        }
        assert!(covered > 500 && refused > 500, "{covered} covered, {refused} refused");
    }
}

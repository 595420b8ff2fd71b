//! A route: a polyline from a drone's position to its goal, measured by arc length `s` (world
//! units) from its first point.

use crate::math::{Real, Vec3, segment_closest_t};
use serde::Serialize;

/// A polyline with the arc length at each of its points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Route {
    points: Vec<Vec3>,
    /// `cumulative[k]`: arc length from the first point to point `k`.
    #[serde(skip)]
    cumulative: Vec<Real>,
}

impl Route {
    /// The route through `points` (at least one).
    ///
    /// ```
    /// use swarmfield::guide::Route;
    /// use swarmfield::math::Vec3;
    /// let r = Route::new(vec![Vec3::ZERO, Vec3::X * 3.0, Vec3::new(3.0, 4.0, 0.0)]);
    /// assert_eq!(r.length(), 7.0);
    /// assert_eq!(r.point_at(5.0), Vec3::new(3.0, 2.0, 0.0));
    /// ```
    #[must_use]
    pub fn new(points: Vec<Vec3>) -> Self {
        let mut cumulative = Vec::with_capacity(points.len());
        let mut s = 0.0;
        for (k, p) in points.iter().enumerate() {
            if k > 0 {
                s += points[k - 1].distance(*p);
            }
            cumulative.push(s);
        }
        Self { points, cumulative }
    }

    /// The points, from the start to the goal.
    #[must_use]
    pub fn points(&self) -> &[Vec3] {
        &self.points
    }

    /// Total length (world units).
    #[must_use]
    pub fn length(&self) -> Real {
        self.cumulative.last().copied().unwrap_or(0.0)
    }

    /// The last point (the goal).
    #[must_use]
    pub fn end(&self) -> Vec3 {
        self.points.last().copied().unwrap_or(Vec3::ZERO)
    }

    /// The point at arc length `s`, clamped to the route.
    #[must_use]
    pub fn point_at(&self, s: Real) -> Vec3 {
        let s = s.clamp(0.0, self.length());
        let k = self.cumulative.partition_point(|&c| c <= s).clamp(1, self.points.len().max(1));
        if k >= self.points.len() {
            return self.end();
        }
        let (a, b) = (self.points[k - 1], self.points[k]);
        let span = self.cumulative[k] - self.cumulative[k - 1];
        if span <= 0.0 { b } else { a.lerp(b, (s - self.cumulative[k - 1]) / span) }
    }

    /// The arc length of the point of the route nearest `p` among those with arc length in
    /// `[from, to]`, and its distance from `p` (the earliest such point on a tie).
    ///
    /// ```
    /// use swarmfield::guide::Route;
    /// use swarmfield::math::Vec3;
    /// let r = Route::new(vec![Vec3::ZERO, Vec3::X * 10.0]);
    /// assert_eq!(r.project(Vec3::new(4.0, 1.0, 0.0), 0.0, 10.0), (4.0, 1.0));
    /// assert_eq!(r.project(Vec3::new(4.0, 1.0, 0.0), 6.0, 10.0).0, 6.0);
    /// ```
    #[must_use]
    pub fn project(&self, p: Vec3, from: Real, to: Real) -> (Real, Real) {
        let (from, to) = (from.clamp(0.0, self.length()), to.clamp(0.0, self.length()));
        let mut best = (from, self.point_at(from).distance(p));
        for (a, b, s0, s1) in self.pieces(from, to) {
            let t = segment_closest_t(a, b, p);
            let d = a.lerp(b, t).distance(p);
            if d < best.1 {
                best = (s0 + t * (s1 - s0), d);
            }
        }
        best
    }

    /// The pieces of the route between arc lengths `from` and `to`: `(a, b, s_a, s_b)`.
    pub fn pieces(&self, from: Real, to: Real) -> impl Iterator<Item = (Vec3, Vec3, Real, Real)> + '_ {
        let (from, to) = (from.max(0.0), to.min(self.length()));
        let first = self.cumulative.partition_point(|&c| c <= from).max(1);
        (first..self.points.len()).take_while(move |&k| self.cumulative[k - 1] < to).filter(move |_| from < to).map(
            move |k| {
                let (c0, c1) = (self.cumulative[k - 1], self.cumulative[k]);
                let (s0, s1) = (c0.max(from), c1.min(to));
                (self.point_at(s0), self.point_at(s1), s0, s1)
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_cover_the_window_exactly() {
        let r = Route::new(vec![Vec3::ZERO, Vec3::X * 2.0, Vec3::new(2.0, 2.0, 0.0), Vec3::new(2.0, 2.0, 2.0)]);
        let pieces: Vec<_> = r.pieces(1.0, 5.0).collect();
        assert_eq!(pieces.len(), 3);
        assert_eq!((pieces[0].0, pieces[0].2), (Vec3::X, 1.0));
        assert_eq!((pieces[2].1, pieces[2].3), (Vec3::new(2.0, 2.0, 1.0), 5.0));
        let covered: Real = pieces.iter().map(|p| p.3 - p.2).sum();
        assert!((covered - 4.0).abs() < 1e-12);
        assert_eq!(r.pieces(3.0, 3.0).count(), 0);
    }

    #[test]
    fn a_single_point_route_is_its_own_end() {
        let r = Route::new(vec![Vec3::ONE]);
        assert_eq!((r.length(), r.point_at(2.0), r.end()), (0.0, Vec3::ONE, Vec3::ONE));
        assert_eq!(r.project(Vec3::ZERO, 0.0, 1.0).0, 0.0);
    }
}

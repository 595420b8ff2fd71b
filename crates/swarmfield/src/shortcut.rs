//! Regression-search shortcutting (section 2.3 of the paper).
//!
//! For a drone's via-points `Q_1 .. Q_N`: from the anchor `Q_a`, extend `j` while the segment
//! `Q_a Q_(j+1)` keeps a clearance of at least `l0` (the shortcut buffer) beyond the safety
//! radius from every obstacle surface; replace `Q_a .. Q_j` by the segment `Q_a Q_j`, make
//! `Q_j` the anchor and repeat until `Q_N`. A single flown step `Q_a Q_(a+1)` is always kept,
//! so the result is never worse than the flown path. The output is checked segment by segment
//! afterwards: [`Shortcut::keeps_buffer`] is true when every segment that is not a flown step
//! keeps the buffer. Points sampled along a flight (every `k`-th step) have no flown steps
//! between them: there every segment must keep the buffer
//! ([`ShortcutObstacles::shortcut_samples`]).
//!
//! Moving obstacles are represented by the set they sweep from `t = 0` on (capsules of their
//! bounding radius around their path, see [`Obstacle::swept_segment_distance`]): a shortcut
//! segment is accepted only if it keeps the buffer from that whole set. Flown steps inside it
//! are kept as flown: they were clear at the times they were flown.
//!
//! # The index
//!
//! A plan's obstacles go once into [`ShortcutObstacles`]: the box of everything each one
//! sweeps ([`Obstacle::swept_aabb`]) in an [`ObstacleIndex`] when it is finite; planes and the
//! sweeps of a velocity (unbounded boxes) in a list that every query measures. A candidate
//! segment then measures only the obstacles whose box, grown by the distance that matters
//! (plus a rounding slack), the segment meets; the results are those of visiting every
//! obstacle (bit for bit), because a pruned obstacle provably could not have changed them:
//! - the decision "keeps `r + l0`" is the conjunction over the obstacles of a test on each
//!   alone, so its order does not matter. The segment misses the box grown by
//!   `rho = max(r + l0, 0) + slack` (a cube of half-edge `rho`, which holds the ball), so
//!   every point of the segment is farther than `rho` from the box and from the swept set in
//!   it; the computed distance is a value the distance function takes (closed forms, or the
//!   minimum of evaluations for the golden-section searches), at least the true minimum less
//!   a rounding error far below `slack`, so the obstacle passes the test.
//! - the minimum clearance ([`ShortcutObstacles::segment_clearance`]) is found within a reach
//!   `R`: the candidates met by the box test at `R + slack` are measured in scenario order with
//!   the all-pairs branch and bound; an obstacle left out has a computed distance above `R`, so
//!   when the candidates' minimum is at most `R` it is the minimum over all obstacles. Else the
//!   reach grows to that minimum (or fourfold without candidates) and the query is repeated;
//!   once every obstacle is a candidate the search is the all-pairs one. (Like the all-pairs
//!   branch and bound, this takes the cheap lower bound to be below the exact distance.)
//!
//! `slack = 1e-9 (1 + s)`, `s` the largest coordinate magnitude of the finite boxes, of the
//! segment's ends and of the reach: the distances involved are computed with errors of a few
//! ulps of `s`, a million times smaller.

use crate::math::{Real, Vec3};
use crate::obstacle::Obstacle;
use crate::spatial::ObstacleIndex;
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

/// Relative rounding slack of the box tests (see the module docs).
const SLACK: Real = 1e-9;

/// A plan's obstacles as the shortcut asks them, indexed once (see the module docs).
///
/// ```
/// use swarmfield::geometry::{Plane, Shape, Sphere};
/// use swarmfield::math::Vec3;
/// use swarmfield::obstacle::Obstacle;
/// use swarmfield::shortcut::{ShortcutObstacles, segment_clearance};
/// let mut obstacles: Vec<Obstacle> = (0..100)
///     .map(|k| {
///         let c = Vec3::new(f64::from(k % 10) * 4.0, f64::from(k / 10) * 4.0, 2.0);
///         Obstacle { shape: Shape::Sphere(Sphere { center: c, radius: 1.0 }), motion: None }
///     })
///     .collect();
/// obstacles.push(Obstacle { shape: Shape::Plane(Plane::floor(0.0)), motion: None });
/// let index = ShortcutObstacles::new(&obstacles);
/// let (a, b) = (Vec3::new(2.0, 1.0, 2.0), Vec3::new(30.0, 3.0, 2.5));
/// assert_eq!(index.segment_clearance(a, b, 0.5), segment_clearance(a, b, &obstacles, 0.5));
/// ```
#[derive(Clone, Debug)]
pub struct ShortcutObstacles<'a> {
    obstacles: &'a [Obstacle],
    /// The obstacles of a finite swept box.
    index: ObstacleIndex,
    /// The others (planes, sweeps along a velocity), measured by every query; ascending.
    always: Vec<usize>,
    /// Largest coordinate magnitude of the indexed boxes.
    scale: Real,
}

impl<'a> ShortcutObstacles<'a> {
    /// Indexes `obstacles` (O(M log M), once per plan).
    #[must_use]
    pub fn new(obstacles: &'a [Obstacle]) -> Self {
        let mut always = Vec::new();
        let mut boxes = Vec::with_capacity(obstacles.len());
        for (j, o) in obstacles.iter().enumerate() {
            let bx = o.swept_aabb();
            if o.shape.is_unbounded() || !(bx.min.is_finite() && bx.max.is_finite()) {
                always.push(j);
            } else {
                boxes.push((j, bx));
            }
        }
        let scale = boxes.iter().map(|(_, b)| b.min.abs().max(b.max.abs()).max_element()).fold(0.0, Real::max);
        Self { obstacles, index: ObstacleIndex::new(boxes), always, scale }
    }

    /// No index: every query visits every obstacle, in scenario order (the all-pairs oracle,
    /// [`crate::spatial::IndexKind::None`]).
    #[must_use]
    pub fn all_pairs(obstacles: &'a [Obstacle]) -> Self {
        Self { obstacles, index: ObstacleIndex::default(), always: (0..obstacles.len()).collect(), scale: 0.0 }
    }

    /// The obstacles.
    #[must_use]
    pub fn obstacles(&self) -> &'a [Obstacle] {
        self.obstacles
    }

    /// The rounding slack of a box test of the segment `a`-`b` at `reach`.
    fn slack(&self, a: Vec3, b: Vec3, reach: Real) -> Real {
        let s = self.scale.max(a.abs().max_element()).max(b.abs().max_element()).max(reach.abs());
        SLACK * (1.0 + s)
    }

    /// Whether the segment `a`-`b` keeps `buffer` beyond `safety_radius` from every obstacle
    /// (from everything a moving one sweeps), as [`Obstacle::sweep_clear`] decides for each.
    #[must_use]
    pub fn keeps(&self, a: Vec3, b: Vec3, safety_radius: Real, buffer: Real) -> bool {
        let pass = |j: usize| self.obstacles[j].sweep_clear(a, b, |d| d - safety_radius >= buffer);
        if !self.always.iter().all(|&j| pass(j)) {
            return false;
        }
        let reach = (safety_radius + buffer).max(0.0);
        if self.index.is_empty() {
            return true;
        }
        if !reach.is_finite() || safety_radius.is_nan() || buffer.is_nan() {
            // Nothing to prune by: measure everything.
            return self.obstacles.iter().all(|o| o.sweep_clear(a, b, |d| d - safety_radius >= buffer));
        }
        self.index.all_near_segment(a, b, reach + self.slack(a, b, reach), pass)
    }

    /// Minimum clearance of the segment `a`-`b` to every obstacle (`None` without obstacles),
    /// bit for bit [`segment_clearance`] over all of them.
    #[must_use]
    pub fn segment_clearance(&self, a: Vec3, b: Vec3, safety_radius: Real) -> Option<Real> {
        self.clearance_from(a, b, safety_radius, 2.0 * safety_radius)
    }

    /// [`ShortcutObstacles::segment_clearance`], searching first within `reach` of the segment.
    fn clearance_from(&self, a: Vec3, b: Vec3, safety_radius: Real, mut reach: Real) -> Option<Real> {
        if self.index.is_empty() {
            return min_distance(self.always.iter().map(|&j| &self.obstacles[j]), a, b).map(|m| m - safety_radius);
        }
        let mut candidates = Vec::new();
        loop {
            candidates.clear();
            candidates.extend_from_slice(&self.always);
            let every = !(reach.is_finite() && reach >= 0.0);
            if every {
                candidates.extend(0..self.obstacles.len());
                candidates.sort_unstable();
                candidates.dedup();
            } else {
                self.index.all_near_segment(a, b, reach + self.slack(a, b, reach), |j| {
                    candidates.push(j);
                    true
                });
                candidates.sort_unstable();
            }
            let best = min_distance(candidates.iter().map(|&j| &self.obstacles[j]), a, b);
            if candidates.len() == self.obstacles.len() || best.is_some_and(|m| m <= reach) {
                return best.map(|m| m - safety_radius);
            }
            // Every obstacle within the candidates' minimum is met at that reach; without
            // candidates look four times as far (an infinite or NaN reach visits everything).
            reach = match best {
                Some(m) if m > reach => m,
                _ => 4.0 * reach.max(Real::MIN_POSITIVE),
            };
        }
    }

    /// Shortens `path` with buffer `buffer` beyond `safety_radius` (see the module docs):
    /// `path` holds every flown step, so a step kept as it was flown is clear by flight.
    #[must_use]
    pub fn shortcut(&self, path: &[Vec3], safety_radius: Real, buffer: Real) -> Shortcut {
        self.shortcut_of(path, safety_radius, buffer, true)
    }

    /// [`ShortcutObstacles::shortcut`] of points sampled along a flight (every `k`-th step,
    /// `k > 1`): the chord between two samples was never flown, so every segment of the result,
    /// a kept chord as well, must keep the buffer for [`Shortcut::keeps_buffer`].
    ///
    /// ```
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// use swarmfield::obstacle::Obstacle;
    /// use swarmfield::shortcut::ShortcutObstacles;
    /// let ball = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::new(5.0, 0.0, 0.0), radius: 1.0 }), motion: None };
    /// let obstacles = ShortcutObstacles::new(std::slice::from_ref(&ball));
    /// // Two samples of a flight round the ball: their chord crosses it.
    /// let samples = [Vec3::ZERO, Vec3::new(10.0, 0.0, 0.0)];
    /// assert!(obstacles.shortcut(&samples, 0.5, 0.2).keeps_buffer);
    /// assert!(!obstacles.shortcut_samples(&samples, 0.5, 0.2).keeps_buffer);
    /// ```
    #[must_use]
    pub fn shortcut_samples(&self, samples: &[Vec3], safety_radius: Real, buffer: Real) -> Shortcut {
        self.shortcut_of(samples, safety_radius, buffer, false)
    }

    fn shortcut_of(&self, path: &[Vec3], safety_radius: Real, buffer: Real, steps_flown: bool) -> Shortcut {
        let mut points = Vec::new();
        let mut flown_step = Vec::new();
        if let Some(&first) = path.first() {
            points.push(first);
        }
        let mut anchor = 0;
        while anchor + 1 < path.len() {
            let mut j = anchor + 1;
            while j + 1 < path.len() && self.keeps(path[anchor], path[j + 1], safety_radius, buffer) {
                j += 1;
            }
            flown_step.push(steps_flown && j == anchor + 1);
            points.push(path[j]);
            anchor = j;
        }
        // From +0: `Sum` of floats starts at -0, which a path of one point would report.
        let length = points.windows(2).map(|w| w[0].distance(w[1])).fold(0.0, |a, b| a + b);
        let mut min_clearance: Option<Real> = None;
        let mut keeps_buffer = true;
        // A kept segment is clear by `buffer`: its minimum is most often found within the reach.
        let reach = 2.0 * (safety_radius + buffer);
        for (w, &is_flown) in points.windows(2).zip(&flown_step) {
            if let Some(c) = self.clearance_from(w[0], w[1], safety_radius, reach) {
                min_clearance = Some(min_clearance.map_or(c, |m| m.min(c)));
                keeps_buffer &= is_flown || c >= buffer;
            }
        }
        Shortcut { points, length, min_clearance, keeps_buffer }
    }
}

/// The all-pairs branch and bound: the minimum swept distance of the segment `a`-`b` over
/// `obstacles`, in their order. An obstacle whose cheap lower bound is not below the best so
/// far cannot change the minimum, so the exact (iterative) query is skipped for it.
fn min_distance<'o>(obstacles: impl IntoIterator<Item = &'o Obstacle>, a: Vec3, b: Vec3) -> Option<Real> {
    let mut best: Option<Real> = None;
    for o in obstacles {
        if best.is_some_and(|m| o.swept_lower_bound(a, b) >= m) {
            continue;
        }
        let d = o.swept_segment_distance(a, b);
        best = Some(best.map_or(d, |m| m.min(d)));
    }
    best
}

/// Minimum clearance of the segment `a`-`b` to every obstacle (`None` without obstacles),
/// visiting every one; for many segments against the same obstacles,
/// [`ShortcutObstacles::segment_clearance`] gives the same values through an index.
///
/// A moving obstacle counts with everything it sweeps from `t = 0` on
/// ([`Obstacle::swept_segment_distance`]): a shortened path has no timing of its own, so a
/// shortcut is only taken where it is clear of the obstacle whenever it is flown.
#[must_use]
pub fn segment_clearance(a: Vec3, b: Vec3, obstacles: &[Obstacle], safety_radius: Real) -> Option<Real> {
    min_distance(obstacles, a, b).map(|m| m - safety_radius)
}

/// Shortens `path` against `obstacles` with buffer `buffer` beyond `safety_radius`, indexing
/// them first ([`ShortcutObstacles::new`]; build it once to shorten several paths).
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
    ShortcutObstacles::new(obstacles).shortcut(path, safety_radius, buffer)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Cuboid, Cylinder, Plane, Shape, Sphere};
    use crate::obstacle::{Motion, Waypoint};
    use proptest::prelude::*;

    /// The shortcut as it was before the index, every obstacle for every candidate segment:
    /// the oracle.
    fn all_pairs_shortcut(path: &[Vec3], obstacles: &[Obstacle], safety_radius: Real, buffer: Real) -> Shortcut {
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
        let length = points.windows(2).map(|w| w[0].distance(w[1])).fold(0.0, |a, b| a + b);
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

    /// The same shortcut, bit for bit.
    fn assert_same(got: &Shortcut, want: &Shortcut) -> Result<(), TestCaseError> {
        let bits = |p: &[Vec3]| p.iter().map(|v| v.to_array().map(f64::to_bits)).collect::<Vec<_>>();
        prop_assert_eq!(bits(&got.points), bits(&want.points));
        prop_assert_eq!(got.length.to_bits(), want.length.to_bits());
        prop_assert_eq!(got.min_clearance.map(f64::to_bits), want.min_clearance.map(f64::to_bits));
        prop_assert_eq!(got.keeps_buffer, want.keeps_buffer);
        Ok(())
    }

    /// One obstacle of a random scene: `kind` picks the shape (sphere, box, cylinder, plane),
    /// `motion` none (most), a velocity or waypoints.
    fn obstacle(kind: u8, at: Vec3, dims: Vec3, motion: u8, mv: Vec3) -> Obstacle {
        let shape = match kind {
            0 => Shape::Sphere(Sphere { center: at, radius: dims.x }),
            1 => Shape::Box(Cuboid { center: at, size: dims }),
            2 => Shape::Cylinder(Cylinder { base: at, radius: 0.5 * dims.x, height: 2.0 * dims.z }),
            // World surfaces 7 to 11 from the origin, axis-aligned or tilted.
            _ => {
                let axis = (dims.x * 10.0) as usize % 4;
                let normal = if axis == 3 {
                    Vec3::new(0.3, -0.4, 1.0).normalize()
                } else {
                    let mut n = Vec3::ZERO;
                    n[axis] = if mv.x > 0.0 { 1.0 } else { -1.0 };
                    n
                };
                return Obstacle { shape: Shape::Plane(Plane { normal, offset: -7.0 - dims.y }), motion: None };
            }
        };
        let motion = match motion {
            0 => Some(Motion::Velocity(mv * 0.3)),
            1 => Some(Motion::Waypoints(vec![
                Waypoint { time_s: -1.0, position: at - mv },
                Waypoint { time_s: 2.0, position: at + mv },
                Waypoint { time_s: 4.0, position: at + Vec3::new(mv.z, mv.x, mv.y) },
            ])),
            _ => None,
        };
        Obstacle { shape, motion }
    }

    /// A random scene: up to 60 obstacles of every kind in a cube of edge 20.
    fn scene() -> impl Strategy<Value = Vec<Obstacle>> {
        let v = |lo: f64, hi: f64| (lo..hi, lo..hi, lo..hi).prop_map(|(x, y, z)| Vec3::new(x, y, z));
        proptest::collection::vec(
            (
                prop_oneof![4 => Just(0u8), 2 => Just(1), 2 => Just(2), 1 => Just(3)],
                v(-10.0, 10.0),
                v(0.1, 2.5),
                prop_oneof![1 => Just(0u8), 1 => Just(1), 8 => Just(2)],
                v(-3.0, 3.0),
            ),
            0..60,
        )
        .prop_map(|o| o.into_iter().map(|(kind, at, dims, motion, mv)| obstacle(kind, at, dims, motion, mv)).collect())
    }

    /// A random walk of 2 to 40 points inside the scene.
    fn walk() -> impl Strategy<Value = Vec<Vec3>> {
        (
            (-8.0..8.0f64, -8.0..8.0f64, -8.0..8.0f64),
            proptest::collection::vec((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), 1..40),
        )
            .prop_map(|((x, y, z), steps)| {
                let mut p = Vec3::new(x, y, z);
                let mut path = vec![p];
                for (dx, dy, dz) in steps {
                    p += Vec3::new(dx, dy, dz);
                    path.push(p);
                }
                path
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]

        /// Through the index the shortcut accepts exactly the segments the all-pairs search
        /// accepts and reports the same figures, bit for bit; so does the all-pairs oracle
        /// kind; every segment's clearance and decision agree too.
        #[test]
        fn indexed_shortcut_is_the_all_pairs_shortcut(
            obstacles in scene(),
            path in walk(),
            r in 0.05..0.8f64,
            buffer in prop_oneof![Just(0.0), 0.0..0.6f64],
        ) {
            let index = ShortcutObstacles::new(&obstacles);
            let want = all_pairs_shortcut(&path, &obstacles, r, buffer);
            assert_same(&index.shortcut(&path, r, buffer), &want)?;
            assert_same(&shortcut(&path, &obstacles, r, buffer), &want)?;
            assert_same(&ShortcutObstacles::all_pairs(&obstacles).shortcut(&path, r, buffer), &want)?;
            for (k, &a) in path.iter().enumerate() {
                let b = path[(k * 7 + 3) % path.len()];
                prop_assert_eq!(
                    index.segment_clearance(a, b, r).map(f64::to_bits),
                    segment_clearance(a, b, &obstacles, r).map(f64::to_bits)
                );
                let keeps = obstacles.iter().all(|o| o.sweep_clear(a, b, |d| d - r >= buffer));
                prop_assert_eq!(index.keeps(a, b, r, buffer), keeps);
            }
        }
    }

    /// A forest of 2,000 spheres, boxes and cylinders on a floor, with a few moving ones: long
    /// random walks are shortened exactly as by the all-pairs search, and the test means
    /// something (segments are both accepted and refused, and the index prunes).
    #[test]
    fn indexed_shortcut_is_the_all_pairs_shortcut_in_a_forest() {
        let mut rng = crate::rng::DroneRng::new(3, 7);
        let mut u = move || rng.uniform();
        let mut obstacles = vec![Obstacle { shape: Shape::Plane(Plane::floor(0.0)), motion: None }];
        for k in 0..2000 {
            let at = Vec3::new(u() * 120.0, u() * 120.0, u() * 6.0);
            let dims = Vec3::new(0.2 + u(), 0.2 + u(), 0.2 + 2.0 * u());
            let motion = if k % 400 == 0 {
                0
            } else if k % 400 == 1 {
                1
            } else {
                2
            };
            obstacles.push(obstacle((k % 3) as u8, at, dims, motion, Vec3::new(u(), u(), 0.0)));
        }
        let index = ShortcutObstacles::new(&obstacles);
        let (r, buffer) = (0.3, 0.2);
        let (mut kept, mut straightened) = (0, 0);
        for seed in 0..6 {
            let start = Vec3::new(10.0 + 20.0 * f64::from(seed), 5.0, 3.0);
            let path: Vec<Vec3> = (0..300)
                .map(|i| {
                    let t = f64::from(i);
                    start + Vec3::new(0.05 * (t * 0.3).sin(), 0.35 * t, 0.5 * (t * 0.1).cos())
                })
                .collect();
            let want = all_pairs_shortcut(&path, &obstacles, r, buffer);
            assert_same(&index.shortcut(&path, r, buffer), &want).unwrap();
            kept += want.points.len();
            straightened += path.len() - want.points.len();
        }
        assert!(kept > 20 && straightened > 100, "{kept} kept, {straightened} straightened");
        let mut visited = 0;
        index.index.all_near_segment(Vec3::new(10.0, 5.0, 3.0), Vec3::new(10.0, 40.0, 3.0), r + buffer, |_| {
            visited += 1;
            true
        });
        assert!(visited < 200, "the index visits {visited} of 2000 for a 35-long segment");
    }

    #[test]
    fn a_path_of_one_point_has_length_plus_zero() {
        let s = shortcut(&[Vec3::ONE], &[], 0.5, 0.2);
        assert_eq!(s.points, vec![Vec3::ONE]);
        assert!(s.length == 0.0 && s.length.is_sign_positive(), "{}", s.length);
    }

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
